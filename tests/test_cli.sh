#!/usr/bin/env bash
# test_cli.sh - the command line as a user meets it: exit codes, messages
# naming file, line and key, the files simulate and friction write.
set -u
exe=${1:-./cranesim}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0
ok()   { pass=$((pass + 1)); }
bad()  { fail=$((fail + 1)); echo "FAIL test_cli: $*" >&2; }
# expect CODE PATTERN -- command...: exit code and a pattern in stderr+stdout
expect() {
  local code=$1 pat=$2; shift 3
  local out; out=$("$@" 2>&1); local rc=$?
  if [ "$rc" -ne "$code" ]; then bad "'$*' exited $rc, expected $code: $out"; return; fi
  if ! grep -qE -- "$pat" <<<"$out"; then bad "'$*': no /$pat/ in: $out"; return; fi
  ok
}

expect 0 "cranesim [0-9]" -- "$exe" --version
expect 2 "unknown command 'simulat'" -- "$exe" simulat
expect 2 "usage" -- "$exe"
expect 2 "--set: rope.lenght: unknown parameter \(did you mean 'rope.length'\?\)" -- "$exe" simulate --set rope.lenght=3
expect 2 "--set: load.mass: value -1 kg is out of bounds" -- "$exe" simulate --set load.mass=-1
expect 2 "--set: friction: 'maybe' is not one of off\|on" -- "$exe" simulate --set friction=maybe
expect 2 "--set: sim.dt: expected NAME=VALUE" -- "$exe" simulate --set sim.dt
expect 2 "--set: sim.duration: 'soon' is not a number" -- "$exe" simulate --set sim.duration=soon
expect 2 "needs a value" -- "$exe" simulate --set
expect 2 "unknown option '--sett'" -- "$exe" simulate --sett a=1
expect 2 "tests/data/bad_unknown.ini:5: rope.lenght: unknown parameter" -- "$exe" simulate tests/data/bad_unknown.ini
# input shapers: a ZV shaper on the slew lowers the default run's residual
# sway; a bad kind is refused with its key (and file and line in a file)
expect 2 "--set: drive2.shaper.kind: 'zw' is not one of none\|zv\|zvd\|ei" -- "$exe" simulate --set drive2.shaper.kind=zw
printf '[drive2]\nshaper.kind = zv\nshaper.frequency = -1\n' > "$tmp/bad_shaper.ini"
expect 2 "bad_shaper.ini:3: drive2.shaper.frequency: value -1 Hz is out of bounds" -- "$exe" simulate "$tmp/bad_shaper.ini"
if "$exe" simulate --out "$tmp/sh_none" > /dev/null 2>&1 &&
   "$exe" simulate --set drive2.shaper.kind=zv --out "$tmp/sh_zv" > /dev/null 2>&1; then
  r0=$(awk -F, '$1 == "residual_sway" {print $2}' "$tmp/sh_none/metrics.csv")
  r1=$(awk -F, '$1 == "residual_sway" {print $2}' "$tmp/sh_zv/metrics.csv")
  awk -v a="$r1" -v b="$r0" 'BEGIN {exit !(a > 0 && a < 0.7 * b)}' && ok \
    || bad "drive2.shaper.kind=zv: residual_sway $r1 not below 0.7 x the unshaped $r0"
else
  bad "simulate with drive2.shaper.kind=zv failed"
fi
expect 2 "tests/data/bad_syntax.ini:3: malformed line" -- "$exe" simulate tests/data/bad_syntax.ini
expect 2 "tests/data/bad_bounds.ini:3: load.mass: value -3" -- "$exe" simulate tests/data/bad_bounds.ini
expect 2 "tests/data/bad_duplicate.ini:4: rope.length: set twice" -- "$exe" simulate tests/data/bad_duplicate.ini
expect 2 "tests/data/missing.ini: cannot open the file" -- "$exe" simulate tests/data/missing.ini
expect 2 "sim.output_dt: sim.output_dt = 0.015 s is not a whole multiple" -- "$exe" simulate --set sim.integrator=rk4 --set sim.dt=1e-2 --set sim.output_dt=0.015

# a short run writes both files, with the named columns and no NaN
expect 0 "ok, 0.05 s simulated" -- "$exe" simulate tests/data/good.ini --set sim.duration=0.05 --out "$tmp/run"
if [ -f "$tmp/run/timeseries.csv" ] && [ -f "$tmp/run/metrics.csv" ]; then ok; else bad "simulate did not write its files"; fi
head -n1 "$tmp/run/timeseries.csv" | grep -q "^t,x1,y1,z1,psi1,theta1,phi1,psi2,psi3,psi4,z5,xl,yl,zl,sway,tdr2,tdr3,tdr4,tdr5,tf2,tf3,tf4,ff5,rope_tension,fs1z,fs2z,fs3z,fs4z,fs5z,fs6z,energy" && ok || bad "timeseries header"
[ "$(wc -l < "$tmp/run/timeseries.csv")" -eq 7 ] && ok || bad "timeseries rows: $(wc -l < "$tmp/run/timeseries.csv")"
grep -qiE "nan|inf" "$tmp/run/timeseries.csv" "$tmp/run/metrics.csv" && bad "NaN or Inf in output" || ok
grep -q "^status,ok" "$tmp/run/metrics.csv" && grep -q "^max_sway," "$tmp/run/metrics.csv" && grep -q "^fsz_min," "$tmp/run/metrics.csv" && ok || bad "metrics.csv content"
ls "$tmp/run" | grep -q "\.tmp$" && bad "temporary files left" || ok

# a step too large: exit 1, reason in metrics.csv, valid rows kept
expect 1 "FAILED" -- "$exe" simulate --set sim.integrator=rk4 --set sim.dt=1e-4 --set sim.duration=0.5 --out "$tmp/fail"
grep -q "^status,failed" "$tmp/fail/metrics.csv" && grep -q "^reason,.*sim.dt" "$tmp/fail/metrics.csv" && ok || bad "failure not recorded"
grep -qiE "nan|inf" "$tmp/fail/timeseries.csv" && bad "NaN in a failed run's series" || ok

# params lists the registry
n=$("$exe" params | wc -l)
[ "$n" -gt 200 ] && ok || bad "params printed $n lines"
"$exe" params | grep -qE "^lugre.sigma0 +1/m +100000 " && ok || bad "params: lugre.sigma0"
"$exe" params --markdown | head -n1 | grep -q "^| name | unit | default | bounds | description |" && ok || bad "params --markdown"
"$exe" params --set load.mass=1500 | grep -qE "^load.mass +kg +1500 " && ok || bad "params shows set values"

# params --ini writes a model file that reads back to the same values, and
# the shipped template is that file
# (every parameter of the finest level once: a changed value of each kind
# of friction face, the telescope's pads among them, comes back)
rt="--set rope.length=4.25 --set lugre.j5.mu_k=0.11 --set lugre.j2B.sigma0=2e5 --set lugre.j4.mu_s=0.17"
"$exe" params --ini $rt > "$tmp/full.ini"
"$exe" params "$tmp/full.ini" > "$tmp/p1.txt" && "$exe" params $rt > "$tmp/p2.txt" \
  && cmp -s "$tmp/p1.txt" "$tmp/p2.txt" && ok || bad "params --ini does not round-trip: $(diff "$tmp/p1.txt" "$tmp/p2.txt" | head -n 4)"
"$exe" params --ini | cmp -s - studies/models/default_crane.ini && ok \
  || bad "studies/models/default_crane.ini is out of date: regenerate with cranesim params --ini"

# the generated docs (parameters, metrics, columns) are the program's
./scripts/update_docs.sh "$exe" --check && ok || bad "docs/reference.md or default_crane.ini out of date: scripts/update_docs.sh"
"$exe" metrics | head -n1 | grep -q "^max_sway " && [ "$("$exe" metrics | wc -l)" -eq "$(($(wc -l < "$tmp/run/metrics.csv") - 2))" ] && ok || bad "metrics list against metrics.csv"
[ "$("$exe" columns | wc -l)" -eq "$(head -n1 "$tmp/run/timeseries.csv" | tr ',' '\n' | wc -l)" ] && ok || bad "columns list against the time-series header"

# friction rig writes its CSV files
# (the summary, whose last line is the chirp's, says what the files hold)
expect 0 "chirp: .* swept from 0\.2 to 5 Hz in 20 s, a from 2 to 100 v_s" -- "$exe" friction --out "$tmp/fr"
for f in steady presliding lag stickslip breakaway; do
  [ -s "$tmp/fr/$f.csv" ] && ok || bad "friction: $f.csv missing"
done
# the chirp record is 20 s at 1 kHz: 20001 samples from t = 0 to t = 20 s
awk -F, 'NR == 1 { next } NR == 2 { first = $1 } { n++; last = $1 } END { exit !(n == 20001 && first == 0 && last == 20) }' \
  "$tmp/fr/chirp.csv" && ok ||
  bad "friction: chirp.csv is not 20 s at 1 kHz: $(($(wc -l < "$tmp/fr/chirp.csv") - 1)) samples, the last $(tail -n 1 "$tmp/fr/chirp.csv")"
# a rising Stribeck curve (F_s < F_c) is a curve: accepted (a fit's search may cross it)
expect 0 "F_s 0.5 N" -- "$exe" friction --set rig.fs=0.5 --out "$tmp/rising"
awk -F, 'NR > 1 && $1 > 0 { if (n++ && $2 <= last) bad = 1; last = $2 } END { exit bad || n < 10 }' "$tmp/rising/steady.csv" &&
  ok || bad "the steady friction of a rising Stribeck curve (F_s 0.5 < F_c 1) does not rise with the speed" 

# driving functions from a table and a trapezoid sequence (model file)
expect 0 "ok, 2 s simulated" -- "$exe" simulate tests/data/table_model.ini --out "$tmp/tab"
awk -F, 'NR > 1 && $1 == "2" { d = $NF; } END { exit !(d != "") }' "$tmp/tab/timeseries.csv" && ok || bad "table run rows"
expect 2 "bad_table_unit.ini:2: drive2.table: table unit 'm' does not fit a revolute drive" -- "$exe" simulate tests/data/bad_table_unit.ini
expect 2 "bad_table_missing.ini:2: drive2.table: cannot open the drive table" -- "$exe" simulate tests/data/bad_table_missing.ini
expect 2 "drive2.table: a table is read from a file" -- "$exe" simulate --set drive2.table=x.csv

