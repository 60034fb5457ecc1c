#!/usr/bin/env bash
# shaper_table.sh CRANESIM - the table of issue 25: the residual sway (rad,
# residual_sway of metrics.csv) of the 90 deg slew of studies/tune_slew.ini
# (boom and telescope held, CVODE at rtol 1e-5, an 8 s window) run by
# `cranesim simulate` with each move profile, at rope lengths 2.5, 3, 3.5 and
# 4.5 m (load 1000 kg); prints a markdown table.
#   - tuned: the optimum of tune_slew (two 45 deg quintic moves);
#   - ZV, ZVD, EI (V = 0.05): one 90 deg quintic move through
#     drive2.shaper.kind, designed at the sway period T = 3.53 s measured on
#     the default run (drive2.shaper.frequency = 1/T), the move's duration
#     chosen so that every shaped profile ends at 13.27 s as the tuned one;
#   - the same shapers with drive2.shaper.frequency = 0: designed at the
#     model's pendulum of each rope length (a different end time per length);
#   - one 90 deg quintic of 12.27 s, and the untuned start (8 s);
#   - with RESULTS_DIR (results/tune_slew_robust by default, when it has a
#     best.csv): the robust tune of studies/tune_slew_robust.ini, run on that
#     study's own model (three 30 deg moves) at each rope length, 1000 kg.
#   shaper_table.sh CRANESIM [RESULTS_DIR]
# Takes about 15 s.
set -eu
exe=${1:?usage: scripts/shaper_table.sh CRANESIM [RESULTS_DIR]}
robust=${2:-results/tune_slew_robust}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/slew.ini" <<'INI'
[sim]
duration = 24
integrator = cvode
rtol = 1e-5
atol = 1e-6
output_dt = 0.01

[drive2]
kind = quintic
t0 = 1
duration = 8
delta = 90 deg

[drive3]
delta = 0

[drive5]
delta = 0

[metrics]
residual_window = 8
INI
lengths="2.5 3 3.5 4.5"
T=3.53
n=0
# one run: prints residual_sway (and t_drive_end into $tmp/end)
sway() {
  n=$((n + 1))
  "$exe" simulate "$tmp/slew.ini" "$@" --out "$tmp/r$n" > /dev/null 2>&1 || { echo "failed"; return; }
  awk -F, '$1 == "residual_sway" {printf "%.4f", $2}' "$tmp/r$n/metrics.csv"
  awk -F, '$1 == "t_drive_end" {printf "%.2f", $2}' "$tmp/r$n/metrics.csv" > "$tmp/end"
}
# a row: label, then the settings of every run (rope.length added)
row() {
  local label=$1 cells="" ends=""; shift
  for L in $lengths; do
    cells="$cells | $(sway --set rope.length=$L "$@")"
    ends="$ends $(cat "$tmp/end")"
  done
  # one end time for the row, or the list when they differ
  local e; e=$(echo $ends | tr ' ' '\n' | sort -u | tr '\n' ' ' | sed 's/ $//')
  echo "| $label$cells | ${e// /, } |"
}
f=$(awk -v T=$T 'BEGIN {printf "%.10g", 1 / T}')
tuned="--set drive2.delta=45deg --set drive2.duration=7.356 --set drive2.move2.kind=quintic
       --set drive2.move2.delta=45deg --set drive2.move2.t0=5.830 --set drive2.move2.duration=7.439"
echo "| profile | rope 2.5 m | 3 m (design) | 3.5 m | 4.5 m | motion ends (s) |"
echo "|---|---:|---:|---:|---:|---:|"
# shellcheck disable=SC2086
row "tuned (tune_slew's optimum: 45° in 7.356 s; 45° at 5.830 s in 7.439 s)" $tuned
for k in zv zvd ei; do
  d=$([ $k = zv ] && echo 10.5 || echo 8.74)
  K=$(echo $k | tr a-z A-Z)
  row "$K at T = $T s, one 90° move of $d s" --set drive2.duration=$d \
    --set drive2.shaper.kind=$k --set drive2.shaper.frequency=$f
done
for k in zv zvd ei; do
  d=$([ $k = zv ] && echo 10.5 || echo 8.74)
  K=$(echo $k | tr a-z A-Z)
  row "$K at the model's pendulum of each rope, one 90° move of $d s" --set drive2.duration=$d \
    --set drive2.shaper.kind=$k --set drive2.shaper.frequency=0
done
row "one 90° quintic, 12.27 s" --set drive2.duration=12.27
row "the untuned start (one 90° move, 8 s)"
if [ -f "$robust/best.csv" ]; then
  # the robust study's model (every section but the study's own), its optimum
  awk '/^\[/ {keep = $0 !~ /^\[(study|scenarios|variables|objective|constraints|optimize)\]/} keep' \
    "$here/../studies/tune_slew_robust.ini" > "$tmp/robust.ini"
  cp "$tmp/slew.ini" "$tmp/slew_plain.ini"; cp "$tmp/robust.ini" "$tmp/slew.ini"
  # shellcheck disable=SC2046
  row "robust tune (tune_slew_robust's optimum, designed for rope 2–6 m, load 200–1500 kg)" \
    $(awk -F, 'NR > 1 && $1 != "objective" {printf " --set %s=%s", $1, $4}' "$robust/best.csv")
  cp "$tmp/slew_plain.ini" "$tmp/slew.ini"
fi
