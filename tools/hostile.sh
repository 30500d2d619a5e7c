#!/usr/bin/env bash
# Hostile-input suite (issue 12): runs the `dragline` binary on inputs an attacker or a careless
# user could give, each case with a timeout and an expected exit code, and checks that no input
# file is changed (by hash) and no output target is replaced when it must not be.
# Usage: bash tools/hostile.sh PATH/TO/dragline
# Prints one counts line; exits non-zero when any count but `cases` is non-zero.
set -uo pipefail
BIN=$(realpath "${1:?usage: hostile.sh PATH/TO/dragline}")
cd "$(dirname "$0")/.."
T=${HOSTILE_TIMEOUT:-5}
W=$(mktemp -d "${TMPDIR:-/tmp}/dragline-hostile.XXXXXX")
trap 'rm -rf "$W"' EXIT
cases=0 panics=0 hangs=0 wrong=0 lost=0

# case EXPECTED_CODE NAME -- ARGS...   (files named in $GUARD must keep their hash)
GUARD=()
hash_all() { for f in "${GUARD[@]}"; do if [ -e "$f" ]; then stat -c '%F' "$f"; [ -f "$f" ] && sha256sum <"$f"; else echo missing; fi; done; }
case_() {
    local want=$1 name=$2; shift 3
    cases=$((cases + 1))
    local before; before=$(hash_all)
    if [ "${CLOSED_STDOUT:-}" = 1 ]; then
        timeout -k 2 "$T" "$BIN" "$@" </dev/null >&- 2>"$W/err"
    else
        timeout -k 2 "$T" "$BIN" "$@" </dev/null >"$W/out" 2>"$W/err"
    fi
    local rc=$?
    local after; after=$(hash_all)
    if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
        hangs=$((hangs + 1)); echo "HANG   $name: $*"
    elif [ $rc -eq 101 ] || grep -q panicked "$W/err" || [ $rc -gt 128 ]; then
        panics=$((panics + 1)); echo "PANIC  $name (exit $rc): $(head -c 300 "$W/err")"
    elif [ "$want" != any ] && [ $rc -ne "$want" ]; then
        wrong=$((wrong + 1)); echo "EXIT   $name: $rc, expected $want: $(head -c 300 "$W/err")"
    fi
    if [ "$before" != "$after" ]; then
        lost=$((lost + 1)); echo "FILE   $name: a guarded file changed"
    fi
    if ls -a "$W" "$W/d" 2>/dev/null | grep -q '\.tmp-'; then
        lost=$((lost + 1)); echo "TMP    $name: a temporary file was left"; rm -f "$W"/.*.tmp-* "$W"/d/.*.tmp-*
    fi
}

M=models/fourbar.loop
D=models/dragline.loop
cp $M "$W/model.loop"
sed 's/input theta2(t) = 2\*pi\*t/input theta2(t) supplied/' $M >"$W/sup.loop"
{ echo "t,value"; for k in $(seq 0 20); do awk -v k="$k" 'BEGIN{t=0.05*k; printf "%.17g,%.17g\n", t, 2*3.141592653589793*t}'; done; } >"$W/th.csv"
ln -s "$W/th.csv" "$W/th_link.csv"
ln -s "$W/model.loop" "$W/model_link.loop"
ln "$W/th.csv" "$W/th_hard.csv"
mkdir -p "$W/d"
GUARD=("$W/model.loop" "$W/sup.loop" "$W/th.csv" "$W/th_link.csv" "$W/model_link.loop" "$M" "$D")
SUP=("$W/sup.loop" --input "theta2=$W/th.csv")
RUN=(--t-end 1 --dt 0.1)

# --- item 8: outputs
mkfifo "$W/fifo"
(timeout 10 cat "$W/fifo" >/dev/null 2>&1 &) ; case_ 0 "csv to a FIFO" -- track $M "${RUN[@]}" --csv "$W/fifo"
[ -p "$W/fifo" ] || { lost=$((lost + 1)); echo "FILE   the FIFO was replaced"; }
if mknod "$W/null" c 1 3 2>/dev/null; then
    case_ 0 "csv to a device node (mknod c 1 3)" -- track $M "${RUN[@]}" --csv "$W/null"
    [ -c "$W/null" ] || { lost=$((lost + 1)); echo "FILE   the device node was replaced"; }
