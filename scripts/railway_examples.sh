#!/bin/sh
# Reproduces results/wheelset-*: the conical wheelset's linear and nonlinear
# critical speeds and the fold of cycles (the nonlinear critical speed)
# followed against the adhesion mu and against the yaw damping (fraction of
# the nominal 2e3 N s/m), and the linear and nonlinear critical speeds
# against the yaw damping by bifur critical. Run from the project root;
# takes about 10 s.
set -e
bifur() { cargo run --quiet --release -- "$@"; }
out=results
mkdir -p "$out"
p=wheelset-conical
bifur eq $p --par V --range 1:200 -o $out/wheelset-eq.json
bifur continue $p --par V --range 1:200 --from $out/wheelset-eq.json --point HB1 \
  -o $out/wheelset-po.json
# The fold curves cover [0.1, 0.4] in mu and [10 %, 200 %] in yaw damping
# (near 200 % the fold orbit shrinks towards the Bautin point at about
# 207 %; the linear and nonlinear speeds are 6e-4 m/s apart there). The
# envelope (bifur critical) checks the yaw-damping curve the slow way.
# Every run at default settings.
bifur fold2 $p --from $out/wheelset-po.json --point LPC1 --par V --par2 mu \
  --range2 0.1:0.4 --range 20:200 -o $out/wheelset-fold-vs-mu.json
bifur fold2 $p --from $out/wheelset-po.json --point LPC1 --par V --par2 yaw_damping \
  --range2 0.1:2 --range 20:200 -o $out/wheelset-fold-vs-yaw-damping.json
bifur critical $p --par V --range 20:200 --par2 yaw_damping --range2 0.1:2 --steps 19 \
  -o $out/wheelset-critical-vs-yaw-damping.json
bifur plot $out/wheelset-eq.json $out/wheelset-po.json -o $out/wheelset-branches.png --y ws.y \
  --title "Conical wheelset: equilibria and periodic orbits (max lateral displacement)"
bifur plot $out/wheelset-critical-vs-yaw-damping.json $out/wheelset-fold-vs-yaw-damping.json \
  -o $out/wheelset-fold-vs-yaw-damping.png \
  --title "Critical speeds against yaw damping (envelope and LPC curve)"
