#!/usr/bin/env bash
# bench.sh - figures, not tests: wall time per simulated second of the
# default manoeuvre (20 s, friction on, RK4 at sim.dt) and right-hand-side
# evaluations per second; then the same without friction.
set -eu
exe=${1:-./cranesim}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
run() { # label, args...
  local label=$1; shift
  local line
  line=$("$exe" simulate "$@" --out "$tmp/r" 2>/dev/null | head -n1)
  # "...: ok, 20 s simulated in 55.1 s wall (2.75 s per simulated second), dt 1e-05 s, 8000001 right-hand sides"
  local sim wall per dt rhs
  sim=$(sed -E 's/.*ok, ([0-9.e+-]+) s simulated.*/\1/' <<<"$line")
  wall=$(sed -E 's/.* in ([0-9.e+-]+) s wall.*/\1/' <<<"$line")
  per=$(sed -E 's/.*\(([0-9.e+-]+) s per simulated second\).*/\1/' <<<"$line")
  dt=$(sed -E 's/.*, dt ([0-9.e+-]+) s,.*/\1/' <<<"$line")
  rhs=$(sed -E 's/.* ([0-9]+) right-hand sides.*/\1/' <<<"$line")
  printf "%-44s %8s s  %9s s  %10.4g ms  %8s s  %10.3g\n" "$label" "$sim" "$wall" \
    "$(awk -v p="$per" 'BEGIN{print 1000*p}')" "$dt" "$(awk -v r="$rhs" -v w="$wall" 'BEGIN{print r/w}')"
}
echo "cranesim $("$exe" --version | cut -d' ' -f2) on $(nproc) cores, $(uname -m); one thread"
printf "%-44s %10s  %11s  %13s  %10s  %10s\n" "case" "simulated" "wall" "per sim. s" "dt" "RHS/s"
run "default manoeuvre, friction on, RK4"
run "default manoeuvre, friction off, RK4" --set friction=off --set sim.dt=1e-3 --set sim.output_dt=1e-2
run "default manoeuvre, friction off, dt 1e-5" --set friction=off

# parallel efficiency of a sweep: 16 cases on 1 thread and on all cores
echo
n=$(nproc)
w1=$("$exe" run "$(dirname "$0")/bench_sweep.ini" --threads 1 --out "$tmp/s1" 2>/dev/null | grep -oE 'in [0-9.]+ s on' | grep -oE '[0-9.]+')
wn=$("$exe" run "$(dirname "$0")/bench_sweep.ini" --threads "$n" --out "$tmp/sn" 2>/dev/null | grep -oE 'in [0-9.]+ s on' | grep -oE '[0-9.]+')
cmp -s "$tmp/s1/summary.csv" "$tmp/sn/summary.csv" && same="identical" || same="DIFFERENT"
awk -v a="$w1" -v b="$wn" -v n="$n" -v s="$same" 'BEGIN {
  printf "sweep of 16 cases (1 s each, friction): %.1f s on 1 thread (%.3f cases/s), %.1f s on %d threads (%.3f cases/s)\n", a, 16 / a, b, n, 16 / b;
  printf "speed-up %.2f, parallel efficiency %.0f %%, tables %s\n", a / b, 100 * a / b / n, s }'
