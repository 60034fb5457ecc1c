#!/usr/bin/env bash
# run every test binary in $1, then the command-line tests against $2 and,
# when $3 names an MPI build, the MPI test; prints one closing line
# "N passed, N failed"
set -u
bindir=$1; exe=$2; mpiexe=${3:-}
here=$(cd "$(dirname "$0")" && pwd)
passed=0; failed=0
for t in "$bindir"/test_*; do
  [ -x "$t" ] || continue
  out=$("$t" 2>&1); rc=$?
  echo "$out" | sed 's/^/  /'
  line=$(echo "$out" | grep -E '^[a-z_]+: [0-9]+ passed, [0-9]+ failed$' | tail -n 1)
  p=$(echo "$line" | sed -E 's/.*: ([0-9]+) passed.*/\1/'); f=$(echo "$line" | sed -E 's/.* ([0-9]+) failed/\1/')
  [ -n "$p" ] || { p=0; f=1; echo "  $(basename "$t"): no result line (rc $rc)"; }
  [ "$rc" -ne 0 ] && [ "$f" -eq 0 ] && f=1
  passed=$((passed + p)); failed=$((failed + f))
done
script() { # name, args...
  local name=$1; shift
  out=$("$here/$name.sh" "$@" 2>&1); rc=$?
  echo "$out" | sed 's/^/  /'
  line=$(echo "$out" | grep -E "^$name: [0-9]+ passed, [0-9]+ failed\$" | tail -n 1)
  p=$(echo "$line" | sed -E 's/.*: ([0-9]+) passed.*/\1/'); f=$(echo "$line" | sed -E 's/.* ([0-9]+) failed/\1/')
  [ -n "$p" ] || { p=0; f=1; }
  [ "$rc" -ne 0 ] && [ "$f" -eq 0 ] && f=1
  passed=$((passed + p)); failed=$((failed + f))
}
script test_cli "$exe"
[ -n "$mpiexe" ] && script test_mpi "$exe" "$mpiexe"
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
