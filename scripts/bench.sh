#!/usr/bin/env bash
# bench.sh - figures, not tests (make bench):
#  1. the accuracy-cost table of every integrator on the default 20 s
#     manoeuvre with friction and without (bench_integrators): wall time per
#     simulated second on one core, right-hand sides per second, the largest
#     distance of the load from a converged reference;
#  2. a 200-case sweep (scripts/bench_sweep.ini) on 1 thread and on all
#     cores: cases per second and the parallel efficiency, tables compared;
#  3. with an MPI build (build/omp-mpi/cranesim), the same sweep over 2
#     ranks of one thread each, tables compared with the one-process run;
#  4. identification (bench_fit.sh): fits of rig and crane records.
#  5. whole runs (bench_whole.sh): cranesim simulate as a user runs it.
#  6. the integrator's robustness (bench_traps.sh): failures and step-size
#     traps over load masses and settings.
#   bench.sh CRANESIM BENCH_INTEGRATORS BENCH_WALL [--quick]
set -eu
exe=${1:-./cranesim}
integ=${2:-build/omp/bench_integrators}
wallexe=${3:-build/omp/bench_wall}
quick=${4:-}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
n=$(nproc)
echo "cranesim $("$exe" --version | cut -d' ' -f2), $(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo '?'), on $n cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'))"
echo

# 1. integrators
"$integ" $quick
echo

# 2. the sweep on 1 thread and on all cores
sweep=$here/bench_sweep.ini
cases=$("$exe" check "$sweep" | grep -oE '[0-9]+ cases' | head -n1 | grep -oE '[0-9]+')
secs() { grep -oE 'in [0-9.]+ s on' | grep -oE '[0-9.]+'; }
min() { awk -v a="$1" -v b="$2" 'BEGIN { print (a < b ? a : b) }'; }
# this machine's timings wander by 20-30 % from run to run (a shared VM):
# every configuration runs twice, interleaved, and the faster run counts
mpiexe=$(dirname "$here")/build/omp-mpi/cranesim
have_mpi=0
if [ -x "$mpiexe" ] && command -v mpirun >/dev/null; then
  have_mpi=1
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
fi
# the efficiency of each pair of runs made one right after the other (the
# machine's speed holds for minutes but not for the whole bench), and the
# faster run of each configuration for the timings
w1=1e9; wn=1e9; wm=1e9; pairs=""; mpairs=""
for rep in 1 2; do
  rm -rf "$tmp/s1" "$tmp/sn" "$tmp/sm"
  a=$("$exe" run "$sweep" --threads 1 --out "$tmp/s1" 2>/dev/null | secs)
  b=$("$exe" run "$sweep" --threads "$n" --out "$tmp/sn" 2>/dev/null | secs)
  w1=$(min "$w1" "$a"); wn=$(min "$wn" "$b")
  pairs="$pairs $(awk -v a="$a" -v b="$b" -v n="$n" 'BEGIN { printf "%.1f", 100 * a / b / n }')"
  if [ "$have_mpi" = 1 ]; then
    m=$(mpirun -n "$n" "$mpiexe" run "$sweep" --threads 1 --out "$tmp/sm" 2>/dev/null | secs)
    wm=$(min "$wm" "$m")
    mpairs="$mpairs $(awk -v a="$a" -v b="$m" -v n="$n" 'BEGIN { printf "%.1f", 100 * a / b / n }')"
  fi
done
mean() { echo "$1" | awk '{ s = 0; for (i = 1; i <= NF; i++) s += $i; printf "%.1f", s / NF }'; }
same() { cmp -s "$1/summary.csv" "$2/summary.csv" && cmp -s "$1/compare.csv" "$2/compare.csv" && echo identical || echo DIFFERENT; }
awk -v a="$w1" -v b="$wn" -v n="$n" -v c="$cases" -v s="$(same "$tmp/s1" "$tmp/sn")" \
    -v e="$(mean "$pairs")" -v p="$pairs" 'BEGIN {
  printf "sweep of %d cases (%s, the faster of 2 runs each): %.1f s on 1 thread (%.3g cases/s), %.1f s on %d threads (%.3g cases/s)\n",
         c, "scripts/bench_sweep.ini", a, c / a, b, n, c / b;
  printf "speed-up %.2f, parallel efficiency %.1f %% (mean of the pairs of runs made in turn:%s %%), tables %s\n",
         a / b, e, p, s }'

# 3. across MPI ranks
if [ "$have_mpi" = 1 ]; then
  awk -v a="$w1" -v b="$wm" -v n="$n" -v c="$cases" -v s="$(same "$tmp/s1" "$tmp/sm")" \
      -v e="$(mean "$mpairs")" -v p="$mpairs" 'BEGIN {
    printf "the same over %d MPI ranks of 1 thread: %.1f s (%.3g cases/s), efficiency %.1f %% against 1 thread (pairs:%s %%), tables %s\n",
           n, b, c / b, e, p, s }'
else
  echo "(no MPI build: make MPI=1 build/omp-mpi/cranesim for the MPI figure)"
fi
echo

# 4. identification: rig and crane fits, least squares against BOBYQA, the
# coverage of the stated standard errors
"$here/bench_fit.sh" "$exe" $quick
echo

# 5. whole runs, as a user sees them
"$here/bench_whole.sh" "$exe" "$wallexe" $quick
echo

# 6. the integrator's robustness: failures and step-size traps over masses
# and settings
"$here/bench_traps.sh" "$exe" $quick
