#!/usr/bin/env bash
# update_docs.sh [CRANESIM] [--check] - regenerate what is generated from the
# code: docs/reference.md (parameters, metrics, time-series columns) and
# studies/models/default_crane.ini.  With --check nothing is written: it
# exits 1 and names the file when one is out of date (make test runs this).
set -eu
exe=./cranesim; check=0
for a in "$@"; do
  case $a in --check) check=1 ;; *) exe=$a ;; esac
done
cd "$(dirname "$0")/.."
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/reference.md" <<TXT
# Reference: parameters, metrics, time-series columns

Generated from the code (\`cranesim params --markdown\`, \`cranesim metrics
--markdown\`, \`cranesim columns --markdown\`); \`make test\` checks that these
tables are the program's. To regenerate: \`scripts/update_docs.sh\`.

## Parameters

One registry (\`src/engine/params.c\`) holds every parameter; model files, study
files, \`--set\`, sweeps, fits and \`cranesim params\` all use it.

$("$exe" params --markdown)

## Metrics

The rows of \`metrics.csv\` and the metric columns of \`summary.csv\`, in
order (the list \`CS_METRIC_LIST\` in \`include/cranesim/cs_metrics.h\`).

$("$exe" metrics --markdown)

## Time-series columns

The columns of \`timeseries.csv\` (and of every case's time series), in order
(the list \`CS_TS_LIST\` in \`include/cranesim/cs_timeseries.h\`); they are also the
channels a crane fit can use.

$("$exe" columns --markdown)
TXT
"$exe" params --ini > "$tmp/default_crane.ini"
stale=0
for pair in "reference.md docs/reference.md" "default_crane.ini studies/models/default_crane.ini"; do
  set -- $pair
  if ! cmp -s "$tmp/$1" "$2"; then
    if [ "$check" = 1 ]; then echo "$2 is out of date: run scripts/update_docs.sh" >&2; stale=1
    else cp "$tmp/$1" "$2"; echo "updated $2"; fi
  fi
done
exit $stale
