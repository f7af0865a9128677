#!/bin/sh
# The Spanish catalogue: complete (msgfmt: nothing untranslated or fuzzy,
# formats checked; POTFILES.in names every file with marked strings), and
# used by the tools once compiled into a locale directory that
# LASMAP_LOCALEDIR points at, with their data output unchanged.
set -u
top=${top_srcdir:?}
build=${top_builddir:?}
po=$top/po/es.po
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-po-XXXXXX") || exit 99
trap 'rm -rf "$tmp"' EXIT
# The gettext tools' own messages in English; the tools' in English
# unless a case asks otherwise.
LC_ALL=C
LANGUAGE=
export LC_ALL LANGUAGE
unset LASMAP_LOCALEDIR
fails=0 n=0

fail() { echo "FAIL $*"; fails=$((fails + 1)); }

for tool in msgfmt msgattrib; do
	command -v "$tool" >/dev/null || { echo "ERROR: $tool not found (package gettext)"; exit 99; }
done

# ------------------------------------------------------------ complete
n=$((n + 1))
if ! msgfmt --check --statistics -o "$tmp/es.mo" "$po" 2>"$tmp/stats"; then
	fail "msgfmt --check $po:"; cat "$tmp/stats"
elif grep -q -e untranslated -e fuzzy "$tmp/stats" ||
	! grep -q '^[1-9][0-9]* translated messages\.$' "$tmp/stats"; then
	fail "es.po is incomplete: $(cat "$tmp/stats")"
	ids='/^msgid / { p = seen++ > 0 } /^msgstr / { p = 0 } p'
	echo "untranslated:"; msgattrib --untranslated --no-obsolete "$po" | awk "$ids"
	echo "fuzzy:"; msgattrib --only-fuzzy --no-obsolete "$po" | awk "$ids"
fi
echo "es.po: $(cat "$tmp/stats")"

