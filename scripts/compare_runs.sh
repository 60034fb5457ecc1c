#!/usr/bin/env bash
# compare_runs.sh - how far two runs of the same sweep differ, metric by
# metric: the largest relative difference over the cases both finished,
# |a - b| / max(|a|, |b|, 1e-3 max|column|) (the floor keeps metrics that are
# nearly zero in some cases from dominating).  For example, the same study
# with two integrators:
#   scripts/compare_runs.sh results/sweep_rk4 results/sweep_cvode
# With --exact A B, A and B are folders of results folders (as
# run_studies.sh writes them) or two results folders: every table (*.csv,
# *.md and optimum.ini, at any depth; not the manifests, reports and logs,
# which hold dates and wall times) must be byte-identical; it lists those
# that differ or are missing and exits 1 when any does.  With --exact
# --common, B may have more: each CSV table of B is cut to the columns of
# A's (by name) and, in long tables with a metric or name column, to A's
# metrics, before the bytes are compared; the .md tables (their layout may
# change) are not compared.  That checks a change that adds metrics leaves
# the old numbers bit for bit.
set -eu
common=0
if [ "${1:-}" = "--exact" ] && [ "${2:-}" = "--common" ]; then common=1; set -- --exact "${@:3}"; fi
project() { # A_FILE B_FILE: B cut to A's columns (and A's metrics in a long table)
  awk -F, 'FNR == 1 { file++ }
    file == 1 && FNR == 1 { na = NF; for (i = 1; i <= NF; i++) { want[$i] = i; if ($i == "metric" || $i == "name") ma = i }; next }
    file == 1 { if (ma) keep[$ma] = 1; next }
    FNR == 1 { same = NF == na; for (i = 1; i <= NF; i++) { if ($i in want) col[want[$i]] = i; if ($i == "metric" || $i == "name") mb = i; same = same && col[i] == i } }
    FNR > 1 && ma && mb && !($mb in keep) { next }
    same { print; next }
    { line = ""; for (i = 1; i <= na; i++) line = line (i > 1 ? "," : "") (col[i] ? $(col[i]) : ""); print line }' "$1" "$2"
}
if [ "${1:-}" = "--exact" ]; then
  [ $# -eq 3 ] || { echo "usage: compare_runs.sh --exact [--common] A B" >&2; exit 2; }
  a=$2; b=$3; n=0; bad=0
  list() { (cd "$1" && find . -type f \( -name '*.csv' -o -name '*.md' -o -name 'optimum.ini' \) \
             ! -name report.md ! -path '*/plots/*' | sort); }
  for f in $( (list "$a"; list "$b") | sort -u); do
    n=$((n + 1))
    if [ ! -f "$a/$f" ] || [ ! -f "$b/$f" ]; then echo "missing in one: $f"; bad=$((bad + 1))
    elif [ "$common" = 1 ] && [ "${f%.md}" != "$f" ]; then n=$((n - 1))
    elif [ "$common" = 1 ] && [ "${f%.csv}" != "$f" ]; then
      if ! project "$a/$f" "$b/$f" | cmp -s - "$a/$f"; then echo "differs: $f"; bad=$((bad + 1)); fi
    elif ! cmp -s "$a/$f" "$b/$f"; then echo "differs: $f"; bad=$((bad + 1)); fi
  done
  echo "$n tables compared, $bad differ"
  [ "$bad" -eq 0 ]
  exit
fi
[ $# -eq 2 ] || { echo "usage: compare_runs.sh RESULTS_A RESULTS_B | --exact A B" >&2; exit 2; }
for d in "$1" "$2"; do
  [ -f "$d/summary.csv" ] || { echo "compare_runs.sh: $d/summary.csv: no such file" >&2; exit 2; }
done
awk -F, '
  FNR == 1 {
    file++; ncol = NF
    for (i = 1; i <= NF; i++) { name[file, i] = $i; if ($i == "status") sc = i; if ($i == "reason") first = i + 1 }
    next
  }
  $sc != "ok" { next }
  { for (i = 1; i <= NF; i++) v[file, $1, i] = $i; ok[file, $1] = 1
    for (i = first; i <= NF; i++) if ($i != "" && (($i < 0 ? -$i : $i) > big[i])) big[i] = ($i < 0 ? -$i : $i) }
  END {
    if (!sc || !first) { print "compare_runs.sh: no status and reason columns" > "/dev/stderr"; exit 2 }
    skip["t_end"] = skip["steps"] = skip["settled"] = skip["fsz_min_support"] = 1
    printf "%-20s %14s %8s\n", "metric", "max rel. diff", "case"
    for (i = first; i <= ncol; i++) {
      if (name[1, i] in skip) continue
      worst = -1; wc = ""; n = 0
      for (k in ok) {
        split(k, kk, SUBSEP); if (kk[1] != 1 || !((2, kk[2]) in ok)) continue
        a = v[1, kk[2], i]; b = v[2, kk[2], i]
        if (a == "" || b == "") continue
        n++
        s = (a < 0 ? -a : a); t = (b < 0 ? -b : b); f = 1e-3 * big[i]
        den = s > t ? s : t; if (den < f) den = f
        r = den > 0 ? (a - b < 0 ? b - a : a - b) / den : 0
        if (r > worst) { worst = r; wc = kk[2] }
      }
      if (n) printf "%-20s %13.3g%% %8s\n", name[1, i], 100 * worst, wc
    }
  }' "$1/summary.csv" "$2/summary.csv"