# studies: check, run, the results folder, interruption and resume
expect 0 "12 cases" -- "$exe" check tests/data/studies/grid.ini
expect 2 "bad_zip.ini:6: rope.length: mode = zip needs lists of equal length" -- "$exe" check tests/data/studies/bad_zip.ini
expect 2 "usage" -- "$exe" run
expect 2 "--threads: 'x' is not a thread count" -- "$exe" run tests/data/studies/grid.ini --threads x
expect 0 "12 of 12 cases done \(0 failed" -- "$exe" run tests/data/studies/grid.ini --out "$tmp/grid" --threads 2
for f in study.ini manifest.ini summary.csv; do [ -s "$tmp/grid/$f" ] && ok || bad "run: $f missing"; done
[ "$(wc -l < "$tmp/grid/summary.csv")" -eq 13 ] && ok || bad "summary rows"
expect 2 "exists: --resume continues it" -- "$exe" run tests/data/studies/grid.ini --out "$tmp/grid"
# a report that cannot be written (report.md.tmp leads nowhere) is said, exit 3, the tables kept
ln -s /nonexistent/cs_test/x "$tmp/grid/report.md.tmp"
expect 3 "report.md: cannot write it" -- "$exe" run tests/data/studies/grid.ini --out "$tmp/grid" --resume
rm -f "$tmp/grid/report.md.tmp"
# the tables announced are those written: a sampled sweep of 2 points has no sensitivity.csv (3 at least)
sed 's/^samples = 10/samples = 2/' tests/data/studies/lhs.ini > "$tmp/lhs2.ini"
expect 1 "tables: .*/summary.csv, compare.csv, compare.md, stats.csv, stats.md, report.md$" -- "$exe" run "$tmp/lhs2.ini" --out "$tmp/lhs2"
[ -s "$tmp/lhs2/stats.csv" ] && [ ! -e "$tmp/lhs2/sensitivity.csv" ] && ok || bad "lhs of 2 points: stats.csv without sensitivity.csv"
expect 1 "3 cases failed" -- "$exe" run tests/data/studies/batch.ini --out "$tmp/batch"
expect 0 "8 of 8 cases done" -- "$exe" run tests/data/studies/interrupt.ini --out "$tmp/ref"
"$exe" run tests/data/studies/interrupt.ini --out "$tmp/int" --threads 1 > "$tmp/int.log" 2>&1 &
pid=$!
for _ in $(seq 1 100); do  # wait until at least one case is stored
  [ -n "$(ls "$tmp/int/cases" 2>/dev/null | grep -v tmp)" ] && break; sleep 0.1
done
kill -INT "$pid"; wait "$pid"; rc=$?
[ "$rc" -eq 130 ] && ok || bad "interrupted run exited $rc: $(cat "$tmp/int.log")"
grep -q "state = interrupted" "$tmp/int/manifest.ini" && ok || bad "manifest after interruption"
n=$(ls "$tmp/int/cases" | grep -c '^[0-9]*\.csv$')
[ "$n" -ge 1 ] && [ "$n" -lt 8 ] && ok || bad "$n cases stored after the interruption"
ls "$tmp/int/cases" | grep -q "tmp$" && bad "a half-written case file was left" || ok
expect 0 "8 of 8 cases done \(0 failed, $n from an earlier run\)" -- "$exe" run tests/data/studies/interrupt.ini --out "$tmp/int" --resume
cmp -s "$tmp/ref/summary.csv" "$tmp/int/summary.csv" && ok || bad "resumed summary differs from the uninterrupted one"
# scripts/compare_runs.sh: identical runs differ by 0 in every metric; a
# changed value shows up as the largest difference of its metric and case
out=$(./scripts/compare_runs.sh "$tmp/ref" "$tmp/int")
echo "$out" | awk 'NR > 1 && $2 != "0%" { bad = 1 } END { exit bad || NR < 10 }' && ok || bad "compare_runs on identical runs: $out"
mkdir -p "$tmp/cmp" && awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "max_sway") c = i } NR == 3 { $c = $c * 1.1 } { print }' "$tmp/ref/summary.csv" > "$tmp/cmp/summary.csv"
./scripts/compare_runs.sh "$tmp/ref" "$tmp/cmp" | grep -qE '^max_sway +9\.09?[0-9]*% +1$' && ok || bad "compare_runs misses a 10 % change: $(./scripts/compare_runs.sh "$tmp/ref" "$tmp/cmp" | head -3)"
grep -q "state = complete" "$tmp/int/manifest.ini" && ok || bad "manifest after resume"

# optimisation: the shipped steady-state rig fit through the command line
expect 0 "study fit_rig_steady \(fit\): 6 variables, LN_BOBYQA" -- "$exe" check studies/fit_rig_steady.ini
expect 0 "rig.sigma0 .*not determined by the data" -- "$exe" run studies/fit_rig_steady.ini --out "$tmp/fit"
for f in history.csv best.csv optimum.ini fit.csv fit.md residuals.csv manifest.ini report.md; do
  [ -s "$tmp/fit/$f" ] && ok || bad "fit: $f missing"
done
grep -q "^rig.fs,N,1.49" "$tmp/fit/fit.csv" && grep -q "^rig.sigma0,.*,no," "$tmp/fit/fit.csv" && ok || bad "fit.csv content"
# a fit may rewrite its own folder (the same study), never another's
cp "$tmp/fit/manifest.ini" "$tmp/fit_manifest.before"
expect 0 "rig.sigma0 .*not determined by the data" -- "$exe" run studies/fit_rig_steady.ini --out "$tmp/fit"
# one verdict per fit (the steady table: closed form, milliseconds)
sed -e "s#^file = .*#file = $PWD/studies/data/rig_steady.csv#" tests/data/optim/verdict.ini > "$tmp/v_rise.ini"
expect 0 "^  converged: the Gauss-Newton step left" -- "$exe" run "$tmp/v_rise.ini" --out "$tmp/v_rise"
grep -q "^verdict = converged" "$tmp/v_rise/manifest.ini" && ok || bad "manifest.ini of a converged fit has no verdict = converged"
awk -F, 'NR == 1 { ok = $NF == "verdict" } NR > 1 && $NF != "converged" { ok = 0 } END { exit !ok }' "$tmp/v_rise/fit.csv" &&
  ok || bad "fit.csv has no verdict column saying converged"
# (its start has F_s 0.6 below F_c 0.8: a rising curve, no refusal; it ends at F_s 1.5)
awk -F, '$1 == "rig.fs" { exit !($3 > 1.49 && $3 < 1.51) }' "$tmp/v_rise/fit.csv" && ok || bad "the fit from F_s < F_c did not reach F_s = 1.5"
# a noise 100 times too small: a stationary point the data do not support
sed -e 's/^noise = 0.01/noise = 1e-4/' "$tmp/v_rise.ini" > "$tmp/v_s2.ini"
expect 0 "NOT converged to a point the data support: .* s\^2 = [0-9.]+e\+03" -- "$exe" run "$tmp/v_s2.ini" --out "$tmp/v_s2"
grep -q "^verdict = not_converged" "$tmp/v_s2/manifest.ini" && ok || bad "manifest.ini: no verdict = not_converged"
# a tolerance the study pins too coarse for finite differences is said before the search, with the one it needs
sed -e "s#^file = data/#file = $PWD/studies/data/#" -e 's/^channels = F/channels = F\nrig.rtol = 1e-2/' \
  -e 's/^maxeval = 400/maxeval = 14/' -e 's/^starts = 2/starts = 1/' studies/fit_rig.ini > "$tmp/tol.ini"
expect 0 "note: rig.rtol = 0.01, set by the study, is too coarse for a least-squares fit: .* the fit needs rig.rtol <= 0.0001" -- \
  "$exe" run "$tmp/tol.ini" --out "$tmp/tol"
# data finer than the rig's default tolerance: the fit takes the one their noise asks for (1e-5 of the finest
# channel's noise over its range), or says that a pinned one is coarse
sed -e "s#^file = data/#file = $PWD/studies/data/#" -e 's/^channels = F/channels = F\nnoise = 1e-7/' \
  -e 's/^maxeval = 400/maxeval = 14/' -e 's/^starts = 2/starts = 1/' studies/fit_rig.ini > "$tmp/tol_noise.ini"
expect 0 "note: rig.rtol 1e-10 -> 1e-13: the finest channel's noise over its range asks for" -- \
  "$exe" run "$tmp/tol_noise.ini" --out "$tmp/tol_noise"
sed -e 's/^noise = 1e-7/noise = 1e-7\nrig.rtol = 1e-11/' "$tmp/tol_noise.ini" > "$tmp/tol_noise_pin.ini"
expect 0 "note: rig.rtol = 1e-11, set by the study, is coarse for these data: .* asks for [0-9.]+e-1[34]" -- \
  "$exe" run "$tmp/tol_noise_pin.ini" --out "$tmp/tol_noise_pin"
# a fit stopped by a signal says so in its verdict, and takes no Jacobian from simulations that stop at once
# (fit_rig_chirp on CVODE's rig, as it was before rk8pd became the default: the fit
# takes 1.4 s on rk8pd, too fast for the signal to land in the search;
# the signal at 1 s: the whole fit takes about 3 s here; on a fast machine it comes during the search, on a slow one before its first evaluation: both say
# interrupted, exit 130, and neither blames a Jacobian; on a loaded one before any evaluation is done:
# "error: interrupted after 0 evaluations")
sed -e "s#^file = data/#file = $PWD/studies/data/#" -e 's/^channels = F/channels = F\nrig.integrator = cvode/' studies/fit_rig_chirp.ini > "$tmp/fit_slow.ini"
out=$(timeout --preserve-status -s INT 1 "$exe" run "$tmp/fit_slow.ini" --out "$tmp/fit_int" 2>&1); rc=$?
[ $rc = 130 ] && grep -qE "NOT converged: interrupted before the fit ended|^  interrupted|error: interrupted after [0-9]+ evaluations" <<<"$out" &&
  ! grep -q "the Jacobian at the end point could not be taken" <<<"$out" && ok ||
  bad "an interrupted fit (exit $rc) did not say so, or blamed a Jacobian: $out"