# Every source file with a marked string is in POTFILES.in, and every
# file there exists (xgettext reads only what is listed).
n=$((n + 1))
(cd "$top" && grep -rlE -e '(^|[^A-Za-z0-9_])N?_\("' -e 'translatable="yes"' \
	--include='*.c' --include='*.h' --include='*.ui' src drivers lib ui 2>/dev/null;
	ls ui/data/*.desktop.in ui/data/*.metainfo.xml.in 2>/dev/null) |
	sort > "$tmp/marked"
grep -v -e '^#' -e '^[[:space:]]*$' "$top/po/POTFILES.in" | sort > "$tmp/listed"
if ! cmp -s "$tmp/marked" "$tmp/listed"; then
	fail "po/POTFILES.in: '<' marked but not listed, '>' listed but not marked:"
	diff "$tmp/marked" "$tmp/listed" | grep '^[<>]'
fi

# ------------------------------------------------------------ used
if ! grep -q '^#define ENABLE_NLS 1' "$build/config.h"; then
	echo "po: built without NLS, the tools cannot be checked"
	echo "po: $((n - fails)) of $n checks passed"
	[ "$fails" = 0 ] && exit 77
	exit 1
fi
if ! locale -a 2>/dev/null | grep -qi '^es_ES\.utf-\?8$'; then
	fail "the es_ES.UTF-8 locale is not installed (see README)"
	echo "po: $((n - fails)) of $n checks passed"
	exit 1
fi
domain=$(sed -n 's/^#define GETTEXT_PACKAGE "\(.*\)"$/\1/p' "$build/config.h")
mkdir -p "$tmp/locale/es/LC_MESSAGES" "$tmp/empty"
cp "$tmp/es.mo" "$tmp/locale/es/LC_MESSAGES/$domain.mo"

es() { env LASMAP_LOCALEDIR="$tmp/locale" LANGUAGE=es LC_ALL=es_ES.UTF-8 "$@"; }

# Each tool's --help: Spanish, a known line of it, the English options at
# the same columns, no line wider than 79 columns; and English again when
# LASMAP_LOCALEDIR leads to no catalogue.
help() { # tool known-spanish-line
	name=$(basename "$1")
	n=$((n + 1))
	"$1" --help > "$tmp/$name.c" 2>&1 || { fail "$name --help (C): exit $?"; return; }
	es "$1" --help > "$tmp/$name.es" 2>&1 || { fail "$name --help (es): exit $?"; return; }
	if cmp -s "$tmp/$name.c" "$tmp/$name.es"; then
		fail "$name --help: not translated"; return
	fi
	grep -qxF -- "$2" "$tmp/$name.es" || fail "$name --help lacks '$2'"
	# Option column: what precedes each English option's description.
	awk '!match($0, /^ +-/) || RLENGTH > 9 { next }
	     match($0, /^ +-([^ ]| [^ ])*  +/) { print substr($0, 1, RLENGTH); next }
	     match($0, /^ +(-[^ ]* )+/) { print substr($0, 1, RLENGTH) }' \
		"$tmp/$name.c" > "$tmp/$name.cols"
	awk 'NR == FNR { want[$0] = 1; next }
	     { for (p in want) if (index($0, p) == 1) delete want[p] }
	     END { for (p in want) print p }' "$tmp/$name.cols" "$tmp/$name.es" > "$tmp/$name.lost"
	if [ -s "$tmp/$name.lost" ]; then
		fail "$name --help: option column changed for:"; cat "$tmp/$name.lost"
	fi
	wide=$(LC_ALL=es_ES.UTF-8 wc -L < "$tmp/$name.es")
	[ "$wide" -le 79 ] || fail "$name --help: a line of $wide columns"
	# (Defaults printed with %g may take the locale's ',' here.)
	env LASMAP_LOCALEDIR="$tmp/empty" LANGUAGE=es LC_ALL=es_ES.UTF-8 "$1" --help \
		> "$tmp/$name.none" 2>&1
	if [ "$(head -n 1 "$tmp/$name.c")" != "$(head -n 1 "$tmp/$name.none")" ] ||
		grep -qxF -- "$2" "$tmp/$name.none"; then
		fail "$name --help: translated with LASMAP_LOCALEDIR leading nowhere"
	fi
}

help "$build/src/lasmap-align" "  -h, --help                    muestra esta ayuda y termina"
help "$build/src/lasmap-map" "      --save-map OUT.lmap       guarda el mapa para continuarlo más tarde"
help "$build/src/lasmap-eval" "Uso: lasmap-eval [OPCIÓN]... TRAJECTORY RELATIONS"
help "$build/src/lasmap-export" "  -e, --eps=FILE           escribe (conserva) el dibujo EPS"
help "$build/src/lasmap-sim" "  scan     escribe un scan en formato polar"
help "$build/src/lasmap-motors" "Comandos:"
help "$build/src/lasmap-client" "  photoscan FILE     guarda un scan en FILE (formato polar)"
help "$build/drivers/sick/lasmap-lms" "Uso: lasmap-lms [OPCIÓN]... DEVICE"
help "$build/drivers/sick/lms-emulator" "ESTADO DE SALIDA"

# A usage error: the tool's message and cli.c's, both in Spanish.
n=$((n + 1))
es "$build/src/lasmap-align" > /dev/null 2> "$tmp/usage.err"
rc=$?
[ "$rc" = 2 ] || fail "usage error: exit $rc, expected 2"
grep -qxF "lasmap-align: se esperaban dos archivos de scan, REF y CUR" "$tmp/usage.err" &&
	grep -qxF "Pruebe 'lasmap-align --help' para más información." "$tmp/usage.err" ||
	{ fail "usage error not in Spanish:"; cat "$tmp/usage.err"; }

# Data output: the same bytes in Spanish as in C ('.' decimals), and
# numbers typed with ',' read as the user meant.
same() { # name command...
	name=$1; shift
	n=$((n + 1))
	"$@" > "$tmp/$name.c" 2> "$tmp/$name.c.err" || { fail "$name (C): exit $?"; cat "$tmp/$name.c.err"; return; }
	grep -q '[0-9]\.[0-9]' "$tmp/$name.c" || { fail "$name: no decimals in the C output"; return; }
	es "$@" > "$tmp/$name.es" 2> "$tmp/$name.es.err" || { fail "$name (es): exit $?"; cat "$tmp/$name.es.err"; return; }
	cmp -s "$tmp/$name.c" "$tmp/$name.es" ||
		{ fail "$name: output differs in Spanish"; diff "$tmp/$name.c" "$tmp/$name.es"; }
}

data=$top/data
same align "$build/src/lasmap-align" "$data/room-ref.scan" "$data/room-cur.scan"
same align-json "$build/src/lasmap-align" --json "$data/room-ref.scan" "$data/room-cur.scan"
same sim-scan "$build/src/lasmap-sim" scan "$data/office.yaml" --pose 3 4 90 --noise 0
n=$((n + 1))
"$build/src/lasmap-align" --estimate 0.4 -0.2 10 "$data/room-ref.scan" "$data/room-cur.scan" \
	> "$tmp/est.c" 2>&1
es "$build/src/lasmap-align" --estimate 0,4 -0,2 10 "$data/room-ref.scan" "$data/room-cur.scan" \
	> "$tmp/est.es" 2>&1
cmp -s "$tmp/est.c" "$tmp/est.es" ||
	{ fail "--estimate 0,4 -0,2 10 in Spanish differs from 0.4 -0.2 10 in C"; diff "$tmp/est.c" "$tmp/est.es"; }

echo "po: $((n - fails)) of $n checks passed"
[ "$fails" = 0 ]
