## Data shipped with the program.

demodatadir = $(pkgdatadir)
dist_demodata_DATA = \
	data/README.md \
	data/office.pgm \
	data/office.yaml \
	data/room-cur.scan \
	data/room-loop.log \
	data/room-loop.relations \
	data/room-ref.scan
EXTRA_DIST += data/demo.sh

## The program that draws the office world (tests/office-world.sh checks
## that it still gives the committed files).
noinst_PROGRAMS += data/make-office
data_make_office_SOURCES = data/make-office.c
data_make_office_LDADD = -lm
