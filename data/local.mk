## Data shipped with the program.

demodatadir = $(pkgdatadir)
dist_demodata_DATA = \
	data/README.md \
	data/room-cur.scan \
	data/room-ref.scan
EXTRA_DIST += data/demo.sh
