#!/bin/sh
# Reproduces results/two-car-*: the linear stability of the two-car test
# train (problems/two-car-test-vehicle*.json, thesis chapter 8):
# - the equilibria over 5-150 m/s at c_steering = 300 kN/m, leading and
#   trailing KERF bogie, with every Hopf point's mode named by body
#   (the printed "mode:" and the branch files' mode_shares);
# - the largest real part of the eigenvalues over (c_steering on a log
#   axis, V): our figs 8.7/8.8 (UIC60 at 1:40 only; see docs/thesis-chapter8.md).
# Run from the project root; takes about 20 s after the build.
set -e
bifur() { cargo run --quiet --release -- "$@"; }
out=results
bifur eq two-car-test-vehicle --par V --range 5:150 -o "$out/two-car-eq.json" \
  | tee "$out/two-car-eq.txt"
bifur eq two-car-test-vehicle-trailing --par V --range 5:150 \
  -o "$out/two-car-trailing-eq.json" | tee "$out/two-car-trailing-eq.txt"
for c in 1e4 1e5 1e6 1e7 1e8; do
  echo "c_steering = $c N/m:"
  bifur eq two-car-test-vehicle --par V --range 5:150 --set c_steering=$c \
    -o /tmp/two-car-eq-$c.json | grep -E "^  HB"
done | tee "$out/two-car-hopf-vs-steering.txt"
bifur eigmap two-car-test-vehicle --par c_steering --range 1e4:1e7 --log --steps 30 \
  --par2 V --range2 5:120 --steps2 23 -o "$out/two-car-eigmap.json"
bifur plot "$out/two-car-eigmap.json" -o "$out/two-car-eigmap.png" \
  --title "two-car train, UIC60 1:40: largest real part of the eigenvalues"
