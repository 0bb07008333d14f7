#!/bin/sh
# Runs a fixed set of bifur commands over the bundled problems and writes
# every output into DIR, so that two builds can be compared file by file:
#
#   sh scripts/output_regression.sh /path/to/old/bifur /tmp/old
#   sh scripts/output_regression.sh target/release/bifur /tmp/new
#   python3 scripts/compare_outputs.py /tmp/old /tmp/new
#
# compare_outputs.py ignores what legitimately differs between builds (the
# version, timings, the command line's binary path). Used for refactors
# that must not change behaviour (issue 15). Run from the project root;
# about 3 minutes.
set -e
bin=$(realpath "$1")
out=$2
mkdir -p "$out"
cd "$(dirname "$0")/.."
# The binary is always called through the same name, so that the command
# line recorded in each file is the same for both builds.
ln -sf "$bin" "$out/bifur"
b="$out/bifur"
log="$out/stdout.txt"
: > "$log"
run() {
  echo "## $*" >> "$log"
  "$b" "$@" >> "$log" 2>&1 || echo "exit $?" >> "$log"
}
run info kerf-half-car
run info bautin
run simulate vanderpol --t-end 20 --dt 0.05 -o "$out/vdp.json"
run simulate lorenz --t-end 5 --dt 0.01 -o "$out/lorenz.csv"
run simulate kerf-half-car --set V=50 --x0 ws.y=0.003 --t-end 1 --dt 1e-2 -o "$out/kerf-sim.json"
run eq bautin --par mu --range -0.5:0.5 -o "$out/bautin-eq.json"
run continue bautin --par mu --range -0.5:0.5 --from "$out/bautin-eq.json" --point HB1 -o "$out/bautin-po.json"
run fold2 bautin --from "$out/bautin-po.json" --point LPC1 --par mu --par2 beta --range2 0.2:2 -o "$out/bautin-lpc.json"
run fold2 bautin --from "$out/bautin-eq.json" --point HB1 --par mu --par2 beta --range2 -1:1 -o "$out/bautin-hb.json"
run eq lorenz --par r --range 1:30 --x0 x=8 --x0 y=8 --x0 z=27 -o "$out/lorenz-eq.json"
run continue lorenz --par r --range 20:30 --from "$out/lorenz-eq.json" --point HB1 --max-points 40 -o "$out/lorenz-po.json"
run continue vanderpol --par mu --range 0.2:3 --from-simulation --at mu=1 -o "$out/vdp-po.json"
run continue period-doubling --par alpha --range -0.2:0.3 --from-simulation --at alpha=-0.2 -o "$out/pd.json"
run continue period-doubling --par alpha --range -0.2:0.3 --from "$out/pd.json" --point PD1 -o "$out/doubled.json"
run continue pitchfork-cycle --par lambda --range -0.2:0.3 --from-simulation --at lambda=-0.2 -o "$out/pitch-po.json"
run continue pitchfork-cycle --par lambda --range -0.2:0.3 --from "$out/pitch-po.json" --point BPC1 -o "$out/pitch-asym.json"
run continue torus --par alpha --range -0.2:0.3 --from-simulation --at alpha=-0.2 -o "$out/torus-po.json"
run fold2 torus --from "$out/torus-po.json" --point NS1 --par alpha --par2 omega --range2 0.2:0.5 --max-points 20 -o "$out/torus-ns.json"
run eq brusselator --par B --range 1:4 -o "$out/bru-eq.json"
run eq wheelset-conical --par V --range 1:200 --ds 0.5 --ds-max 5 -o "$out/ws-eq.json"
run continue wheelset-conical --par V --range 1:200 --from "$out/ws-eq.json" --point HB1 --ds 1e-3 --ds-max 0.5 --amplitude 1e-4 -o "$out/ws-po.json"
run fold2 wheelset-conical --from "$out/ws-po.json" --point LPC1 --par V --par2 mu --range2 0.25:0.35 --range 20:200 --newton-tol 1e-8 --max-points 20 -o "$out/ws-fold-mu.json"
run critical wheelset-conical --par V --range 20:200 --par2 yaw_damping --range2 0.5:1.5 --steps 3 --ds 1e-3 --ds-max 0.5 --amplitude 1e-4 -o "$out/ws-critical.json"
run eq wheelset --par V --range 1:200 --ds 0.5 --ds-max 5 -o "$out/wr-eq.json"
run eq bogie-conical --par V --range 1:200 --ds 0.5 --ds-max 5 -o "$out/bogie-eq.json"
run eq cooperrider --par V --range 1:200 --ds 0.5 --ds-max 5 -o "$out/coop-eq.json"
run eq kerf-half-car --par V --range 5:200 --ds 0.5 --ds-max 5 -o "$out/kerf-eq.json"
run continue kerf-half-car --par V --range 5:200 --from "$out/kerf-eq.json" --point HB1 --ds 1e-2 --ds-max 5 --amplitude 1e-4 --state-weight 1e4 --rtol 1e-9 --atol 1e-11 --newton-tol 1e-8 --max-points 70 -o "$out/kerf-po.json"
run eq kerf-half-car-track --par V --range 5:200 --ds 0.5 --ds-max 5 -o "$out/kerf-track-eq.json"
run eq kerf-half-car-curve --par V --range 5:40 --ds 0.5 --ds-max 5 --t-transient 3 -o "$out/kerf-curve-eq.json"
run simulate kerf-half-car-s-curve --t-end 2 --dt 1e-2 -o "$out/kerf-s.json"
run simulate kerf-half-car-beam --set V=50 --x0 ws.y=0.005 --t-end 0.05 --dt 1e-3 --columns ws.y,ws.rail_r_y,ws.rail_l_y -o "$out/beam.json"
run sweep bautin --par mu --from 0.3 --to -0.4 --step 0.01 --x0 x=1 --both -o "$out/sweep.json"
run poincare lorenz --maxima z --points 200 -o "$out/lorenz-section.json"
run lyapunov lorenz --exponents 3 --t 200 -o "$out/lorenz-lyapunov.json"
run transient bautin --par mu --range -0.4:0.3 --steps 8 --par2 beta --range2 0.5:1.5 --steps2 3 --disturb x=0.3 --t 50 -o "$out/map.json"
run eigmap bautin --par mu --range -0.5:0.5 --par2 beta --range2 -1:1 -o "$out/eig.json"
run geometry --wheel tests/data/profiles/MBench_S1002_v3.prw --rail tests/data/profiles/MBench_UIC60_v3.prr --inclination 0 -o "$out/geom.csv"
run geometry --wheel tests/data/profiles/MBench_S1002_v3.prw --rail tests/data/profiles/MBench_UIC60_v3.prr -o "$out/geom.json"
run conicity --delta-r tests/data/en15302/delta-r-E1.dat -o "$out/conicity.csv"
run creep --a 0.006 --b 0.004 --N 70000 --xi-y -0.003 --spin 0.3 --law fastsim
run creep --a 0.006 --b 0.004 --N 70000 --xi-y -0.003 --spin 0.3 --law polach
run creep --a 0.006 --b 0.004 --N 70000 --law she --xi-x-range -0.01:0.01 --xi-y-range -0.01:0.01 --steps 11 -o "$out/creep-surface.json"
run patch --wheel problems/profiles/MBench_S1002_v3.prw --rail problems/profiles/MBench_UIC60_v3.prr --inclination 0 --y 5 --N 6e4 --elements 16 -o "$out/patch.json"
run profile problems/profiles/MBench_S1002_v3.prw --kind wheel -o "$out/profile.csv"
run plot "$out/bautin-eq.json" "$out/bautin-po.json" "$out/sweep.json" -o "$out/fig.svg"
run plot "$out/bautin-lpc.json" -o "$out/lpc.svg"
run plot "$out/map.json" -o "$out/map.svg"
run plot "$out/patch.json" -o "$out/patch.svg"
run plot "$out/creep-surface.json" -o "$out/creep.svg"
echo "outputs in $out"
