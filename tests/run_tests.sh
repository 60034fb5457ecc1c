#!/usr/bin/env bash
# run every test binary in $1, then the command-line tests against $2,
# when $3 names an MPI build the MPI test, and when $4 names the fuzz
# build each harness for 3 s; prints one closing line
# "N passed, N failed".  With $5 (make test T=NAME) only the test NAME runs:
# friction or test_friction (tests/test_friction.c), cli, layers,
# report_html, fresh_make, mpi or fuzz.
set -u
bindir=$1; exe=$2; mpiexe=${3:-}; fuzzdir=${4:-}
only=${5:-}; only=${only#test_}; only=${only%.c}; only=${only%.sh}
here=$(cd "$(dirname "$0")" && pwd)
passed=0; failed=0; ran=0
wanted() { [ -z "$only" ] || [ "$only" = "$1" ]; }
for t in "$bindir"/test_*; do
  [ -x "$t" ] || continue
  wanted "$(basename "$t" | sed 's/^test_//')" || continue
  ran=$((ran + 1))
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
  wanted "${name#test_}" || return 0
  ran=$((ran + 1))
  out=$("$path" "$@" 2>&1); rc=$?
  echo "$out" | sed 's/^/  /'
  line=$(echo "$out" | grep -E "^$name: [0-9]+ passed, [0-9]+ failed\$" | tail -n 1)
  p=$(echo "$line" | sed -E 's/.*: ([0-9]+) passed.*/\1/'); f=$(echo "$line" | sed -E 's/.* ([0-9]+) failed/\1/')
  [ -n "$p" ] || { p=0; f=1; }
  [ "$rc" -ne 0 ] && [ "$f" -eq 0 ] && f=1
  passed=$((passed + p)); failed=$((failed + f))
}
script test_cli "$here/test_cli.sh" "$exe"
# the layers of src/ and the public headers (scripts/check_layers.sh)
script test_layers "$here/test_layers.sh"
# report.html in a headless chromium
script test_report_html "$here/test_report_html.sh" "$exe"
# the first make run on a machine without the -dev packages
script test_fresh_make "$here/test_fresh_make.sh" "$(dirname "$bindir")"
[ -n "$mpiexe" ] && script test_mpi "$here/test_mpi.sh" "$exe" "$mpiexe"
# the fuzz harnesses keep building and their seeds stay clean (3 s each)
[ -n "$fuzzdir" ] && script fuzz "$here/../scripts/fuzz.sh" "$fuzzdir" 3
if [ "$ran" -eq 0 ]; then
  echo "run_tests.sh: no test named '$only' (T=friction for tests/test_friction.c, T=cli, layers, report_html, fresh_make, mpi, fuzz)" >&2
  exit 2
fi
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
