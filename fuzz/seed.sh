#!/bin/sh
# Builds the seed corpora from ../models/*.loop and seeds/*.loop (run from fuzz/).
# parse_check: the files as they are. evaluate: each file, a NUL, then number bytes
# (see fuzz_targets/evaluate.rs): none (every value its default), and a few small ones.
set -e
cd "$(dirname "$0")"
mkdir -p corpus/parse_check corpus/evaluate
for f in ../models/*.loop seeds/*.loop; do
    b=$(basename "$f" .loop)
    cp "$f" "corpus/parse_check/$b.loop"
    { cat "$f"; printf '\000'; } > "corpus/evaluate/$b-defaults"
    # t = 1/64*64 = 1.0 (tag 1, i16 64), then q[0] special pi (tag 2, index 6), q[1] zero (tag 2, 0)
    { cat "$f"; printf '\000\001\100\000\002\006\002\000'; } > "corpus/evaluate/$b-small"
    # t = NaN, q[0] = inf, q[1] = -0.0
    { cat "$f"; printf '\000\002\016\002\014\002\001'; } > "corpus/evaluate/$b-special"
done
echo "parse_check: $(ls corpus/parse_check | wc -l) seeds, evaluate: $(ls corpus/evaluate | wc -l) seeds"
