## The map-building workflow of the desktop application (photoscans,
## alignment, map files, automatic mapping, PCA), built into ui/lasmap,
## and its tests: the model without a display (tests/check_session) and
## the whole application under Xvfb, driven through AT-SPI (tests/gui-e2e.sh).

UI_WORKFLOW_RESOURCE_XML = ui/lasmap-workflow.gresource.xml
UI_WORKFLOW_RESOURCE_FILES = \
	ui/mapping/lasmap-align-panel.ui \
	ui/mapping/lasmap-estimate-dialog.ui \
	ui/pca/lasmap-pca-dialog.ui

## The parts without GTK, shared with tests/check_session.
UI_MODEL_SOURCES = \
	ui/mapping/lasmap-session.c ui/mapping/lasmap-session.h \
	ui/mapping/lasmap-automap.c ui/mapping/lasmap-automap.h \
	ui/mapping/lasmap-estimate.c ui/mapping/lasmap-estimate.h \
	ui/pca/lasmap-pca-job.c ui/pca/lasmap-pca-job.h

UI_WORKFLOW_SOURCES = $(UI_MODEL_SOURCES) \
	ui/mapping/lasmap-align-panel.c ui/mapping/lasmap-align-panel.h \
	ui/mapping/lasmap-estimate-dialog.c ui/mapping/lasmap-estimate-dialog.h \
	ui/mapping/lasmap-map-chooser.c ui/mapping/lasmap-map-chooser.h \
	ui/pca/lasmap-pca-controller.c ui/pca/lasmap-pca-controller.h \
	ui/pca/lasmap-pca-dialog.c ui/pca/lasmap-pca-dialog.h \
	ui/mapping/lasmap-session-view.c ui/mapping/lasmap-session-view.h \
	ui/mapping/lasmap-task-bar.c ui/mapping/lasmap-task-bar.h \
	ui/mapping/lasmap-workflow.c ui/mapping/lasmap-workflow.h

UI_WORKFLOW_TESTS = tests/gui-e2e.sh
EXTRA_DIST += $(UI_WORKFLOW_RESOURCE_XML) $(UI_WORKFLOW_RESOURCE_FILES) \
	$(UI_WORKFLOW_TESTS) tests/gui-e2e.py tests/gui_driver.py \
	docs/screenshots.sh docs/screenshots.py

if BUILD_GUI
ui_lasmap_SOURCES += $(UI_WORKFLOW_SOURCES)
nodist_ui_lasmap_SOURCES += ui/lasmap-workflow-resources.c
ui_lasmap_CPPFLAGS += -I$(top_srcdir)
ui_lasmap_LDADD += src/libcli.la

ui/lasmap-workflow-resources.c: $(srcdir)/$(UI_WORKFLOW_RESOURCE_XML) \
		$(addprefix $(srcdir)/,$(UI_WORKFLOW_RESOURCE_FILES))
	$(AM_V_GEN)$(MKDIR_P) ui && $(GLIB_COMPILE_RESOURCES) --target=$@ \
		--sourcedir=$(srcdir)/ui --generate-source \
		--c-name lasmap_workflow $<
BUILT_SOURCES += ui/lasmap-workflow-resources.c
CLEANFILES += ui/lasmap-workflow-resources.c

if HAVE_CHECK
check_PROGRAMS += tests/check_session
TESTS += tests/check_session
tests_check_session_SOURCES = tests/check_session.c $(UI_MODEL_SOURCES)
tests_check_session_CPPFLAGS = $(TEST_CPPFLAGS) -I$(top_srcdir) -I$(top_srcdir)/ui $(UI_FOLDERS_CPPFLAGS)
tests_check_session_CFLAGS = $(TEST_CFLAGS) $(GUI_CFLAGS)
tests_check_session_LDADD = $(TEST_LIBS) src/libcli.la $(GUI_LIBS) $(LTLIBINTL)

check_PROGRAMS += tests/check_automap
TESTS += tests/check_automap
tests_check_automap_SOURCES = tests/check_automap.c $(UI_MODEL_SOURCES)
tests_check_automap_CPPFLAGS = $(tests_check_session_CPPFLAGS)
tests_check_automap_CFLAGS = $(TEST_CFLAGS) $(GUI_CFLAGS)
tests_check_automap_LDADD = $(tests_check_session_LDADD)
endif

TESTS += $(UI_WORKFLOW_TESTS)
endif
