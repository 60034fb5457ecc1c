# accuracy.sh - sourced by bench_whole.sh and compare_speed.sh: the
# references and the two accuracy figures of a `cranesim simulate` run.
#   cs_references EXE DIR "MASSES" [ARGS]  RK4 at 1e-5 s for each load mass
#                                          into DIR/ref_<mass>, in parallel
#   cs_load_path REF RUN                   the largest distance of the load
#                                          between two runs' samples, mm
#   cs_peak_error REF RUN                  the largest relative error of the
#                                          four peak drive torques, %

cs_references() {
  local exe=$1 dir=$2 masses=$3 args=${4:-}
  for m in $masses; do echo "$m"; done | xargs -P "$(nproc)" -I{} sh -c \
    "\"$exe\" simulate $args --set sim.integrator=rk4 --set load.mass={} --out \"$dir/ref_{}\" > /dev/null 2>&1"
}

cs_load_path() {
  paste -d, <(grep -v '^#' "$1/timeseries.csv") <(grep -v '^#' "$2/timeseries.csv") | awk -F, '
    NR == 1 { n = NF / 2; for (i = 1; i <= n; i++) { if ($i == "xl") X = i; if ($i == "yl") Y = i; if ($i == "zl") Z = i } next }
    { d = sqrt(($X - $(n + X))^2 + ($Y - $(n + Y))^2 + ($Z - $(n + Z))^2); if (d > w) w = d }
    END { printf "%.4f\n", 1000 * w }'
}

cs_peak_error() {
  local worst=0 k a b
  for k in tdr2_peak tdr3_peak tdr4_peak tdr5_peak; do
    a=$(grep "^$k," "$1/metrics.csv" | cut -d, -f2); b=$(grep "^$k," "$2/metrics.csv" | cut -d, -f2)
    worst=$(awk -v a="$a" -v b="$b" -v w="$worst" 'BEGIN { e = 100 * (b / a - 1); if (e < 0) e = -e; print (e > w ? e : w) }')
  done
  printf "%.3f\n" "$worst"
}
