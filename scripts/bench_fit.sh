#!/usr/bin/env bash
# bench_fit.sh - identification figures, not tests (make bench, section 4):
#  a. the six-parameter rig fit of one 20 s chirp at 1 kHz with 1 % force
#     noise (studies/fit_rig_chirp.ini): least squares on 1 and 2 threads,
#     BOBYQA on the same integrator, and BOBYQA on the previous build's RK4
#     rig (1e-5 s); also on the chirp of an independent implementation
#     (scripts/independent_rig.py, when python3 is there);
#  b. the same six from the spring-pulled record's displacement alone;
#  c. the 8-parameter crane campaign (studies/fit_crane_campaign.ini);
#  d. the coverage of the stated standard errors: 20 noisy copies of the
#     chirp, each fitted; how often the truth is within 1 and 2 stated
#     standard errors of the estimate (68 % and 95 % if they are honest).
# Every line gives wall time, evaluations and each parameter's error
# against the truth that made the data.
#   bench_fit.sh CRANESIM [--quick]   (--quick: no BOBYQA, 5 copies)
set -eu
exe=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
quick=${2:-}
here=$(cd "$(dirname "$0")" && pwd)
studies=$(dirname "$here")/studies
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
n=$(nproc)

# the truths (studies/data/README.md)
rig_truth="rig.sigma0=1e5 rig.sigma1=316.227766 rig.sigma2=0.4 rig.fc=1 rig.fs=1.5 rig.vs=1e-3"
crane_truth=""
for j in 2 3 4 5; do crane_truth="$crane_truth lugre.j$j.mu_k=0.10 lugre.j$j.mu_s=0.15"; done

# a study FILE from a shipped one: data paths made absolute, then sed
# expressions (the rest of the arguments)
variant() {
  local base=$1 out=$2; shift 2
  sed -e "s#^file = data/#file = $studies/data/#" -e "s#^model = models/#model = $studies/models/#" "$@" \
    "$studies/$base" > "$out"
}

# one fit: LABEL STUDY THREADS TRUTH; prints time, evaluations, verdict and
# the error of each parameter (in % of the truth, and in stated standard errors)
fit() {
  local label=$1 study=$2 threads=$3 truth=$4 dir=$tmp/out_$RANDOM
  local log; log=$("$exe" run "$study" --threads "$threads" --out "$dir" 2>&1) || { echo "$label: FAILED: $log" | tail -3; return; }
  local head; head=$(grep -oE '[0-9]+ evaluations \([0-9]+ failed\) in [0-9.]+ s on [0-9]+ threads?' <<<"$log")
  local verdict; verdict=$(grep -qE '^  converged' <<<"$log" && echo converged || echo "NOT converged")
  awk -F, -v truth="$truth" -v label="$label" -v head="$head" -v verdict="$verdict" '
    BEGIN { n = split(truth, kv, " "); for (i = 1; i <= n; i++) { split(kv[i], p, "="); t[p[1]] = p[2] } }
    NR > 1 && ($1 in t) {
      err = 100 * ($3 / t[$1] - 1)
      s = s sprintf("  %s %+.3f%%", $1, err)
      if ($4 != "") s = s sprintf(" (%.2f SE)", ($3 - t[$1]) / $4)
    }
    END { printf "%-44s %s, %s\n%s\n", label ":", head, verdict, s }' "$dir/fit.csv"
  rm -rf "$dir"
}

only=${BENCH_FIT_ONLY:-abcd} # a subset of the sections, e.g. BENCH_FIT_ONLY=d
echo "identification (each parameter: error against the truth that made the data, and in stated standard errors)"

