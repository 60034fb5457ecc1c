#!/usr/bin/env bash
# test_mpi.sh - studies across MPI ranks: a sweep run by `mpirun -n 2`
# (one thread per rank) gives the tables and case files of a single-process
# run byte for byte, and so does a fit whose starts are spread over the
# ranks; --resume under mpirun completes a run whose cases were partly
# removed; a sobol sweep's indices are those of one process; the MPI
# build also runs without mpirun.
#   test_mpi.sh PLAIN_EXE MPI_EXE
set -u
exe=$1; mpiexe=$2
here=$(cd "$(dirname "$0")" && pwd)
study=$here/data/mpi/small_sweep.ini
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0
ok()  { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL test_mpi: $*" >&2; }
check() { if eval "$2"; then ok; else bad "$1"; fi; }
# Open MPI refuses root unless told; CI containers run as root
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
same_tables() { # dir1 dir2
  local f
  for f in summary.csv compare.csv compare.md; do cmp -s "$1/$f" "$2/$f" || return 1; done
  [ "$(ls "$1/cases" | wc -l)" -eq "$(ls "$2/cases" | wc -l)" ] || return 1
  for f in "$1"/cases/*; do cmp -s "$f" "$2/cases/$(basename "$f")" || return 1; done
}

"$exe" run "$study" --threads 2 --out "$tmp/single" >"$tmp/single.log" 2>&1
check "single-process run" '[ $? -eq 0 ] && [ -f "$tmp/single/summary.csv" ]'
out=$(mpirun -n 2 "$mpiexe" run "$study" --threads 1 --out "$tmp/ranks" 2>&1); rc=$?
check "mpirun -n 2 exited $rc: $out" '[ $rc -eq 0 ]'
check "2 ranks reported: $out" 'grep -q "in each of 2 MPI ranks" <<<"$out"'
check "manifest says 2 ranks" 'grep -q "^ranks = 2" "$tmp/ranks/manifest.ini"'
check "12 cases done: $out" 'grep -q "12 of 12 cases done (0 failed" <<<"$out"'
check "tables and case files identical to the single-process run" 'same_tables "$tmp/single" "$tmp/ranks"'
check "no scratch folder left behind" '! ls "${TMPDIR:-/tmp}"/cranesim-rank-* >/dev/null 2>&1'

# resume under mpirun: remove some cases and the tables, run again
rm -f "$tmp/ranks"/cases/000003.csv "$tmp/ranks"/cases/000007.csv "$tmp/ranks"/cases/000007_timeseries.csv \
      "$tmp/ranks/summary.csv" "$tmp/ranks/compare.csv"
out=$(mpirun -n 2 "$mpiexe" run "$study" --threads 1 --resume --out "$tmp/ranks" 2>&1); rc=$?
check "resume under mpirun exited $rc: $out" '[ $rc -eq 0 ]'
check "resume ran only the missing cases: $out" 'grep -q "(0 failed, 10 from an earlier run)" <<<"$out"'
check "resumed tables identical" 'same_tables "$tmp/single" "$tmp/ranks"'

# three ranks, two threads on rank 0: the same tables again
out=$(mpirun -n 3 "$mpiexe" run "$study" --threads 1 --out "$tmp/three" 2>&1); rc=$?
check "mpirun -n 3 exited $rc: $out" '[ $rc -eq 0 ] && same_tables "$tmp/single" "$tmp/three"'

# a sobol sweep over 2 ranks: the indices of a single-process run
sob=$here/data/studies/sobol_small.ini
"$exe" run "$sob" --threads 2 --out "$tmp/sob1" >/dev/null 2>&1
out=$(mpirun -n 2 "$mpiexe" run "$sob" --threads 1 --out "$tmp/sob2" 2>&1); rc=$?
check "sobol under mpirun exited $rc: $out" '[ $rc -eq 0 ]'
for f in sobol.csv sobol.md summary.csv; do
  check "sobol over 2 ranks: $f identical" 'cmp -s "$tmp/sob1/$f" "$tmp/sob2/$f"'
done

# fits over 2 ranks give the files of a one-process fit: BOBYQA's 4
# starts spread over the ranks (fit_rig_steady), and least squares with the
# Jacobian's columns of a simulated rig record spread over them (fit_rig)
for name in fit_rig_steady fit_rig; do
  fit=$here/../studies/$name.ini
  "$exe" run "$fit" --threads 2 --out "$tmp/${name}_1" >/dev/null 2>&1
  out=$(mpirun -n 2 "$mpiexe" run "$fit" --threads 1 --out "$tmp/${name}_2" 2>&1); rc=$?
  check "$name under mpirun exited $rc: $out" '[ $rc -eq 0 ]'
  for f in history.csv best.csv optimum.ini fit.csv residuals.csv; do
    check "$name over 2 ranks: $f identical" 'cmp -s "$tmp/${name}_1/$f" "$tmp/${name}_2/$f"'
  done
done

# a tune with [scenarios] over 2 ranks: each start runs on both ranks in
# lockstep, its scenarios spread over them; the files of one process
cat > "$tmp/tune_sc.ini" <<'INI'
[study]
name = tune_sc
kind = tune
[sim]
duration = 14
rtol = 1e-4
atol = 1e-5
output_dt = 0.05
[drive2]
delta = 45 deg
[drive3]
delta = 0
[drive5]
delta = 0
[metrics]
residual_window = 4
[scenarios]
rope.length = 2.5, 3.5, 4.5
[variables]
drive2.duration = 8, 5, 10
[objective]
residual_sway = 1, max
[optimize]
algorithm = LN_COBYLA
maxeval = 5
starts = 2
INI
"$exe" run "$tmp/tune_sc.ini" --threads 1 --out "$tmp/sc_1" >/dev/null 2>&1
out=$(mpirun -n 2 "$mpiexe" run "$tmp/tune_sc.ini" --threads 1 --out "$tmp/sc_2" 2>&1); rc=$?
check "a tune with scenarios under mpirun exited $rc: $out" '[ $rc -eq 0 ]'
for f in history.csv best.csv scenarios.csv optimum.ini; do
  check "a tune with scenarios over 2 ranks: $f identical" 'cmp -s "$tmp/sc_1/$f" "$tmp/sc_2/$f"'
done

# the MPI build without mpirun is a one-process run
out=$("$mpiexe" run "$study" --threads 2 --out "$tmp/alone" 2>&1); rc=$?
check "MPI build without mpirun exited $rc: $out" '[ $rc -eq 0 ] && same_tables "$tmp/single" "$tmp/alone"'

# a bad study under mpirun: every rank stops, rank 0 names file and key
out=$(mpirun -n 2 "$mpiexe" run "$here/data/studies/bad_case.ini" --out "$tmp/bad" 2>&1); rc=$?
check "bad study under mpirun: rc $rc, $out" '[ $rc -ne 0 ] && grep -q "drive5.delta" <<<"$out"'

# SIGTERM to one rank (a batch system's, a kill): the run stops as
# interrupted, not as an I/O error; mpirun ends with 130 (rank 0's), the
# manifest says interrupted on another rank, no scratch folder is left
mkdir -p "$tmp/scratch"
printf '[study]\nname = slow\n[sim]\nintegrator = rk4\nduration = 1\n[sweep]\nload.mass = linspace(500, 1200, 48)\n' > "$tmp/slow.ini"
TMPDIR=$tmp/scratch mpirun -n 2 "$mpiexe" run "$tmp/slow.ini" --threads 1 --out "$tmp/term" > "$tmp/term.log" 2>&1 & mp=$!
# rank 1 is found through /proc alone (a clean machine may have no procps,
# so no pgrep): the process whose environment says rank 1 and whose
# command line names this run's folder
rank1() {
  local f d
  for f in $(grep -lzx 'OMPI_COMM_WORLD_RANK=1' /proc/[0-9]*/environ 2>/dev/null); do
    d=${f%/environ}
    grep -qzxF -- "$tmp/term" "$d/cmdline" 2>/dev/null && { echo "${d#/proc/}"; return; }
  done
}
r1=""
for _ in $(seq 1 600); do
  [ -n "$r1" ] || r1=$(rank1)
  [ -n "$r1" ] && [ -n "$(ls "$tmp/term/cases" 2>/dev/null)" ] && break; sleep 0.1
