#!/bin/sh
# Reproduces results/kerf-curve-* and results/kerf-s-curve*: the KERF half
# car in curves (thesis section 8.4). In the steady curve of
# problems/kerf-half-car-curve.json (R = 500 m, cant 150 mm): the
# quasi-static position against the speed, with the linear critical speed
# in the curve, and against the steering stiffness at 30 m/s (thesis fig.
# 8.20); through the S-curve of problems/kerf-half-car-s-curve.json (R =
# 300 m right then left, no cant, no transitions, 14 m/s; thesis fig.
# 8.21-8.22): the wheelset's angle of attack in time. The quasi-static
# position lies 5 mm (wheelset) to 5 cm (car body) from rest: eq simulates
# until Newton's method converges from where the motion has gone (one
# second here). Every run at default settings. Run from the project root;
# takes about 5 s after the build.
set -e
bifur() { cargo run --quiet --release -- "$@"; }
out=results
mkdir -p "$out"
bifur eq kerf-half-car-curve --par V --range 5:50 -o $out/kerf-curve-eq.json
bifur eq kerf-half-car-curve --par c_steering --range 5e4:1e6 -o $out/kerf-curve-vs-steering.json
bifur plot $out/kerf-curve-vs-steering.json -o $out/kerf-curve-vs-steering.png --y ws.psi \
  --title "KERF half car, R = 500 m, cant 150 mm, 30 m/s: angle of attack against steering stiffness"
bifur simulate kerf-half-car-s-curve --t-end 20 --dt 0.05 -o $out/kerf-s-curve.json
bifur plot $out/kerf-s-curve.json -o $out/kerf-s-curve.png --y ws.psi \
  --title "KERF half car through an S-curve (R = 300 m, 14 m/s): angle of attack"