fi
for tgt in "$W/th.csv" "$W/th_link.csv" "$W/th_hard.csv" "$W/./d/../th.csv"; do
    for flag in --csv --json-out --plot; do
        case_ 3 "$flag naming an input ($tgt)" -- track "${SUP[@]}" "${RUN[@]}" $flag "$tgt"
    done
done
# the model file as an output keeps its exit 2 (an existing test holds it)
case_ 2 "--csv naming the model (supplied)" -- track "${SUP[@]}" "${RUN[@]}" --csv "$W/sup.loop"
case_ 2 "--csv naming the model" -- track "$W/model.loop" "${RUN[@]}" --csv "$W/model.loop"
case_ 2 "--csv naming the model through a symlink" -- track "$W/model.loop" "${RUN[@]}" --csv "$W/model_link.loop"
case_ 2 "--json-out naming the model by another spelling" -- integrate "$W/model.loop" --alpha 6 --beta 9 "${RUN[@]}" --json-out "$W/d/../model.loop"
case_ 2 "--plot naming the shipped model" -- track $M "${RUN[@]}" --plot $M
case_ 3 "--csv a directory" -- track $M "${RUN[@]}" --csv "$W/d"
case_ 3 "--csv in a missing directory" -- track $M "${RUN[@]}" --csv "$W/nope/x.csv"
case_ 0 "--csv with a 250-byte name" -- track $M "${RUN[@]}" --csv "$W/d/$(printf 'a%.0s' $(seq 250)).csv"
case_ 3 "--csv with a 300-byte name" -- track $M "${RUN[@]}" --csv "$W/d/$(printf 'b%.0s' $(seq 300)).csv"
case_ 0 "--csv to a regular file" -- track $M "${RUN[@]}" --csv "$W/d/out.csv"
CLOSED_STDOUT=1 case_ 3 "stdout closed (check)" -- check $M --json
CLOSED_STDOUT=1 case_ 3 "stdout closed (track)" -- track $M "${RUN[@]}"
# --- item 9: grids
case_ 2 "track --t-end 1e19 --dt 1" -- track $D --t-end 1e19 --dt 1
case_ 2 "track --t-end 1e300 --dt 1" -- track $D --t-end 1e300 --dt 1
case_ 2 "track --dt 1e-9 over 10 s" -- track $D --t-end 10 --dt 1e-9
case_ 2 "integrate --dt 5e-324" -- integrate $M --alpha 6 --beta 9 --t-end 10 --dt 5e-324
case_ 2 "integrate --method dopri --t-end 1e300" -- integrate $M --alpha 6 --beta 9 --method dopri --t-end 1e300 --dt 1e299
case_ 2 "integrate --method dopri --t-end 1e300 --dt 1" -- integrate $M --alpha 6 --beta 9 --method dopri --t-end 1e300 --dt 1
case_ 2 "integrate --t-end 1e19 --dt 1" -- integrate $D --alpha 6 --beta 9 --t-end 1e19 --dt 1
case_ 2 "report --dt 1e-9" -- report $M --t-end 10 --dt 1e-9 --out "$W/rep"
case_ 2 "report --t-end 1e300" -- report $M --t-end 1e300 --dt 1 --out "$W/rep"
case_ 2 "view --dt 1e-9" -- view $M --t-end 10 --dt 1e-9 --out "$W/v.html"
case_ 2 "view --t-end 1e300" -- view $M --t-end 1e300 --dt 1 --out "$W/v.html"
case_ 2 "--t0 -1e308 --t-end 1e308" -- track $M --t0 -1e308 --t-end 1e308 --dt 1e307
case_ 2 "--dt 0" -- track $M --t-end 1 --dt 0
case_ 2 "--dt -1" -- track $M --t-end 1 --dt -1
case_ 2 "--dt NaN" -- track $M --t-end 1 --dt NaN
case_ 2 "--dt inf" -- track $M --t-end 1 --dt inf
case_ 2 "--t-end before --t0" -- track $M --t0 2 --t-end 1 --dt 0.1
case_ 2 "--dt larger than the span" -- track $M --t-end 1 --dt 2
case_ 2 "--dt 1e-300" -- track $M --t-end 1 --dt 1e-300
case_ 2 "--t0 1e18 tiny span" -- track $M --t0 1e18 --t-end 1.0000000001e18 --dt 1
case_ 0 "--t-end 0 --dt 1 (one point)" -- track $M --t-end 0 --dt 1
case_ 2 "--dt empty" -- track $M --t-end 1 --dt ""
case_ 2 "--dt 0x10" -- track $M --t-end 1 --dt 0x10
case_ 2 "1e7+1 points" -- track $M --t-end 10000000 --dt 0.999999
# --- item 10: model files that are not regular files
mkfifo "$W/model_fifo.loop"
case_ 2 "model is a FIFO" -- check "$W/model_fifo.loop"
mknod "$W/zero" c 1 5 2>/dev/null && case_ 2 "model is a zero device (mknod c 1 5)" -- check "$W/zero"
mknod "$W/urandom" c 1 9 2>/dev/null && case_ 2 "model is a urandom device (mknod c 1 9)" -- check "$W/urandom"
case_ 2 "model is a directory" -- check "$W/d"
case_ 2 "model missing" -- check "$W/none.loop"
truncate -s 17M "$W/big.loop"; case_ 2 "model of 17 MiB" -- check "$W/big.loop"
case_ 2 "field data is a FIFO" -- track "$W/sup.loop" "${RUN[@]}" --input "theta2=$W/model_fifo.loop"
[ -e "$W/zero" ] && case_ 2 "field data is a zero device" -- track "$W/sup.loop" "${RUN[@]}" --input "theta2=$W/zero"
case_ 2 "field data is a directory" -- track "$W/sup.loop" "${RUN[@]}" --input "theta2=$W/d"
truncate -s 300M "$W/big.csv"; case_ 2 "field data of 300 MiB" -- track "$W/sup.loop" "${RUN[@]}" --input "theta2=$W/big.csv"
printf '\xff\xfe garbage' >"$W/bad.loop"; case_ 2 "model not UTF-8" -- check "$W/bad.loop"
head -c 4096 /dev/urandom >"$W/rand.loop"; case_ 2 "model of random bytes" -- check "$W/rand.loop"
printf 'mechanism x\n' >"$W/empty_mech.loop"; case_ any "model with no coordinates" -- track "$W/empty_mech.loop" "${RUN[@]}"
: >"$W/empty.loop"; case_ 2 "empty model" -- check "$W/empty.loop"
if command -v python3 >/dev/null; then
    python3 -c "print('mechanism deep'); print('param a = ' + '('*100000 + '1' + ')'*100000)" >"$W/deep.loop"; case_ 2 "deeply nested expression" -- check "$W/deep.loop"
    python3 -c "print('mechanism long'); print('param a = ' + '+'.join(['1']*200000))" >"$W/long.loop"; case_ any "a 200,000-term sum" -- check "$W/long.loop"