# a. the chirp
if [[ $only == *a* ]]; then
chirp=$tmp/chirp.ini
variant fit_rig_chirp.ini "$chirp"
fit "chirp, least squares, 1 thread" "$chirp" 1 "$rig_truth"
fit "chirp, least squares, $n threads" "$chirp" "$n" "$rig_truth"
if [ "$quick" != --quick ]; then
  variant fit_rig_chirp.ini "$tmp/chirp_bobyqa.ini" -e 's/^\[variables\]/[optimize]\nalgorithm = LN_BOBYQA\nmaxeval = 2000\nxtol_rel = 1e-6\n[variables]/'
  fit "chirp, BOBYQA, CVODE rig, 1 thread" "$tmp/chirp_bobyqa.ini" 1 "$rig_truth"
  fit "chirp, BOBYQA, CVODE rig, $n threads" "$tmp/chirp_bobyqa.ini" "$n" "$rig_truth"
  variant fit_rig_chirp.ini "$tmp/chirp_rk4.ini" -e 's/^\[variables\]/[rig]\nintegrator = rk4\n[optimize]\nalgorithm = LN_BOBYQA\nmaxeval = 2000\nxtol_rel = 1e-6\n[variables]/'
  fit "chirp, BOBYQA, RK4 rig 1e-5 s (before), $n thr" "$tmp/chirp_rk4.ini" "$n" "$rig_truth"
fi
if command -v python3 >/dev/null; then
  python3 "$here/independent_rig.py" "$tmp/ind.csv" --seed 7 2>/dev/null
  variant fit_rig_chirp.ini "$tmp/ind.ini" -e "s#^file = .*#file = $tmp/ind.csv#"
  fit "independent chirp (python, seed 7), $n thr" "$tmp/ind.ini" "$n" "$rig_truth"
fi
fi

# b. the spring pull, its displacement alone
if [[ $only == *b* ]]; then
variant fit_rig_chirp.ini "$tmp/spring.ini" -e "s#^file = .*#file = $studies/data/rig_spring.csv\ninput = spring#" \
  -e 's/^channels = F/channels = x/' -e 's/^\[variables\]/[optimize]\nmaxeval = 1000\n[variables]/'
fit "spring pull, x alone, least squares, $n thr" "$tmp/spring.ini" "$n" "$rig_truth"
fi

# c. the crane campaign
if [[ $only == *c* ]]; then
variant fit_crane_campaign.ini "$tmp/campaign.ini"
fit "crane campaign (8 parameters), $n threads" "$tmp/campaign.ini" "$n" "$crane_truth"
fi

# d. coverage over noisy copies of the chirp
[[ $only == *d* ]] || exit 0
copies=20; [ "$quick" = --quick ] && copies=5
"$exe" friction --out "$tmp/rig" > /dev/null
for k in $(seq 1 "$copies"); do
  "$exe" synth "$tmp/rig/chirp.csv" "$tmp/copy$k.csv" --columns t,v,F --noise F=0.01 --seed $((1000 + k)) > /dev/null
  variant fit_rig_chirp.ini "$tmp/copy$k.ini" -e "s#^file = .*#file = $tmp/copy$k.csv#"
  "$exe" run "$tmp/copy$k.ini" --threads "$n" --out "$tmp/cov$k" > "$tmp/cov$k.log" 2>&1 || true
done
cat "$tmp"/cov*/fit.csv 2>/dev/null | awk -F, -v truth="$rig_truth" -v copies="$copies" '
  BEGIN { n = split(truth, kv, " "); for (i = 1; i <= n; i++) { split(kv[i], w, "="); t[w[1]] = w[2]; order[i] = w[1] } }
  ($1 in t) && $4 != "" { z = ($3 - t[$1]) / $4; m[$1]++; if (z < 0) z = -z; in1[$1] += z <= 1; in2[$1] += z <= 2
                          e = 100 * ($3 / t[$1] - 1); if (e < 0) e = -e; if (e > worst[$1]) worst[$1] = e }
  END {
    printf "coverage over %d noisy copies of the chirp (1 %% force noise): truth within 1 SE / 2 SE of the estimate (68 / 95 %% if honest)\n", copies
    for (i = 1; i <= n; i++) { q = order[i]
      if (m[q] > 0) printf "  %-11s %2d fits with SE: %3.0f %% / %3.0f %%, largest error %.3f %%\n", q, m[q], 100 * in1[q] / m[q], 100 * in2[q] / m[q], worst[q]
      else printf "  %-11s no fit gave a standard error\n", q }
  }'
conv=$(grep -l '^  converged' "$tmp"/cov*.log 2>/dev/null | wc -l)
echo "  converged: $conv of $copies"