# starts = auto (a least-squares fit's default): a first start that fits to the noise is enough; one that does
# not draws more until two agree; a number keeps its meaning; NLopt and tunes take a number
grep -q "starts = auto: the first start fits to the noise" "$tmp/v_rise/fit.md" && ok || bad "v_rise: no starts = auto note in fit.md"
grep -qE "^  starts = auto: starts 1 and [2-8] agree \(objectives" "$tmp/v_s2/report.md" "$tmp/v_s2/fit.md" 2>/dev/null ||
  "$exe" run "$tmp/v_s2.ini" --out "$tmp/v_s2b" 2>&1 | grep -qE "^  starts = auto: starts [1-7] and [2-8] agree" && ok ||
  bad "a fit whose first start does not fit the noise did not draw starts until two agreed"
# the evaluations counted are those in history.csv, the first start's polish's too (they were left out: a
# fit said 380 where its history had 1095 rows)
n_man=$(awk -F' = ' '$1 == "evaluations" { print $2 }' "$tmp/v_s2/manifest.ini")
n_hist=$(($(wc -l < "$tmp/v_s2/history.csv") - 1))
[ -n "$n_man" ] && [ "$n_man" = "$n_hist" ] && ok ||
  bad "v_s2: manifest.ini counts $n_man evaluations, history.csv has $n_hist rows"
expect 0 "starts = auto \(until two agree, at most 8\)" -- "$exe" check "$tmp/v_rise.ini"
sed -e 's/^\[variables\]/[optimize]\nstarts = 3\n\n[variables]/' "$tmp/v_rise.ini" > "$tmp/v_three.ini"
expect 0 "\), 3 starts$" -- "$exe" check "$tmp/v_three.ini"
sed -e 's/^\[variables\]/[optimize]\nalgorithm = LN_BOBYQA\nstarts = auto\n\n[variables]/' "$tmp/v_rise.ini" > "$tmp/v_nla.ini"
expect 2 "optimize.starts: starts = auto runs the starts of a least-squares fit one after another: give a number for an NLopt algorithm" -- \
  "$exe" check "$tmp/v_nla.ini"
# every evaluation fails (RK4 far too coarse for the bristles): failed, exit 1, no value printed as fitted
sed -e "s#^file = .*#file = $PWD/studies/data/rig_chirp.csv\nrig.integrator = rk4\nrig.dt = 0.002#" -e '/^noise/d' \
  tests/data/optim/verdict.ini > "$tmp/v_fail.ini"
expect 1 "failed: every evaluation failed; the most frequent reason \([0-9]+ of [0-9]+\): rig.dt: record data: the rig diverged" -- \
  "$exe" run "$tmp/v_fail.ini" --out "$tmp/v_fail"
"$exe" run "$tmp/v_fail.ini" --out "$tmp/v_fail2" 2>&1 | grep -qE -- "->" && bad "a fit whose every evaluation failed printed values" || ok
grep -q "^verdict = failed" "$tmp/v_fail/manifest.ini" && ok || bad "manifest.ini: no verdict = failed"
# noise and names that would make results that are not results
awk -F, '/^[#a-z]/ { print; next } { print $1 "," $2 ",1.0" }' studies/data/rig_chirp.csv > "$tmp/const.csv"
printf '[study]\nname = c\nkind = fit\n[data]\ntarget = rig\nfile = %s\n[variables]\nrig.fc = 1, 0.1, 3\n' "$tmp/const.csv" > "$tmp/const.ini"
expect 2 "const.ini:5: data.noise: channel F: its noise cannot be estimated from the data .*give noise =" -- "$exe" check "$tmp/const.ini"
sed -e "s#^file = .*#file = $PWD/studies/data/rig_steady.csv#" -e 's/^noise = 0.01/weights = 0/' tests/data/optim/verdict.ini > "$tmp/w0.ini"
expect 2 "w0.ini:[0-9]+: data.weights: one positive number per channel" -- "$exe" check "$tmp/w0.ini"
sed -e "s#^file = .*#file = $PWD/studies/data/rig_steady.csv#" -e 's/^noise = 0.01/noise = 1e-300/' tests/data/optim/verdict.ini > "$tmp/n300.ini"
expect 2 "n300.ini:[0-9]+: data.noise: channel F: a noise of 1e-300 is outside 1e-100 .. 1e100" -- "$exe" check "$tmp/n300.ini"
sed -e "s#^file = .*#file = $PWD/studies/data/rig_steady.csv#" -e 's/^\[data\]/[data.a,b"c]/' tests/data/optim/verdict.ini > "$tmp/name.ini"
expect 2 "name.ini:[0-9]+: data.a,b\"c: a record's NAME in \[data.NAME\] has letters, digits, _ and - only \(',' is none\)" -- "$exe" check "$tmp/name.ini"
sed -e "s#^file = .*#file = $PWD/studies/data/rig_steady.csv#" -e 's/^\[data\]/[data.data]/' tests/data/optim/verdict.ini > "$tmp/dd.ini"
expect 2 "\[data.data\] could not be told from \[data\]" -- "$exe" check "$tmp/dd.ini"
expect 2 "bad_algorithm.ini:10: optimize.algorithm: unknown algorithm" -- "$exe" check tests/data/optim/bad_algorithm.ini
expect 2 "cannot open the data file" -- "$exe" run tests/data/optim/bad_missing.ini --out "$tmp/nofit"
expect 2 "--resume is for sweeps" -- "$exe" run studies/fit_rig_steady.ini --resume --out "$tmp/fit2"
expect 2 "usage: cranesim synth" -- "$exe" synth
expect 0 "written" -- "$exe" synth "$tmp/run/timeseries.csv" "$tmp/syn.csv" --columns t,angle=psi2 --every 2 --noise angle=0.01 --seed 3
[ "$(sed -n 2p "$tmp/syn.csv")" = "t,angle" ] && [ "$(wc -l < "$tmp/syn.csv")" -eq 5 ] && ok || bad "synth output"

# measured data: what cannot be used is refused with file, line and reason
# (exit 2); what people have (BOM, comments, CRLF, extra columns, missing
# cells) is read, the missing samples counted
d=$tmp/data; mkdir -p "$d"
rigfit() { # rigfit NAME DATAFILE [extra study lines]
  printf '[study]\nname = %s\nkind = fit\n[data]\ntarget = rig\nfile = %s\n%s\n[variables]\nrig.fc = 1, 0.5, 2\n' \
    "$1" "$2" "${3:-}" > "$d/$1.ini"
}
printf 't,v,F\n0,0.001,1\n0.001,0.001,1\n0.001,0.001,1\n' > "$d/still.csv"
rigfit still still.csv
expect 2 "still.csv:4: t: the times t must increase \(0.001 after 0.001\)" -- "$exe" check "$d/still.ini"
printf 't,v,F\n0,0.001,1\n0.001,0.001,1\n0.002,0.001,1\n' > "$d/ok.csv"
rigfit nowin ok.csv "t_start = 5
t_end = 6"
expect 2 "nowin.ini:7: data.t_start: record data: no sample in the window \[5, 6\] s" -- "$exe" check "$d/nowin.ini"
rigfit rev ok.csv "t_start = 0.002
t_end = 0.001"
expect 2 "rev.ini:7: data.t_start: the window is reversed" -- "$exe" check "$d/rev.ini"
rigfit nochan ok.csv "channels = G"
expect 2 "nochan.ini.*channels.*G" -- "$exe" check "$d/nochan.ini"
printf 't,v,F\n0,0.001,1\n0.001,,1\n0.002,0.001,1\n' > "$d/gap.csv"
rigfit gap gap.csv
expect 2 "gap.csv:3: v: the input v is missing" -- "$exe" check "$d/gap.ini"
printf 't,v,F\n0,0.001,1\n0.001,0.001x,1\n' > "$d/junk.csv"
rigfit junk junk.csv
expect 2 "junk.csv:3.*column 2" -- "$exe" check "$d/junk.ini"
printf 't,psi2\n0,0\n1,0\n3,0\n' > "$d/long.csv"
printf '[study]\nname = long\nkind = fit\n[sim]\nduration = 2\n[data]\nfile = long.csv\nchannels = psi2\nnoise = 1e-4\n[variables]\nlugre.j2.mu_k = 0.1, 0.05, 0.2\n' > "$d/long.ini"
expect 2 "long.ini.*sim.duration: record data runs to t = 3 s, beyond its simulation" -- "$exe" check "$d/long.ini"
printf '\xef\xbb\xbf# a comment\r\n# another\r\nF,extra,t,v\r\n1,9,0,0.001\r\nnan,9,0.001,0.001\r\n1,9,0.002,0.001\r\n' > "$d/people.csv"
rigfit people people.csv "noise = 0.01"
expect 0 "F \(1 missing\)|1 missing" -- "$exe" check "$d/people.ini"

