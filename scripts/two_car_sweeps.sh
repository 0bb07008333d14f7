#!/bin/sh
# Reproduces results/two-car-sweep-*: brute-force ramps of the two-car train
# (thesis figs 8.3-8.6 are brute-force diagrams of ws1's largest lateral
# displacement against V), laid over the continuation of the KERF bogie's
# branch (results/two-car-hb3-po.json), on UIC60 at 1:40, c_steering 300
# kN/m. Each point: 10 s transient, 5 s recorded, the state carried on.
# - down from a hunting start at 50 m/s to 26, then 30.5 -> 29.3 in 0.1 m/s
#   steps (the fold LPC1, 29.538 m/s by continuation, bracketed);
# - up from 50 m/s (the motor bogies' Hopf point is 85.19 m/s: the motion
#   stops being periodic at 86, and at 90 m/s ws4 in flange contact leaves
#   its geometry table, so the ramp ends there with exit 3, accepted);
# - down from a start in flange contact (ws1.y = 8 mm) at 70 m/s: the
#   train does not stay in flange contact; it settles on a 12 Hz family
#   (down to 54 m/s), then an 8 Hz one (50-40 m/s), and from that one's
#   state at 40 m/s on down to 20 m/s (it ends below 40; the ramp lands
#   on the branch's 6.6 Hz orbits at 38 m/s and at rest below 29.5).
# Then the table of every point against the branch (scripts/sweep_summary.py
# -> results/two-car-sweep-summary.txt) and the plot. About 40 minutes on
# two cores. Run from the project root.
set -e
bifur() { cargo run --quiet --release -- "$@"; }
out=results
common="--transient 10 --record 5 --observe ws1.y"
bifur sweep two-car-test-vehicle --par V --from 50 --to 26 --step 1 --x0 ws1.y=0.003 $common \
  -o $out/two-car-sweep-down.json
bifur sweep two-car-test-vehicle --par V --from 30.5 --to 29.3 --step 0.1 --x0 ws1.y=0.0003 \
  --transient 20 --record 5 --observe ws1.y -o $out/two-car-sweep-fold.json
bifur sweep two-car-test-vehicle --par V --from 50 --to 100 --step 2 --x0 ws1.y=0.003 $common \
  -o $out/two-car-sweep-up.json || true
bifur sweep two-car-test-vehicle --par V --from 70 --to 40 --step 2 --x0 ws1.y=0.008 $common \
  -o $out/two-car-sweep-from-flange.json
start=$(python3 -c "
import json
d = json.load(open('$out/two-car-sweep-from-flange.json')); p = d['points'][-1]
assert p['par'] == 40.0
print(','.join(f'{n}={v!r}' for n, v in zip(d['states'], p['state'])))")
bifur sweep two-car-test-vehicle --par V --from 40 --to 20 --step 1 --start "$start" $common \
  -o $out/two-car-sweep-8hz-down.json
# The two other families continued from the ramps' states down to their
# folds (dense 121-state shooting, about 30 s per orbit): the 8 Hz one from
# 40 m/s (12 orbits) and the 12 Hz one from 56 m/s (22 orbits).
family() {
  python3 -c "
import json
d = json.load(open('$1')); p = [p for p in d['points'] if p['par'] == $2][0]
print(' '.join(f'--x0 {n}={v!r}' for n, v in zip(d['states'], p['state'])))"
}
bifur continue two-car-test-vehicle --from-simulation --at V=40 \
  $(family $out/two-car-sweep-8hz-down.json 40.0) --t-transient 5 --direction down \
  --par V --range 5:150 --max-points 12 -o $out/two-car-8hz-po.json
bifur continue two-car-test-vehicle --from-simulation --at V=56 \
  $(family $out/two-car-sweep-from-flange.json 56.0) --t-transient 5 --direction down \
  --par V --range 5:150 --max-points 22 -o $out/two-car-12hz-po.json
# And both families upwards (30 orbits each): the 8 Hz one to its torus
# bifurcation and beyond, the 12 Hz one into the flange band (its 31st
# orbit, at 124.6 m/s, takes very short steps; 30 is where the committed
# run was stopped).
bifur continue two-car-test-vehicle --from-simulation --at V=40 \
  $(family $out/two-car-sweep-8hz-down.json 40.0) --t-transient 5 --direction up \
  --par V --range 5:150 --max-points 30 -o $out/two-car-8hz-up-po.json
bifur continue two-car-test-vehicle --from-simulation --at V=56 \
  $(family $out/two-car-sweep-from-flange.json 56.0) --t-transient 5 --direction up \
  --par V --range 5:150 --max-points 30 -o $out/two-car-12hz-up-po.json
python3 scripts/sweep_summary.py ws1.y $out/two-car-sweep-down.json $out/two-car-sweep-fold.json \
  $out/two-car-sweep-up.json $out/two-car-sweep-from-flange.json $out/two-car-sweep-8hz-down.json \
  --branch $out/two-car-hb3-po.json > $out/two-car-sweep-summary.txt
bifur plot $out/two-car-hb3-po.json $out/two-car-8hz-po.json $out/two-car-12hz-po.json \
  $out/two-car-8hz-up-po.json $out/two-car-12hz-up-po.json \
  $out/two-car-sweep-down.json $out/two-car-sweep-up.json \
  $out/two-car-sweep-from-flange.json $out/two-car-sweep-8hz-down.json --y ws1.y \
  -o $out/two-car-sweep.png \
  --title "Two-car train, UIC60 1:40: ws1 lateral, branch from HB3 and brute-force ramps"
# Starts in flange contact: ws1 at 7 mm, seated on the rails (its z and phi
# at the rigid contact position), at 40, 60, 80 and 100 m/s, 40 s
# transients (15 s left slow asymmetric transients that explore classed as
# asymmetric orbits); classified only (--shard 1/1 traces nothing). 2 min.
bifur explore two-car-test-vehicle --par V --range 40:100 --values 4 \
  --perturb ws1.y=7e-3 --t-transient 40 --shard 1/1 -o $out/two-car-explore-flange.json
