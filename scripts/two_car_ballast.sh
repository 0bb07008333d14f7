#!/bin/sh
# Thesis section 8.5, figs 8.23/8.24: the two-car train at 30 m/s over a
# change of ballast (200 MN/m, 20 MN/m for 25 m, 200 MN/m) on rails modelled
# as vertical beams on discrete sleepers (problems/two-car-test-vehicle-ballast.json).
# Writes results/two-car-ballast.json (the wheel loads and rail deflections
# under the wheelsets, the rails at a fixed soft and a fixed hard point, the
# car bodies' vertical accelerations above the bogies), then the summary and
# the two figures by scripts/ballast_summary.py. About 5 minutes on 2 cores.
set -e
BIFUR=${BIFUR:-"cargo run --release --quiet --"}
out=${OUT:-results}
# ws1 starts 38.25 m along the track; after 3.45 s ws7 has passed the
# hard point (100 m) by 3 m. DOP853: the track's stiffest modes (about
# 8e3 rad/s) bound its step near 1e-4 s, which the explicit method takes
# without a Jacobian of the 1661 states.
$BIFUR simulate two-car-test-vehicle-ballast --t-end 3.45 --dt 0.0005 --method dop853 \
  --columns ws1.z,ws1.Q_r,ws1.Q_l,ws1.rail_r_z,ws2.Q_r,ws2.rail_r_z,ws7.Q_r,soft_point.rail_r_z,hard_point.rail_r_z,car1.z,car1.chi,car1_over_kerf.a_z,car1_over_bogie2.a_z,car2_over_bogie3.a_z \
  -o $out/two-car-ballast.json
python3 scripts/ballast_summary.py $out/two-car-ballast.json