fi
tr '\n' '\r' <$M >"$W/cr.loop"; case_ 0 "model with lone CR line ends" -- check "$W/cr.loop"
sed 's/$/\r/' $M >"$W/crlf.loop"; case_ 0 "model with CRLF line ends" -- check "$W/crlf.loop"
{ printf '\xef\xbb\xbf'; cat $M; } >"$W/bom.loop"; case_ 0 "model with a BOM" -- check "$W/bom.loop"
# --- item 11: field data, lists, numbers
csv() { printf "$1" >"$W/c.csv"; case_ "$2" "field data: $3" -- track "$W/sup.loop" "${RUN[@]}" --input "theta2=$W/c.csv"; }
ramp() { local e=$1; printf "t,value$e"; for k in $(seq 0 10); do printf "%s,%s$e" "0.$k" "$k"; done | sed 's/0\.10,/1,/'; }
ramp '\n' | sed '1s/^/\xef\xbb\xbf/' >"$W/bom.csv"; case_ 0 "field data with a BOM" -- track "$W/sup.loop" "${RUN[@]}" --input "theta2=$W/bom.csv"
ramp '\r' >"$W/cr.csv"; case_ 0 "field data with lone CR line ends" -- track "$W/sup.loop" "${RUN[@]}" --input "theta2=$W/cr.csv"
ramp '\r\n' >"$W/crlf.csv"; case_ 0 "field data with CRLF line ends" -- track "$W/sup.loop" "${RUN[@]}" --input "theta2=$W/crlf.csv"
csv 't,value\n0,0\n0.5,\0001\n1,6\n' 2 "a NUL inside a cell"
grep -q 'c.csv:3: error' "$W/err" || { wrong=$((wrong + 1)); echo "MSG    NUL cell without FILE:LINE"; }
csv 't,value\n0,0\n0.5,1e999\n1,6\n' 2 "a value that overflows to infinity"
grep -q 'c.csv:3: error' "$W/err" || { wrong=$((wrong + 1)); echo "MSG    overflow without FILE:LINE"; }
csv 't,value\n0,0\n1e400,1\n' 2 "a time that overflows"
csv 't,value\n0,0\n0.5,NaN\n1,6\n' 2 "NaN"
csv 't,value\n0,0\n0.5,inf\n1,6\n' 2 "inf"
csv 't,value\n0,0\n' 2 "one sample"
csv '' 2 "empty"
csv 't,value\n1,0\n0,1\n' 2 "decreasing times"
csv 't,value\n0,0\n0,1\n1,2\n' 2 "repeated time"
csv 'value\n0\n1\n' 2 "no t column"
csv 't,value\n0,0\n0.5\n1,6\n' 2 "a short row"
csv 't,value\n0,0\n1,6,7,8,9\n' 0 "extra cells"
csv 't,value\n0,0\n0.5,\xff\n1,6\n' 2 "invalid UTF-8"
csv 't,value\n1e299,0\n1e300,1\n' 2 "data not covering the run (huge times)"
grep -Eq '[0-9]{20}' "$W/err" && { wrong=$((wrong + 1)); echo "MSG    a 20+ digit number: $(head -c 200 "$W/err")"; }
case_ 2 "--input without =" -- track "$W/sup.loop" "${RUN[@]}" --input "theta2"
case_ 2 "--input of an undeclared name" -- track "$W/sup.loop" "${RUN[@]}" --input "nope=$W/th.csv"
case_ 2 "no --input for a supplied input" -- track "$W/sup.loop" "${RUN[@]}"
case_ 2 "eval --q 1,,,,1" -- eval $M --q 1,,,,1
case_ 2 "eval --q 1," -- eval $M --q 1,
case_ 2 "eval --q ,1" -- eval $M --q ,1
case_ 2 "eval --q one value" -- eval $M --q 1
case_ 2 "eval --q NaN,1" -- eval $M --q NaN,1
case_ 2 "eval --q 1e999,1" -- eval $M --q 1e999,1
case_ 0 "eval --q 1e300,1" -- eval $M --q 1e300,1
case_ 2 "eval --q with a NUL-like text" -- eval $M --q "$(printf '1\t,1x')"
case_ 2 "solve --q0 1,,1" -- solve $M --q0 1,,1
case_ 2 "--set without =" -- solve $M --set a
case_ 2 "--set unknown" -- solve $M --set nope=1
case_ 2 "--set inf" -- solve $M --set a=inf
case_ any "--set a=1e300" -- solve $M --set a=1e300
case_ 2 "--alpha NaN" -- integrate $M --alpha NaN --beta 9 "${RUN[@]}"
case_ 2 "integrate --qd0 without --as-given" -- integrate $M --alpha 6 --beta 9 "${RUN[@]}" --qd0 1,1
case_ 2 "unknown flag" -- track $M --frobnicate
case_ 2 "unknown subcommand" -- frobnicate
case_ 2 "expand --emit nonsense" -- expand $M --emit nonsense
case_ 0 "expand | head (closed pipe)" -- expand $M
cases=$((cases + 1))
timeout -k 2 "$T" "$BIN" expand $M 2>"$W/err" | head -c 1 >/dev/null
rc=${PIPESTATUS[0]}
[ "$rc" -eq 0 ] || { wrong=$((wrong + 1)); echo "EXIT   expand | head -c 1: $rc, expected 0: $(head -c 200 "$W/err")"; }
# --- output collisions and FIFOs nobody reads
rm -f "$W/d/x"; ln -s "$W/d/x" "$W/d/xlink"
case_ 3 "--csv x --json-out x" -- track $M "${RUN[@]}" --csv "$W/d/x" --json-out "$W/d/x"
case_ 3 "--csv x --json-out ./x" -- track $M "${RUN[@]}" --csv "$W/d/x" --json-out "$W/d/./x"
case_ 3 "--csv x --json-out ../d/x" -- track $M "${RUN[@]}" --csv "$W/d/x" --json-out "$W/d/../d/x"
case_ 3 "--csv x --json-out dangling symlink to x" -- track $M "${RUN[@]}" --csv "$W/d/x" --json-out "$W/d/xlink"
case_ 3 "--csv x --plot x" -- track $M "${RUN[@]}" --csv "$W/d/x" --plot "$W/d/x"
case_ 3 "integrate --json-out x --plot x" -- integrate $M --alpha 6 --beta 9 "${RUN[@]}" --json-out "$W/d/x" --plot "$W/d/x"
[ -e "$W/d/x" ] && { lost=$((lost + 1)); echo "FILE   a colliding output was written"; }
echo keep >"$W/d/x"; ln "$W/d/x" "$W/d/xhard"; GUARD+=("$W/d/x")
case_ 3 "--csv x --json-out symlink to existing x" -- track $M "${RUN[@]}" --csv "$W/d/x" --json-out "$W/d/xlink"
case_ 3 "--csv x --json-out hard link to x" -- track $M "${RUN[@]}" --csv "$W/d/x" --json-out "$W/d/xhard"
case_ 3 "--csv x --json-out x --plot x" -- track $M "${RUN[@]}" --csv "$W/d/x" --json-out "$W/d/x" --plot "$W/d/x"
unset 'GUARD[-1]'
case_ 0 "--csv and --json-out distinct" -- track $M "${RUN[@]}" --csv "$W/d/o1" --json-out "$W/d/o2"
if [ -c "$W/null" ]; then
    case_ 0 "--csv and --json-out the same character device" -- track $M "${RUN[@]}" --csv "$W/null" --json-out "$W/null"
