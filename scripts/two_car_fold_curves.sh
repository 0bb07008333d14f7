#!/bin/sh
# Reproduces results/two-car-fold-vs-steering.* and
# results/two-car-fold-vs-yaw-damping.*: the two-car train's nonlinear
# critical speed (its lowest fold of cycles, LPC1 of the KERF bogie's
# branch from HB3, 29.538 m/s at 300 kN/m) followed by fold2 against the
# steering stiffness over 100 kN/m - 1 MN/m (thesis fig. 8.17, which
# studies 500 kN/m - 1 MN/m) and, from that curve's user point UZ2 (the
# fold at 750 kN/m, the thesis's value for its yaw damper study), against
# the yaw damping over 10 % - 200 % of nominal (fig. 8.19's nonlinear
# half). From the
# committed branch results/two-car-hb3-po.json (continue from HB3 at
# defaults, 40 orbits, then --resume to 80: about 50 minutes; its command
# lines are in docs/thesis-chapter8.md). Dense shooting of 121 states, at default settings: about a
# minute per point, an hour or more per curve on 2 cores.
set -e
bifur() { cargo run --quiet --release -- "$@"; }
out=results
bifur fold2 two-car-test-vehicle --from $out/two-car-hb3-po.json --point LPC1 --par V \
  --par2 c_steering --range2 1e5:1e6 --mark 5e5,7.5e5,1e6 -o $out/two-car-fold-vs-steering.json
# The linear critical speed of the same mode (the KERF bogie's Hopf point
# HB3 of results/two-car-eq.json), for fig. 8.18: a Hopf curve, 20 s.
bifur fold2 two-car-test-vehicle --from $out/two-car-eq.json --point HB3 --par V \
  --par2 c_steering --range2 1e5:1e6 --mark 5e5,7.5e5 -o $out/two-car-hopf-vs-steering.json
bifur plot $out/two-car-hopf-vs-steering.json $out/two-car-fold-vs-steering.json \
  -o $out/two-car-fold-vs-steering.png \
  --title "Two-car train: linear (HB3) and nonlinear (LPC1) critical speed against c_steering"
# Against the yaw damping in two runs from the nominal damping, down to 10 %
# and up to 200 % (each starts at an end of its range, so it goes one way),
# each its own file: either can be rerun alone.
bifur fold2 two-car-test-vehicle --from $out/two-car-fold-vs-steering.json --point UZ2 --par V \
  --par2 yaw_damping --range2 0.1:1 --range 5:150 --mark 0.1,0.5 \
  -o $out/two-car-fold-vs-yaw-damping.json
bifur fold2 two-car-test-vehicle --from $out/two-car-fold-vs-steering.json --point UZ2 --par V \
  --par2 yaw_damping --range2 1:2 --range 5:150 --mark 1.5,2 \
  -o $out/two-car-fold-vs-yaw-damping-up.json
# Below 50 % the steps shrink (about 5 minutes per point below 40 %): a
# third run from the first one's user point at 50 %, down to 10 %
# (the committed file stopped at 17 %, after 2.5 hours).
bifur fold2 two-car-test-vehicle --from $out/two-car-fold-vs-yaw-damping.json --point UZ1 --par V \
  --par2 yaw_damping --range2 0.1:0.5 --range 5:150 --mark 0.1,0.2,0.3 \
  -o $out/two-car-fold-vs-yaw-damping-low.json
# A fourth from the third's user point at 30 %, down to 10 % (16 points,
# 94 minutes with other jobs beside it; its way up from 30 % was
# interrupted, as the third run covers it). A run that is stopped can be
# taken up with fold2 --resume FILE and the same options.
bifur fold2 two-car-test-vehicle --from $out/two-car-fold-vs-yaw-damping-low.json --point UZ1 --par V \
  --par2 yaw_damping --range2 0.1:0.5 --range 5:150 --mark 0.1,0.15,0.2 \
  -o $out/two-car-fold-vs-yaw-damping-lowest.json
# A fifth from the fourth's user point at 15 % up through 20 %, whose user
# point the earlier runs bracketed but could not locate before Newton
# accepted residuals stalled at the shooting's noise (9 points, 44
# minutes; the steps are set only to reach 20 % in few points).
bifur fold2 two-car-test-vehicle --from $out/two-car-fold-vs-yaw-damping-lowest.json --point UZ1 --par V \
  --par2 yaw_damping --range2 0.149:0.5 --range 5:150 --mark 0.2 --ds 0.01 --ds-max 0.02 \
  --max-points 8 -o $out/two-car-fold-vs-yaw-damping-20.json
bifur plot $out/two-car-fold-vs-yaw-damping.json $out/two-car-fold-vs-yaw-damping-up.json \
  $out/two-car-fold-vs-yaw-damping-low.json $out/two-car-fold-vs-yaw-damping-lowest.json \
  -o $out/two-car-fold-vs-yaw-damping.png \
  --title "Two-car train: nonlinear critical speed (LPC1) against yaw damping"
