#!/usr/bin/env bash
# compare_speed.sh - is a change faster, judged on an ensemble?  One run's
# counters move by 5-10 % with any change at rounding level (the stick-slip
# events of the default manoeuvre take other steps), so a change to the
# integrator or the right-hand side is timed here over 20 runs: the default
# crane at eleven values of sim.atol (0.95 to 1.05 times ATOL) and the nine
# load masses of make bench, A's run and B's run in turn (the machine's
# drift hits both alike).  Prints for A and B the summed wall time, the
# summed right-hand sides, and the load-path error against RK4 at 1e-5 s
# (median and largest over the atol values, largest over the masses).
#   compare_speed.sh CRANESIM_A CRANESIM_B
# Settings through the environment: CS_ARGS for both ("--set k=v ..."),
# CS_ARGS_A and CS_ARGS_B for one of them, CS_ATOL the atol scanned around
# (1e-7, the default).  Two settings of one build:
#   CS_ARGS_B="--set sim.nls_coef=0.03" scripts/compare_speed.sh ./cranesim ./cranesim
set -eu
[ $# -eq 2 ] || { echo "usage: compare_speed.sh CRANESIM_A CRANESIM_B (settings: CS_ARGS, CS_ARGS_A, CS_ARGS_B, CS_ATOL)" >&2; exit 2; }
abspath() { echo "$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"; }
A=$(abspath "$1"); B=$(abspath "$2"); name_a=$1; name_b=$2
common=${CS_ARGS:-}; args_a=${CS_ARGS_A:-}; args_b=${CS_ARGS_B:-}; atol=${CS_ATOL:-1e-7}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
export OMP_NUM_THREADS=1
masses="800 850 900 950 1000 1050 1100 1150 1200"

# the references: RK4 at 1e-5 s for each mass (with the common settings)
# shellcheck source=accuracy.sh
. "$(dirname "$0")/accuracy.sh"
cs_references "$A" "$tmp" "$masses" "$common"

# one run of EXE with ARGS into DIR; its wall (ns) and right-hand sides on stdout
one() {
  local exe=$1 dir=$2; shift 2
  local t0 t1 line
  t0=$(date +%s%N)
  # shellcheck disable=SC2086
  line=$("$exe" simulate $common "$@" --out "$dir" 2>&1 | grep '^cranesim simulate' || true)
  t1=$(date +%s%N)
  grep -q FAILED <<<"$line" && echo "failed: $exe $* ($line)" >&2
  echo "$((t1 - t0)) $(grep -oE '[0-9]+ right-hand sides' <<<"$line" | cut -d' ' -f1)"
}

wa=0; wb=0; ra=0; rb=0
: > "$tmp/err_a_atol"; : > "$tmp/err_b_atol"; : > "$tmp/err_a_mass"; : > "$tmp/err_b_mass"
for f in 0.95 0.96 0.97 0.98 0.99 1.00 1.01 1.02 1.03 1.04 1.05 $masses; do
  if [ "${f%.*}" = "$f" ]; then kind=mass; set -- --set load.mass="$f"; ref=$tmp/ref_$f
  else kind=atol; set -- --set sim.atol="$(awk -v a="$atol" -v f="$f" 'BEGIN { printf "%.6g", a * f }')"; ref=$tmp/ref_1000; fi
  # shellcheck disable=SC2086
  read -r t r < <(one "$A" "$tmp/a" $args_a "$@"); wa=$((wa + t)); ra=$((ra + ${r:-0}))
  # shellcheck disable=SC2086
  read -r t r < <(one "$B" "$tmp/b" $args_b "$@"); wb=$((wb + t)); rb=$((rb + ${r:-0}))
  cs_load_path "$ref" "$tmp/a" >> "$tmp/err_a_$kind"
  cs_load_path "$ref" "$tmp/b" >> "$tmp/err_b_$kind"
done

summary() {
  local s m
  s=$(sort -g "$tmp/err_$1_atol" | awk '{ v[NR] = $1 } END { printf "median %.3f, largest %.3f mm", v[int((NR + 1) / 2)], v[NR] }')
  m=$(sort -g "$tmp/err_$1_mass" | awk '{ v[NR] = $1 } END { printf "%.3f mm", v[NR] }')
  echo "atol scan $s; 9 masses largest $m"
}
echo "20 runs each (11 values of sim.atol around $atol on the default crane, 9 load masses), interleaved:"
printf 'A %s %s: %d ms, %d right-hand sides; %s\n' "$name_a" "$args_a" $((wa / 1000000)) "$ra" "$(summary a)"
printf 'B %s %s: %d ms, %d right-hand sides; %s\n' "$name_b" "$args_b" $((wb / 1000000)) "$rb" "$(summary b)"
awk -v a="$wa" -v b="$wb" -v ra="$ra" -v rb="$rb" 'BEGIN { printf "B/A: wall %.3f, right-hand sides %.3f\n", b / a, rb / ra }'
