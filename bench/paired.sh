#!/bin/sh
# bench/paired.sh [-n RUNS] [--warmup W] [--pin CPUS] --vs 'COMMAND_B' -- COMMAND_A [ARG]...
# Time two whole commands in turn with GNU time: W warm-up runs of each
# (default 1), then A B A B ... RUNS times (default 5); print each one's
# median wall and processor (user + system) seconds and peak memory, then
# the medians of the ratios A/B taken pair by pair (on a shared machine
# whose speed drifts, a pair's two runs see about the same load). COMMAND_B
# is one string split as the shell splits words; --pin runs both under
# taskset -c CPUS. Both commands' output is discarded.
set -eu
runs=5 warm=1 pin="" b=""
usage() { echo "usage: $0 [-n RUNS] [--warmup W] [--pin CPUS] --vs 'COMMAND_B' -- COMMAND_A [ARG]..." >&2; exit 2; }
while [ $# -gt 0 ]; do
	case $1 in
	-n) [ $# -ge 2 ] || usage; runs=$2; shift 2 ;;
	--warmup) [ $# -ge 2 ] || usage; warm=$2; shift 2 ;;
	--pin) [ $# -ge 2 ] || usage; pin=$2; shift 2 ;;
	--vs) [ $# -ge 2 ] || usage; b=$2; shift 2 ;;
	--) shift; break ;;
	*) usage ;;
	esac
done
[ -n "$b" ] && [ $# -ge 1 ] || usage
case $runs$warm in *[!0-9]*) usage ;; esac
[ "$runs" -ge 1 ] || usage
[ -x /usr/bin/time ] || { echo "$0: needs GNU time (apt-get install time)" >&2; exit 2; }
[ -z "$pin" ] || command -v taskset >/dev/null || { echo "$0: --pin needs taskset (util-linux)" >&2; exit 2; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/lasmap-paired-XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM

once() { # file command...: append "wall cpu peak_kb"
	f=$1; shift
	if [ -n "$pin" ]; then set -- taskset -c "$pin" "$@"; fi
	# GNU time's own wall clock has 10 ms steps: the wall is read around it.
	s=$(date +%s.%N)
	/usr/bin/time -f '%U %S %M' -o "$tmp/t" "$@" >/dev/null 2>&1 </dev/null ||
		echo "$0: exit $? from: $*" >&2
	e=$(date +%s.%N)
	LC_ALL=C awk -v s="$s" -v e="$e" '{ printf "%.4f %.3f %s\n", e - s, $1 + $2, $3 }' "$tmp/t" >> "$f"
}

i=0
while [ "$i" -lt "$warm" ]; do
	# shellcheck disable=SC2086
	once "$tmp/warm" $b
	once "$tmp/warm" "$@"
	i=$((i + 1))
done
i=0
while [ "$i" -lt "$runs" ]; do
	once "$tmp/a" "$@"
	# shellcheck disable=SC2086
	once "$tmp/b" $b
	i=$((i + 1))
done
median() {
	LC_ALL=C sort -g | LC_ALL=C awk '{ v[NR] = $1 } END { printf "%.3f\n", NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'
}
for w in A B; do
	f=$tmp/$(echo "$w" | tr AB ab)
	printf '%s wall s %s  cpu s %s  peak MiB %s\n' "$w" "$(cut -d' ' -f1 "$f" | median)" \
		"$(cut -d' ' -f2 "$f" | median)" "$(LC_ALL=C awk '{ print $3 / 1024 }' "$f" | median)"
done
printf 'A/B wall %s\n' "$(paste -d' ' "$tmp/a" "$tmp/b" | LC_ALL=C awk '{ print ($4 > 0 ? $1 / $4 : 0) }' | median)"
printf 'A/B cpu  %s\n' "$(paste -d' ' "$tmp/a" "$tmp/b" | LC_ALL=C awk '{ print ($5 > 0 ? $2 / $5 : 0) }' | median)"
