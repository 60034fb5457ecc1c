#!/usr/bin/env bash
# bench_ident.sh - the randomized identification suite (make bench, and by
# hand): rig records made by scripts/independent_rig.py (its own integrator,
# no cranesim code) for seeded random truths, fitted by cranesim from one
# generic start, the classic set (sigma0 1e5, sigma1 316, sigma2 0.4, F_c 1,
# F_s 1.5, v_s 1e-3), and scored as docs/benchmarks.md says:
#   a  a 20 s velocity chirp alone (t, v, F)
#   b  a 40 s spring pull, x alone (the mass simulated): F_c and F_s scored
#   c  chirp and spring together, the steady table kept back (validate)
#   f  a 20 s force record (t, u, x, v), the mass driven by a known force
# A fit succeeds when it says converged and each scored parameter is within
# 1 % of the truth (sigma0, sigma1 within 5 %) or within 2.5 of its stated
# standard errors; a parameter it reports not determined passes only when
# the generator's Fisher information at the truth agrees.
#   bench_ident.sh CRANESIM [SUITE_DIR] [--count N] [--seed S] [--sets abcf] [--threads T]
# SUITE_DIR is made with the generator when it has no truths (about 2 min a
# truth on one core); the table goes to stdout, one line a fit, then the
# success counts and times per set.
set -u
exe=$(cd "$(dirname "$1")" && pwd)/$(basename "$1"); shift
suite=""; count=20; seed=2026; sets=abcf; threads=$(nproc)
while [ $# -gt 0 ]; do
  case $1 in
    --count) count=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --sets) sets=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    *) suite=$1; shift ;;
  esac
done
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3; [ -x "$py" ] || py=python3
[ -n "$suite" ] || suite=$(mktemp -d)
if ! ls -d "$suite"/truth_* > /dev/null 2>&1; then
  echo "making $count truths in $suite (seed $seed) ..." >&2
  "$py" "$here/independent_rig.py" suite "$suite" --seed "$seed" --count "$count" >&2 || exit 1
fi
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT

# the generic start and bounds wide enough for every truth the generator draws
variables() {
  cat <<EOF
[variables]
rig.sigma0 = 1e5, 1e3, 1e7, log
rig.sigma1 = 316, 1, 1e4, log
rig.sigma2 = 0.4, 0, 10
rig.fc = 1, 0.01, 20
rig.fs = 1.5, 0.01, 20
rig.vs = 1e-3, 1e-5, 1, log
EOF
}
val() { awk -F' = ' -v k="$1" '$1 == k { print $2 }' "$2"; }

# the study of set S for truth folder D into FILE
study() {
  local s=$1 d=$2 f=$3 m k vd
  m=$(val rig.mass "$d/truth.ini"); k=$(val rig.spring "$d/truth.ini"); vd=$(val rig.pull_speed "$d/truth.ini")
  {
    printf '[study]\nname = ident_%s\nkind = fit\n\n' "$s"
    case $s in
      a|c) printf '[data.chirp]\ntarget = rig\nfile = %s/chirp.csv\n\n' "$d" ;;
    esac
    case $s in
      b|c) printf '[data.spring]\ntarget = rig\ninput = spring\nfile = %s/spring.csv\nchannels = x\nrig.mass = %s\nrig.spring = %s\nrig.pull_speed = %s\n\n' "$d" "$m" "$k" "$vd" ;;
    esac
    [ "$s" = c ] && printf '[data.steady]\ntarget = rig\nfile = %s/steady.csv\nrole = validate\n\n' "$d"
    [ "$s" = f ] && printf '[data.force]\ntarget = rig\ninput = force\nfile = %s/force.csv\nchannels = x, v\nrig.mass = %s\n\n' "$d" "$m"
    variables
  } > "$f"
}

# the determinability set of the generator for fit set S
detset() { case $1 in a) echo chirp ;; b) echo spring ;; c) echo chirp+spring ;; f) echo force ;; esac; }

