#!/usr/bin/env bash
# robust_table.sh CRANESIM [RESULTS_DIR] - the robust slew (issue 25) against
# the classic input shapers, over the range of studies/tune_slew_robust.ini:
# rope 2-6 m and load 200-1500 kg.  Prints a markdown table:
#   - the robust tune: the optimum of RESULTS_DIR/best.csv (default
#     results/tune_slew_robust, the study's own run);
#   - ZV, ZVD and EI (V = 0.05): one 90 deg quintic move through
#     drive2.shaper.kind, each at the same motion end as the robust optimum
#     (the move's duration = that end - 1 s - the shaper's length), designed
#     at the frequency that minimises its own worst case over every point of
#     the table (a scan of 0.16-0.42 Hz in steps of 0.01 Hz; the pendulum spans 0.20-0.35 Hz): the fairest
#     fixed design of each;
#   - one 90 deg quintic ending at the same time, the study's start, and
#     tune_slew's optimum (tuned for rope 3 m and 1000 kg alone; its own
#     motion time).
# Columns: the worst residual sway (rad) over the study's grid (rope 2, 3, 4,
# 5, 6 m x load 200, 1500 kg), the worst over points between its nodes (rope
# 2.5, 3.5, 4.5, 5.5 m x load 525, 850, 1175 kg), the largest slew torque over
# all of them (the limit is 12 kN m), when the motion ends.  Every run is
# `cranesim simulate` on the study's own model (its [sim], [drive*] and
# [metrics]); about 1 min on 2 cores (JOBS=N runs N at a time, default: one
# per core).
set -eu
exe=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
res=${2:-results/tune_slew_robust}
here=$(cd "$(dirname "$0")" && pwd)
study=$here/../studies/tune_slew_robust.ini
[ -f "$res/best.csv" ] || { echo "robust_table.sh: no $res/best.csv: run 'cranesim run studies/tune_slew_robust.ini' first" >&2; exit 2; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
# the study's model: every section but the study's own
awk '/^\[/ {keep = $0 !~ /^\[(study|scenarios|variables|objective|constraints|optimize)\]/} keep' "$study" > "$tmp/base.ini"
grid="2:200 3:200 4:200 5:200 6:200 2:1500 3:1500 4:1500 5:1500 6:1500"
between=""
for L in 2.5 3.5 4.5 5.5; do for M in 525 850 1175; do between="$between $L:$M"; done; done
# the robust optimum's settings, from best.csv
robust=$(awk -F, 'NR > 1 && $1 != "objective" {printf " --set %s=%s", $1, $4}' "$res/best.csv")
start=$(awk -F, 'NR > 1 && $1 != "objective" {printf " --set %s=%s", $1, $3}' "$res/best.csv")
# the baselines drop the study's own slew (its preload move at 0.3 s and its
# spline move) and start at 1 s
plain="--set drive2.t0=1 --set drive2.spline.n=0"
# tune_slew's optimum (scripts/shaper_table.sh): two 45 deg moves
point="$plain --set drive2.delta=45deg --set drive2.duration=7.356 --set drive2.move2.kind=quintic --set drive2.move2.t0=5.830"
point="$point --set drive2.move2.duration=7.439 --set drive2.move2.delta=45deg --set drive2.move3.kind=none"
# the one-move profiles: the study's three moves replaced by one 90 deg move
one="$plain --set drive2.delta=90deg --set drive2.move2.kind=none --set drive2.move3.kind=none --set drive2.move4.kind=none"

# jobs file lines: TAG L M SETTINGS...; results: TAG L M residual torque end
run_jobs() {
  # shellcheck disable=SC2016
  xargs -P "${JOBS:-$(nproc)}" -L 1 sh -c '
    tag=$1; L=$2; M=$3; shift 3; d=$(mktemp -d)
    if "$0" simulate "$base" --set rope.length=$L --set load.mass=$M "$@" --out "$d/r" > /dev/null 2> "$d/err"; then
      awk -F, -v t="$tag" -v L="$L" -v M="$M" "\$1 == \"residual_sway\" {r = \$2} \$1 == \"tdr2_peak\" {q = \$2}
        \$1 == \"t_drive_end\" {e = \$2} END {printf \"%s %s %s %.6f %.0f %.3f\\n\", t, L, M, r, q, e}" "$d/r/metrics.csv"
    else
      echo "$tag $L $M failed: $(grep -m1 error "$d/err")"
    fi
    rm -rf "$d"' "$exe"
}
export base="$tmp/base.ini"
points() { for p in $grid $between; do echo "${p%:*} ${p#*:}"; done; }
# the robust optimum's motion end
points | head -1 | while read -r L M; do echo "robust $L $M $robust"; done | run_jobs > "$tmp/end.txt"
T=$(awk '{print $6}' "$tmp/end.txt")
{
  points | while read -r L M; do
    echo "robust $L $M $robust"
    echo "start $L $M $start"
    echo "quintic $L $M $one --set drive2.duration=$(awk -v T="$T" 'BEGIN {printf "%.6f", T - 1}')"
    echo "point $L $M $point"
  done
  for k in zv zvd ei; do
    for f in $(seq 0.16 0.01 0.42); do
      len=$(awk -v f="$f" -v k=$k 'BEGIN {print (k == "zv" ? 0.5 : 1) / f}')
      D=$(awk -v T="$T" -v l="$len" 'BEGIN {printf "%.6f", T - 1 - l}')
      points | while read -r L M; do
        echo "$k@$f $L $M $one --set drive2.duration=$D --set drive2.shaper.kind=$k --set drive2.shaper.frequency=$f"
      done
    done
  done
} > "$tmp/jobs.txt"
run_jobs < "$tmp/jobs.txt" > "$tmp/all.txt"
if grep -q failed "$tmp/all.txt"; then
  echo "robust_table.sh: $(grep -c failed "$tmp/all.txt") runs failed, the first:" >&2
  grep failed "$tmp/all.txt" | head -5 >&2; exit 1
fi
# per tag: the worst over the grid, over the points between, the torque, the end
awk -v grid="$grid" '
  BEGIN {n = split(grid, g, " "); for (i = 1; i <= n; i++) ing[g[i]] = 1}
  {tag = $1; key = $2 ":" $3; r = $4 + 0
   if (key in ing) { if (r > wg[tag]) wg[tag] = r } else { if (r > wb[tag]) wb[tag] = r }
   if ($5 + 0 > q[tag]) q[tag] = $5 + 0; e[tag] = $6; w = (r > w_[tag]) ? r : w_[tag]; w_[tag] = w}
  END {for (t in wg) printf "%s %.4f %.4f %.0f %.2f %.6f\n", t, wg[t], wb[t], q[t], e[t], w_[t]}' "$tmp/all.txt" > "$tmp/rows.txt"
echo "| profile | worst on the grid (rad) | worst between nodes (rad) | largest slew torque (N m) | motion ends (s) |"
echo "|---|---:|---:|---:|---:|"
row() { awk -v t="$1" -v label="$2" '$1 == t {printf "| %s | %s | %s | %s | %s |\n", label, $2, $3, $4, $5}' "$tmp/rows.txt"; }
row robust "robust tune (tune_slew_robust's optimum)"
for k in zv zvd ei; do
  K=$(echo $k | tr a-z A-Z)
  best=$(awk -v k="$k@" 'index($1, k) == 1 {if (!s || $6 < b) {b = $6; t = $1; s = 1}} END {print t}' "$tmp/rows.txt")
  row "$best" "$K at ${best#*@} Hz (its best design frequency), one 90° move"
done
row quintic "one 90° quintic ending at the same time"
row start "the study's start (scripts/slew_spline_design.c's rigid, friction-free design, with the preload)"
row point "tune_slew's optimum (tuned for rope 3 m, 1000 kg alone)"
