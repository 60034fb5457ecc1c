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
# a record seed: a study and its data files in one input, parts separated
# by a line "#%%" (fuzz_record.c); the data cut to their first rows
record_seed() { # name study-text files...
  local out="$dir/corpus_record/$1" text=$2; shift 2
  printf '%s' "$text" > "$out"
  for f in "$@"; do printf '\n#%%%%\n' >> "$out"; head -n 60 "$f" >> "$out"; done
}
for h in model study csv table set record; do
  case $h in
    model) c=$(seed model studies/models/*.ini tests/data/*.ini) ;;
    study) c=$(seed study studies/*.ini tests/data/studies/*.ini tests/data/optim/*.ini tests/data/mpi/*.ini)
           cp tests/data/optim/*.csv "$dir/" ;;  # the records' data, beside the study the harness writes
    csv) c=$(seed csv studies/data/*.csv tests/data/optim/*.csv) ;;
    table) c=$(seed table tests/data/slew_table.csv) ;;
    record) c=$(seed record)
            sed -e 's/^file = .*/file = d1.csv, d2.csv/' tests/data/optim/export.ini > "$dir/export_seed.ini"
            record_seed export "$(cat "$dir/export_seed.ini")" tests/data/optim/export_force.csv tests/data/optim/export_speed.csv
            rm -f "$dir/export_seed.ini"
            record_seed velocity "$(printf '[study]\nname = v\nkind = fit\n[data.run1]\ntarget = rig\nfile = d1.csv\nnoise = 0.01\nt_start = 0.001\nt_end = 0.05\n[variables]\nrig.fc = 0.8, 0.1, 3\nrig.fs = 1.2, 0.1, 3\nrig.sigma0 = 3e4, 1e4, 1e6, log\n')" studies/data/rig_chirp.csv
            record_seed steady "$(printf '[study]\nname = s\nkind = fit\n[data]\ntarget = rig\nfile = d1.csv\n[variables]\nrig.fc = 0.8, 0.1, 3\nrig.vs = 3e-3, 1e-4, 1e-1, log\n')" studies/data/rig_steady.csv
            record_seed spring "$(printf '[study]\nname = p\nkind = fit\n[rig]\nmass = 1\n[data]\ntarget = rig\ninput = spring\nfile = d1.csv\nchannels = x\nnoise = 1e-4\nrig.pull_speed = 0.1\n[variables]\nrig.fc = 0.8, 0.1, 3\n')" studies/data/rig_spring.csv
            record_seed crane "$(printf '[study]\nname = c\nkind = fit\n[sim]\nduration = 1\n[data.slew]\nfile = d1.csv\nchannels = psi2\nnoise = 1e-4\nweight = 2\nrole = fit\n[data.check]\nfile = d2.csv\nchannels = psi2\nrole = validate\n[variables]\nlugre.j2.mu_k = 0.1, 0.05, 0.2\n')" studies/data/crane_slew.csv studies/data/crane_check.csv ;;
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
