#!/bin/sh
# Reproduces results/kerf-track-explore*: bifur explore on the KERF half car
# on the moving track of thesis section 7.1 (problems/kerf-half-car-track.json),
# with the settings of scripts/kerf_explore.sh (ten speeds over 20-200 m/s,
# seven starts, 30 s transients, branches of 60 orbits both ways), to set its
# nonlinear critical speed against the rigid track's (docs/thesis.md, issue
# 19 item 1). About 65 minutes on two cores with other work beside it.
set -e
bifur() { cargo run --quiet --release -- "$@"; }
# The branch of the moving-track half car from point $2 of the branch file
# $1, up to $3 orbits, into $4.
branch_from() {
  bifur continue kerf-half-car-track --par V --range 20:200 \
    --from "$1" --point "$2" --max-points "$3" -o "$4"
}
bifur explore kerf-half-car-track --par V --range 20:200 --values 10 \
  --perturb ws.y=0.5e-3,3e-3,5.5e-3 --perturb ws.psi=3e-3 --random 3 \
  --t-transient 30 --max-points 60 \
  -o results/kerf-track-explore.json
bifur plot results/kerf-track-eq.json results/kerf-track-explore-branch*.json --y ws.y \
  -o results/kerf-track-explore.png \
  --title "KERF half car on the moving track: the branches explore continued"
