#!/bin/sh
# Reproduces results/kerf-*: the KERF half car's equilibria with the linear
# critical speed (HB1), the same on the simple moving track, and HB1
# followed against the steering stiffness c_steering (the linear critical
# speed against c_steering, with the first Lyapunov coefficient along it).
# Every run at default settings. Run from the project root; takes about
# 10 s after the build.
set -e
bifur() { cargo run --quiet --release -- "$@"; }
out=results
mkdir -p "$out"
bifur eq kerf-half-car --par V --range 5:200 -o $out/kerf-eq.json
bifur eq kerf-half-car-track --par V --range 5:200 -o $out/kerf-track-eq.json
bifur fold2 kerf-half-car --from $out/kerf-eq.json --point HB1 --par V --par2 c_steering \
  --range2 5e4:1e6 -o $out/kerf-hb-vs-steering.json
bifur plot $out/kerf-hb-vs-steering.json -o $out/kerf-hb-vs-steering.png \
  --title "KERF half car: linear critical speed (HB) against steering stiffness"
