#!/usr/bin/env bash
# bench_coverage.sh - do the stated standard errors hold on coloured
# residuals?  COUNT copies of one chirp record made by
# scripts/independent_rig.py (its own integrator, no cranesim code), each
# with its own Gaussian noise (1 % of F_c) and a mains ripple of 1 % of F_c
# at 60 Hz with a random phase added to F, are fitted by cranesim from the
# generic start; for each parameter the share of fits whose +-2 SE interval
# covers the truth is counted (the goal: 85-100 %).  With white-noise
# standard errors the ripple makes the intervals too narrow.
#   bench_coverage.sh CRANESIM [--count 20] [--seed 1] [--ripple 0.01] [--hz 60] [--threads T] [--keep DIR]
# The truth: sigma0 2.2e5, sigma1 150, sigma2 0.7, F_c 1.3, F_s 2.0, v_s
# 2.5e-3 (away from the generic start).  One line a fit, then the coverage.
set -u
exe=$(cd "$(dirname "$1")" && pwd)/$(basename "$1"); shift
count=20; seed=1; ripple=0.01; hz=60; threads=$(nproc); keep=""
while [ $# -gt 0 ]; do
  case $1 in
    --count) count=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --ripple) ripple=$2; shift 2 ;;
    --hz) hz=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    *) echo "bench_coverage.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3; [ -x "$py" ] || py=python3
work=${keep:-$(mktemp -d)}
mkdir -p "$work"
[ -n "$keep" ] || trap 'rm -rf "$work"' EXIT
# a truth away from the generic start (and from the generator's defaults)
fc=1.3
truth="rig.sigma0=220000 rig.sigma1=150 rig.sigma2=0.7 rig.fc=1.3 rig.fs=2.0 rig.vs=0.0025"
targs="--sigma0 220000 --sigma1 150 --sigma2 0.7 --fc 1.3 --fs 2.0 --vs 0.0025"

printf '%-5s %-14s %s\n' copy verdict "per parameter: error / SE (* outside 2 SE)"
: > "$work/cover.txt"
for k in $(seq 1 "$count"); do
  f=$work/chirp_$k.csv
  if [ ! -s "$f" ]; then
    # shellcheck disable=SC2086
    "$py" "$here/independent_rig.py" "$work/plain_$k.csv" --seed $((seed * 1000 + k)) --noise 0.013 $targs \
      > /dev/null 2>&1 || exit 1
    # the ripple, its phase drawn from the copy's number
    awk -F, -v a="$ripple" -v fc="$fc" -v hz="$hz" -v k="$k" -v s="$seed" '
      BEGIN { srand(s * 1000 + k); ph = 2 * 3.141592653589793 * rand(); OFS = "," }
      /^#/ || /^t,/ { print; next }
      { $3 = sprintf("%.10g", $3 + a * fc * sin(2 * 3.141592653589793 * hz * $1 + ph)); print }' \
      "$work/plain_$k.csv" > "$f"
  fi
  cat > "$work/fit_$k.ini" <<EOF
[study]
name = coverage
kind = fit

[data.chirp]
target = rig
file = $f

[variables]
rig.sigma0 = 1e5, 1e3, 1e7, log
rig.sigma1 = 316, 1, 1e4, log
rig.sigma2 = 0.4, 0, 10
rig.fc = 1, 0.01, 20
rig.fs = 1.5, 0.01, 20
rig.vs = 1e-3, 1e-5, 1, log
EOF
  rm -rf "$work/out_$k"
  "$exe" run "$work/fit_$k.ini" --threads "$threads" --out "$work/out_$k" > "$work/log_$k" 2>&1
  awk -F, -v truth="$truth" -v k="$k" '
    BEGIN { n = split(truth, kv, " "); for (i = 1; i <= n; i++) { split(kv[i], pv, "="); tru[pv[1]] = pv[2] } }
    FNR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
    { p = $1; v = $3; se = $4; verdict = $col["verdict"]
      z = se > 0 ? (v - tru[p]) / se : "nan"
      line = line sprintf(" %s %s%s", substr(p, 5), z == "nan" ? "noSE" : sprintf("%+.2f", z), (z == "nan" || z > 2 || z < -2) ? "*" : "")
      cov[p] = (z != "nan" && z <= 2 && z >= -2) }
    END { printf "%-5s %-14s%s\n", k, verdict, line
          for (p in cov) print p, cov[p] > "/dev/stderr" }' "$work/out_$k/fit.csv" 2>> "$work/cover.txt"
done
echo "coverage of +-2 SE over $count copies (ripple $ripple F_c at $hz Hz, noise 0.01 F_c):"
awk '{ n[$1]++; c[$1] += $2 } END { for (p in n) printf "  %-12s %3d of %d (%.0f %%)\n", p, c[p], n[p], 100 * c[p] / n[p] }' \
  "$work/cover.txt" | sort