fi
mkfifo "$W/lonely"
case_ 3 "--csv a FIFO nobody reads" -- track $M "${RUN[@]}" --csv "$W/lonely"
case_ 3 "--json-out a FIFO nobody reads" -- integrate $M --alpha 6 --beta 9 "${RUN[@]}" --json-out "$W/lonely"
mkdir -p "$W/rfifo2"; mkfifo "$W/rfifo2/index.html"
case_ 3 "report index.html a FIFO nobody reads" -- report $M --t-end 1 --dt 0.1 --out "$W/rfifo2"
[ -p "$W/lonely" ] || { lost=$((lost + 1)); echo "FILE   the FIFO was replaced"; }
(timeout 5 cat "$W/lonely" >/dev/null 2>&1 &); case_ 3 "--csv F --json-out F, F a FIFO with a reader" -- track $M "${RUN[@]}" --csv "$W/lonely" --json-out "$W/lonely"
case_ 2 "--csv empty name" -- track $M "${RUN[@]}" --csv ""
case_ 3 "--json-out /" -- track $M "${RUN[@]}" --json-out /
if command -v python3 >/dev/null; then
    python3 -c "import socket,sys; s=socket.socket(socket.AF_UNIX); s.bind(sys.argv[1])" "$W/sock" 2>/dev/null
    [ -S "$W/sock" ] && case_ 3 "--csv a socket" -- track $M "${RUN[@]}" --csv "$W/sock"