done
check "SIGTERM to rank 1: rank 1's process found (in /proc) while cases ran" '[ -n "$r1" ]'
[ -n "$r1" ] && kill -TERM "$r1"
wait "$mp"; rc=$?
check "SIGTERM to rank 1: mpirun exited $rc, expected 130: $(tail -5 "$tmp/term.log")" '[ $rc -eq 130 ]'
check "SIGTERM to rank 1: the manifest says interrupted on another rank: $(cat "$tmp/term/manifest.ini")" \
  'grep -q "^state = interrupted" "$tmp/term/manifest.ini" && grep -q "^reason = interrupted (SIGINT or SIGTERM on another rank)" "$tmp/term/manifest.ini"'
check "SIGTERM to rank 1: not called an I/O error" '! grep -qi "I/O error\|could not be stored" "$tmp/term.log"'
check "SIGTERM to rank 1: no scratch folder left: $(ls "$tmp/scratch")" '[ -z "$(ls "$tmp/scratch")" ]'
# (a Ctrl-C to mpirun itself stops the ranks the same way and the manifest
# says interrupted, but Open MPI 4's mpirun sets its own exit status to 1
# when it is interrupted, before the ranks' 130 arrive)
TMPDIR=$tmp/scratch mpirun -n 2 "$mpiexe" run "$tmp/slow.ini" --threads 1 --out "$tmp/int" > "$tmp/int.log" 2>&1 & mp=$!
for _ in $(seq 1 600); do [ -n "$(ls "$tmp/int/cases" 2>/dev/null)" ] && break; sleep 0.1; done
kill -INT "$mp"; wait "$mp"; rc=$?
check "SIGINT to mpirun: exit $rc (130, or Open MPI's own 1): $(tail -3 "$tmp/int.log")" '[ $rc -eq 130 ] || [ $rc -eq 1 ]'
check "SIGINT to mpirun: the manifest says interrupted" 'grep -q "^state = interrupted" "$tmp/int/manifest.ini"'
check "SIGINT to mpirun: no scratch folder left: $(ls "$tmp/scratch")" '[ -z "$(ls "$tmp/scratch")" ]'

echo "test_mpi: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
