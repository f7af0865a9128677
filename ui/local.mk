## The desktop application `lasmap` (GTK 3 + GooCanvas 2), built unless
## configure found no GTK or was given --disable-gui. The .ui templates,
## menus and CSS are compiled into a GResource; the GSettings schema is
## also compiled into ui/ so that the uninstalled program finds it.

APP_ID = org.lasmap.LasMap

UI_RESOURCE_XML = ui/lasmap.gresource.xml
UI_RESOURCE_FILES = \
	ui/gtk/help-overlay.ui \
	ui/gtk/menus.ui \
	ui/lasmap-window.ui \
	ui/lasmap.css \
	ui/data/$(APP_ID).svg
UI_SCHEMA = ui/data/$(APP_ID).gschema.xml
UI_DESKTOP_IN = ui/data/$(APP_ID).desktop.in
UI_METAINFO_IN = ui/data/$(APP_ID).metainfo.xml.in

## The sources shared by the program and its bench/tests.
UI_CORE_SOURCES = \
	ui/canvas/lasmap-canvas.c ui/canvas/lasmap-canvas.h ui/canvas/lasmap-goo.h \
	ui/canvas/lasmap-points-item.c ui/canvas/lasmap-points-item.h \
	ui/canvas/lasmap-cached-group.c ui/canvas/lasmap-cached-group.h

## One folder a concept: the canvas, the robot (connection, driving), the
## map-building workflow, the PCA; the shell stays at the top.
UI_FOLDERS_CPPFLAGS = -I$(top_srcdir)/ui/canvas -I$(top_srcdir)/ui/robot \
	-I$(top_srcdir)/ui/mapping -I$(top_srcdir)/ui/pca

EXTRA_DIST += $(UI_RESOURCE_XML) $(UI_RESOURCE_FILES) $(UI_SCHEMA) \
	$(UI_DESKTOP_IN) $(UI_METAINFO_IN) ui/README.md

if BUILD_GUI
UI_CPPFLAGS = $(AM_CPPFLAGS) -I$(top_srcdir)/ui -I$(top_builddir)/ui $(UI_FOLDERS_CPPFLAGS) \
	-DLOCALEDIR=\"$(localedir)\" -DBINDIR=\"$(bindir)\" \
	-DPKGDATADIR=\"$(pkgdatadir)\" \
	-DLASMAP_BUILDDIR=\"$(abs_top_builddir)\" \
	-DLASMAP_SRCDIR=\"$(abs_top_srcdir)\" \
	-DLASMAP_APP_ID=\"$(APP_ID)\" \
	-DGDK_VERSION_MIN_REQUIRED=GDK_VERSION_3_22 \
	-DGLIB_VERSION_MIN_REQUIRED=GLIB_VERSION_2_56
UI_CFLAGS = $(AM_CFLAGS) $(GUI_CFLAGS) -Wno-missing-field-initializers

noinst_LTLIBRARIES += ui/libcanvas.la
ui_libcanvas_la_SOURCES = $(UI_CORE_SOURCES)
ui_libcanvas_la_CPPFLAGS = $(UI_CPPFLAGS)
ui_libcanvas_la_CFLAGS = $(UI_CFLAGS)
ui_libcanvas_la_LIBADD = lib/liblasmap/liblasmap.la $(GUI_LIBS) -lm

bin_PROGRAMS += ui/lasmap
ui_lasmap_SOURCES = \
	ui/main.c \
	ui/lasmap-application.c ui/lasmap-application.h \
	ui/lasmap-window.c ui/lasmap-window.h \
	ui/robot/lasmap-nav-pad.c ui/robot/lasmap-nav-pad.h \
	ui/robot/lasmap-drive.c ui/robot/lasmap-drive.h \
	ui/robot/lasmap-connection.c ui/robot/lasmap-connection.h \
	ui/robot/lasmap-demo-server.c ui/robot/lasmap-demo-server.h
nodist_ui_lasmap_SOURCES = ui/lasmap-resources.c ui/lasmap-resources.h
ui_lasmap_CPPFLAGS = $(UI_CPPFLAGS)
ui_lasmap_CFLAGS = $(UI_CFLAGS)
ui_lasmap_LDADD = ui/libcanvas.la lib/liblasmap/liblasmap.la \
	$(GUI_LIBS) $(LTLIBINTL) -lm
## GtkBuilder finds the templates' signal handlers by name.
ui_lasmap_LDFLAGS = -export-dynamic

UI_RESOURCE_DEPS = \
	$(srcdir)/ui/gtk/help-overlay.ui \
	$(srcdir)/ui/gtk/menus.ui \
	$(srcdir)/ui/lasmap-window.ui \
	$(srcdir)/ui/lasmap.css \
	$(srcdir)/ui/data/$(APP_ID).svg