# The asymmetric orbits from the frame family's first symmetry-breaking
# point (BPC1, 41.49 m/s): about 10 minutes.
branch_from results/kerf-track-explore-branch2-up.json BPC1 40 results/kerf-track-bpc1.json
# The period-doubled orbits from that branch's PD1 (48.687 m/s): about 35
# minutes. They form a bubble: stable up to their own period doubling at
# 50.479 m/s, unstable on, rejoining the asymmetric orbits at their PD2
# (64.197 m/s), after which the branch is the asymmetric orbit run twice.
branch_from results/kerf-track-bpc1.json PD1 40 results/kerf-track-pd1.json
# A brute-force sweep up the doubled orbits (a start on them at 49.82 m/s,
# 0.1 m/s steps to 53, 20 s transients, 10 s recorded; 1.5 min): the
# period-doubling cascade 2, 4, 8, a chaotic band at 50.9-51.2 and a
# period-3 window from 51.3 m/s; then the largest Lyapunov exponent in the
# band (51.0) and in the window (52.0), 150 s each from the sweep's states.
start=$(python3 -c "
import json
d = json.load(open('results/kerf-track-pd1.json')); p = d['points'][2]
print(','.join(f'{n}={v!r}' for n, v in zip(d['states'], p['state'])))")
bifur sweep kerf-half-car-track --par V --from 49.6 --to 53 --step 0.1 \
  --transient 20 --record 10 --observe ws.y --start "$start" \
  -o results/kerf-track-sweep-pd.json
for v in 51.0 52.0; do
  x0=$(python3 -c "
import json
d = json.load(open('results/kerf-track-sweep-pd.json'))
p = next(p for p in d['points'] if abs(p['par'] - $v) < 1e-9)
print(' '.join(f'--x0 {n}={s!r}' for n, s in zip(d['states'], p['state'])))")
  # shellcheck disable=SC2086
  bifur lyapunov kerf-half-car-track --set V=$v $x0 --t 150 --transient 10 \
    -o "results/kerf-track-lyapunov-${v%.0}.json"
done
# The period-3 orbit the sweep lands on at 51.3 m/s, from a simulation at
# 52 m/s (the sweep's state there), both ways (about 3 min each): symmetric,
# stable from its fold at 47.917 m/s to a torus bifurcation at 57.28 m/s.
x0=$(python3 -c "
import json
d = json.load(open('results/kerf-track-sweep-pd.json'))
p = next(p for p in d['points'] if abs(p['par'] - 52.0) < 1e-9)
print(' '.join(f'--x0 {n}={s!r}' for n, s in zip(d['states'], p['state'])))")
for way in up down; do
  # shellcheck disable=SC2086
  bifur continue kerf-half-car-track --par V --range 45:60 --from-simulation --at V=52 $x0 \
    --t-transient 20 --max-points 40 --direction $way -o "results/kerf-track-period3-$way.json"
done
# The period-4 orbits from the doubled orbits' own period doubling (50.479
# m/s), 36 orbits (about 12 minutes): stable up to their period doubling at
# 50.780 m/s. At the default amplitude the first orbit lands past that
# window; the branch switch notices (its multipliers) and starts ten times
# nearer, as it prints.
branch_from results/kerf-track-pd1.json PD1 36 results/kerf-track-period4.json
# The period-8 orbits from the period-4 orbits' doubling (50.780 m/s), 8
# orbits (about 12 minutes; the run that made the file was stopped after
# its eighth orbit): stable up to their own period doubling at 50.8413
# m/s. The four doublings' intervals shrink by 5.97 and then 4.88
# (Feigenbaum's 4.669), accumulating near 50.858 m/s, where the sweep's
# non-periodic band begins (docs/thesis.md).
branch_from results/kerf-track-period4.json PD1 8 results/kerf-track-period8.json
# The period-16 orbits from the period-8 orbits' doubling, 13 orbits
# (about 20 minutes; the file was made in two runs, the second a
# --resume of the first's 8 orbits): stable up to their doubling at
# 50.85454 m/s, the third interval ratio 4.658 against Feigenbaum's 4.669.
branch_from results/kerf-track-period8.json PD1 13 results/kerf-track-period16.json
# The period-32 orbits from the period-16 orbits' doubling, 5 orbits of
# period 4.397 s (about 13 minutes; the run that made the file was
# stopped after its fifth): stable up to their doubling at 50.85741 m/s,
# the fourth interval ratio 4.606; the doublings accumulate at 50.8582.
branch_from results/kerf-track-period16.json PD1 5 results/kerf-track-period32.json
# Figs 5.10/5.11's question, how much the cascade owes to the geometry
# table between its 0.02 mm knots: the same sweep from the same start with
# the table interpolated linearly (C0) and by an interpolating cubic spline
# (C2, which overshoots at the contact jumps) instead of the monotone cubic
# (C1) the problem uses, and with the monotone table's curvature columns
# smoothed over 0.5 mm (`curvature_smoothing`, the thesis's fig. 5.10);
# 1-3 minutes each.
tmp=$(mktemp -d)
for variant in linear cubic smoothed; do
  python3 -c "
import json, os
p = json.load(open('problems/kerf-half-car-track.json'))
for k in ('wheel', 'rail'):
    p['model']['contact'][k] = os.path.abspath(os.path.join('problems', p['model']['contact'][k]))
if '$variant' == 'smoothed':
    p['model']['contact']['curvature_smoothing'] = 0.5e-3
else:
    p['model']['contact']['interpolation'] = '$variant'
p['name'] = 'kerf-half-car-track-$variant'
json.dump(p, open('$tmp/track-$variant.json', 'w'), indent=1)"
  bifur sweep "$tmp/track-$variant.json" --par V --from 49.6 --to 53 --step 0.1 \
    --transient 20 --record 10 --observe ws.y --start "$start" \
    -o "results/kerf-track-sweep-pd-$variant.json"
done
# The smoothed table's sweep on from its last state to 57 m/s (30 s).
on=$(python3 -c "
import json
d = json.load(open('results/kerf-track-sweep-pd-smoothed.json')); p = d['points'][-1]
print(','.join(f'{n}={v!r}' for n, v in zip(d['states'], p['state'])))")
bifur sweep "$tmp/track-smoothed.json" --par V --from 53.1 --to 57 --step 0.1 \
  --transient 20 --record 10 --observe ws.y --start "$on" \
  -o results/kerf-track-sweep-pd-smoothed-on.json
rm -rf "$tmp"