# a setting that a record's kind does not use is refused with file, line and
# key (the kinds and their settings: one table in src/study/record.c)
printf 't,x,F\n0,0,1\n0.001,1e-6,1\n0.002,2e-6,1\n' > "$d/disp.csv"
printf 'v,F\n0.001,1.4\n0.01,1.1\n0.1,1.0\n' > "$d/steady.csv"
printf 't,u,x\n0,0,0\n0.001,0.5,0\n0.002,1,0\n' > "$d/force.csv"
for kind in ok.csv:velocity disp.csv:displacement steady.csv:steady force.csv:force; do
  f=${kind%%:*}; k=${kind#*:}
  rigfit "use_$k" "$f" "input = $k
channels = $([ "$k" = force ] && echo x || echo F)
rig.spring = 2e3"
  expect 2 "use_$k.ini:9: data.rig.spring: a $k record does not use rig.spring \(it uses rig.sigma" -- "$exe" check "$d/use_$k.ini"
done
rigfit use_pull ok.csv "rig.pull_speed = 0.2"
expect 2 "use_pull.ini:7: data.rig.pull_speed: a velocity record does not use rig.pull_speed" -- "$exe" check "$d/use_pull.ini"
rigfit use_mass steady.csv "rig.mass = 2"
expect 2 "use_mass.ini:7: data.rig.mass: a steady record does not use rig.mass \(it uses rig.sigma2, rig.fc, rig.fs and rig.vs\)" -- "$exe" run "$d/use_mass.ini" --out "$d/o_use_mass"
rigfit use_crane ok.csv "load.mass = 900"
expect 2 "use_crane.ini:7: data.load.mass: a velocity record \(the friction rig\) does not use load.mass, a crane parameter" -- "$exe" check "$d/use_crane.ini"
rigfit use_model ok.csv "model = m.ini"
expect 2 "use_model.ini:7: data.model: a rig record takes no model file" -- "$exe" check "$d/use_model.ini"
printf 't,psi2\n0,0\n1,0\n' > "$d/crane.csv"
printf '[study]\nname = c\nkind = fit\n[data]\nfile = crane.csv\nchannels = psi2\nrig.fc = 2\n[variables]\nlugre.j2.mu_k = 0.1, 0.05, 0.2\n' > "$d/use_rig.ini"
expect 2 "use_rig.ini:7: data.rig.fc: a crane record does not use rig.fc \(the friction rig's\)" -- "$exe" check "$d/use_rig.ini"
rigfit use_ok ok.csv "rig.mass = 2
rig.rtol = 1e-9
noise = 0.01"
expect 0 "use_ok.ini: ok" -- "$exe" check "$d/use_ok.ini"

# two exports of a rig, as a data logger writes them: the force in volts
# every 0.5 ms on a clock 4 ms late, the speed in rpm every 1/1500 s, each
# starting 0.1 s before the motion; made from the friction rig's chirp (the
# first 3 s, interpolated), noise 0.01 N.  Fitted with file = a, b,
# t_shift, scale and offset: F_c and F_s within 4 standard errors
g=$tmp/export; mkdir -p "$g"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  $1 + 0 > 3.1 { exit }
  { n++; T[n] = $1; V[n] = $c["v"]; F[n] = $c["F"] }
  function at(A, t,   k, a) { if (t <= 0) return 0; k = int(t / 0.001) + 1; a = (t - T[k]) / 0.001; return A[k] * (1 - a) + A[k + 1] * a }
  END {
    print "t,F" > (d "/ftrue.csv")
    for (k = 0; k <= 6200; k++) { s = -0.1 + k * 0.0005; printf "%.7f,%.12g\n", s, at(F, s + 0.004) > (d "/ftrue.csv") }
    print "# speed export, rpm\nt,v" > (d "/speed.csv")
    for (j = 0; j <= 4650; j++) { s = -0.1 + j / 1500; printf "%.8f,%.10g\n", s, at(V, s) / -0.000333 + 1.5 > (d "/speed.csv") }
  }' d="$g" "$tmp/fr/chirp.csv"
"$exe" synth "$g/ftrue.csv" "$g/fnoisy.csv" --columns t,F --noise F=0.01 --seed 11 > /dev/null
awk -F, 'NR <= 2 { print (NR == 2 ? "t,F" : "# force export, volts"); next } { printf "%s,%.8g\n", $1, $2 / -200 + 0.0125 }' "$g/fnoisy.csv" > "$g/force.csv"
export_study() { # export_study NAME [lines replacing the default ones]
  printf '[study]\nname = %s\nkind = fit\n[data]\ntarget = rig\nfile = force.csv, speed.csv\n%s\n[variables]\nrig.fc = 0.8, 0.1, 3\nrig.fs = 1.2, 0.1, 3\nrig.sigma2 = 1, 0, 5\n' \
    "$1" "${2:-t_shift = 0.004, 0
scale = F=-200, v=-0.000333
offset = F=first(190), v=first(100)
t_start = 0.01
t_end = 2.99}" > "$g/$1.ini"
}
expect 0 "record data \(fit, velocity\): tests/data/optim/export_force.csv, tests/data/optim/export_speed.csv, 12 rows" -- "$exe" check tests/data/optim/export.ini
export_study export
expect 0 "record data \(fit, velocity\): .*force.csv, .*speed.csv, 5961 rows in the window, channel F" -- "$exe" check "$g/export.ini"
expect 0 "converged" -- "$exe" run "$g/export.ini" --out "$g/o"
awk -F, '$1 == "rig.fc" { e = ($3 - 1) / $4 } $1 == "rig.fs" { f = ($3 - 1.5) / $4 }
  END { printf "  note: export fit: F_c %+.2f, F_s %+.2f standard errors from the truth\n", e, f; exit !(e * e < 16 && f * f < 16) }' "$g/o/fit.csv" && ok || bad "the two exports do not give F_c, F_s: $(cat "$g/o/fit.csv")"
# what cannot be meant is refused with file, line and key
export_study e_col "scale = G=2"
expect 2 "e_col.ini:7: data.scale: no file of record data has a column 'G'" -- "$exe" check "$g/e_col.ini"
export_study e_time "t_shift = 0.004
scale = t=2"
expect 2 "e_time.ini:8: data.scale: t is a time: a file's clock is moved with t_shift" -- "$exe" check "$g/e_time.ini"
export_study e_shift "t_shift = 0.004, 0, 1"
expect 2 "e_shift.ini:7: data.t_shift: one shift per file \(2 files\) or one for all: 3 given" -- "$exe" check "$g/e_shift.ini"
export_study e_first "offset = F=first(7000)"
expect 2 "e_first.ini:7: data.offset: F=first\(7000\): .*force.csv has 6201 samples of F" -- "$exe" check "$g/e_first.ini"
export_study e_form "offset = F=first(ten)"
expect 2 "e_form.ini:7: data.offset: 'first\(ten\)': first\(N\) takes a whole number N >= 1" -- "$exe" check "$g/e_form.ini"
export_study e_zero "scale = v=0"
expect 2 "e_zero.ini:7: data.scale: 'v=0': expected a finite number other than 0" -- "$exe" check "$g/e_zero.ini"
export_study e_span "t_shift = 0.2, 0"
expect 2 "e_span.ini:7: data.t_shift: record data: its channels have samples in \[0.1, 3.2\] s, and its input v only in \[-0.1, 3\] s" -- "$exe" check "$g/e_span.ini"
cp "$g/speed.csv" "$g/speed2.csv"
sed -i 's/^t,v$/t,F/' "$g/speed2.csv"
printf '[study]\nname = two\nkind = fit\n[data]\ntarget = rig\ninput = velocity\nfile = force.csv, speed2.csv\n[variables]\nrig.fc = 0.8, 0.1, 3\n' > "$g/e_two.ini"
expect 2 "e_two.ini:7: data.file: .*has no column v \(the input of a velocity record\)" -- "$exe" check "$g/e_two.ini"
printf '[study]\nname = both\nkind = fit\n[data]\ntarget = rig\nfile = force.csv, speed.csv, speed2.csv\n[variables]\nrig.fc = 0.8, 0.1, 3\n' > "$g/e_both.ini"
expect 2 "e_both.ini:6: data.file: channel 'F' is a column of 2 of the files: it must come from one" -- "$exe" check "$g/e_both.ini"
printf 't,temp\n0,20\n1,21\n' > "$g/temp.csv"
printf '[study]\nname = idle\nkind = fit\n[data]\ntarget = rig\nfile = force.csv, speed.csv, temp.csv\n[variables]\nrig.fc = 0.8, 0.1, 3\n' > "$g/e_idle.ini"
expect 2 "e_idle.ini:6: data.file: .*temp.csv holds no channel \(F\) and not the input" -- "$exe" check "$g/e_idle.ini"
printf '[study]\nname = st2\nkind = fit\n[data]\ntarget = rig\nfile = %s, %s\n[variables]\nrig.fc = 0.8, 0.1, 3\n' "$d/steady.csv" "$d/steady.csv" > "$g/e_steady2.ini"
expect 2 "e_steady2.ini:6: data.file: a steady table is one file" -- "$exe" check "$g/e_steady2.ini"

# reliability at the edges (issue 12), each class through the command line
e=$tmp/edge; mkdir -p "$e"
# inputs: endless, a folder, not a regular file
expect 2 "/dev/zero: the file must be a regular file, and this is a character device" -- timeout 20 "$exe" simulate /dev/zero
expect 2 "/dev/zero: the file must be a regular file" -- timeout 20 "$exe" check /dev/zero
expect 2 "/dev/zero: the input must be a regular file" -- timeout 20 "$exe" synth /dev/zero "$e/x.csv" --columns t
expect 2 "$e: .*(a folder|not a regular file)" -- "$exe" simulate "$e"
printf '[drive2]\ntable = /dev/zero rad\n' > "$e/zero_table.ini"
expect 2 "zero_table.ini:2: drive2.table: the drive table must be a regular file, and this is a character device \(/dev/zero\)" -- timeout 20 "$exe" simulate "$e/zero_table.ini"
# outputs that are not regular files: a FIFO is written through, a symlink followed
mkfifo "$e/fifo"
cat "$e/fifo" > "$e/fifo.out" & reader=$!
expect 0 "written" -- timeout 20 "$exe" synth "$tmp/run/timeseries.csv" "$e/fifo" --columns t,psi2
wait "$reader"
[ -p "$e/fifo" ] && [ "$(wc -l < "$e/fifo.out")" -eq 8 ] && ok || bad "the FIFO must stay a FIFO and get the rows: $(ls -l "$e")"
echo old > "$e/target.csv"; ln -s target.csv "$e/link.csv"
expect 0 "written" -- "$exe" synth "$tmp/run/timeseries.csv" "$e/link.csv" --columns t,psi2
[ -L "$e/link.csv" ] && grep -q '^t,psi2' "$e/target.csv" && ok || bad "a symlinked output must stay a link, its target written"
expect 3 "/dev/full: .*(No space left on device)" -- "$exe" synth "$tmp/run/timeseries.csv" /dev/full --columns t,psi2
[ -c /dev/full ] && ok || bad "/dev/full must stay a device"
ls "$e" | grep -q '\.tmp$' && bad "a .tmp file was left: $(ls "$e")" || ok
# a study name is a plain folder name
printf '[study]\nname = ..\n[sweep]\nload.mass = 500, 600\n' > "$e/dots.ini"
expect 2 "dots.ini:2: study.name: a name of letters, digits.*but not . or .." -- "$exe" check "$e/dots.ini"
# one writer per folder: a second run of the same folder is refused with the first one's process id
"$exe" run tests/data/studies/interrupt.ini --out "$e/busy" --threads 1 > "$e/busy.log" 2>&1 & first=$!
for _ in $(seq 1 100); do [ -s "$e/busy/.lock" ] && break; sleep 0.05; done
expect 2 "being written by another cranesim run \(process $first\)" -- "$exe" run tests/data/studies/interrupt.ini --out "$e/busy" --resume
wait "$first"
expect 0 "8 of 8 cases done" -- "$exe" run tests/data/studies/interrupt.ini --out "$e/busy" --resume
# a killed run leaves no lock behind: the next --resume runs
"$exe" run tests/data/studies/interrupt.ini --out "$e/killed" --threads 1 > /dev/null 2>&1 & victim=$!
for _ in $(seq 1 100); do [ -n "$(ls "$e/killed/cases" 2>/dev/null | grep -v tmp)" ] && break; sleep 0.05; done
kill -KILL "$victim"; wait "$victim" 2>/dev/null
expect 0 "8 of 8 cases done" -- "$exe" run tests/data/studies/interrupt.ini --out "$e/killed" --resume
# a diverging rig is a failure with its reason, never a result
expect 1 "rig.dt.*diverged|diverged.*rig.dt" -- "$exe" friction --set rig.dt=5e-3 --out "$e/rig"
grep -rqiE 'nan|inf' "$e/rig" && bad "a non-finite value was written: $(grep -rliE 'nan|inf' "$e/rig")" || ok
ls "$e/rig" | grep -q '\.tmp$' && bad "the rig left a .tmp file" || ok
# SIGTERM during simulate: the valid part written and marked, exit 130
"$exe" simulate --set sim.integrator=rk4 --set sim.duration=1000 --out "$e/term" > "$e/term.log" 2>&1 & pid=$!
for _ in $(seq 1 200); do [ -s "$e/term/timeseries.csv.tmp" ] && break; sleep 0.05; done
sleep 0.5; kill -TERM "$pid"; wait "$pid"; rc=$?
[ "$rc" -eq 130 ] && ok || bad "simulate after SIGTERM exited $rc: $(cat "$e/term.log")"
grep -q "state = interrupted" "$e/term/manifest.ini" && grep -q '^reason,"interrupted at t = ' "$e/term/metrics.csv" && ok || bad "simulate interrupted: manifest and metrics must say so"
[ "$(wc -l < "$e/term/timeseries.csv")" -ge 2 ] && ! ls "$e/term" | grep -q '\.tmp$' && ok || bad "simulate interrupted: the time series so far, no .tmp"
# a long RK4 run says so before it starts
expect 130 "will take about [0-9.]+ (days|hours)" -- timeout --preserve-status -s INT 2 "$exe" simulate --set sim.integrator=rk4 --set sim.duration=1e5 --set sim.output_dt=1 --out "$e/long"
# strict numbers in tables and data
printf 't,q\n0,0\n1,\n' > "$e/short_row.csv"
printf '[drive2]\ntable = short_row.csv rad\n' > "$e/short_row.ini"
expect 2 "short_row.csv:3: column 2 \(q\): '' is not a number" -- "$exe" simulate "$e/short_row.ini"
printf 't,q\n0,0\n1,-1e308-1\n' > "$e/glued.csv"
printf '[drive2]\ntable = glued.csv rad\n' > "$e/glued.ini"
expect 2 "glued.csv:3.*column 2" -- "$exe" simulate "$e/glued.ini"
expect 2 "--noise.*a=-1|noise.*must be" -- "$exe" synth "$tmp/run/timeseries.csv" "$e/n.csv" --columns t,a=psi2 --noise a=-1

