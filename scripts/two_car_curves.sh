#!/bin/sh
# Reproduces results/two-car-curve-* and results/two-car-s-curve*: the
# two-car train in curves (thesis section 8.4).
# - Fig. 8.20: the quasi-static position in the steady curve (R = 500 m,
#   cant 150 mm) at 30 m/s against the steering stiffness, on rails at 1:20
#   (the thesis's) and 1:40 (the contact nearest the thesis's, see
#   docs/thesis.md). At 30 m/s the transient from rest hunts, so eq finds
#   the position along V from 20 m/s first (a user point at 30 m/s) and
#   then follows it along c_steering from there.
# - Figs. 8.21/8.22: ws1's angle of attack through the S-curve (R = 300 m
#   right then left, no cant, no transitions, 14 m/s, c_steering 750 kN/m)
#   on rigid track at both inclinations, and at 1:40 with a soft steering
#   (30 kN/m): each of these ends when a wheelset in flange contact,
#   bouncing on the undamped contact stiffness, is thrown off (it leaves
#   its geometry table at 12 mm): simulate writes the series up to the
#   failure and exits with an error, which the script accepts. Then at
#   1:40 on the thesis's damped moving track (section 7.1), where the
#   train runs through (about 20 minutes: RODAS takes over from DOP853).
#   The wheel loads (WS.Q_r, WS.Q_l) show the bouncing
#   (docs/thesis-chapter8.md).
# - The same S-curve on the damped track with the gear's arm, the
#   steering stiffness and the yaw damping varied (the table
#   results/two-car-s-curve-steering.md).
# Every run at default settings but the varied parameter. Run from the
# project root; about 110 minutes after the build.
set -e
bifur() { cargo run --quiet --release -- "$@"; }
out=results
mkdir -p "$out"
for variant in curve curve-1-40; do
  bifur eq two-car-test-vehicle-$variant --par V --range 5:35 --mark 30 -o $out/two-car-$variant-vs-speed.json
  bifur eq two-car-test-vehicle-$variant --from $out/two-car-$variant-vs-speed.json --point UZ1 \
    --par c_steering --range 5e4:1e6 --mark 1e5,5e5,7.5e5,1e6 -o $out/two-car-$variant-vs-steering.json
done
for y in ws1.y ws1.psi; do
  bifur plot $out/two-car-curve-vs-steering.json $out/two-car-curve-1-40-vs-steering.json \
    -o $out/two-car-curve-vs-steering-$y.png --y $y \
    --title "Two-car train, R = 500 m, cant 150 mm, 30 m/s: quasi-static $y of ws1 (1:20, 1:40)"
done
columns=ws1.y,ws1.z,ws1.psi,kerf.psi,car1.psi,ws2.y,ws2.psi,ws4.y,ws4.z,ws4.psi,ws1.Q_r,ws1.Q_l,ws4.Q_r,ws4.Q_l
for variant in s-curve s-curve-1-40; do
  bifur simulate two-car-test-vehicle-$variant --t-end 24 --dt 0.01 --columns $columns \
    -o $out/two-car-$variant.json || true
done
bifur simulate two-car-test-vehicle-s-curve-1-40 --set c_steering=3e4 --t-end 24 --dt 0.01 \
  --columns $columns -o $out/two-car-s-curve-1-40-soft.json || true
bifur simulate two-car-test-vehicle-s-curve-1-40-track --t-end 24 --dt 0.01 --columns $columns \
  -o $out/two-car-s-curve-1-40-track.json
bifur plot $out/two-car-s-curve.json $out/two-car-s-curve-1-40.json $out/two-car-s-curve-1-40-soft.json \
  $out/two-car-s-curve-1-40-track.json \
  -o $out/two-car-s-curve.png --y ws1.psi \
  --title "Two-car train, S-curve R = 300 m at 14 m/s: ws1 angle of attack"
# The steering's gear and stiffness on the damped track: the angle rods'
# output arm (steering_arm: 0 = no gear, 0.35 m = radial, the default) and
# c_steering at the radial gear; about 10 minutes each. The series go to a
# temporary directory; the table to results/two-car-s-curve-steering.md and
# the angles to results/two-car-s-curve-steering.png.
tmp=$(mktemp -d)
for arm in 0 0.1 0.175 0.25 0.5; do
  bifur simulate two-car-test-vehicle-s-curve-1-40-track --set steering_arm=$arm --t-end 24 --dt 0.01 \
    --columns $columns -o "$tmp/arm-$arm.json"
done
for c in 3e5 3e4; do
  bifur simulate two-car-test-vehicle-s-curve-1-40-track --set c_steering=$c --t-end 24 --dt 0.01 \
    --columns $columns -o "$tmp/c-$c.json"
done
bifur simulate two-car-test-vehicle-s-curve-1-40-track --set yaw_damping=0.1 --t-end 24 --dt 0.01 \
  --columns $columns -o "$tmp/yaw-damping-0.1.json"
python3 scripts/s_curve_summary.py "$tmp"/arm-0.json "$tmp"/arm-0.1.json "$tmp"/arm-0.175.json \
  "$tmp"/arm-0.25.json $out/two-car-s-curve-1-40-track.json "$tmp"/arm-0.5.json \
  "$tmp"/c-3e5.json "$tmp"/c-3e4.json "$tmp"/yaw-damping-0.1.json > $out/two-car-s-curve-steering.md
bifur plot "$tmp"/arm-0.json "$tmp"/arm-0.175.json $out/two-car-s-curve-1-40-track.json \
  "$tmp"/arm-0.5.json "$tmp"/c-3e4.json -o $out/two-car-s-curve-steering.png --y ws1.psi \
  --title "S-curve on the damped track: ws1 angle of attack, gear arm 0 / 0.175 / 0.35 / 0.5 m, and 30 kN/m"
rm -rf "$tmp"
