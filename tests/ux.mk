## harden-ux: command-line checks of what a new user trips over.
UX_TESTS = tests/ux-cli.sh
EXTRA_DIST += $(UX_TESTS) tests/es-locale.sh
TESTS += $(UX_TESTS)