total=0
printf '%-4s %-9s %-9s %7s %6s  %s\n' set truth verdict time evals "per parameter: error % (SE), * = fails"
for s in $(echo "$sets" | grep -o .); do
  ok=0; n=0; tsum=0; tmax=0
  for d in "$suite"/truth_*; do
    [ -f "$d/truth.ini" ] || continue
    n=$((n + 1)); name=$(basename "$d")
    study "$s" "$d" "$work/$s.ini"
    out=$work/out_${s}_$name
    t0=$(date +%s.%N)
    "$exe" run "$work/$s.ini" --threads "$threads" --out "$out" > "$work/log" 2>&1
    rc=$?
    t1=$(date +%s.%N)
    dt=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')
    line=$(awk -F, -v set="$s" -v dset="$(detset "$s")" -v rc="$rc" '
      FNR == NR { if (FNR > 1 && $1 == dset) det[$2] = $5; next }
      FILENAME ~ /truth.ini$/ { split($0, kv, " = "); if (kv[1] ~ /^rig\./) tru[kv[1]] = kv[2]; next }
      FNR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
      {
        p = $1; v = $3; se = $4; d = $col["determined"]; verdict = ("verdict" in col) ? $col["verdict"] : ""
        if (set == "b" && p != "rig.fc" && p != "rig.fs") next
        t = tru[p]; err = (v - t) / t; tol = (p == "rig.sigma0" || p == "rig.sigma1") ? 0.05 : 0.01
        good = (err < tol && err > -tol) || (se != "" && se > 0 && (v - t) / se < 2.5 && (v - t) / se > -2.5)
        if (d == "no") good = det[p] == "no"
        s = s sprintf(" %s %+.2f%%%s%s", substr(p, 5), 100 * err, se != "" && se > 0 ? sprintf("(%.1f)", (v - t) / se) : "",
                      good ? "" : "*")
        allgood = allgood && good
      }
      BEGIN { allgood = 1 }
      END { if (verdict != "converged") allgood = 0; printf "%s %d|%s", verdict == "" ? "rc" rc : verdict, allgood, s }
    ' "$d/determinability.csv" "$d/truth.ini" "$out/fit.csv" 2>/dev/null)
    verdict=${line%% *}; rest=${line#* }; good=${rest%%|*}; detail=${rest#*|}
    if [ "${verdict#rc}" != "$verdict" ] && [ -f "$out/fit.csv" ]; then # a build before fit.csv had its verdict
      if grep -qE '^  converged' "$work/log"; then verdict=converged; else verdict=not_conv; good=0; fi
      [ "$verdict" = converged ] && good=$(grep -c '\*' <<<"$detail" | awk '{ print $1 == 0 }')
    fi
    [ -f "$out/fit.csv" ] || { verdict="rc$rc"; good=0; detail=" $(tail -n 1 "$work/log")"; }
    evals=$(grep -oE '[0-9]+ evaluations \(' "$work/log" | head -n 1 | grep -oE '[0-9]+') # the summary's, not a progress line's
    printf '%-4s %-9s %-9s %6ss %6s %s\n' "$s" "$name" "$verdict" "$dt" "${evals:-?}" "$detail"
    [ "$good" = 1 ] && ok=$((ok + 1))
    tsum=$(awk -v a="$tsum" -v b="$dt" 'BEGIN { print a + b }')
    tmax=$(awk -v a="$tmax" -v b="$dt" 'BEGIN { print (b > a ? b : a) }')
  done
  echo "set $s: $ok of $n succeed; mean $(awk -v a="$tsum" -v n="$n" 'BEGIN { printf "%.1f", n ? a / n : 0 }') s, largest $tmax s ($threads threads)" >&2
  echo "set $s: $ok of $n succeed; mean $(awk -v a="$tsum" -v n="$n" 'BEGIN { printf "%.1f", n ? a / n : 0 }') s, largest $tmax s ($threads threads)"
  total=$((total + n))
done
