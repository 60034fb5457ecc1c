#!/usr/bin/env bash
# run every test binary in $1, then the command-line tests against $2,
# when $3 names an MPI build the MPI test, and when $4 names the fuzz
# build each harness for 3 s; prints one closing line
# "N passed, N failed"
set -u
bindir=$1; exe=$2; mpiexe=${3:-}; fuzzdir=${4:-}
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
script() { # name, script, args...
  local name=$1 path=$2; shift 2
  out=$("$path" "$@" 2>&1); rc=$?
  echo "$out" | sed 's/^/  /'
  line=$(echo "$out" | grep -E "^$name: [0-9]+ passed, [0-9]+ failed\$" | tail -n 1)
  p=$(echo "$line" | sed -E 's/.*: ([0-9]+) passed.*/\1/'); f=$(echo "$line" | sed -E 's/.* ([0-9]+) failed/\1/')
  [ -n "$p" ] || { p=0; f=1; }
  [ "$rc" -ne 0 ] && [ "$f" -eq 0 ] && f=1
  passed=$((passed + p)); failed=$((failed + f))
}
script test_cli "$here/test_cli.sh" "$exe"
# report.html in a headless chromium
script test_report_html "$here/test_report_html.sh" "$exe"
# the first make run on a machine without the -dev packages
script test_fresh_make "$here/test_fresh_make.sh" "$(dirname "$bindir")"
[ -n "$mpiexe" ] && script test_mpi "$here/test_mpi.sh" "$exe" "$mpiexe"
# the fuzz harnesses keep building and their seeds stay clean (3 s each)
[ -n "$fuzzdir" ] && script fuzz "$here/../scripts/fuzz.sh" "$fuzzdir" 3
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
