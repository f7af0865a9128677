// bench/peer-icp: the peer the issue compares with, measured side by
// side: MRPT's ICP (point-to-point, "icpClassic") chaining the consecutive
// scans of a CARMEN log from the odometry estimates (or from zero), read
// with liblasmap's CARMEN reader and written as a LasMap trajectory for
// lasmap-eval. Built and run by bench/peer-icp.sh (`make bench-peer`)
// where Debian's libmrpt-slam-dev is installed.
// usage: peer-icp LOG OUT.traj odometry|zero [MAX_ITER [THRESHOLD_M [SMALLEST_M]]]
#include <mrpt/slam/CICP.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPosePDFGaussian.h>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <vector>
extern "C" {
#include <lasmap.h>
}
int main(int argc, char **argv)
{
	if (argc < 4) { fprintf(stderr, "usage: peer-icp LOG OUT.traj odometry|zero\n"); return 2; }
	bool zero = !strcmp(argv[3], "zero");
	lm_carmen_reader *r; lm_carmen_record rec;
	if (lm_carmen_open(&r, argv[1], nullptr)) { fprintf(stderr, "%s\n", lm_error_detail()); return 1; }
	std::vector<mrpt::maps::CSimplePointsMap> maps; std::vector<lm_pose> odo; std::vector<double> ts;
	while (lm_carmen_next(r, &rec) > 0) {
		if (rec.kind == LM_CARMEN_ODOM) continue;
		mrpt::maps::CSimplePointsMap m;
		for (size_t i = 0; i < lm_scan_size(rec.scan); i++)
			if (lm_scan_status(rec.scan, i) == LM_RAY_VALID) { lm_point p = lm_scan_point(rec.scan, i); m.insertPoint(p.x, p.y, 0); }
		maps.push_back(m); odo.push_back(rec.odom); ts.push_back(rec.timestamp);
	}
	lm_carmen_close(r);
	mrpt::slam::CICP icp; // defaults: icpClassic (point-to-point)
	if (argc > 4) icp.options.maxIterations = atoi(argv[4]);
	if (argc > 5) icp.options.thresholdDist = atof(argv[5]);
	if (argc > 6) icp.options.smallestThresholdDist = atof(argv[6]);
	fprintf(stderr, "peer-icp: maxIterations %u thresholdDist %g thresholdAng %g ALFA %g smallest %g\n", (unsigned)icp.options.maxIterations, icp.options.thresholdDist, icp.options.thresholdAng, icp.options.ALFA, icp.options.smallestThresholdDist);
	std::vector<lm_stamped_pose> traj(maps.size());
	traj[0].t = ts[0]; traj[0].pose = {0, 0, 0};
	auto t0 = std::chrono::steady_clock::now();
	for (size_t i = 1; i < maps.size(); i++) {
		lm_pose e = zero ? lm_pose{0, 0, 0} : lm_pose_between(&odo[i - 1], &odo[i]);
		mrpt::poses::CPose2D init(e.x, e.y, e.theta);
		mrpt::slam::CICP::TReturnInfo info;
		auto pdf = icp.Align(&maps[i - 1], &maps[i], init, info);
		mrpt::poses::CPose2D m = pdf->getMeanVal();
		lm_pose mo = { m.x(), m.y(), m.phi() };
		traj[i].t = ts[i]; traj[i].pose = lm_pose_compose(&traj[i - 1].pose, &mo);
	}
	double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
	lm_trajectory_save(traj.data(), traj.size(), argv[2]);
	fprintf(stderr, "peer-icp: %zu pairs, %.3f ms per pair\n", maps.size() - 1, 1000 * el / (maps.size() - 1));
	return 0;
}