# a full disk (a 256 KB tmpfs, where this machine lets us mount one): exit
# status 3, the system's reason and the path, manifests that tell the truth
full=$tmp/full; mkdir -p "$full"
if mount -t tmpfs -o size=256k tmpfs "$full" 2>/dev/null; then
  expect 3 "$full/s/timeseries.csv: writing it failed: No space left on device" -- \
    "$exe" simulate --set sim.integrator=cvode --set sim.rtol=1e-5 --out "$full/s"
  grep -q "state = failed" "$full/s/manifest.ini" && grep -q 'No space left on device' "$full/s/metrics.csv" && ok || bad "full disk: simulate's manifest and metrics must say it failed"
  printf '[study]\nname = full\ntimeseries = all\n[sim]\nduration = 2\nintegrator = cvode\nrtol = 1e-5\n[sweep]\nload.mass = 500, 600, 700, 800, 900, 1000\n' > "$tmp/full.ini"
  expect 3 "No space left on device" -- "$exe" run "$tmp/full.ini" --out "$full/r"
  grep -q "state = complete" "$full/r/manifest.ini" && bad "full disk: the manifest says complete" || ok
  grep -qE "^state = (failed|incomplete)$" "$full/r/manifest.ini" && grep -qE "^reason = .*No space left on device" "$full/r/manifest.ini" && ok || bad "full disk: the manifest must say what failed: $(cat "$full/r/manifest.ini")"
  umount "$full"
else
  echo "  note: test_cli: no tmpfs could be mounted here; the full-disk checks ran in test_files (/dev/full) only"
fi

# issue 22: the stop flag is read at every sample between two integrator
# steps (a tiny sim.output_dt puts millions of samples in one step)
t0=$(date +%s.%N)
expect 130 "INTERRUPTED" -- timeout --preserve-status -s INT 1 "$exe" simulate --set sim.duration=0.05 --set sim.output_dt=1e-8 --out "$e/tiny_dt"
awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { exit !(b - a < 5) }' && ok || bad "simulate with sim.output_dt = 1e-8 did not stop within 4 s of SIGINT"
grep -q "state = interrupted" "$e/tiny_dt/manifest.ini" && ok || bad "tiny output_dt interrupted: manifest"

# issue 22: one results folder open and close for every command. A command
# rewrites a folder of its own kind and study; another study's or kind's
# folder, or one with files cranesim did not write, is refused (exit 2)
# unless --overwrite
own=$tmp/own; mkdir -p "$own"
expect 0 "ok, 0.05 s simulated" -- "$exe" simulate --set sim.duration=0.05 --out "$own/sim"
expect 0 "ok, 0.05 s simulated" -- "$exe" simulate --set sim.duration=0.05 --out "$own/sim"
grep -q "^kind = simulate" "$own/sim/manifest.ini" && grep -q "^state = complete" "$own/sim/manifest.ini" && ok || bad "simulate manifest: kind and state"
expect 2 "$own/sim holds the results of a simulate \(default\), not of this friction \(default\): --out DIR writes elsewhere, --overwrite" -- "$exe" friction --out "$own/sim"
expect 2 "$tmp/grid holds the results of a sweep \(grid\), not of this fit \(fit_rig_steady\)" -- "$exe" run studies/fit_rig_steady.ini --out "$tmp/grid"
grep -q "^kind = sweep" "$tmp/grid/manifest.ini" && [ ! -e "$tmp/grid/history.csv" ] && ok || bad "a refused fit touched the sweep's folder"
expect 2 "exists: --resume continues it, --overwrite starts afresh" -- "$exe" run tests/data/studies/grid.ini --out "$tmp/grid"
expect 0 "12 of 12 cases done \(0 failed, 12 from an earlier run" -- "$exe" run tests/data/studies/grid.ini --out "$tmp/grid" --resume
expect 0 "12 of 12 cases done \(0 failed, 0 from an earlier run" -- "$exe" run tests/data/studies/grid.ini --out "$tmp/grid" --overwrite
expect 2 "$tmp/fit holds the results of a fit \(fit_rig_steady\), not of this fit \(verdict\)" -- "$exe" run "$tmp/v_rise.ini" --out "$tmp/fit"
mkdir -p "$own/user"; echo "my notes" > "$own/user/report.md"
expect 2 "$own/user holds files cranesim did not write \(report.md, and no manifest.ini of cranesim's\)" -- "$exe" simulate --set sim.duration=0.05 --out "$own/user"
[ "$(cat "$own/user/report.md")" = "my notes" ] && [ ! -e "$own/user/.lock" ] && ok || bad "a refused folder was changed: $(ls -a "$own/user")"
echo "mine" > "$own/sim/notes.txt"
expect 2 "$own/sim holds notes.txt, which cranesim's simulate does not write" -- "$exe" simulate --set sim.duration=0.05 --out "$own/sim"
expect 0 "ok, 0.05 s simulated" -- "$exe" simulate --set sim.duration=0.05 --out "$own/user" --overwrite
grep -q "^kind = simulate" "$own/user/manifest.ini" && ok || bad "--overwrite: no manifest"

# one vocabulary of manifest states (running, complete, incomplete, failed,
# interrupted) for every kind, interrupted for every kind
grep -q "^state = complete" "$tmp/grid/manifest.ini" && grep -q "^state = complete" "$tmp/fit/manifest.ini" && ok || bad "sweep and fit: state = complete"
grep -q "^state = interrupted" "$e/term/manifest.ini" && ok || bad "simulate interrupted: state"
expect 130 "interrupted" -- timeout --preserve-status -s INT 1 "$exe" run "$tmp/fit_slow.ini" --out "$own/fit_int"
grep -q "^state = interrupted" "$own/fit_int/manifest.ini" && grep -q "^kind = fit" "$own/fit_int/manifest.ini" && ok || bad "an interrupted fit's manifest: $(cat "$own/fit_int/manifest.ini")"
expect 1 "FAILED" -- "$exe" simulate --set sim.integrator=rk4 --set sim.dt=1e-4 --set sim.duration=0.5 --out "$own/fail"
grep -q "^state = failed" "$own/fail/manifest.ini" && grep -q "^reason = .*sim.dt" "$own/fail/manifest.ini" && ok || bad "a failed simulate: state and reason"

# the history through the atomic path: on a small disk a history.csv holds
# every evaluation or is not there, the parts stay whole, the manifest says
# why; the reserve never takes the last space
for size in 40k 116k; do
  mkdir -p "$tmp/hfull"
  if mount -t tmpfs -o size=$size tmpfs "$tmp/hfull" 2>/dev/null; then
    expect 3 "No space left on device" -- "$exe" run studies/fit_rig_steady.ini --out "$tmp/hfull/f"
    ev=$(sed -n 's/^evaluations = //p' "$tmp/hfull/f/manifest.ini")
    if [ -e "$tmp/hfull/f/history.csv" ]; then
      [ "$(($(wc -l < "$tmp/hfull/f/history.csv") - 1))" -eq "$ev" ] && ok || bad "$size: history.csv holds $(wc -l < "$tmp/hfull/f/history.csv") lines for $ev evaluations"
    else
      grep -q "^history = no history.csv: .*No space left on device" "$tmp/hfull/f/manifest.ini" && ok || bad "$size: no history.csv and the manifest does not say why: $(cat "$tmp/hfull/f/manifest.ini")"
    fi
    grep -q "^state = failed" "$tmp/hfull/f/manifest.ini" && ok || bad "$size: the manifest must say failed"
    ls "$tmp/hfull/f" | grep -qE '\.tmp$|^\.reserve$' && bad "$size: a .tmp or the reserve was left: $(ls -a "$tmp/hfull/f")" || ok
    umount "$tmp/hfull"
  fi
done

