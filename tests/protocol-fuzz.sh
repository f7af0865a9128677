#!/bin/sh
# The protocol fuzz target's corpus (fuzz/corpus/protocol) replayed through
# the target built with the ordinary compiler: no crash, no sanitizer
# report, and the corpus must not be empty.
set -u
"${top_builddir:?}/tests/check_protocol_fuzz" "${top_srcdir:?}/fuzz/corpus/protocol"
