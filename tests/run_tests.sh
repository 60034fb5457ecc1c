#!/usr/bin/env bash
# run every test binary in $1, then the command-line tests against $2,
# when $3 names an MPI build the MPI test, and when $4 names the fuzz
# build each harness for 3 s, several at a time (CS_TEST_JOBS, else one per
# core); prints one closing line
# "N passed, N failed".  With $5 (make test T=NAME) only the test NAME runs:
# friction or test_friction (tests/test_friction.c), cli, layers,
# report_html, fresh_make, mpi or fuzz.
set -u
bindir=$1; exe=$2; mpiexe=${3:-}; fuzzdir=${4:-}
only=${5:-}; only=${only#test_}; only=${only%.c}; only=${only%.sh}
here=$(cd "$(dirname "$0")" && pwd)
passed=0; failed=0; ran=0
wanted() { [ -z "$only" ] || [ "$only" = "$1" ]; }
# the tests run $jobs at a time (CS_TEST_JOBS, else the cores), each into
# its own output file; their outputs are printed in the order below
jobs=${CS_TEST_JOBS:-$(nproc 2>/dev/null || echo 1)}
outdir=$(mktemp -d) || exit 1
trap 'rm -rf "$outdir"' EXIT
names=()
launch() { # name (its result line's prefix), command...
  local name=$1; shift
  ran=$((ran + 1))
  names+=("$name")
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n 2>/dev/null || true; done
  ( "$@" > "$outdir/$name.out" 2>&1; echo $? > "$outdir/$name.rc" ) &
}
# the longest first (test_fit, then the command-line tests), so that the
# others fill the other cores beside them
[ -x "$bindir/test_fit" ] && wanted fit && launch test_fit "$bindir/test_fit"
wanted cli && launch test_cli "$here/test_cli.sh" "$exe"
for t in "$bindir"/test_*; do
  [ -x "$t" ] && [ "$(basename "$t")" != test_fit ] || continue
  wanted "$(basename "$t" | sed 's/^test_//')" || continue
  launch "$(basename "$t")" "$t"
done
# the layers of src/ and the public headers (scripts/check_layers.sh)
wanted layers && launch test_layers "$here/test_layers.sh"
# report.html in a headless chromium
wanted report_html && launch test_report_html "$here/test_report_html.sh" "$exe"
# the first make run on a machine without the -dev packages
wanted fresh_make && launch test_fresh_make "$here/test_fresh_make.sh" "$(dirname "$bindir")"
[ -n "$mpiexe" ] && wanted mpi && launch test_mpi "$here/test_mpi.sh" "$exe" "$mpiexe"
# the fuzz harnesses keep building and their seeds stay clean (3 s each)
[ -n "$fuzzdir" ] && wanted fuzz && launch fuzz "$here/../scripts/fuzz.sh" "$fuzzdir" 3
wait
for name in "${names[@]}"; do
  out=$(cat "$outdir/$name.out" 2>/dev/null); rc=$(cat "$outdir/$name.rc" 2>/dev/null || echo 1)
  echo "$out" | sed 's/^/  /'
  line=$(echo "$out" | grep -E "^$name: [0-9]+ passed, [0-9]+ failed\$" | tail -n 1)
  p=$(echo "$line" | sed -E 's/.*: ([0-9]+) passed.*/\1/'); f=$(echo "$line" | sed -E 's/.* ([0-9]+) failed/\1/')
  [ -n "$p" ] || { p=0; f=1; echo "  $name: no result line (rc $rc)"; }
  [ "$rc" -ne 0 ] && [ "$f" -eq 0 ] && f=1
  passed=$((passed + p)); failed=$((failed + f))
done
if [ "$ran" -eq 0 ]; then
  echo "run_tests.sh: no test named '$only' (T=friction for tests/test_friction.c, T=cli, layers, report_html, fresh_make, mpi, fuzz)" >&2
  exit 2
fi
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
