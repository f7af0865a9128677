// The yardstick of `lasmap-sim grid` (issue 14): MRPT's
// COccupancyGridMap2D::laserScanSimulator for the same poses, one thread.
//
//   peer-sim WORLD.yaml SET.lss OUT
//
// Loads the ROS map (map_server YAML), reads the poses of a binary scan
// set (docs/formats.md) and its geometry (rays over start..start + (N-1)
// step, maximum range), simulates every scan with the set's noise-free
// geometry and a 1 cm range noise as lasmap-sim's default, and writes the
// ranges as float32 to OUT (what lasmap-sim grid writes, less the poses).
// Built and run by bench/peer-sim.sh.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>

static uint32_t u32(const unsigned char *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static double f64(const unsigned char *p)
{
	uint64_t v = (uint64_t)u32(p) | (uint64_t)u32(p + 4) << 32;
	double d;

	std::memcpy(&d, &v, sizeof(d));
	return d;
}

int main(int argc, char **argv)
{
	if (argc != 4) {
		std::fprintf(stderr, "usage: peer-sim WORLD.yaml SET.lss OUT\n");
		return 2;
	}
	mrpt::maps::COccupancyGridMap2D grid;
	if (!grid.loadFromROSMapServerYAML(argv[1])) {
		std::fprintf(stderr, "peer-sim: cannot load %s\n", argv[1]);
		return 1;
	}
	FILE *in = std::fopen(argv[2], "rb");
	unsigned char h[64];
	if (!in || std::fread(h, 1, 64, in) != 64 || std::memcmp(h, "LMSCNSET", 8) != 0) {
		std::fprintf(stderr, "peer-sim: %s: not a binary scan set\n", argv[2]);
		return 1;
	}
	const size_t n = u32(h + 16);
	const uint64_t m = (uint64_t)u32(h + 24) | (uint64_t)u32(h + 28) << 32;
	const double start = f64(h + 32), step = f64(h + 40), max_range = f64(h + 48);
	std::vector<unsigned char> rec(24 + 4 * n);
	std::vector<double> poses;
	poses.reserve(3 * m);
	for (uint64_t k = 0; k < m; k++) {
		if (std::fread(rec.data(), 1, rec.size(), in) != rec.size()) {
			std::fprintf(stderr, "peer-sim: %s: truncated\n", argv[2]);
			return 1;
		}
		for (int i = 0; i < 3; i++)
			poses.push_back(f64(rec.data() + 8 * i));
	}
	std::fclose(in);

	FILE *out = std::fopen(argv[3], "wb");
	if (!out)
		return 1;
	mrpt::obs::CObservation2DRangeScan scan;
	scan.aperture = (float)(step * (double)(n - 1));
	scan.rightToLeft = true;
	scan.maxRange = (float)max_range;
	// The scan is centred on the sensor's heading: start = -aperture / 2.
	const double turn = start + 0.5 * (double)scan.aperture;
	scan.sensorPose = mrpt::poses::CPose3D(0, 0, 0, turn, 0, 0);
	std::vector<float> r(n);
	for (uint64_t k = 0; k < m; k++) {
		mrpt::poses::CPose2D p(poses[3 * k], poses[3 * k + 1], poses[3 * k + 2]);

		grid.laserScanSimulator(scan, p, 0.6f, n, 0.01f);
		for (size_t i = 0; i < n; i++)
			r[i] = scan.getScanRangeValidity(i) ? scan.getScanRange(i) : INFINITY;
		if (std::fwrite(r.data(), sizeof(float), n, out) != n)
			return 1;
	}
	if (std::fclose(out) != 0)
		return 1;
	std::printf("%llu scans of %zu rays\n", (unsigned long long)m, n);
	return 0;
}
