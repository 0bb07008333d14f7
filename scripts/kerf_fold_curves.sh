#!/bin/sh
# Reproduces results/kerf-fold-vs-mu.* and results/kerf-fold-vs-yaw-damping.*:
# the KERF half car's nonlinear critical speed (its fold of cycles LPC1)
# followed against the adhesion mu over [0.1, 0.4] and against the yaw
# damping (fraction of nominal) over [0.1, 2]. First the README's simulated
# start reaches LPC1 (28.99 m/s at mu = 0.3, under a minute); then fold2
# follows it (a few seconds per point with the exact vehicle Jacobian).
# Every run at default settings (`--max-points 35` is a budget: it ends the
# first branch some orbits past its fold). Run from the project root;
# takes about 6 minutes.
set -e
bifur() { cargo run --quiet --release -- "$@"; }
out=results
tmp=$(mktemp -d)
bifur continue kerf-half-car --from-simulation --at V=33 --x0 ws.y=0.003 --t-transient 20 \
  --direction down --par V --range 5:150 --max-points 35 -o "$tmp/kerf-po.json"
bifur fold2 kerf-half-car --from "$tmp/kerf-po.json" --point LPC1 --par V --par2 mu \
  --range2 0.1:0.4 --range 5:150 -o $out/kerf-fold-vs-mu.json
bifur fold2 kerf-half-car --from "$tmp/kerf-po.json" --point LPC1 --par V --par2 yaw_damping \
  --range2 0.1:2 --range 5:150 -o $out/kerf-fold-vs-yaw-damping.json
bifur plot $out/kerf-fold-vs-mu.json -o $out/kerf-fold-vs-mu.png \
  --title "KERF half car: nonlinear critical speed (LPC1) against adhesion"
bifur plot $out/kerf-fold-vs-yaw-damping.json -o $out/kerf-fold-vs-yaw-damping.png \
  --title "KERF half car: nonlinear critical speed (LPC1) against yaw damping"
rm -rf "$tmp"
