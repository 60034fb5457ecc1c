#!/usr/bin/env bash
# run_studies.sh CRANESIM OUT [STUDY...] - run shipped studies (all of
# studies/*.ini by default) into OUT/<name>, one after the other, and print
# each one's exit status and wall time.  With compare_runs.sh --exact this
# checks that a change leaves every table bit for bit:
#   scripts/run_studies.sh /tmp/old/cranesim /tmp/before
#   scripts/run_studies.sh ./cranesim /tmp/after
#   scripts/compare_runs.sh --exact /tmp/before /tmp/after
set -u
[ $# -ge 2 ] || { echo "usage: run_studies.sh CRANESIM OUT [STUDY...]" >&2; exit 2; }
exe=$(cd "$(dirname "$1")" && pwd)/$(basename "$1"); out=$2; shift 2
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
if [ $# -eq 0 ]; then set -- $(cd "$root/studies" && ls *.ini | sed 's/\.ini$//'); fi
for s in "$@"; do
  t0=$(date +%s.%N)
  (cd "$root" && "$exe" run "studies/$s.ini" --out "$out/$s") > "$out/$s.log" 2>&1
  rc=$?
  printf '%-22s exit %d, %.1f s\n' "$s" "$rc" "$(echo "$(date +%s.%N) - $t0" | bc)"
done