# ... and in the friction rig's experiments (a tiny rig.dt: each holds millions of steps)
t0=$(date +%s.%N)
expect 130 "interrupted at t = .*written: nothing" -- timeout --preserve-status -s INT 1 "$exe" friction --set rig.dt=1e-7 --out "$own/fr_int"
awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { exit !(b - a < 5) }' && ok || bad "friction with rig.dt = 1e-7 did not stop within 4 s of SIGINT"
grep -q "^state = interrupted" "$own/fr_int/manifest.ini" && ok || bad "friction interrupted: manifest"

# the output's size is estimated before a run: over --max-output (4 GiB by
# default) it is refused with the figure; check prints it
expect 2 "--max-output: this run would write about 9.88e\+03 GB .*timeseries.csv: 2e\+10 rows" -- "$exe" simulate --set sim.integrator=rk4 --set sim.dt=1e-9 --set sim.output_dt=1e-9 --out "$own/huge"
[ ! -e "$own/huge" ] && ok || bad "a refused simulate made its folder"
expect 2 "--max-output: this run would write about 2.47 GB" -- "$exe" simulate --set sim.duration=0.05 --set sim.output_dt=1e-8 --max-output 1e9 --out "$own/huge"
expect 2 "--max-output: 'lots' is not a number of bytes" -- "$exe" simulate --max-output lots
printf '[study]\nname = big\ntimeseries = all\n[sim]\nduration = 1\noutput_dt = 1e-6\n[sweep]\nload.mass = 500, 600, 700\n' > "$own/big.ini"
expect 0 "output: about 1.48 GB \(cases/NNNNNN_timeseries.csv: 3e\+06 rows in all over 3 cases" -- "$exe" check "$own/big.ini"
expect 2 "--max-output: this run would write about 1.48 GB.*timeseries = none" -- "$exe" check "$own/big.ini" --max-output 1e9
expect 2 "--max-output: this run would write about 1.48 GB" -- "$exe" run "$own/big.ini" --max-output 1e9 --out "$own/big"
[ ! -e "$own/big" ] && ok || bad "a refused run made its folder"
expect 0 "output: about [0-9.]+ MB \((residuals|history).csv" -- "$exe" check studies/fit_rig_chirp.ini

# plausible times in records: a Unix clock on a rig record is noted and
# simulated from its first sample (the same result), on a crane record
# refused naming t_shift; an extra last row at t = 1e9 refused at its line;
# an all-nan channel blamed on the channel; a simulation far longer than
# its record noted
pt=$tmp/ptimes; mkdir -p "$pt"
awk -F, '/^#/ { next } NR <= 2 || $1 + 0 <= 2 { print }' studies/data/rig_chirp.csv > "$pt/c.csv"
awk -F, 'NR == 1 { print; next } { printf "%.10f,%s,%s\n", $1 + 1600000000, $2, $3 }' "$pt/c.csv" > "$pt/e.csv"
{ cat "$pt/c.csv"; echo "1000000000,0,0"; } > "$pt/x.csv"
awk -F, -v OFS=, 'NR == 1 { print; next } { print $1, $2, "nan" }' "$pt/c.csv" > "$pt/n.csv"
for f in c e x n; do
  printf '[study]\nname = r%s\nkind = fit\n[data]\ntarget = rig\nfile = %s.csv\nnoise = 0.01\n[variables]\nrig.fc = 0.8, 0.1, 3\nrig.fs = 1.2, 0.1, 3\n' $f $f > "$pt/$f.ini"
done
expect 0 "note: its times start at t = 1600000000 s, like a Unix clock: .*t_shift = -1600000000" -- "$exe" check "$pt/e.ini"
expect 0 "converged" -- "$exe" run "$pt/c.ini" --out "$pt/oc"
expect 0 "converged" -- "$exe" run "$pt/e.ini" --out "$pt/oe"
paste -d, "$pt/oc/fit.csv" "$pt/oe/fit.csv" | awk -F, 'NR > 1 && ($1 == "rig.fc" || $1 == "rig.fs") { n = NF / 2; d = $3 - $(n + 3); if (d < 0) d = -d; if (d > 1e-6 * $3) bad = 1; k++ } END { exit bad || k != 2 }' &&
  ok || bad "an epoch clock changed the fit: $(cat "$pt/oc/fit.csv" "$pt/oe/fit.csv")"
sed -n 2p "$pt/oe/residuals.csv" | grep -q ',1600000000,' && ok || bad "residuals.csv must keep the file's times: $(sed -n 2p "$pt/oe/residuals.csv")"
expect 2 "x.csv:2003: t: a gap of 1e\+09 s after t = 2 s, 1e\+12 times the file's median interval \(0.001 s\) .*a stray row" -- "$exe" check "$pt/x.ini"
expect 2 "n.ini:[0-9]+: data.channels: record data: channel F holds no number: every one of its 2001 cells in .*n.csv is empty or nan" -- "$exe" check "$pt/n.ini"
printf 't,psi2\n1600000000,0\n1600000001,0\n' > "$pt/ce.csv"
printf '[study]\nname = ce\nkind = fit\n[data]\nfile = ce.csv\nchannels = psi2\nnoise = 1e-4\n[variables]\nlugre.j2.mu_k = 0.1, 0.05, 0.2\n' > "$pt/ce.ini"
expect 2 "ce.ini:[0-9]+: t_shift: record data starts at t = 1600000000 s, like a Unix clock.*t_shift = -1600000000" -- "$exe" check "$pt/ce.ini"
printf 't,psi2\n0,0\n0.25,0\n0.5,0\n' > "$pt/cs.csv"
printf '[study]\nname = cs\nkind = fit\n[data]\nfile = cs.csv\nchannels = psi2\nnoise = 1e-4\n[variables]\nlugre.j2.mu_k = 0.1, 0.05, 0.2\n' > "$pt/cs.ini"
expect 0 "note: simulated for 20 s \(sim.duration\), and its data end at t = 0.5 s" -- "$exe" check "$pt/cs.ini"

# true messages: maxeval = 1 runs one evaluation per start (NLopt) or is
# refused with the minimum (least squares: a step is n + 1 evaluations); a
# sweep interrupted before its first case does not claim a report.md
sed -e "s#^file = data/#file = $PWD/studies/data/#" -e 's/^maxeval = .*/maxeval = 1/' studies/fit_rig_steady.ini > "$own/me1.ini"
expect 0 "4 evaluations \(0 failed; 4 in the search" -- "$exe" run "$own/me1.ini" --out "$own/me1"
[ "$(awk -F, 'NR > 1 && $2 == 1' "$own/me1/history.csv" | wc -l)" -eq 4 ] && ok || bad "maxeval = 1: the history must hold one search evaluation per start"
{ cat "$tmp/v_rise.ini"; printf '[optimize]\nmaxeval = 1\n'; } > "$own/lsq1.ini"
expect 2 "lsq1.ini:[0-9]+: optimize.maxeval: maxeval = 1 is less than one step of least squares: a step takes n \+ 1 = 5 evaluations .*so at least 5" -- "$exe" check "$own/lsq1.ini"
printf '[study]\nname = slow0\n[sim]\nintegrator = rk4\nduration = 5\n[sweep]\nload.mass = 500, 600\n' > "$own/slow0.ini"
expect 130 "no report.md: no case done" -- timeout --preserve-status -s INT 1 "$exe" run "$own/slow0.ini" --out "$own/slow0"
timeout --preserve-status -s INT 1 "$exe" run "$own/slow0.ini" --out "$own/slow0c" 2>&1 | grep -q "tables: .*, report.md$" && bad "0 cases done, and report.md claimed" || ok

# figures and reports: every kind of results folder plots; failed cases are
# reported as failed
png_ok() { [ -s "$1" ] && [ "$(head -c 4 "$1" | od -An -c | tr -d ' ')" = "211PNG" ]; }
plot="$(dirname "$0")/../scripts/plot.sh"
if command -v gnuplot >/dev/null; then
  "$plot" "$tmp/run" "$exe" > /dev/null 2>&1 && ok || bad "plot.sh on a simulate folder"
  for f in fig3_trajectory fig4_drives sway friction supports; do png_ok "$tmp/run/plots/$f.png" && ok || bad "simulate plot $f.png"; done
  grep -q "^!\[fig4_drives.png\](plots/fig4_drives.png)" "$tmp/run/report.md" && grep -q "^| max_sway |" "$tmp/run/report.md" && ok || bad "simulate report.md"
  "$plot" "$tmp/fr" "$exe" > /dev/null 2>&1 && ok || bad "plot.sh on a friction folder"
  for f in rig_presliding rig_lag rig_stickslip rig_breakaway rig_steady; do png_ok "$tmp/fr/plots/$f.png" && ok || bad "rig plot $f.png"; done
  "$plot" "$tmp/batch" "$exe" > /dev/null 2>&1 && ok || bad "plot.sh on a study with failed cases"
  for f in p0_fig3_trajectory p0_fig4_drives p5_sway sweep_max_sway sweep_tdr5_peak sweep_fsz_min; do png_ok "$tmp/batch/plots/$f.png" && ok || bad "study plot $f.png"; done
  [ "$(grep -cE '^\| [0-9]+ \| (on|off) \| [a-z0-9_.]+ = [^|]+ \| sim.dt: the friction loop' "$tmp/batch/report.md")" -eq 3 ] && ok || bad "report.md must list the 3 failed cases with their parameters"
  grep -q "12 cases in summary.csv, 9 ok, 3 failed" "$tmp/batch/report.md" && grep -q "^## batch: with and without friction" "$tmp/batch/report.md" && ok || bad "study report.md"
  "$plot" "$tmp/fit" "$exe" > /dev/null 2>&1 && ok || bad "plot.sh on a fit folder"
  for f in convergence fit_F fit_estimates; do png_ok "$tmp/fit/plots/$f.png" && ok || bad "fit plot $f.png"; done
  grep -q "^## fit: fitted parameters\|^## fit_rig_steady: fitted parameters" "$tmp/fit/report.md" && ok || bad "fit report.md"
  "$plot" "$tmp" "$exe" > /dev/null 2>&1; [ $? -eq 2 ] && ok || bad "plot.sh must refuse a folder that is not a result"
else
  bad "gnuplot is missing: make deps installs it"
fi
[ -s "$tmp/grid/report.md" ] && ok || bad "run writes report.md"

