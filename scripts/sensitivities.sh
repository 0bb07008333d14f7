#!/bin/sh
# Reproduces results/kerf-sensitivity-{hb1,lpc1}.* and
# results/two-car-sensitivity-{lpc1,hb3}.*: which numbers of the vehicle move its
# linear critical speed (HB1) and its nonlinear critical speed (LPC1, the
# lowest fold of cycles) most, by `bifur sensitivity` (adjoint of the Hopf
# system, left null vector of the fold's shooting matrix; no continuation
# per parameter). KERF: equilibria, then the README's simulated start to
# LPC1 (under a minute). The two-car train: from its committed HB3 branch
# results/two-car-hb3-po.json (continue from HB3 at defaults, then --resume;
# docs/thesis-chapter8.md), whose
# LPC1 at 29.54 m/s is the train's nonlinear critical speed, and from its
# equilibria results/two-car-eq.json, whose HB3 (90.99 m/s) is the KERF
# bogie's Hopf point, the same mode's linear one. Every run at
# default settings. Run from the project root; takes about 10 minutes, most
# of it the train (121 states: dense shooting for the fold's null vector).
set -e
bifur() { cargo run --quiet --release -- "$@"; }
out=results
tmp=$(mktemp -d)
bifur eq kerf-half-car --par V --range 5:200 -o "$tmp/kerf-eq.json"
bifur sensitivity kerf-half-car --from "$tmp/kerf-eq.json" --point HB1 --top 12 \
  -o $out/kerf-sensitivity-hb1.json
bifur continue kerf-half-car --from-simulation --at V=33 --x0 ws.y=0.003 --t-transient 20 \
  --direction down --par V --range 5:150 --max-points 35 -o "$tmp/kerf-po.json"
bifur sensitivity kerf-half-car --from "$tmp/kerf-po.json" --point LPC1 --top 12 \
  -o $out/kerf-sensitivity-lpc1.json
bifur sensitivity two-car-test-vehicle --from $out/two-car-hb3-po.json --point LPC1 --top 15 \
  -o $out/two-car-sensitivity-lpc1.json
bifur sensitivity two-car-test-vehicle --from $out/two-car-eq.json --point HB3 --top 15 \
  -o $out/two-car-sensitivity-hb3.json
rm -rf "$tmp"
