# Sourced by the command-line tests that also run under es_ES.UTF-8.
# have_es: that locale works here. skip_es N: say that N checks were
# skipped without it ("NAME: skipped N checks: ..."), which bootstrap.sh
# counts as skipped.
have_es() {
	[ "$(LC_ALL=es_ES.UTF-8 locale decimal_point 2>/dev/null)" = "," ]
}
skip_es() { # checks
	echo "$(basename "$0" .sh): skipped $1 check$([ "$1" = 1 ] || echo s):" \
		"the es_ES.UTF-8 locale is not installed (see README, Building by hand)"
}