fi
# --- item 2: singular solve
cat >"$W/implied.loop" <<'LOOP'
mechanism implied
param a = 0.05
param b = 0.20
param c = 0.15
param d = 0.18
coord theta2 = 0.5
coord theta3 = 0.4 in -pi .. pi
coord theta4 = 1.4 in -pi .. pi
point O2 = origin
point O4 = O2 + (d, 0)
point A = O2 + polar(a, theta2)
point B = A + polar(b, theta3)
loop closure: B == O4 + polar(c, theta4)
constraint cosines: dist(A, O4 + polar(c, theta4)) = b
LOOP
case_ 1 "solve on a rank-deficient square system (a four-bar with one implied row)" -- solve "$W/implied.loop"
grep -q "dependent: cosines" "$W/err" || { wrong=$((wrong + 1)); echo "MSG    singular solve without the dependent row"; }
grep -q "qd =" "$W/out" && { wrong=$((wrong + 1)); echo "MSG    singular solve printed qd"; }
case_ 1 "solve --json on a rank-deficient square system" -- solve "$W/implied.loop" --json
grep -q '"singular": true' "$W/out" || { wrong=$((wrong + 1)); echo "MSG    singular solve --json without singular: true"; }
case_ 1 "solve the law-of-cosines dragline (Eq. 3)" -- solve models/dragline_eq3.loop
case_ 0 "solve a regular four-bar" -- solve $M
case_ 1 "track the rank-deficient system" -- track "$W/implied.loop" "${RUN[@]}"
# --- item 3: integrate past the end of the solution set
printf 'mechanism ending\ncoord x = 1\nconstraint c: sqrt(x) = 1 - t\n' >"$W/sqrt.loop"
case_ 1 "integrate past the end of the solution set (sqrt(x) = 1 - t to t = 2)" -- integrate "$W/sqrt.loop" --alpha 10 --beta 25 --t-end 2 --dt 0.01 --csv "$W/d/sqrt.csv"
[ -s "$W/d/sqrt.csv" ] || { lost=$((lost + 1)); echo "FILE   the points before the stop were not written"; }
case_ 1 "integrate --method dopri past the end" -- integrate "$W/sqrt.loop" --alpha 10 --beta 25 --t-end 2 --dt 0.01 --method dopri
case_ 1 "track past the end" -- track "$W/sqrt.loop" --t-end 2 --dt 0.01
case_ 1 "integrate past the end --max-residual 1e-3" -- integrate "$W/sqrt.loop" --alpha 10 --beta 25 --t-end 2 --dt 0.01 --max-residual 1e-3
case_ 0 "integrate to t = 0.9 (before the end)" -- integrate "$W/sqrt.loop" --alpha 10 --beta 25 --t-end 0.9 --dt 0.01
case_ 0 "the paper's inconsistent start (--as-given, max|G| = 9.96) runs to the end" -- integrate $D --alpha 6 --beta 9 --t-end 10 --dt 0.01 --as-given
case_ 0 "the paper's inconsistent start, gains (1, 0.25)" -- integrate $D --alpha 1 --beta 0.25 --t-end 10 --dt 0.01 --as-given
case_ 2 "--max-residual 0" -- integrate $M --alpha 6 --beta 9 "${RUN[@]}" --max-residual 0
case_ 2 "--max-residual -1" -- integrate $M --alpha 6 --beta 9 "${RUN[@]}" --max-residual -1
case_ 2 "--max-residual NaN" -- integrate $M --alpha 6 --beta 9 "${RUN[@]}" --max-residual NaN
case_ 2 "--max-residual inf" -- integrate $M --alpha 6 --beta 9 "${RUN[@]}" --max-residual inf
case_ 1 "integrate with negative gains (the error grows)" -- integrate $M --alpha -6 --beta 9 --t-end 10 --dt 0.01 --as-given
# --- item 4: equilibrium multipliers from the file alone
printf 'mechanism hanging_point\nparam L = 2\ncoord x = 0.3\ncoord y = -1.5\ncoord z = 0.2\npoint A = (0, 0, 0)\npoint P = (x, y, z)\nconstraint rope: dist(A, P) = L\nequilibrium hanging: minimize y(P)\n' >"$W/rope.loop"
case_ 0 "point on a rope: equilibrium with two free degrees of freedom" -- solve "$W/rope.loop"
case_ 0 "point on a rope with --q0 including lambda.rope" -- solve "$W/rope.loop" --q0 0.1,-1.9,0.1,1
case_ 2 "point on a rope with --q0 missing lambda.rope" -- solve "$W/rope.loop" --q0 0.1,-1.9,0.1
# --- item 6: contradictory rows, singular starts
{ cat $M; echo 'constraint pin: theta4 = 3.0'; } >"$W/pin.loop"
case_ 0 "check a contradictory extra row (pin: theta4 = 3.0)" -- check "$W/pin.loop"
grep -q "contradictory: pin" "$W/out" || { wrong=$((wrong + 1)); echo "MSG    pin not called contradictory: $(head -c 300 "$W/out")"; }
case_ 0 "check a redundant row (Eq. 3)" -- check models/dragline_eq3.loop
grep -q "dependent: eq3" "$W/out" || { wrong=$((wrong + 1)); echo "MSG    eq3 not dependent"; }
case_ 2 "solve a contradictory model (not square)" -- solve "$W/pin.loop"
case_ 4 "track --stop-on-bound" -- track $D --t-end 10 --dt 0.01 --stop-on-bound
# --- more arguments
case_ 2 "solve --t NaN" -- solve $M --t NaN
case_ 2 "solve --t 1e400" -- solve $M --t 1e400
case_ 2 "solve --t empty" -- solve $M --t ""
case_ 2 "solve --q0 NaN" -- solve $M --q0 NaN,1
case_ 2 "eval --qd 1,,1" -- eval $M --q 0.3,1.2 --qd 1,,1
case_ 2 "integrate --qd0 1,,1" -- integrate $M --alpha 6 --beta 9 "${RUN[@]}" --as-given --qd0 1,,1
case_ 2 "--alpha 1e999" -- integrate $M --alpha 1e999 --beta 9 "${RUN[@]}"
case_ 2 "integrate --method nonsense" -- integrate $M --alpha 6 --beta 9 "${RUN[@]}" --method nonsense
case_ 2 "--input twice for one input" -- track "${SUP[@]}" "${RUN[@]}" --input "theta2=$W/th.csv"
# --- model errors (exit 2): duplicate names, non-finite constants, names Rust cannot spell
bad() { printf "$2" >"$W/bad.loop"; case_ 2 "model: $1" -- check "$W/bad.loop"; }
bad "two constraint c: lines" 'mechanism m\ncoord x = 1\nconstraint c: x = 1\nconstraint c: x = 2\n'
bad "a loop and a constraint named c" 'mechanism m\ncoord x = 1\ncoord y = 1\nloop c: (x, y) == (1, 1)\nconstraint c: x = 2\n'
bad "bound 0/0 <= x" 'mechanism m\ncoord x = 1\nconstraint c: x = 1\nbound 0/0 <= x\n'
bad "bound 1e308*10 <= x" 'mechanism m\ncoord x = 1\nconstraint c: x = 1\nbound 1e308*10 <= x\n'
bad "coord x = 1e308*10" 'mechanism m\ncoord x = 1e308*10\nconstraint c: x = 1\n'
bad "a range 5 .. -5" 'mechanism m\ncoord x = 0 in 5 .. -5\nconstraint c: x = 1\n'
bad "param self = 1" 'mechanism m\nparam self = 1\ncoord x = 1\nconstraint c: x = 1\n'
bad "mechanism self_" 'mechanism self_\ncoord x = 1\nconstraint c: x = 1\n'
printf 'mechanism kw\nparam type = 2\ncoord x = 1\nconstraint c: x = type\n' >"$W/kw.loop"
case_ 0 "expand a model with param type = 2" -- expand "$W/kw.loop"
echo "cases=$cases panics=$panics hangs=$hangs wrong_exit=$wrong lost_or_corrupted=$lost"
[ $((panics + hangs + wrong + lost)) -eq 0 ]
