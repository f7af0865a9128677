# Score a `lasmap-pca track` output against a ground truth file
# ("timestamp x y theta" per scan, radians), matching lines by timestamp:
#   awk -f bench/track-score.awk [-v splice=N] gt.txt track.out
# splice = the number of scans before a kidnapping (0: none). Prints
# one line of "key value" pairs: scans, first (the first scan, 1-based,
# reported localized), first_ok (whether it was right), after (scans
# from there on), within (of those, within 0.5 m and 10 deg), share,
# median_m, median_deg, p99_m, recovery (scans after the splice until
# the output is localized and right for 5 scans in a row, counted to
# the first of them; -1 never), converged (the first scan, 1-based,
# from which 10 in a row are right, whatever their state).
function key(t) { return sprintf("%.3f", t + 0) }
function wrap(a) { while (a > 180) a -= 360; while (a < -180) a += 360; return a }
function sort(v, n,   i, j, x) {
	for (i = 2; i <= n; i++) { x = v[i]; for (j = i - 1; j >= 1 && v[j] > x; j--) v[j + 1] = v[j]; v[j + 1] = x }
}
function q(v, n, f,   i) { if (n == 0) return -1; i = int(f * (n - 1) + 0.5) + 1; return v[i] }
BEGIN { tol_m = 0.5; tol_deg = 10; pi = atan2(0, -1); recovery = -1; converged = -1 }
FNR == NR { gx[key($1)] = $2; gy[key($1)] = $3; gt[key($1)] = $4; next }
{
	n++; k = key($1)
	if (!(k in gx)) { missing++; next }
	e = sqrt(($2 - gx[k]) ^ 2 + ($3 - gy[k]) ^ 2)
	eh = wrap($4 - gt[k] * 180 / pi); if (eh < 0) eh = -eh
	ok = e <= tol_m && eh <= tol_deg
	if (!first && $5 == "localized") { first = n; first_ok = ok }
	if (ok) { okrun++; if (okrun == 10 && converged < 0) converged = n - 9 } else okrun = 0
	if (first && (splice == 0 || n <= splice)) {
		after++; if (ok) { within++; em[++ne] = e; ed[ne] = eh }
		ea[after] = e
	}
	if (splice && n > splice && recovery < 0) {
		if ($5 == "localized" && ok) { run++; if (run == 5) recovery = n - splice - 4 } else run = 0
	}
	if (splice && n > splice + 20 && recovery >= 0) {
		after2++; if (ok) within2++
	}
}
END {
	sort(em, ne); sort(ed, ne); sort(ea, after)
	printf "scans %d missing %d first %d first_ok %d after %d within %d share %.4f median_m %.4f median_deg %.3f p99_m %.3f converged %d", \
		n, missing, first, first_ok, after, within, after ? within / after : 0, q(em, ne, 0.5), q(ed, ne, 0.5), q(ea, after, 0.99), converged
	if (splice) printf " recovery %d after_splice %d within_after_splice %d", recovery, after2, within2
	printf "\n"
}
