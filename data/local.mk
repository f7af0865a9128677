## Demo worlds and examples, installed under $(pkgdatadir).

lasmapdatadir = $(pkgdatadir)
dist_lasmapdata_DATA = \
	data/office.pgm \
	data/office.yaml

## The program that draws the office world (tests/office-world.sh checks
## that it still gives the committed files).
noinst_PROGRAMS += data/make-office
data_make_office_SOURCES = data/make-office.c
data_make_office_LDADD = -lm
