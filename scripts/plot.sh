#!/usr/bin/env bash
# plot.sh DIR [CRANESIM] - turn a cranesim results folder into PNG figures in
# DIR/plots/ with gnuplot, then rewrite DIR/report.md (cranesim report DIR).
# Folder kinds: `simulate` (timeseries.csv), a study (manifest.ini,
# summary.csv, optional case time series), `friction` (steady.csv ...).
set -euo pipefail
dir=${1:?usage: plot.sh RESULTS_DIR [cranesim]}
exe=${2:-./cranesim}
[ -d "$dir" ] || { echo "plot.sh: no folder $dir" >&2; exit 2; }
command -v gnuplot >/dev/null || { echo "plot.sh: gnuplot is missing (make deps installs it)" >&2; exit 2; }
out="$dir/plots"
mkdir -p "$out"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
made=0

# common gnuplot settings: PNG, CSV with a header, grid, readable fonts
gp() {
  gnuplot 2> >(grep -v "^Warning: empty [a-z]* range" >&2) -e "set terminal pngcairo size ${SIZE:-1000,700} font 'Sans,11' noenhanced" \
          -e 'set datafile separator ","; set datafile columnheaders; set grid; set key box opaque' \
          -e "$1"
  made=$((made + 1))
}

# ---- one time series (simulate), or a pair with and without friction -------
# timeseries_figures PREFIX FILE_WITH [FILE_WITHOUT] TITLE
timeseries_figures() {
  local pre=$1 a=$2 b=${3:-} title=$4
  local la="with friction" lb="without friction"
  [ -z "$b" ] && la=""
  local pb=""
  # Fig. 3: the load trajectory in the x-y plane
  [ -n "$b" ] && pb=", '$b' using 'xl':'yl' with lines lw 2 dt 2 lc rgb '#d95f02' title '$lb'"
  gp "set output '$out/${pre}fig3_trajectory.png'; set size ratio -1;
      set title '$title: load trajectory in the x-y plane (Fig. 3)';
      set xlabel 'x [m]'; set ylabel 'y [m]'; set key top left;
      plot '$a' using 'xl':'yl' with lines lw 2 lc rgb '#1b9e77' title '${la:-load}', \
           '$a' using 'xp':'yp' with lines lw 1 lc rgb '#999999' title 'rope point P'$pb"
  # Fig. 4: drive torques and force
  local cmd="set output '$out/${pre}fig4_drives.png'; set multiplot layout 2,2 title '$title: drive torques and force (Fig. 4)';
      set xlabel 't [s]'; set key bottom right;"
  local names=("slew, joint 2" "boom, joint 3" "jib, joint 4" "telescope, joint 5")
  local units=("N m" "N m" "N m" "N")
  for j in 2 3 4 5; do
    local k=$((j - 2)) second=""
    [ -n "$b" ] && second=", '$b' using 't':'tdr$j' with lines lw 1.5 dt 2 lc rgb '#d95f02' title '$lb'"
    cmd="$cmd set title 'drive ${names[$k]}'; set ylabel 'tdr$j [${units[$k]}]';
         plot '$a' using 't':'tdr$j' with lines lw 1.5 lc rgb '#1b9e77' title '${la:-tdr$j}'$second;"
  done
  SIZE=1200,850 gp "$cmd unset multiplot"
  # sway over time
  [ -n "$b" ] && pb=", '$b' using 't':(column('sway')*180/pi) with lines lw 1.5 dt 2 lc rgb '#d95f02' title '$lb'"
  gp "set output '$out/${pre}sway.png'; set title '$title: rope angle from the vertical';
      set xlabel 't [s]'; set ylabel 'sway [deg]';
      plot '$a' using 't':(column('sway')*180/pi) with lines lw 1.5 lc rgb '#1b9e77' title '${la:-sway}'$pb"
  # friction torques and force (the run with friction)
  cmd="set output '$out/${pre}friction.png'; set multiplot layout 2,2 title '$title: friction torques and force';
       set xlabel 't [s]'; set key off;"
  local fn=("tf2" "tf3" "tf4" "ff5")
  for k in 0 1 2 3; do
    cmd="$cmd set title '${fn[$k]}, ${names[$k]}'; set ylabel '${fn[$k]} [${units[$k]}]';
         plot '$a' using 't':'${fn[$k]}' with lines lw 1 lc rgb '#7570b3';"
  done
  SIZE=1200,850 gp "$cmd unset multiplot"
  # vertical support forces: the tipping margin
  cmd="set output '$out/${pre}supports.png'; set title '$title: vertical support forces (< 0: would lift off)';
       set xlabel 't [s]'; set ylabel 'force [N]'; set key outside right;
       plot 0 with lines lc rgb 'black' lw 2 notitle"
  local sn=("wheel 1 (front +y)" "wheel 2 (front -y)" "wheel 3 (rear +y)" "wheel 4 (rear -y)" "outrigger 5 (+y)" "outrigger 6 (-y)")
  for i in 1 2 3 4 5 6; do cmd="$cmd, '$a' using 't':'fs${i}z' with lines lw 1.5 title '${sn[$((i - 1))]}'"; done
  gp "$cmd"
}

