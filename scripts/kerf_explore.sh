#!/bin/sh
# Reproduces results/kerf-explore*: the KERF half car's attractors over
# 20-200 m/s from ws.y = 0.5, 3 and 5.5 mm (below the flange at 6.2 mm;
# results/kerf-explore.json was made before starts were seated on the
# rails, when a start in flange contact with the wheelset's z and phi at
# rest was a violent kick that left the table; the flange-contact starts
# follow below), from a yaw of 3 mrad, and from three
# random combinations of the two (seed 1); 30 s transients, each periodic
# attractor not yet on a branch continued downwards (60 orbits). Run from
# the project root; takes about 15 minutes on two cores.
set -e
bifur() { cargo run --quiet --release -- "$@"; }
bifur explore kerf-half-car --par V --range 20:200 --values 10 \
  --perturb ws.y=0.5e-3,3e-3,5.5e-3 --perturb ws.psi=3e-3 --random 3 \
  --t-transient 30 --max-points 60 \
  -o results/kerf-explore.json
# The wheelset family's upward branch ends its 60 orbits just past its fold
# back at 108.96 m/s (5.3 mm, the flange band): take it up to 100 orbits.
bifur continue kerf-half-car --par V --range 20:200 --max-points 100 \
  --resume results/kerf-explore-branch1-up.json -o results/kerf-explore-branch1-up-resumed.json
# Starts in flange contact (ws.y = 6.5, 7 and 8 mm), which explore seats on
# the rails (the wheelset's z and phi at the rigid contact position there),
# over 30-150 m/s: does a flange-contact orbit exist (thesis fig. 5.3)?
# About 12 minutes.
bifur explore kerf-half-car --par V --range 30:150 --values 9 \
  --perturb ws.y=6.5e-3,7e-3,8e-3 --t-transient 30 --max-points 60 \
  -o results/kerf-explore-flange.json
# The wheelset family into the flange band (item 4 of docs/thesis.md): taken
# up to 271 orbits it zigzags between 97.7 and 110.2 m/s with stable
# windows at 108.6-108.9 and 100.0-100.7 m/s, pinned at the jump onto the
# flange (6.2 mm); the asymmetric orbits from its BPC1 (99.73 m/s). About
# 50 minutes.
bifur continue kerf-half-car --par V --range 20:200 --max-points 271 \
  --resume results/kerf-explore-branch1-up-resumed.json -o results/kerf-explore-branch1-up-flange.json
bifur continue kerf-half-car --par V --range 20:200 --max-points 21 \
  --from results/kerf-explore-branch1-up-flange.json --point BPC1 \
  -o results/kerf-explore-branch1-flange-bpc1.json
# The same starts without the spin degree of freedom (item 2): the
# wheelset family's folds with and without theta.
bifur explore kerf-half-car-no-spin --par V --range 20:200 --values 10 \
  --perturb ws.y=0.5e-3,3e-3,5.5e-3 --perturb ws.psi=3e-3 --random 3 \
  --t-transient 30 --max-points 60 \
  -o results/kerf-no-spin-explore.json
bifur plot results/kerf-eq.json results/kerf-explore-branch*.json --y ws.y \
  -o results/kerf-explore.png \
  --title "KERF half car: the branches explore continued from simulated attractors"
