#!/bin/sh
# Reproduces results/two-car-*: the linear stability of the two-car test
# train (problems/two-car-test-vehicle*.json, thesis chapter 8):
# - the equilibria over 5-150 m/s at c_steering = 300 kN/m, leading and
#   trailing KERF bogie, with every Hopf point's mode named by body
#   (the printed "mode:" and the branch files' mode_shares);
# - the largest real part of the eigenvalues over (c_steering on a log
#   axis, V) on UIC60 at 1:40 and at 1:20: our figs 8.7/8.8 (the thesis's
#   DSB45 rail is not public; see docs/thesis-chapter8.md);
# - the transient map of ws1 and car1 3-4 s after a 4 mm disturbance of the
#   KERF frame (figs 8.11-8.14), on a coarse 9 x 12 grid.
# Run from the project root; takes about 6 minutes after the build.
set -e
bifur() { cargo run --quiet --release -- "$@"; }
out=results
bifur eq two-car-test-vehicle --par V --range 5:150 -o "$out/two-car-eq.json" \
  | tee "$out/two-car-eq.txt"
bifur eq two-car-test-vehicle-1-20 --par V --range 5:150 -o "$out/two-car-1-20-eq.json" \
  | tee "$out/two-car-1-20-eq.txt"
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
bifur eigmap two-car-test-vehicle-1-20 --par c_steering --range 1e4:1e7 --log --steps 30 \
  --par2 V --range2 5:120 --steps2 23 -o "$out/two-car-1-20-eigmap.json"
bifur plot "$out/two-car-1-20-eigmap.json" -o "$out/two-car-1-20-eigmap.png" \
  --title "two-car train, UIC60 1:20: largest real part of the eigenvalues"
bifur transient two-car-test-vehicle --par c_steering --range 1e4:1e7 --log --steps 8 \
  --par2 V --range2 10:120 --steps2 11 --disturb kerf.y=0.004 --t 3 --window 1 \
  --observe ws1.y,car1.y --rtol 1e-6 --atol 1e-9 -o "$out/two-car-transient.json" \
  || [ $? -eq 3 ]   # exit 3: some cells failed (wheelsets leaving the table at 120 m/s)
for state in ws1.y car1.y; do
  bifur plot "$out/two-car-transient.json" --y "$state" -o "$out/two-car-transient-$state.png" \
    --title "two-car train, UIC60 1:40: max |$state| 3-4 s after 4 mm of kerf.y"
done
