#!/bin/sh
# Makes docs/images/bautin.png, the README's picture: equilibria and periodic
# orbits of the Bautin normal form by continuation, with a downward sweep
# (brute-force time integration) over them. Run from the project root.
set -e
bifur() { cargo run --quiet --release -- "$@"; }
out=$(mktemp -d)
bifur eq bautin --par mu --range -0.5:0.5 -o "$out/eq.json" > /dev/null
bifur continue bautin --par mu --range -0.5:0.5 --from "$out/eq.json" --point HB1 -o "$out/po.json" > /dev/null
bifur sweep bautin --par mu --from 0.3 --to -0.4 --step 0.01 --x0 x=1 --transient 150 --record 20 -o "$out/sweep.json" > /dev/null
bifur plot "$out/eq.json" "$out/po.json" "$out/sweep.json" -o docs/images/bautin.png \
  --title "Bautin normal form (beta = 1): continuation and a downward sweep" --y-label "x, max x over the orbit"
rm -r "$out"
