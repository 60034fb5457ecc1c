#!/usr/bin/env bash
# bench_traps.sh - the integrator's robustness as a user meets it (make
# bench, section 6): `cranesim simulate` on the default manoeuvre over nine
# load masses and seven integrator settings, from loose to tight; prints the
# runs that failed, the right-hand sides summed and the largest single run.
# A step-size trap shows as a run of 1e5-1e6 right-hand sides where the
# others need 1e4 (see docs/benchmarks.md, "Whole runs").
#   bench_traps.sh CRANESIM [--quick]   (--quick: three masses)
set -u
exe=$1; quick=${2:-}
masses="800 850 900 950 1000 1050 1100 1150 1200"
[ "$quick" = --quick ] && masses="800 1000 1200"
settings=("" "--set sim.rtol=1e-4 --set sim.atol=1e-6"
          "--set sim.rtol=1e-3 --set sim.atol=1e-4 --set sim.max_order=2 --set sim.nls_coef=0.1"
          "--set sim.rtol=2e-4 --set sim.atol=2e-5 --set sim.max_order=2 --set sim.nls_coef=0.1"
          "--set sim.hmax=0.02" "--set sim.rtol=1e-3 --set sim.atol=1e-5" "--set sim.rtol=1e-6 --set sim.atol=1e-8")
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
export OMP_NUM_THREADS=1
runs=0; failed=0; total=0; largest=0; worst=""
for m in $masses; do
  for s in "${settings[@]}"; do
    # shellcheck disable=SC2086
    line=$("$exe" simulate --set load.mass="$m" $s --out "$tmp/run" 2>&1 | grep '^cranesim simulate')
    rhs=$(grep -oE '[0-9]+ right-hand sides' <<<"$line" | cut -d' ' -f1)
    runs=$((runs + 1))
    if grep -q FAILED <<<"$line" || [ -z "$rhs" ]; then
      failed=$((failed + 1)); echo "  failed: load.mass=$m $s"; continue
    fi
    total=$((total + rhs))
    [ "$rhs" -gt "$largest" ] && { largest=$rhs; worst="load.mass=$m ${s:-(the default settings)}"; }
  done
done
echo "integrator robustness: $runs runs of cranesim simulate ($(wc -w <<<"$masses") masses x ${#settings[@]} settings), $failed failed; right-hand sides $total in all, the largest run $largest ($worst)"
