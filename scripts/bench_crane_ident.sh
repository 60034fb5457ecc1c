#!/usr/bin/env bash
# bench_crane_ident.sh - the randomized crane identification suite
# (docs/benchmarks.md): COUNT truths of the friction of the four joints,
# drawn by a seeded generator (per joint mu_k log-uniform in 0.06-0.15 and
# mu_s / mu_k uniform in 1.2-1.8), each with three 8 s manoeuvres to fit
# and a fourth kept back (the shipped campaign's: studies/models/
# campaign_{slew,boom,jib,check}.ini run for 8 s), sampled at 50 Hz with
# the noise of studies/data (psi 1e-4 rad, z5 1e-4 m, tdr2-4 50 N m, tdr5
# 20 N, xl and yl 1 mm).  No independent crane model ships, so the data
# are cranesim's own at CVODE rtol 1e-10 (which agrees with an independent
# implementation of the paper to about 1e-9 m).  Each fit starts from
# mu_k 0.13, mu_s 0.20 on every joint; a parameter succeeds within 2 % of
# its truth, or within 2.5 standard errors when those exceed 0.8 % (weakly
# determined: 2.5 SE > 2 %); a fit succeeds when it says converged and
# all 8 succeed.
#   bench_crane_ident.sh CRANESIM [--count 5] [--from 0] [--seed 2026] [--threads T] [--keep DIR]
# (--from F: truths F to COUNT - 1 only, the same draws)
set -u
exe=$(cd "$(dirname "$1")" && pwd)/$(basename "$1"); shift
count=5; from=0; seed=2026; threads=$(nproc); keep=""
while [ $# -gt 0 ]; do
  case $1 in
    --count) count=$2; shift 2 ;;
    --from) from=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    *) echo "bench_crane_ident.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
root=$(cd "$(dirname "$0")/.." && pwd)
work=${keep:-$(mktemp -d)}
mkdir -p "$work"
[ -n "$keep" ] || trap 'rm -rf "$work"' EXIT
chans="psi2,psi3,psi4,z5,tdr2,tdr3,tdr4,tdr5,xl,yl"
noise="--noise psi2=1e-4 --noise psi3=1e-4 --noise psi4=1e-4 --noise z5=1e-4 --noise tdr2=50 --noise tdr3=50
       --noise tdr4=50 --noise tdr5=20 --noise xl=1e-3 --noise yl=1e-3"
ok=0; tsum=0; tmax=0
printf '%-6s %-14s %7s  %s\n' truth verdict time "per parameter: error % (error / SE), * = fails"
for i in $(seq "$from" $((count - 1))); do
  d=$work/truth_$i
  mkdir -p "$d"
  # the truth: awk's generator seeded by (seed, i)
  awk -v s=$((seed * 100 + i)) 'BEGIN { srand(s)
      for (j = 2; j <= 5; j++) { mk = 0.06 * exp(log(0.15 / 0.06) * rand()); r = 1.2 + 0.6 * rand()
        printf "lugre.j%d.mu_k %.6g\nlugre.j%d.mu_s %.6g\n", j, mk, j, mk * r } }' > "$d/truth.txt"
  sets=$(awk '{ printf " --set %s=%s", $1, $2 }' "$d/truth.txt")
  n=0
  for m in slew boom jib check; do
    if [ ! -s "$d/$m.csv" ]; then
      # shellcheck disable=SC2086
      "$exe" simulate "$root/studies/models/campaign_$m.ini" --set sim.duration=8 --set sim.output_dt=0.02 \
        --set sim.integrator=cvode --set sim.rtol=1e-10 --set sim.atol=1e-11 $sets --out "$d/sim_$m" \
        > "$d/sim_$m.log" 2>&1 || { echo "truth $i: $m did not simulate: $(tail -n 1 "$d/sim_$m.log")" >&2; continue 2; }
      # shellcheck disable=SC2086
      "$exe" synth "$d/sim_$m/timeseries.csv" "$d/$m.csv" --columns "t,$chans" $noise \
        --seed $((seed * 1000 + 10 * i + n)) > /dev/null 2>&1 || { echo "truth $i: synth failed" >&2; continue 2; }
    fi
    n=$((n + 1))
  done
  {
    printf '[study]\nname = crane_ident\nkind = fit\n\n'
    for m in slew boom jib check; do
      printf '[data.%s]\nmodel = %s\nfile = %s\nchannels = %s\nsim.duration = 8\n' "$m" \
        "$root/studies/models/campaign_$m.ini" "$d/$m.csv" "$(echo $chans | sed 's/,/, /g')"
      [ $m = check ] && printf 'role = validate\n'
      printf '\n'
    done
    printf '[variables]\n'
    for j in 2 3 4 5; do printf 'lugre.j%d.mu_k = 0.13, 0.05, 0.3\nlugre.j%d.mu_s = 0.20, 0.05, 0.4\n' $j $j; done
  } > "$d/fit.ini"
  rm -rf "$d/out"
  t0=$(date +%s.%N)
  "$exe" run "$d/fit.ini" --threads "$threads" --out "$d/out" > "$d/fit.log" 2>&1
  rc=$?
  dt=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
  line=$(awk -F, -v rc=$rc '
    FILENAME ~ /truth.txt$/ { split($0, kv, " "); tru[kv[1]] = kv[2]; next }
    FNR == 1 { for (c = 1; c <= NF; c++) col[$c] = c; next }
    { p = $1; v = $3; se = $4; verdict = $col["verdict"]; t = tru[p]; err = (v - t) / t
      z = se > 0 ? (v - t) / se : 0
      good = (err <= 0.02 && err >= -0.02) || (se > 0 && se / t > 0.008 && z <= 2.5 && z >= -2.5)
      all = all && good
      s = s sprintf(" %s %+.2f%%(%s)%s", substr(p, 7), 100 * err, se > 0 ? sprintf("%.1f", z) : "-", good ? "" : "*") }
    BEGIN { all = 1 }
    END { if (verdict != "converged") all = 0; printf "%s|%d|%s", verdict == "" ? "rc" rc : verdict, all, s }' \
    "$d/truth.txt" "$d/out/fit.csv" 2> /dev/null)
  [ -n "$line" ] || line="rc$rc|0| $(tail -n 1 "$d/fit.log")"
  verdict=${line%%|*}; rest=${line#*|}; good=${rest%%|*}; detail=${rest#*|}
  printf '%-6s %-14s %6ss %s\n' "$i" "$verdict" "$dt" "$detail"
  [ "$good" = 1 ] && ok=$((ok + 1))
  tsum=$(awk -v a="$tsum" -v b="$dt" 'BEGIN { print a + b }')
  tmax=$(awk -v a="$tmax" -v b="$dt" 'BEGIN { print (b > a ? b : a) }')
done
ran=$((count - from))
echo "crane suite: $ok of $ran succeed; mean $(awk -v a="$tsum" -v n="$ran" 'BEGIN { printf "%.1f", (n > 0 ? a / n : 0) }') s, largest $tmax s ($threads threads)"
