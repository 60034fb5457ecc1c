#!/usr/bin/env bash
# bench_whole.sh - the speed a user sees (make bench, section 5): whole
# processes of `cranesim simulate` on the default 20 s manoeuvre with
# friction, one core, timed by bench_wall (best and mean of 10 spawns),
# against the paper's RK4; each setting's accuracy against RK4 at 1e-5 s
# at the time series' 10 ms samples (the largest distance of the load, and
# the largest error of the four peak drive torques), on the default crane
# and over nine load masses (800 to 1200 kg); the cost of writing the time
# series; a study's cost per case beyond its integration.
#   bench_whole.sh CRANESIM BENCH_WALL [--quick]   (--quick: the default mass only)
set -eu
exe=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
wall=$2
quick=${3:-}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
export OMP_NUM_THREADS=1

# the references: RK4 at 1e-5 s (the paper's integrator) for each mass
# shellcheck source=accuracy.sh
. "$(dirname "$0")/accuracy.sh"
masses="800 850 900 950 1000 1050 1100 1150 1200"
[ "$quick" = --quick ] && masses=1000
cs_references "$exe" "$tmp" "$masses"

# one setting: LABEL, then its --set arguments
row() {
  local label=$1; shift
  local args=()
  for kv in "$@"; do args+=(--set "$kv"); done
  local t; t=$("$wall" 10 "$exe" simulate "${args[@]}" --out "$tmp/run")
  local path peak; path=$(cs_load_path "$tmp/ref_1000" "$tmp/run"); peak=$(cs_peak_error "$tmp/ref_1000" "$tmp/run")
  local worst=0 mean=0 k=0
  for m in $masses; do
    "$exe" simulate "${args[@]}" --set load.mass="$m" --out "$tmp/m$m" > /dev/null 2>&1
    local a; a=$(cs_load_path "$tmp/ref_$m" "$tmp/m$m")
    worst=$(awk -v a="$a" -v w="$worst" 'BEGIN { print (a > w ? a : w) }'); mean=$(awk -v a="$a" -v s="$mean" 'BEGIN { print a + s }'); k=$((k + 1))
  done
  printf "| %s | %s | %s mm | %s %% | %s mm | %s mm |\n" "$label" "${t%% over*}" "$path" "$peak" \
    "$worst" "$(awk -v s="$mean" -v k="$k" 'BEGIN { printf "%.4f", s / k }')"
}

echo "whole runs of cranesim simulate, the default 20 s manoeuvre with friction, one core (bench_wall: best and mean of 10)"
echo "| setting | wall | load path (default crane) | peak drive torques | load path, worst of $(wc -w <<<"$masses") masses | mean |"
echo "|---|---|---:|---:|---:|---:|"
row "the default (CVODE rtol 1e-5, atol 1e-7)"
row "1 mm: rtol 1e-4, atol 1e-6" sim.rtol=1e-4 sim.atol=1e-6
row "the old 1 mm row: rtol 2e-4, atol 2e-5, order 2, nls 0.1" sim.rtol=2e-4 sim.atol=2e-5 sim.max_order=2 sim.nls_coef=0.1
if [ "$quick" != --quick ]; then
  t=$("$wall" 2 "$exe" simulate --set sim.integrator=rk4 --out "$tmp/run")
  echo "| the paper's RK4, dt 1e-5 s (the reference) | ${t%% over*} | 0 | 0 | 0 | 0 |"
fi
echo "(MuJoCo 2.2.2, the crane without friction, 20 s at 0.9 mm, as a whole process: 73-76 ms, measured in issue 13)"
# the same comparison on equal terms: the crane without friction, the
# default setting, against RK4 at 1e-4 s without friction (within 1e-13 m
# of RK4 at 5e-5 s, docs/benchmarks.md)
"$exe" simulate --set friction=off --set sim.integrator=rk4 --set sim.dt=1e-4 --out "$tmp/ref_off" > /dev/null 2>&1
t=$("$wall" 10 "$exe" simulate --set friction=off --out "$tmp/run_off")
printf "| the default setting, the crane without friction (friction=off; against RK4 at 1e-4 s without it) | %s | %s mm | %s %% | | |\n" \
  "${t%% over*}" "$(cs_load_path "$tmp/ref_off" "$tmp/run_off")" "$(cs_peak_error "$tmp/ref_off" "$tmp/run_off")"

# how much of the default's accuracy on the default crane is chance: its
# load-path error over eleven values of sim.atol from 0.95e-7 to 1.05e-7
for f in 0.95 0.96 0.97 0.98 0.99 1.00 1.01 1.02 1.03 1.04 1.05; do
  "$exe" simulate --set sim.atol="$(awk -v f="$f" 'BEGIN { printf "%.6g", 1e-7 * f }')" --out "$tmp/sc" > /dev/null 2>&1
  cs_load_path "$tmp/ref_1000" "$tmp/sc"
done | sort -g | awk 'NF { v[++n] = $1; if ($1 <= 0.1) w++ }
  END { printf "the default on the default crane over sim.atol = 0.95e-7 ... 1.05e-7 (11 runs): load path median %.3f mm, smallest %.3f, largest %.3f mm, %d of %d within 0.1 mm\n", v[int((n + 1) / 2)], v[1], v[n], w, n }'

# the cost of writing the time series: the same run without samples
a=$("$wall" 10 "$exe" simulate --out "$tmp/w1" | grep -oE 'best [0-9.]+' | grep -oE '[0-9.]+')
b=$("$wall" 10 "$exe" simulate --set sim.output_dt=20 --out "$tmp/w2" | grep -oE 'best [0-9.]+' | grep -oE '[0-9.]+')
rows=$(($(grep -vc '^#' "$tmp/w1/timeseries.csv") - 1))
awk -v a="$a" -v b="$b" -v r="$rows" 'BEGIN { printf "the time series (%d rows): %.1f ms with it, %.1f ms without (the samples\x27 right-hand sides and their text)\n", r, a, b, a - b }'

# a study's cost per case beyond its integration: 400 cases of 0.01 s
printf '[study]\nname = overhead\n[sim]\nduration = 0.01\n[sweep]\nmode = lhs\nsamples = 400\nload.mass = range(500, 1500)\n' > "$tmp/oh.ini"
"$exe" run "$tmp/oh.ini" --threads 1 --out "$tmp/oh" 2>/dev/null | grep -oE 'in [0-9.]+ s on 1 thread' |
  awk '{ printf "a study case of 0.01 s (model, equilibrium, 0.01 s of CVODE, metrics, its case file): %.2f ms each, 400 cases on 1 thread\n", 1000 * $2 / 400 }'