# ---- issue 23: tables that answer, marks, peaks, failures, bare angles ----
# angles without a unit: refused beyond a full turn, listed by check below it
printf '[drive2]\ndelta = 10\n' > "$tmp/angle10.ini"
expect 2 "angle10.ini:2: drive2.delta: '10' has no unit .*did you mean 10 deg\?" -- "$exe" simulate "$tmp/angle10.ini"
expect 2 "drive2.delta: '90' has no unit .*did you mean 90 deg\?" -- "$exe" simulate --set drive2.delta=90
expect 0 "ok, 0.05 s simulated" -- "$exe" simulate --set drive2.delta="90 deg" --set sim.duration=0.05 --out "$tmp/deg90"
printf '[study]\nname = bare\nkind = sweep\n[drive2]\ndelta = 1.2\n[drive3]\ndelta = 5 deg\n[sweep]\nmode = grid\ndrive2.q0 = 0, 0.3, 2 deg\n' > "$tmp/bare.ini"
expect 0 "bare.ini:5: drive2.delta = 1.2" -- "$exe" check "$tmp/bare.ini"
expect 0 "bare.ini:10: drive2.q0 = 0, 0.3, 2 deg" -- "$exe" check "$tmp/bare.ini"
"$exe" check "$tmp/bare.ini" | grep -q "drive3.delta" && bad "check listed an angle with its unit" || ok
"$exe" params --ini | grep -qE "^alpha += 1.396263402 rad" && ok || bad "params --ini must write angles with rad"

# peaks: their time and length; the report names those shorter than output_dt
"$exe" simulate --out "$tmp/peaks" > /dev/null 2>&1
awk -F, '$1 == "len_ff5_peak" { exit !($2 > 0 && $2 < 0.01) }' "$tmp/peaks/metrics.csv" && ok || bad "len_ff5_peak of the default run is a spike below 10 ms"
awk -F, '$1 == "t_ff5_peak" { exit !($2 > 8.4 && $2 < 8.5) }' "$tmp/peaks/metrics.csv" && ok || bad "t_ff5_peak of the default run near 8.45 s"
awk -F, '$1 == "len_tdr3_peak" { exit !($2 > 15 && $2 <= 20) }' "$tmp/peaks/metrics.csv" && ok || bad "len_tdr3_peak: the boom holds the load most of the run"
grep -q "^Peaks shorter than sim.output_dt = 0.01 s.*\`ff5_peak\`" "$tmp/peaks/report.md" && ok || bad "report.md must name the peaks shorter than output_dt"
grep -q "^| max_sway | 12.7 | deg |" "$tmp/peaks/report.md" && ok || bad "report.md gives sway in degrees"
awk -F, '$1 == "lifted_off" && $2 == 1 { a = 1 } $1 == "beyond_model" && $2 == 0 { b = 1 } END { exit !(a && b) }' "$tmp/peaks/metrics.csv" \
  && ok || bad "the default run lifts off (wheel 2) and stays within the model"

# a 4 s slew with friction: the failure names the friction loop, no tolerance
expect 1 "friction loop: joint [2-5] \([a-z]+\) unsettled .*normal force .*mu .*state at t = " -- \
  "$exe" simulate --set drive2.duration=4 --set load.mass=525 --set rope.length=4 --out "$tmp/slew4"
grep -q "sim.rtol\|cannot be met" "$tmp/slew4/metrics.csv" && bad "a model failure must not blame the tolerance" || ok

# compare = friction: the friction-effect table, marks, failed cases with parameters
printf '[study]\nname = effect\nkind = sweep\ncompare = friction\n[sim]\nduration = 20\nintegrator = cvode\n[sweep]\nmode = grid\nload.mass = 525\nrope.length = 4\ndrive2.duration = 4, 8\n' > "$tmp/effect.ini"
expect 1 "4 of 4 cases done \(1 failed" -- "$exe" run "$tmp/effect.ini" --out "$tmp/effect"
md="$tmp/effect/compare.md"
grep -q "^## Friction effect" "$md" && ok || bad "compare.md: no friction-effect table"
for m in max_sway residual_sway tdr2_peak tdr3_peak tdr4_peak tdr5_peak fsz_min rope_tension_peak; do
  grep -qE "^\| $m \| " "$md" && ok || bad "compare.md: no row for $m"
done
grep -qE "^\| max_sway \| deg \| " "$md" && ok || bad "compare.md: sway in degrees"
grep -qE "^\| fsz_min \| N \| [^|]+\| [^|]+\| [^|]+\| – \|" "$md" && ok || bad "compare.md: fsz_min has no relative change"
grep -qE "^\| tdr2_peak \| N m \| .*\| [+-][0-9.]+ % \| point 1: load.mass = 525 kg, rope.length = 4 m, drive2.duration = 8 s \|" "$md" \
  && ok || bad "compare.md: tdr2_peak row with its relative change and where"
grep -q "^## point" "$md" && bad "compare.md still has per-point blocks" || ok
[ "$(wc -l < "$md")" -lt 60 ] && ok || bad "compare.md is $(wc -l < "$md") lines"
grep -qE "^\| 0 \| load.mass = 525 kg, rope.length = 4 m, drive2.duration = 4 s \| failed \| lifts off, beyond the model" "$md" \
  && ok || bad "compare.md: the 4 s point beyond the model"
grep -qE "^\| 0 \| 0 \| on \| load.mass = 525 kg, .* \| CVODE gave up .*friction loop" "$md" && ok || bad "compare.md: failed case with parameters"
head -n1 "$tmp/effect/compare.csv" | grep -q ",abs_diff,rel_diff,diff_kind$" && ok || bad "compare.csv header"
grep -q ",xl_end,m,.*,abs$" "$tmp/effect/compare.csv" && grep -q ",tdr2_peak,N m,.*,rel$" "$tmp/effect/compare.csv" && ok || bad "compare.csv diff_kind"
for c in lifted_off beyond_model tip_margin t_tdr2_peak len_tdr2_peak; do
  head -n1 "$tmp/effect/summary.csv" | tr ',' '\n' | grep -qx "$c" && ok || bad "summary.csv: no column $c"
done
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i } NR == 3 { exit !($c["beyond_model"] == 1 && $c["status"] == "ok") }' "$tmp/effect/summary.csv" \
  && ok || bad "summary.csv: the 4 s slew without friction is beyond the model"
grep -qE "^\| 1 \| off \| 525 \| 4 \| 4 \| [0-9.]+ \|.*\| lifts off, beyond the model" "$tmp/effect/report.md" && ok || bad "report.md summary: marks and 4 digits"

# global sensitivity: sobol indices the same on 1 and 2 threads and after
# a SIGKILL and --resume; morris; distributions; from_fit and its refusals
sob=tests/data/studies/sobol_small.ini
expect 0 "study sobol_crane \(sweep, sobol\): 2048 sweep points" -- "$exe" check studies/sobol_crane.ini
expect 0 "study morris_crane \(sweep, morris\): 140 sweep points" -- "$exe" check studies/morris_crane.ini
expect 0 "40 cases" -- "$exe" check "$sob"
expect 0 "40 of 40 cases done \(0 failed" -- "$exe" run "$sob" --out "$tmp/sob1" --threads 1
expect 0 "sobol.csv, sobol.md" -- "$exe" run "$sob" --out "$tmp/sob2" --threads 2
for f in sobol.csv sobol.md summary.csv; do cmp -s "$tmp/sob1/$f" "$tmp/sob2/$f" && ok || bad "sobol: $f differs between 1 and 2 threads"; done
[ "$(grep -c '^max_sway,' "$tmp/sob1/sobol.csv")" -eq 3 ] && ok || bad "sobol.csv: 3 indices of max_sway"
grep -q "^On 8 of 8 samples" "$tmp/sob1/sobol.md" && ok || bad "sobol.md: the samples the indices rest on"
awk -F, 'NR > 1 && $1 == "max_sway" && $2 == "rope.length" { exit !($3 > 0.3 && $6 >= $3 - 0.05 && $4 < $3 && $5 > $3) } ' "$tmp/sob1/sobol.csv" \
  && ok || bad "sobol: the rope drives the sway: $(grep '^max_sway,rope' "$tmp/sob1/sobol.csv")"
"$exe" run "$sob" --out "$tmp/sobk" --threads 1 > /dev/null 2>&1 & victim=$!
for _ in $(seq 1 200); do [ "$(ls "$tmp/sobk/cases" 2>/dev/null | grep -c '^[0-9]*\.csv$')" -ge 3 ] && break; sleep 0.05; done
kill -KILL "$victim"; wait "$victim" 2>/dev/null
n=$(ls "$tmp/sobk/cases" | grep -c '^[0-9]*\.csv$')
[ "$n" -ge 1 ] && [ "$n" -lt 40 ] && ok || bad "sobol: $n cases stored when killed"
expect 0 "40 of 40 cases done \(0 failed, $n from an earlier run\)" -- "$exe" run "$sob" --out "$tmp/sobk" --resume --threads 2
for f in sobol.csv sobol.md summary.csv; do cmp -s "$tmp/sob1/$f" "$tmp/sobk/$f" && ok || bad "sobol: $f differs after SIGKILL and --resume"; done
expect 0 "16 of 16 cases done" -- "$exe" run tests/data/studies/morris_small.ini --out "$tmp/mor" --threads 2
awk -F, 'NR > 1 && $1 == "max_sway" { n++; if (!($5 >= 0 && $8 == 4)) bad = 1 } END { exit bad || n != 3 }' "$tmp/mor/morris.csv" \
  && ok || bad "morris.csv: mu* of 3 parameters on 4 effects each"
