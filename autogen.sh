#!/bin/sh
# Regenerate the build system (configure, Makefile.in, po/Makefile.in.in).
set -e
cd "$(dirname "$0")"
autoreconf --force --install --verbose
