#!/usr/bin/env bash
# Compares two sets of `dragline track` CSVs numerically (what a change may move by rounding):
#
#   tools/compare_tracks.sh BEFORE_DIR AFTER_DIR [TOL]
#
# For each BEFORE_DIR/NAME.csv with an AFTER_DIR/NAME.csv, one line: the row counts, the largest
# absolute difference of the coordinates (the columns between `t` and the first `*_dot`, the
# inputs' values among them), of the velocities (the `*_dot` columns), the largest relative difference max|a - b| / max(1, |a|)
# of every other column except the diagnostics `residual`, `cond` and `iterations`, and the
# number of rows whose `iterations` differ. Fails (exit 1) when row counts differ or a
# coordinate moved by more than TOL (default 1e-12). `tools/baseline.sh` leaves its CSVs in the
# target directory's `baseline/`: copy that directory before a change, run the script after.
set -euo pipefail
export LC_ALL=C

[[ $# -ge 2 ]] || { echo "usage: tools/compare_tracks.sh BEFORE_DIR AFTER_DIR [TOL]" >&2; exit 2; }
before=$1 after=$2 tol=${3:-1e-12}
status=0
for a in "$before"/*.csv; do
    name=$(basename "$a")
    b=$after/$name
    [[ -f $b ]] || { echo "$name: missing in $after"; status=1; continue; }
    line=$(awk -F, -v tol="$tol" -v name="$name" '
        function abs(x) { return x < 0 ? -x : x }
        FNR == 1 {
            if (NR == 1) {
                for (i = 1; i <= NF; i++) head[i] = $i
                first_dot = 0
                for (i = 2; i <= NF; i++) if (head[i] ~ /_dot$/ && head[i] !~ /_ddot$/) { first_dot = i; break }
            }
            next
        }
        NR == FNR { rows_a++; for (i = 1; i <= NF; i++) va[FNR, i] = $i; next }
        {
            rows_b++
            for (i = 2; i <= NF; i++) {
                x = va[FNR, i]; y = $i
                if (head[i] == "iterations") { if (x != y) iter++; continue }
                if (head[i] == "residual" || head[i] == "cond") continue
                d = abs(x - y)
                if (x != y && (x == "NaN" || y == "NaN" || x ~ /inf/ || y ~ /inf/)) d = 1e300
                if (i < first_dot) { if (d > dq) dq = d }
                else if (head[i] ~ /_dot$/ && head[i] !~ /_ddot$/) { if (d > dqd) dqd = d }
                else { s = abs(x) > 1 ? abs(x) : 1; if (d / s > dother) dother = d / s }
            }
        }
        END {
            bad = (rows_a != rows_b) || (dq > tol)
            printf "%s: rows %d/%d, max|dq| %.3g, max|dqd| %.3g, other (rel) %.3g, iterations differ in %d rows%s\n", \
                name, rows_a, rows_b, dq, dqd, dother, iter, bad ? "  FAIL" : ""
            exit bad
        }' "$a" "$b") || status=1
    echo "$line"
done
exit $status