# ---- a column index by name in a CSV header --------------------------------
col() { head -n1 "$1" | tr ',' '\n' | grep -nx "$2" | cut -d: -f1; }

# ---- sweeps: every metric against the swept parameters ---------------------
# the unit of a metric or parameter from cranesim's own lists ("" if none)
unit_of() {
  [ -x "$exe" ] || return 0
  { "$exe" metrics --markdown; "$exe" params --markdown; } 2>/dev/null |
    awk -F'|' -v n="\`$1\`" '{ gsub(/^ +| +$/, "", $2); gsub(/^ +| +$/, "", $3) } $2 == n { print $3; exit }'
}
# a label with its unit, angles in degrees: "max_sway [deg]"
label_of() {
  local u; u=$(unit_of "$1")
  case $u in rad) echo "$1 [deg]";; ""|-) echo "$1";; *) echo "$1 [$u]";; esac
}
scale_of() { [ "$(unit_of "$1")" = rad ] && echo "180/pi" || echo 1; }

# Grids of 1-3 parameters: small multiples, one panel per value of the
# third, the metric over the first, one line per value of the second,
# friction on solid and off dashed in the same colour, every panel on one
# y scale.  Filled points: valid cases; hollow circles: beyond the model;
# hollow squares: the case lifts off.  Other designs (more parameters,
# lhs, random, zip): a main-effects scatter, the metric against each
# parameter, points only, one y scale.
sweep_figures() {
  local sum="$dir/summary.csv" name=$1
  local status; status=$(col "$sum" status)
  local fr; fr=$(col "$sum" friction || true)
  local first=3; [ -n "$fr" ] && first=4
  local axes=(); for ((c = first; c < status; c++)); do axes+=("$(head -n1 "$sum" | cut -d, -f$c)"); done
  [ ${#axes[@]} -ge 1 ] || return 0
  local na=${#axes[@]}
  local metrics=(max_sway residual_sway tdr2_peak tdr3_peak tdr4_peak tdr5_peak fsz_min rope_tension_peak tip_margin ef2 ef5)
  local mode; mode=$(grep -E '^mode *=' "$dir/study.ini" | head -n1 | sed -E 's/.*= *([a-z]+).*/\1/' || true)
  [ -n "$mode" ] || mode=grid
  local bm; bm=$(col "$sum" beyond_model || true)
  local lo; lo=$(col "$sum" lifted_off || true)
  local xl=() xs=()
  for a in "${axes[@]}"; do xl+=("$(label_of "$a")"); xs+=("$(scale_of "$a")"); done
  local key="set key at screen 0.995, screen 0.9 right top box opaque title 'points: filled valid, o beyond the model, [] lifts off';"
  for m in "${metrics[@]}"; do
    local mc; mc=$(col "$sum" "$m") || continue
    local ylab; ylab=$(label_of "$m"); local ys; ys=$(scale_of "$m")
    # rows: variant, values of the axes, the metric, the point type
    awk -F, -v st="$status" -v fr="${fr:-0}" -v a="$first" -v na="$na" -v mc="$mc" -v bm="${bm:-0}" -v lo="${lo:-0}" \
      'NR > 1 && $st == "ok" && $(mc) != "" {
         pt = (bm && $(bm) == 1) ? 6 : (lo && $(lo) == 1) ? 4 : 7
         printf "%s", (fr ? $(fr) : "all")
         for (k = 0; k < 3; k++) printf ",%s", (k < na ? $(a + k) : 0)
         print "," $(mc) "," pt }' "$sum" > "$tmp/$m.rows"
    [ -s "$tmp/$m.rows" ] || continue
    local yr; yr=$(awk -F, -v s="$ys" 'BEGIN { f = (s == 1) ? 1 : 180 / 3.141592653589793 }
        { v = $5 * f; if (NR == 1 || v < a) a = v; if (NR == 1 || v > b) b = v }
        END { d = (b - a) * 0.05; if (d == 0) d = (a == 0 ? 1 : 0.05 * (a < 0 ? -a : a)); printf "[%g:%g]", a - d, b + d }' "$tmp/$m.rows")
    if [ "$mode" = grid ] && [ "$na" -le 3 ]; then
      local p3=(0); [ "$na" -ge 3 ] && mapfile -t p3 < <(cut -d, -f4 "$tmp/$m.rows" | sort -gu)
      local p2=(0); [ "$na" -ge 2 ] && mapfile -t p2 < <(cut -d, -f3 "$tmp/$m.rows" | sort -gu)
      local np=${#p3[@]} cols=${#p3[@]}; [ "$cols" -eq 4 ] && cols=2; [ "$cols" -gt 3 ] && cols=3
      local rows=$(( (np + cols - 1) / cols ))
      local cmd="set output '$out/sweep_$m.png';
                 set multiplot layout $rows,$cols title '$name: $ylab' font ',13' margins 0.06, 0.70, 0.08, 0.9 spacing 0.07, 0.12;
                 set yrange $yr; set xlabel '${xl[0]}'; set ylabel '$ylab'; set key off;"
      local k3=0
      for v3 in "${p3[@]}"; do
        local plots="" k2=0
        for v2 in "${p2[@]}"; do
          k2=$((k2 + 1))
          for v in on off all; do
            awk -F, -v v="$v" -v v2="$v2" -v v3="$v3" '$1 == v && $3 == v2 && $4 == v3 { print $2 "," $5 "," $6 }' "$tmp/$m.rows" |
              sort -t, -g -k1 > "$tmp/$m.$k3.$k2.$v.dat"
            [ -s "$tmp/$m.$k3.$k2.$v.dat" ] || continue
            local dt=1 t2=""
            [ "$v" = off ] && dt=2
            [ "$na" -ge 2 ] && t2="${axes[1]} = $v2 "
            [ "$v" != all ] && t2="${t2}friction $v"
            local f="'$tmp/$m.$k3.$k2.$v.dat'"
            plots="$plots${plots:+, }$f using (\$1*${xs[0]}):(\$2*$ys) with lines lw 2 dt $dt lc $k2 title '$t2',
                   $f using (\$1*${xs[0]}):(\$2*$ys):3 with points pt variable ps 1.3 lc $k2 notitle"
          done
        done
        local t3=""; [ "$na" -ge 3 ] && t3="${xl[2]%% \[*} = $(awk -v x="$v3" -v s="${xs[2]}" 'BEGIN { f = (s == 1) ? 1 : 180 / 3.141592653589793; printf "%g", x * f }')$( u=$(unit_of "${axes[2]}"); case $u in rad) echo " deg";; ""|-) ;; *) echo " $u";; esac )"
        # the last panel carries the key
        k3=$((k3 + 1))
        local kk=""; [ "$k3" -eq "$np" ] && kk="$key"
        [ -n "$plots" ] && cmd="$cmd set title '$t3'; $kk plot $plots;"
      done
      SIZE=$((480 * cols + 480)),$((400 * rows + 80)) gp "set datafile nocolumnheaders; $cmd unset multiplot"
    else
      # main effects: the metric against each parameter, one y scale
      local cols=$na; [ "$cols" -gt 4 ] && cols=4
      local rows=$(( (na + cols - 1) / cols ))
      local cmd="set output '$out/sweep_$m.png';
                 set multiplot layout $rows,$cols title '$name: $ylab (main effects)' margins 0.06, 0.70, 0.08, 0.9 spacing 0.07, 0.12;
                 set yrange $yr; set ylabel '$ylab'; set key off;"
      for ((k = 0; k < na; k++)); do
        local ac=$((first + k)) plots=""
        for v in on off all; do
          awk -F, -v st="$status" -v fr="${fr:-0}" -v v="$v" -v ac="$ac" -v mc="$mc" -v bm="${bm:-0}" -v lo="${lo:-0}" \
            'NR > 1 && $st == "ok" && $(mc) != "" && ((fr == 0 && v == "all") || (fr && $fr == v)) {
               print $(ac) "," $(mc) "," ((bm && $(bm) == 1) ? 6 : (lo && $(lo) == 1) ? 4 : 7) }' "$sum" > "$tmp/$m.$k.$v.dat"
          [ -s "$tmp/$m.$k.$v.dat" ] || continue
          local lc=1; [ "$v" = off ] && lc=2
          local t="friction $v"; [ "$v" = all ] && t="$m"
          plots="$plots${plots:+, }'$tmp/$m.$k.$v.dat' using (\$1*${xs[$k]}):(\$2*$ys):3 with points pt variable lc $lc title '$t'"
        done
        local kk=""; [ "$k" -eq $((na - 1)) ] && kk="$key"
        [ -n "$plots" ] && cmd="$cmd set xlabel '${xl[$k]}'; $kk plot $plots;"
      done
      SIZE=$((480 * cols + 480)),$((400 * rows + 80)) gp "set datafile nocolumnheaders; $cmd unset multiplot"
    fi
  done
}

# ---- sobol: first-order beside total index per headline metric -------------
# sobol.csv: metric,parameter,S1,S1_lo,S1_hi,ST,ST_lo,ST_hi,samples,of
HEADLINE=(max_sway residual_sway settling_time tdr2_peak tdr3_peak tdr4_peak tdr5_peak rope_tension_peak fsz_min tip_margin)
sobol_figures() {
  local name=$1
  for m in "${HEADLINE[@]}"; do
    awk -F, -v m="$m" 'NR > 1 && $1 == m { print $2 "," $3 "," $4 "," $5 "," $6 "," $7 "," $8; n = $9; of = $10 }
                       END { if (n != "") print n "," of > "/dev/stderr" }' "$dir/sobol.csv" > "$tmp/sobol_$m.dat" 2> "$tmp/sobol_$m.n"
    [ -s "$tmp/sobol_$m.dat" ] || continue
    local used; used=$(cut -d, -f1 "$tmp/sobol_$m.n"); local of; of=$(cut -d, -f2 "$tmp/sobol_$m.n")
    gp "set datafile nocolumnheaders; set output '$out/sobol_$m.png';
        set title '$name: Sobol indices of $m (95 % bootstrap intervals; $used of $of samples)';
        set style data histogram; set style histogram errorbars gap 2 lw 1.5; set style fill solid 0.7 border -1;
        set yrange [-0.05:1.05]; set ylabel 'index'; set xtics rotate by -20; set key top right;
        plot '$tmp/sobol_$m.dat' using 2:3:4:xtic(1) lc rgb '#1b9e77' title 'first order S1',
             '' using 5:6:7 lc rgb '#d95f02' title 'total ST'"
  done
}

# ---- morris: mu* against sigma per headline metric ----------------------------
# morris.csv: metric,unit,parameter,mu,mu_star,sigma,se_mu_star,effects
morris_figures() {
  local name=$1
  for m in "${HEADLINE[@]}"; do
    awk -F, -v m="$m" 'NR > 1 && $1 == m && $5 != "" && $6 != "" {
        f = ($2 == "rad") ? 180 / 3.141592653589793 : 1; print $3 "," $5 * f "," $6 * f }' "$dir/morris.csv" > "$tmp/morris_$m.dat"
    [ -s "$tmp/morris_$m.dat" ] || continue
    local lab; lab=$(label_of "$m")
    gp "set datafile nocolumnheaders; set output '$out/morris_$m.png';
        set title '$name: Morris screening of $lab'; set xlabel 'mu* (mean |elementary effect|)'; set ylabel 'sigma';
        set xrange [0:*]; set yrange [0:*]; set offsets graph 0, graph 0.25, graph 0.1, 0; unset key;
        plot '$tmp/morris_$m.dat' using 2:3 with points pt 7 ps 1.5 lc rgb '#1b9e77',
             '' using 2:3:1 with labels offset 1, 0.7 left font ',9'"
  done
}

# ---- the friction rig -------------------------------------------------------
friction_figures() {
  gp "set output '$out/rig_presliding.png'; set title 'LuGre presliding: friction force against displacement';
      set xlabel 'x [m]'; set ylabel 'F [N]'; unset key; set format x '%.0e';
      plot '$dir/presliding.csv' using 'x':'F' with lines lw 1.5 lc rgb '#1b9e77'"
  # the last of the three periods of each frequency: the loop after its transient
  awk -F, 'NR > 1 && $2 >= 2 * 2 * 3.14159265 / $1 { if ($1 != w) { if (w != "") print "\n"; w = $1 } print $1 "," $5 "," $6 }' "$dir/lag.csv" > "$tmp/lag.dat"
  gp "set datafile nocolumnheaders; set output '$out/rig_lag.png'; set title 'LuGre frictional lag: v = 1e-3 (cos wt + 1.5) m/s';
      set xlabel 'v [m/s]'; set ylabel 'F [N]'; set key top right;
      plot for [i=0:2] '$tmp/lag.dat' index i using 2:3 with lines lw 1.5 title sprintf('w = %s rad/s', word('1 10 25', i + 1))"
  SIZE=1000,900 gp "set output '$out/rig_stickslip.png'; set multiplot layout 3,1 title 'LuGre stick-slip: mass pulled through a spring';
      set xlabel 't [s]'; unset key;
      set ylabel 'x [m]'; plot '$dir/stickslip.csv' using 't':'x' with lines lw 1.5;
      set ylabel 'v [m/s]'; plot '$dir/stickslip.csv' using 't':'v' with lines lw 1.5;
      set ylabel 'F [N]'; plot '$dir/stickslip.csv' using 't':'F' with lines lw 1.5 title 'friction', '$dir/stickslip.csv' using 't':'u' with lines lw 1 title 'spring';
      unset multiplot"
  gp "set output '$out/rig_breakaway.png'; set title 'LuGre break-away force against the rate of the applied force';
      set logscale x; set xlabel 'force rate [N/s]'; set ylabel 'break-away force [N]'; unset key;
      plot '$dir/breakaway.csv' using 'rate':'F_breakaway' with linespoints lw 2 pt 7"
  awk -F, 'NR > 1 && $1 > 0 { print $1 "," $2 "," $3 }' "$dir/steady.csv" > "$tmp/steady.dat"
  gp "set datafile nocolumnheaders; set output '$out/rig_steady.png'; set title 'LuGre steady state against the Stribeck curve';
      set logscale x; set xlabel 'v [m/s]'; set ylabel 'F [N]';
      plot '$tmp/steady.dat' using 1:3 with lines lw 2 title 'g(v) + sigma2 v', '$tmp/steady.dat' using 1:2 with points pt 6 title 'simulated'"
}

# ---- tune and fit: convergence, before/after, measured against fitted -------
optim_figures() {
  local name=$1 h="$dir/history.csv"
  local oc; oc=$(col "$h" objective); local sc; sc=$(col "$h" status)
  # the objective of every evaluation and the best so far (feasible ones)
  awk -F, -v oc="$oc" -v sc="$sc" 'NR > 1 { n++; f = $(oc); ok = ($(sc) == "ok");
      if (ok && (best == "" || f < best)) best = f;
      print n "," (ok ? f : "") "," (best == "" ? "" : best) }' "$h" > "$tmp/conv.dat"
  gp "set datafile nocolumnheaders; set output '$out/convergence.png'; set title '$name: convergence';
      set logscale y; set xlabel 'evaluation (all starts, in start order)'; set ylabel 'objective';
      plot '$tmp/conv.dat' using 1:2 with points pt 7 ps 0.5 lc rgb '#999999' title 'evaluation',
           '$tmp/conv.dat' using 1:3 with lines lw 2 lc rgb '#d95f02' title 'best feasible so far'"
  # driving functions and sway at the start and at the optimum
  if [ -s "$dir/start_timeseries.csv" ] && [ -s "$dir/best_timeseries.csv" ]; then
    local a="$dir/start_timeseries.csv" b="$dir/best_timeseries.csv"
    SIZE=1200,900 gp "set output '$out/before_after.png'; set multiplot layout 2,2 title '$name: start against optimum';
        set xlabel 't [s]'; set key bottom right;
        set title 'slew reference'; set ylabel 'psi2_ref [deg]';
        plot '$a' using 't':(column('psi2_ref')*180/pi) with lines lw 1.5 dt 2 title 'start', '$b' using 't':(column('psi2_ref')*180/pi) with lines lw 2 title 'optimum';
        set title 'telescope reference'; set ylabel 'z5_ref [m]';
        plot '$a' using 't':'z5_ref' with lines lw 1.5 dt 2 title 'start', '$b' using 't':'z5_ref' with lines lw 2 title 'optimum';
        set title 'rope angle'; set ylabel 'sway [deg]'; set key top right;
        plot '$a' using 't':(column('sway')*180/pi) with lines lw 1.5 dt 2 title 'start', '$b' using 't':(column('sway')*180/pi) with lines lw 2 title 'optimum';
        set title 'slew drive torque'; set ylabel 'tdr2 [N m]';
        plot '$a' using 't':'tdr2' with lines lw 1.5 dt 2 title 'start', '$b' using 't':'tdr2' with lines lw 2 title 'optimum';
        unset multiplot"
  fi
  # a fit: each record's channels measured against fitted, with the
  # residuals (residuals.csv: record,role,channel,t,data,fit,residual,...)
  if [ -s "$dir/residuals.csv" ]; then
    awk -F, 'NR > 1 && !seen[$1 "," $3]++ { print $1 "," $2 "," $3 }' "$dir/residuals.csv" > "$tmp/pairs.dat"
    while IFS=, read -r rec role ch; do
      local f="$tmp/res_${rec}_$ch.csv" png="fit_${rec}_$ch.png" x=t
      [ "$rec" = data ] && png="fit_$ch.png"
      awk -F, -v r="$rec" -v c="$ch" 'NR == 1 { print "t,data,fit,residual" } NR > 1 && $1 == r && $3 == c { print $4 "," $5 "," $6 "," $7 }' \
          "$dir/residuals.csv" > "$f"
      # a steady record's rows are speeds
      grep -q "^| $rec | [a-z]* | steady |" "$dir/fit.md" 2>/dev/null && x=v
      SIZE=1000,800 gp "set output '$out/$png'; set multiplot layout 2,1 title '$name: record $rec ($role), $ch measured and fitted';
          set xlabel '$x'; $( [ "$x" = v ] && echo "set logscale x;" )
          set ylabel '$ch'; plot '$f' using 't':'data' with points pt 7 ps 0.4 title 'measured',
                                 '$f' using 't':'fit' with lines lw 2 title 'fitted';
          set ylabel 'residual'; unset key; plot '$f' using 't':'residual' with points pt 7 ps 0.4;
          unset multiplot"
    done < "$tmp/pairs.dat"
    # estimates with one-standard-error bars, relative to the estimate
    awk -F, 'NR > 1 { n++; rel = ($5 == "" ? -1 : $5); print n "," $1 "," (rel < 0 ? 0 : rel) "," ($6 == "yes" ? 1 : 0) }' "$dir/fit.csv" > "$tmp/est.dat"
    gp "set datafile nocolumnheaders; set output '$out/fit_estimates.png'; set title '$name: estimates +- one standard error (relative)';
        set ylabel 'estimate / fitted value'; set xrange [0.5:*]; set offsets 0, 0.5, 0, 0; set yrange [0:2];
        set xtics rotate by -30; unset key;
        plot '$tmp/est.dat' using 1:(1):3:xtic(2) with yerrorbars pt 7 ps 1.5 lc rgb '#1b9e77',
             '$tmp/est.dat' using 1:(\$4 > 0.5 ? 1/0 : 1.8):('not determined') with labels tc rgb '#d95f02'"
  fi
}

# ---- dispatch ----------------------------------------------------------------
if [ -f "$dir/timeseries.csv" ]; then
  timeseries_figures "" "$dir/timeseries.csv" "" "$(basename "$dir")"
elif [ -f "$dir/steady.csv" ]; then
  friction_figures
elif [ -f "$dir/history.csv" ]; then
  optim_figures "$(basename "$dir")"
elif [ -f "$dir/summary.csv" ]; then
  name=$(basename "$dir")
  frc=$(col "$dir/summary.csv" friction || true)
  points=$(awk -F, 'NR > 1 { print $2 }' "$dir/summary.csv" | sort -u | wc -l)
  # time series of up to six points: the paper's figures, with and without friction
  if ls "$dir"/cases/*_timeseries.csv >/dev/null 2>&1 && [ "$points" -le 6 ]; then
    for p in $(awk -F, 'NR > 1 { print $2 }' "$dir/summary.csv" | sort -un); do
      pre=""; [ "$points" -gt 1 ] && pre="p${p}_"
      if [ -n "$frc" ]; then
        a=$(printf '%s/cases/%06d_timeseries.csv' "$dir" $((2 * p))); b=$(printf '%s/cases/%06d_timeseries.csv' "$dir" $((2 * p + 1)))
        [ -s "$a" ] && [ -s "$b" ] && timeseries_figures "$pre" "$a" "$b" "$name${pre:+ point $p}"
      else
        a=$(printf '%s/cases/%06d_timeseries.csv' "$dir" "$p")
        [ -s "$a" ] && timeseries_figures "$pre" "$a" "" "$name${pre:+ point $p}"
      fi
    done
  fi
  sweep_figures "$name"
  [ -f "$dir/sobol.csv" ] && sobol_figures "$name"
  [ -f "$dir/morris.csv" ] && morris_figures "$name"
else
  echo "plot.sh: $dir is not a cranesim results folder" >&2; exit 2
fi
echo "plot.sh: $made figures in $out"
if [ -x "$exe" ]; then "$exe" report "$dir"; fi