grep -q "^## max_sway \[deg\]" "$tmp/mor/morris.md" && ok || bad "morris.md: a table per headline metric"
u=$tmp/uq; mkdir -p "$u/fit"
sweep() { # file mode lines...
  local f=$1 mode=$2; shift 2
  printf '[study]\nname = uq\ncompare = friction\n[sim]\nduration = 3\nrtol = 1e-6\n[drive2]\nt0 = 0\nduration = 3\n[sweep]\nmode = %s\nseed = 5\n' "$mode" > "$f"
  printf '%s\n' "$@" >> "$f"
}
fitcsv() { # verdict determined
  { echo "parameter,unit,value,std_error,rel_std_error,determined,at_bound,start,lo,hi,log,corr_lugre.j2.mu_k,corr_lugre.j2.mu_s,verdict"
    echo "lugre.j2.mu_k,-,0.1,0.004,0.04,$2,no,0.13,0.05,0.3,0,1.0000,-0.5000,$1"
    echo "lugre.j2.mu_s,-,0.15,0.006,0.04,yes,no,0.2,0.05,0.4,1,-0.5000,1.0000,$1"; } > "$u/fit/fit.csv"
}
fitcsv converged yes
sweep "$u/uq.ini" lhs "samples = 6" "from_fit = fit" "load.mass = lognormal(1000, 1.2)"
expect 0 "lugre.j2.mu_s +from the fit: 0.15, standard error 0.006 - \(log scale\)" -- "$exe" check "$u/uq.ini"
expect 0 "12 of 12 cases done" -- "$exe" run "$u/uq.ini" --out "$u/r" --threads 2
grep -qE "^\| tdr2_peak \| [-+][0-9.e+-]+ % \(95 %: [-+][0-9.e+-]+ % … [-+][0-9.e+-]+ %\)" "$u/r/stats.md" && ok || bad "stats.md: friction effect with its interval: $(grep tdr2_peak "$u/r/stats.md")"
awk -F, 'NR > 1 && $1 == "max_sway" { n++ } END { exit n != 4 }' "$u/r/stats.csv" && ok || bad "stats.csv: max_sway on, off, effect, effect_rel"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i } NR > 1 { if ($c["lugre.j2.mu_k"] == 0.1 || $c["lugre.j2.mu_k"] == "") bad = 1 } END { exit bad }' "$u/r/summary.csv" \
  && ok || bad "from_fit: drawn values in summary.csv"
fitcsv "NOT converged" yes
expect 2 "uq.ini:14: sweep.from_fit: the fit in .*fit.csv did not converge \(verdict: NOT converged\)" -- "$exe" check "$u/uq.ini"
fitcsv converged no
expect 2 "sweep.from_fit: the fit in .*fit.csv does not determine lugre.j2.mu_k" -- "$exe" check "$u/uq.ini"
fitcsv converged yes
sweep "$u/s.ini" sobol "samples = 4" "from_fit = fit"
expect 2 "from_fit is for mode = random or lhs" -- "$exe" check "$u/s.ini"
sweep "$u/s.ini" lhs "samples = 4" "from_fit = fit" "lugre.j2.mu_k = range(0.05, 0.1)"
expect 2 "s.ini:15: lugre.j2.mu_k: swept twice: from_fit draws it already" -- "$exe" check "$u/s.ini"
sweep "$u/s.ini" morris "samples = 2" "load.mass = normal(1000, 100)"
expect 2 "s.ini:14: load.mass: mode = morris steps over a grid of levels between finite bounds" -- "$exe" check "$u/s.ini"
sweep "$u/s.ini" random "samples = 2" "load.mass = normal(1000, 0)"
expect 2 "s.ini:14: load.mass: the standard deviation must be > 0" -- "$exe" check "$u/s.ini"
sweep "$u/s.ini" random "samples = 2" "load.mass = triangular(500, 2000, 1500)"
expect 2 "s.ini:14: load.mass: the mode must lie in \[lo, hi\]" -- "$exe" check "$u/s.ini"
sweep "$u/s.ini" grid "load.mass = normal(1000, 10)"
expect 2 "s.ini:13: load.mass: normal\(\) is for mode = lhs, random, sobol or morris" -- "$exe" check "$u/s.ini"
sweep "$u/s.ini" sobol "samples = 2" "levels = 4" "load.mass = range(500, 600)"
expect 2 "s.ini:14: sweep.levels: levels is for mode = morris" -- "$exe" check "$u/s.ini"

# scripts/shaper_table.sh reproduces issue 25's rows (ZV and ZVD designed at
# T = 3.53 s, the untuned start) and writes the table of docs/usage.md
# (without the robust study's results: its row is the README's, from its run)
if scripts/shaper_table.sh "$exe" "$tmp/no_robust_results" > "$tmp/shaper_table.md" 2> "$tmp/shaper_table.err"; then
  grep -qE "^\| ZV at T = 3.53 s.* \| 0.0086 \| 0.0114 \| 0.0136 \| 0.0140 \| 13.27 \|$" "$tmp/shaper_table.md" && ok \
    || bad "shaper_table.sh: the ZV row is not issue 25's: $(grep '^| ZV at T' "$tmp/shaper_table.md")"
  grep -qE "^\| ZVD at T = 3.53 s.* \| 0.0163 \| 0.0233 \| 0.0292 \| 0.0561 \| 13.27 \|$" "$tmp/shaper_table.md" && ok \
    || bad "shaper_table.sh: the ZVD row is not issue 25's"
  grep -qE "^\| the untuned start .* \| 0.0466 \| 0.0975 \| 0.1766 \| 0.2712 \| 9.00 \|$" "$tmp/shaper_table.md" && ok \
    || bad "shaper_table.sh: the untuned row is not issue 25's"
  while IFS= read -r line; do
    grep -qF -- "$line" docs/usage.md || { bad "docs/usage.md lacks shaper_table.sh's row: $line"; break; }
  done < "$tmp/shaper_table.md"
else
  bad "scripts/shaper_table.sh failed: $(cat "$tmp/shaper_table.err")"
fi

# a tune with [scenarios]: the same files on 1 and 2 threads, scenarios.csv
# with every scenario at the start and the optimum, the objective the worst
# scenario's residual sway plus the time term; a bad aggregate is refused
cat > "$tmp/tune_sc.ini" <<'INI'
[study]
name = tune_sc
kind = tune
[sim]
duration = 22
rtol = 1e-4
atol = 1e-5
output_dt = 0.05
[drive2]
delta = 45 deg
move2.kind = quintic
move2.t0 = 1
move2.duration = 8
move2.delta = 45 deg
[drive3]
delta = 0
[drive5]
delta = 0
[metrics]
residual_window = 5
[scenarios]
rope.length = 2.5, 3.5
load.mass = 800, 1200
[variables]
drive2.move2.t0 = 1, 1, 8
[objective]
residual_sway = 1, max
t_drive_end = 0.002
[constraints]
tdr2_peak = <= 14000
[optimize]
algorithm = LN_COBYLA
maxeval = 6
starts = 2
seed = 1
INI
if "$exe" run "$tmp/tune_sc.ini" --threads 1 --out "$tmp/sc1" > /dev/null 2>&1 &&
   "$exe" run "$tmp/tune_sc.ini" --threads 2 --out "$tmp/sc2" > /dev/null 2>&1; then
  same=1
  for f in best.csv scenarios.csv history.csv compare.csv optimum.ini; do cmp -s "$tmp/sc1/$f" "$tmp/sc2/$f" || same=0; done
  [ $same = 1 ] && ok || bad "a tune with scenarios differs on 1 and 2 threads"
  [ "$(grep -c '^start,' "$tmp/sc1/scenarios.csv")" = 4 ] && [ "$(grep -c '^optimum,' "$tmp/sc1/scenarios.csv")" = 4 ] && ok \
    || bad "scenarios.csv: not 4 scenarios at the start and the optimum"
  f0=$(awk -F, '$1 == "objective" {print $3}' "$tmp/sc1/best.csv")
  awk -F, -v f="$f0" 'NR == 1 {for (i = 1; i <= NF; i++) if ($i == "residual_sway") c = i}
    $1 == "start" && $c > m {m = $c} END {d = m + 0.002 * 9 - f; exit !(d < 1e-9 && d > -1e-9)}' "$tmp/sc1/scenarios.csv" && ok \
    || bad "a tune with scenarios: the start's objective $f0 is not the worst residual sway + 0.002 x 9 s"
else
  bad "a tune with [scenarios] failed"
fi
# one start: its scenarios go over the threads inside each evaluation, the
# same files on 1 and 2 threads; a scenario that fails (the friction loop
# allowed one iteration) fails the point with the lowest failed scenario
# named, the same on any thread count
sed 's/^starts = 2/starts = 1/' "$tmp/tune_sc.ini" > "$tmp/tune_sc1.ini"
sed -e 's/^starts = 2/starts = 1/' -e 's/^maxeval = 6/maxeval = 2/' \
    -e 's/^load.mass = 800, 1200/friction.fp_maxit = 50, 1, 1\nfriction.fp_tol = 1e-14/' "$tmp/tune_sc.ini" > "$tmp/tune_scf.ini"
if "$exe" run "$tmp/tune_sc1.ini" --threads 1 --out "$tmp/sc11" > /dev/null 2>&1 &&
   "$exe" run "$tmp/tune_sc1.ini" --threads 2 --out "$tmp/sc12" > /dev/null 2>&1; then
  same=1
  for f in best.csv scenarios.csv history.csv; do cmp -s "$tmp/sc11/$f" "$tmp/sc12/$f" || same=0; done
  [ $same = 1 ] && ok || bad "one start's scenarios on 2 threads differ from 1 thread's"
else
  bad "a one-start tune with [scenarios] failed"
fi
"$exe" run "$tmp/tune_scf.ini" --threads 1 --out "$tmp/scf1" > /dev/null 2>&1
"$exe" run "$tmp/tune_scf.ini" --threads 2 --out "$tmp/scf2" > /dev/null 2>&1
grep -q 'scenario 1: CVODE gave up' "$tmp/scf1/history.csv" 2>/dev/null && cmp -s "$tmp/scf1/history.csv" "$tmp/scf2/history.csv" \
  && ok || bad "a failed scenario: not named as scenario 1 the same on 1 and 2 threads"
# a run that ends inside the residual window: check says so, and every
# evaluation of a tune scored on residual_sway fails naming sim.duration
# (not a residual sway of 0 over a window cut short)
sed -e 's/^duration = 22/duration = 9/' -e 's/^maxeval = 6/maxeval = 2/' "$tmp/tune_sc.ini" > "$tmp/tune_short.ini"
expect 0 "note: sim.duration = 9 s ends before the residual window after the drives" -- "$exe" check "$tmp/tune_short.ini"
"$exe" run "$tmp/tune_short.ini" --out "$tmp/tune_short" > /dev/null 2>&1
grep -q "residual_sway does not apply: the run ends at 9 s, before the residual window does .* sim.duration must be at least" \
  "$tmp/tune_short/history.csv" 2>/dev/null && ok || bad "a tune whose runs end inside the residual window: no sim.duration reason"
sed 's/^residual_sway = 1, max/residual_sway = 1, worst/' "$tmp/tune_sc.ini" > "$tmp/tune_sc_bad.ini"
expect 2 "tune_sc_bad.ini:27: objective.residual_sway: '1, worst': expected weight\[, max \| mean \| quantile\(q\)\]" -- "$exe" check "$tmp/tune_sc_bad.ini"

echo "test_cli: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
