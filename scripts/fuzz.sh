#!/usr/bin/env bash
# fuzz.sh BUILD_DIR SECONDS - run every libFuzzer harness of BUILD_DIR
# (make fuzz builds them) for SECONDS each, seeded from the shipped files,
# and print each one's executions, coverage and verdict.  A crash, leak or
# undefined behaviour stops that harness, keeps the input in BUILD_DIR and
# makes this script exit 1.
set -u
dir=$1; secs=${2:-60}
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
seed() { # harness, files...
  local c="$dir/corpus_$1"; shift
  mkdir -p "$c"
  for f in "$@"; do [ -f "$f" ] && cp "$f" "$c/$(echo "$f" | tr '/' '_')"; done
  echo "$c"
}
bad=0; pass=0
for h in model study csv table set; do
  case $h in
    model) c=$(seed model studies/models/*.ini tests/data/*.ini) ;;
    study) c=$(seed study studies/*.ini tests/data/studies/*.ini tests/data/optim/*.ini tests/data/mpi/*.ini)
           cp tests/data/optim/*.csv "$dir/" ;;  # the records' data, beside the study the harness writes
    csv) c=$(seed csv studies/data/*.csv tests/data/optim/*.csv) ;;
    table) c=$(seed table tests/data/slew_table.csv) ;;
    set) c=$(seed set)
         printf 'rope.length=3\nsim.dt=1e-3\nfriction=off\nload.mass=1500 kg\ncolumn.alpha=80 deg\n' > "$c/sets" ;;
  esac
  log="$dir/fuzz_$h.log"
  (cd "$dir" && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1 \
     "./fuzz_$h" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
     "corpus_$h" > "fuzz_$h.log" 2>&1)
  rc=$?
  runs=$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -oE '[0-9]+$')
  cov=$(grep -E '^#[0-9]+.*(DONE|pulse|NEW|REDUCE).*cov:' "$log" | tail -n1 | grep -oE 'cov: [0-9]+ ft: [0-9]+')
  if [ "$rc" -eq 0 ]; then verdict=clean; pass=$((pass + 1)); else verdict="FAILED (rc $rc, see $log)"; bad=$((bad + 1)); fi
  printf 'fuzz_%-6s %8s s  %10s executions  %-18s %s\n' "$h" "$secs" "${runs:-?}" "${cov:-cov: ?}" "$verdict"
done
echo "fuzz: $pass passed, $bad failed"
[ "$bad" -eq 0 ]
