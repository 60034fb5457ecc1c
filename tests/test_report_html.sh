#!/usr/bin/env bash
# test_report_html.sh CRANESIM - report.html in a real browser: a small
# sweep with and without friction, its figures (scripts/plot.sh), then
# Debian's chromium loads report.html headless (make test installs it) and
# the rendered DOM must hold every figure inline, every table of report.md,
# the whole summary sorted by the page's script (opened with #sort=), and
# no external URL.
set -u
exe=$(cd "$(dirname "${1:-./cranesim}")" && pwd)/$(basename "${1:-./cranesim}")
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0
ok()  { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL test_report_html: $*" >&2; }
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  bad "chromium is missing: make test installs it (TEST_DEBS)"
  echo "test_report_html: $pass passed, $fail failed"; exit 1
fi
printf '[study]\nname = html\nkind = sweep\ncompare = friction\n[sim]\nduration = 12\nintegrator = cvode\n[sweep]\nmode = grid\nload.mass = 500, 1500\nrope.length = 2, 4\n' > "$tmp/html.ini"
"$exe" run "$tmp/html.ini" --out "$tmp/r" > "$tmp/run.log" 2>&1 && ok || bad "the sweep failed: $(tail -3 "$tmp/run.log")"
"$here/../scripts/plot.sh" "$tmp/r" "$exe" > "$tmp/plot.log" 2>&1 && ok || bad "plot.sh failed: $(tail -3 "$tmp/plot.log")"
html="$tmp/r/report.html"
[ -s "$html" ] && ok || bad "no report.html"
# no external reference in the file itself
grep -qE '(src|href)="[^d#]|://|url\(' "$html" && bad "report.html refers to something outside it: $(grep -oE '(src|href)="[^d#][^"]{0,40}|[a-z]+://[^" ]{0,40}' "$html" | head -3)" || ok
# the browser's DOM, sorted by case descending through the page's script
timeout 120 "$browser" --headless --no-sandbox --disable-gpu --user-data-dir="$tmp/profile" \
  --dump-dom "file://$html#sort=summary:0:desc" > "$tmp/dom.html" 2> "$tmp/browser.log"
[ -s "$tmp/dom.html" ] && ok || bad "chromium rendered nothing: $(tail -3 "$tmp/browser.log")"
npng=$(ls "$tmp/r/plots"/*.png 2>/dev/null | wc -l)
nimg=$(grep -o '<img [^>]*src="data:image/png;base64,[A-Za-z0-9+/=]\{100,\}"' "$tmp/dom.html" | wc -l)
[ "$npng" -ge 8 ] && [ "$nimg" -eq "$npng" ] && ok || bad "$nimg inline figures in the DOM for $npng figures in plots/"
# every markdown table of report.md is a table, plus the whole summary
nmd=$(awk '/^[|]/ { if (!t) n++; t = 1; next } { t = 0 } END { print n }' "$tmp/r/report.md")
ntab=$(grep -o '<table class="sortable"' "$tmp/dom.html" | wc -l)
[ "$ntab" -eq $((nmd + 1)) ] && ok || bad "$ntab tables in the DOM, report.md has $nmd (+1 the summary)"
[ "$(grep -o 'data-sortable="ready"' "$tmp/dom.html" | wc -l)" -eq "$ntab" ] && ok || bad "the sorting script did not run on every table"
grep -q '<h3>Friction effect</h3>' "$tmp/dom.html" && grep -q '<td>tdr2_peak</td><td>N m</td>' "$tmp/dom.html" && ok || bad "no friction-effect table in the DOM"
grep -q '<th[^>]*>max_sway \[deg\]</th>' "$tmp/dom.html" && ok || bad "the summary's angles are not in degrees"
# the whole summary came sorted by case, 7 down to 0
order=$(sed -n '/id="summary"/,/<\/table>/p' "$tmp/dom.html" | grep -o '<tr><td>[0-9]*</td>' | sed 's/[^0-9]//g' | tr '\n' ' ')
[ "$order" = "7 6 5 4 3 2 1 0 " ] && ok || bad "the summary is not sorted by case, descending: $order"
grep -q 'id="summary"[^>]*data-sorted="0:desc"' "$tmp/dom.html" && ok || bad "the summary does not say how it is sorted"
# a sweep whose report has no figures yet still makes a page
"$exe" report "$tmp/r" > /dev/null && ok || bad "cranesim report failed"
echo "test_report_html: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
