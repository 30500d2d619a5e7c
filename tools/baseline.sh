#!/usr/bin/env bash
# What a change that should not alter results must leave alone, and what it costs:
#
#   1. for every model in models/*.loop, the SHA-256 of the CSV of
#      `dragline track FILE --t-end 5 --dt 0.01` (a model that does not track to the end is
#      recorded by the exit code, with the hash of what it wrote, if anything); a model with free
#      degrees of freedom (`dof` > 0 in `check --json`) is run by `simulate` instead;
#   2. the instruction counts (callgrind) of the workloads of benches/profile.rs.
#
# Usage: tools/baseline.sh [tracks|counts]   (default: both)
# Results go to stdout, sorted, one line each: compare two runs with `diff`. Build output goes
# to stderr; files (CSVs, logs, callgrind profiles) only to the target directory's baseline/.
# Seconds once the release CLI and the profile bench are built (the first run builds them).
set -euo pipefail
export LC_ALL=C

cd "$(dirname "$0")/.."
what=${1:-all}
case $what in
    all | tracks | counts) ;;
    *)
        echo "usage: tools/baseline.sh [tracks|counts]" >&2
        exit 2
        ;;
esac

# The executable that `cargo ARGS` builds for the target named $1 (diagnostics go to stderr).
executable() {
    local name=$1
    shift
    cargo "$@" --message-format=json-render-diagnostics |
        sed -n "/\"reason\":\"compiler-artifact\"/{/\"name\":\"$name\"/s/.*\"executable\":\"\([^\"]*\)\".*/\1/p}"
}

target_dir=$(cargo metadata --format-version 1 --no-deps | sed 's/.*"target_directory":"\([^"]*\)".*/\1/')
out=$target_dir/baseline
mkdir -p "$out"

if [[ $what != counts ]]; then
    cli=$(executable dragline build --release -p dragline-cli)
    [[ -x $cli ]] || { echo "baseline.sh: no dragline executable" >&2; exit 1; }
    for model in models/*.loop; do
        name=$(basename "$model")
        csv=$out/${name%.loop}.csv
        rm -f "$csv"
        status=0
        # track fits models with as many constraints as coordinates; simulate the others
        sub=track
        "$cli" check "$model" --json 2>/dev/null | grep -q '"dof": 0,' || sub=simulate
        "$cli" $sub "$model" --t-end 5 --dt 0.01 --csv "$csv" >"$out/${name%.loop}.log" 2>&1 || status=$?
        hash=-
        [[ -f $csv ]] && hash=$(sha256sum <"$csv" | cut -d' ' -f1)
        if ((status == 0)); then
            echo "$hash  $name"
        else
            echo "$hash  $name  exit $status"
        fi
    done
fi

if [[ $what != tracks ]]; then
    bench=$(executable profile bench --bench profile --no-run)
    [[ -x $bench ]] || { echo "baseline.sh: no profile bench executable" >&2; exit 1; }
    for workload in dragline-track fourbar-newton paper-baumgarte paper-track paper-newton paper-newton-lazy paper-rk4 paper-rk4-last \
        reference-track reference-newton reference-rk4; do
        file=$out/$workload.callgrind
        valgrind --tool=callgrind --collect-atstart=no --toggle-collect='profile::measured*' \
            --callgrind-out-file="$file" "$bench" "$workload" 2>"$out/$workload.log" ||
            { cat "$out/$workload.log" >&2; exit 1; }
        count=$(sed -n 's/^totals: *\([0-9]*\).*/\1/p' "$file")
        [[ -n $count && $count != 0 ]] || { echo "baseline.sh: $workload: nothing counted" >&2; exit 1; }
        printf '%-16s %s\n' "$workload" "$(sed ':a;s/\B[0-9]\{3\}\>/,&/;ta' <<<"$count")"
    done
fi
