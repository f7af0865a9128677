# Build a LasMap map file from a CARMEN log's FLASER lines and a pose
# file ("timestamp x y theta" per scan, in the same order), e.g. the
# Intel run with its ground truth, for benchmarking the export on real
# data (docs/BENCHMARKS.md):
#   LC_ALL=C awk -f bench/carmen-gt-map.awk gt.txt scans.log > intel.lmap
# With -v max=N only the first N scans are kept.
# FLASER has no angles: 1° steps with beam 0 at -90°; readings of 80 m
# or more are out of range, 0 is no echo.
FNR == NR { t[NR] = $1; x[NR] = $2; y[NR] = $3; th[NR] = $4; np = NR; next }
$1 == "FLASER" && (max == "" || k < max + 0) {
	n = $2; k++
	if (k > np) { print "more scans than poses" > "/dev/stderr"; exit 1 }
	ranges = ""; status = ""
	for (i = 3; i < 3 + n; i++) {
		ranges = ranges " " $i
		status = status ($i + 0 >= 80 ? "1" : $i + 0 <= 0 ? "2" : "0")
	}
	scan[k] = sprintf("SCAN %d POLAR %d -1.5707963267948966 0.017453292519943295 80\n" \
		"POSE %s %s %s\nSCAN_POSE 0 0 0\nTIME %s\nRANGES%s\nSTATUS %s\n",
		k - 1, n, x[k], y[k], th[k], t[k], ranges, status)
}
END {
	print "LASMAP-MAP 1"
	print "SCANS " k
	for (i = 1; i <= k; i++) printf "%s", scan[i]
	print "END"
}