ui/lasmap-resources.c: $(srcdir)/$(UI_RESOURCE_XML) $(UI_RESOURCE_DEPS)
	$(AM_V_GEN)$(MKDIR_P) ui && $(GLIB_COMPILE_RESOURCES) --target=$@ \
		--sourcedir=$(srcdir)/ui --generate-source --c-name lasmap $<
ui/lasmap-resources.h: $(srcdir)/$(UI_RESOURCE_XML) $(UI_RESOURCE_DEPS)
	$(AM_V_GEN)$(MKDIR_P) ui && $(GLIB_COMPILE_RESOURCES) --target=$@ \
		--sourcedir=$(srcdir)/ui --generate-header --c-name lasmap $<
BUILT_SOURCES += ui/lasmap-resources.c ui/lasmap-resources.h
CLEANFILES += ui/lasmap-resources.c ui/lasmap-resources.h

## GSettings: the schema installed (and compiled unless DESTDIR is set, as
## packages compile it in their trigger), and compiled here for the
## uninstalled program.
gsettingsschemadir = $(datadir)/glib-2.0/schemas
gsettingsschema_DATA = $(UI_SCHEMA)
ui/gschemas.compiled: $(srcdir)/$(UI_SCHEMA)
	$(AM_V_GEN)$(MKDIR_P) ui && \
		$(GLIB_COMPILE_SCHEMAS) --strict --targetdir=ui $(srcdir)/ui/data
noinst_DATA = ui/gschemas.compiled
CLEANFILES += ui/gschemas.compiled

## The desktop entry and the AppStream metainfo, with their translations.
desktopdir = $(datadir)/applications
desktop_DATA = ui/$(APP_ID).desktop
ui/$(APP_ID).desktop: $(srcdir)/$(UI_DESKTOP_IN) $(top_srcdir)/po/es.po
	$(AM_V_GEN)$(MKDIR_P) ui && $(MSGFMT) --desktop -d $(top_srcdir)/po \
		--template $(srcdir)/$(UI_DESKTOP_IN) -o $@
metainfodir = $(datadir)/metainfo
metainfo_DATA = ui/$(APP_ID).metainfo.xml
ui/$(APP_ID).metainfo.xml: $(srcdir)/$(UI_METAINFO_IN) $(top_srcdir)/po/es.po
	$(AM_V_GEN)$(MKDIR_P) ui && $(MSGFMT) --xml -d $(top_srcdir)/po \
		--template $(srcdir)/$(UI_METAINFO_IN) -o $@
CLEANFILES += ui/$(APP_ID).desktop ui/$(APP_ID).metainfo.xml

icondir = $(datadir)/icons/hicolor/scalable/apps
icon_DATA = ui/data/$(APP_ID).svg

install-data-hook: install-gui-schemas
install-gui-schemas:
	@if test -z "$(DESTDIR)"; then \
		echo "glib-compile-schemas $(gsettingsschemadir)"; \
		$(GLIB_COMPILE_SCHEMAS) $(gsettingsschemadir); \
	fi
uninstall-hook: uninstall-gui-schemas
uninstall-gui-schemas:
	@if test -z "$(DESTDIR)"; then \
		if ls $(gsettingsschemadir)/*.gschema.xml >/dev/null 2>&1; then \
			$(GLIB_COMPILE_SCHEMAS) $(gsettingsschemadir); \
		else \
			rm -f $(gsettingsschemadir)/gschemas.compiled; \
		fi; \
	fi
endif
.PHONY: install-gui-schemas uninstall-gui-schemas

## bench/gui: the live-scan update under a map of 100 photoscans (needs a
## display: bench/gui.sh runs it under Xvfb).
EXTRA_DIST += bench/gui.c bench/gui.sh
if BUILD_GUI
EXTRA_PROGRAMS += bench/gui
CLEANFILES += bench/gui
bench_gui_SOURCES = bench/gui.c
bench_gui_CPPFLAGS = $(UI_CPPFLAGS) -DTOP_SRCDIR=\"$(abs_top_srcdir)\"
bench_gui_CFLAGS = $(UI_CFLAGS)
bench_gui_LDADD = ui/libcanvas.la lib/liblasmap/liblasmap.la $(GUI_LIBS) -lm
endif

## The installed metadata (tests/gui-install.sh: make install DESTDIR=);
## the shell end to end under Xvfb against lasmapd --sim (tests/gui-shell.sh).
TESTS += tests/gui-install.sh tests/gui-shell.sh
EXTRA_DIST += tests/gui-install.sh tests/gui-shell.sh tests/gui-shell.py tests/gui-env.sh
