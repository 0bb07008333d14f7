#!/usr/bin/env python3
"""Write problems/two-car-test-vehicle*.json: the two-car test train of
Slivsgaard (1995) chapter 8 (section 8.1, fig. 8.2) with the mechanically
steered single-axle (KERF) bogie, in its variants (UIC60 at 1:40 and 1:20; the KERF bogie
leading or trailing; steady and S-curves; ride on irregular track; a change of ballast).

The problem files are what users start from and edit; this script keeps
their many positions consistent (every element's two ends meet along the
vehicle, as curves need) and is the record of how they were made. Every
number is bifur's own choice for a 1970s suburban two-car set, labelled as
chosen in the files' descriptions; nothing is tuned to a result.

Usage: python3 scripts/two_car_problem.py   (from the project root)
"""
import json
import math
import os

G = 9.81
# Layout (x forward from the front car's centre of gravity) [m]
X_CAR1, X_CAR2 = 0.0, -21.0           # car centres 21 m apart (20 m bodies, 1 m gap)
X_COUPLER = -10.5
X_KERF, X_BOGIE2, X_BOGIE3, X_BOGIE4 = 7.0, -7.0, -14.0, -28.0
HALF_BASE = 1.25                      # two-axle bogies: wheelbase 2.5 m
M_CAR1, M_CAR2 = 26000.0, 30000.0
M_KERF_FRAME, M_KERF_WS = 1500.0, 1300.0
M_TRAILER_FRAME, M_TRAILER_WS = 2000.0, 1300.0
M_MOTOR_FRAME, M_MOTOR_WS = 3000.0, 1800.0
ROD_FRONT, ROD_REAR = 8.0, -11.0
X_ROD = (ROD_FRONT + ROD_REAR) / 2
M_ROD = 150.0
L_ROD = ROD_FRONT - ROD_REAR
X_ANGLE, Y_ANGLE = 8.5, 0.9           # angle rod pivots on the front car
ARM_IN, ARM_OUT = 0.3, 0.35           # angle rod arms: input (back), output (outboard)
Z_UNDERFRAME = 1.0                    # under-floor level below the car centres

def r(v): return round(v, 6)
bodies, susp = [], []
def body(name, kind, x, mass, inertia, dofs, **kw):
    b = {"name": name, "kind": kind}
    if x is not None: b["x"] = r(x)
    b.update({"mass": mass, "inertia": inertia, "dofs": dofs}); b.update(kw); bodies.append(b)
def el(name, a, b, at, at2, **kw):
    e = {"name": name, "between": [a, b], "at": [r(v) for v in at], "at2": [r(v) for v in at2]}
    e.update(kw); susp.append(e)
WS = ["y", "z", "phi", "psi", "theta"]; FR = ["y", "z", "phi", "psi"]
# the front (driving trailer) car with the KERF single-axle bogie in front
# Static axle loads: each car body on its two bogie centres (the coupler
# carries no static load), the steering parts' weight shared by the supports
# that hold them (the coupling rod by car1 at x = 0 and car2 at x = -11 m;
# the angle rods on car1 at x = 8.5 m), so that the wheel loads sum to the
# train's weight.
M_ANGLE_RODS = 2 * 30.0
ROD_ON_CAR1 = M_ROD * (X_ROD - ROD_REAR) / (0.0 - ROD_REAR)
ROD_ON_CAR2 = M_ROD - ROD_ON_CAR1
def share(at, front, rear):
    """The fractions of a load at `at` carried at `front` and `rear`."""
    f = (at - rear) / (front - rear)
    return f, 1.0 - f
kerf_share, bogie2_share = share(X_ANGLE, X_KERF, X_BOGIE2)
car2_front, car2_rear = share(ROD_REAR, X_BOGIE3, X_BOGIE4)
CAR1_ON_KERF = M_CAR1 / 2 + ROD_ON_CAR1 / 2 + M_ANGLE_RODS * kerf_share
CAR1_ON_BOGIE2 = M_CAR1 / 2 + ROD_ON_CAR1 / 2 + M_ANGLE_RODS * bogie2_share
CAR2_ON_BOGIE3 = M_CAR2 / 2 + ROD_ON_CAR2 * car2_front
CAR2_ON_BOGIE4 = M_CAR2 / 2 + ROD_ON_CAR2 * car2_rear
def wheel_load(wheelset, frame_share, body_share):
    return f"9.81 * ({wheelset:g} + {frame_share:g} + {r(body_share)!r}) / 2"
load_kerf = wheel_load(M_KERF_WS, M_KERF_FRAME, CAR1_ON_KERF)
load_trailer = wheel_load(M_TRAILER_WS, M_TRAILER_FRAME / 2, CAR1_ON_BOGIE2 / 2)
load_motor_front = wheel_load(M_MOTOR_WS, M_MOTOR_FRAME / 2, CAR2_ON_BOGIE3 / 2)
load_motor_rear = wheel_load(M_MOTOR_WS, M_MOTOR_FRAME / 2, CAR2_ON_BOGIE4 / 2)
body("ws1", "wheelset", X_KERF, M_KERF_WS, {"x": 750, "y": 120, "z": 750}, WS, wheel_load=load_kerf)
body("kerf", "frame", X_KERF, M_KERF_FRAME, {"x": 900, "z": 1100}, FR)
for i, (xb, name) in enumerate([(X_BOGIE2, "bogie2"), (X_BOGIE3, "bogie3"), (X_BOGIE4, "bogie4")]):
    motor = name != "bogie2"
    for j, dx in enumerate([HALF_BASE, -HALF_BASE]):
        wsn = f"ws{2 + 2*i + j}"
        if motor:
            load = load_motor_front if name == "bogie3" else load_motor_rear
            body(wsn, "wheelset", xb + dx, M_MOTOR_WS, {"x": 1000, "y": 200, "z": 1000}, WS, wheel_load=load)
        else:
            body(wsn, "wheelset", xb + dx, M_TRAILER_WS, {"x": 750, "y": 120, "z": 750}, WS, wheel_load=load_trailer)
    if motor:
        body(name, "frame", xb, M_MOTOR_FRAME, {"x": 1800, "z": 2800}, FR)
    else:
        body(name, "frame", xb, M_TRAILER_FRAME, {"x": 1200, "z": 1800}, FR)
body("car1", "car_body", X_CAR1, M_CAR1, {"x": 36000, "z": 1.0e6}, FR)
body("car2", "car_body", X_CAR2, M_CAR2, {"x": 42000, "z": 1.15e6}, FR)
body("steering_rod", "frame", X_ROD, M_ROD, {"z": r(M_ROD * L_ROD**2 / 12)}, ["y", "psi"])
bodies.append({"name": "angle_rod", "kind": "frame", "mass": 30, "inertia": {"z": 10},
               "dofs": ["psi"], "link": {"to": "car1", "at": [X_ANGLE, Y_ANGLE, Z_UNDERFRAME]}, "mirror": True})
# KERF bogie: as kerf-half-car, the car body now the front car 7 m behind the bogie
d = X_KERF - X_CAR1
el("kerf_primary_front", "ws1", "kerf", [0.2, 1.0, 0.0], [0.2, 1.0, 0.15], stiffness={"x": 1.5e6, "y": 1.0e6, "z": 6.0e5}, mirror=True)
el("kerf_primary_rear", "ws1", "kerf", [-0.2, 1.0, 0.0], [-0.2, 1.0, 0.15], stiffness={"x": 1.5e6, "y": 1.0e6, "z": 6.0e5}, mirror=True)
el("kerf_primary_damper_front", "ws1", "kerf", [0.2, 1.05, 0.0], [0.2, 1.05, 0.15], damping={"z": 5.0e3}, mirror=True)
el("kerf_primary_damper_rear", "ws1", "kerf", [-0.2, 1.05, 0.0], [-0.2, 1.05, 0.15], damping={"z": 5.0e3}, mirror=True)
el("kerf_secondary", "kerf", "car1", [0.0, 1.0, -0.1], [d, 1.0, 0.9], stiffness={"x": 1.2e5, "y": 1.2e5, "z": 4.0e5}, mirror=True)
el("kerf_anti_pitch", "kerf", "car1", [0.0, 0.9, 0.2], [d, 0.9, 1.2], stiffness={"x": 1.0e5}, mirror=True)
el("kerf_lateral_damper", "kerf", "car1", [0.0, 0.0, -0.1], [d, 0.0, 0.9], damping={"y": 2.0e4})
el("kerf_vertical_damper", "kerf", "car1", [0.0, 1.1, -0.1], [d, 1.1, 0.9], damping={"z": 1.5e4}, mirror=True)
el("kerf_yaw_damper", "kerf", "car1", [0.0, 1.25, -0.1], [d, 1.25, 0.9], damping={"x": "1.5e5 * yaw_damping"}, series_stiffness={"x": 5.0e6}, mirror=True)
# two-axle bogies
for i, (xb, name, car, xc) in enumerate([(X_BOGIE2, "bogie2", "car1", X_CAR1), (X_BOGIE3, "bogie3", "car2", X_CAR2), (X_BOGIE4, "bogie4", "car2", X_CAR2)]):
    motor = car == "car2"
    kp = {"x": 1.0e7, "y": 5.0e6, "z": 1.2e6} if motor else {"x": 8.0e6, "y": 4.0e6, "z": 1.0e6}
    cp = 1.5e4 if motor else 1.0e4
    ks = {"x": 2.5e5, "y": 2.5e5, "z": 6.0e5} if motor else {"x": 2.0e5, "y": 2.0e5, "z": 5.0e5}
    cz, cy = (2.5e4, 4.0e4) if motor else (2.0e4, 3.0e4)
    for j, dx in enumerate([HALF_BASE, -HALF_BASE]):
        wsn = f"ws{2 + 2*i + j}"
        el(f"{wsn}_primary", wsn, name, [0.0, 1.0, 0.0], [dx, 1.0, 0.15], stiffness=kp, mirror=True)
        el(f"{wsn}_primary_damper", wsn, name, [0.0, 1.05, 0.0], [dx, 1.05, 0.15], damping={"z": cp}, mirror=True)
    rel = xb - xc
    el(f"{name}_secondary", name, car, [0.0, 1.0, -0.1], [rel, 1.0, 0.9], stiffness=ks, mirror=True)
    el(f"{name}_vertical_damper", name, car, [0.0, 1.1, -0.1], [rel, 1.1, 0.9], damping={"z": cz}, mirror=True)
    el(f"{name}_lateral_damper", name, car, [0.0, 0.0, -0.1], [rel, 0.0, 0.9], damping={"y": cy})
# the coupling between the cars: a central coupler, lateral and vertical, free in yaw
el("coupler", "car1", "car2", [X_COUPLER - X_CAR1, 0.0, 0.8], [X_COUPLER - X_CAR2, 0.0, 0.8],
   stiffness={"y": 1.0e7, "z": 1.0e7}, damping={"y": 2.0e4, "z": 2.0e4})
# the mechanical steering (thesis section 8.1, fig. 8.2)
el("rod_to_car1", "steering_rod", "car1", [0.0 - X_ROD, 0.0, 0.0], [0.0 - X_CAR1, 0.0, Z_UNDERFRAME], stiffness={"y": 1.0e8}, damping={"y": 1.0e4})
el("rod_to_car2", "steering_rod", "car2", [ROD_REAR - X_ROD, 0.0, 0.0], [ROD_REAR - X_CAR2, 0.0, Z_UNDERFRAME], stiffness={"y": 1.0e8}, damping={"y": 1.0e4})
el("rod_to_angle_rod", "steering_rod", "angle_rod", [X_ANGLE - ARM_IN - X_ROD, Y_ANGLE, 0.0], [-ARM_IN, 0.0, 0.0], stiffness={"y": 1.0e8}, damping={"y": 4.0e3}, mirror=True)
el("steering", "angle_rod", "kerf", [0.0, ARM_OUT, 0.0], [X_ANGLE - X_KERF, Y_ANGLE + ARM_OUT, -0.1], stiffness={"x": "c_steering"}, mirror=True)
contact = {"kind": "table", "wheel": "profiles/MBench_S1002_v3.prw", "rail": "profiles/MBench_UIC60_v3.prr",
  "inclination": 0.0, "step": 2e-5, "interpolation": "monotone", "wheel_load": load_kerf, "friction": "mu", "law": "she",
  "normal": {"law": "constant", "stiffness": 1.0e9}}
problem = {"format": "bifur.problem/1", "name": "two-car-test-vehicle", "description": "DESCRIPTION", "source": "SOURCE",
  "model": {"kind": "railway", "speed": "V", "bodies": bodies, "suspension": susp, "contact": contact},
  "parameters": {"V": 20.0, "c_steering": 3.0e5, "mu": 0.3, "yaw_damping": 1.0},
  "units": {"V": "m/s", "c_steering": "N/m per steering spring (angle rod to the single-axle bogie)", "mu": "-",
            "yaw_damping": "fraction of 1.5e5 N s/m per yaw damper of the single-axle bogie"}}

DESCRIPTION = (
    "The two-car test train of Slivsgaard (1995) chapter 8 (section 8.1, fig. 8.2): two car bodies "
    "(y, z, phi, psi; car1 the driving trailer in front, 26 t, car2 the motor car, 30 t, centres 21 m apart) "
    "joined by a central coupler (lateral and vertical springs and dampers at the gap, free in yaw); "
    "under car1 the single-axle KERF bogie of kerf-half-car at the front (7 m ahead of the car's centre: "
    "the same wheelset, frame, primary suspension, secondary springs, dampers and yaw dampers with series "
    "stiffness; its two steering springs now go to the angle rods) and a two-axle trailer bogie at the rear; "
    "under car2 two two-axle motor bogies (heavier wheelsets and frames, stiffer suspension); every two-axle "
    "bogie as the thesis describes it: per wheelset two 3-D primary springs and two vertical dampers, "
    "secondary two 3-D springs, two vertical dampers and one lateral damper, wheelbase 2.5 m, no yaw dampers. "
    "Seven wheelsets (y, z, phi, psi and the spin perturbation theta): ws1 on the KERF bogie, then front to rear. "
    "The mechanical steering: a coupling rod (steering_rod, y and psi, 150 kg, 19 m long under car1) held "
    "laterally by car1 at its centre and by car2 0.5 m behind the coupler, so it turns with the cars' relative "
    "yaw; two angle rods (bell cranks, psi only, 30 kg, 10 kg m2) linked at their centres of gravity to car1 "
    "1.5 m ahead of the KERF bogie at y = +-0.9 m (links, eq. 2.12: their forces pass to car1, eq. 8.1; bifur "
    "keeps their small mass on the host, where the thesis neglects their accelerations); each driven laterally "
    "by the coupling rod at an arm of 0.3 m and pushing the bogie longitudinally through the steering spring "
    "c_steering at an arm of 0.35 m (at y = +-1.25 m on the frame, where kerf-half-car has its steering springs, "
    "so the two models' c_steering compare as in section 8.2): in a steady curve the gear turns the bogie by "
    "about a third of the cars' relative yaw, i.e. radially. The 'very stiff' springs of the thesis are 100 MN/m "
    "here, with small dampers (rubber bushes) so that the rods' own modes are damped; at 20 m/s the train's "
    "stiffest eigenvalues have real parts down to -2780 1/s and frequencies up to 2720 rad/s, which DOP853 "
    "follows (a 3 s simulation with flange contact takes 7 s), so no constraint formulation is needed. 121 first-order equations, as the thesis counts on rigid track: 7 wheelsets x 9, "
    "4 frames x 8, 2 cars x 8, the coupling rod 4, the angle rods 2 x 2, the KERF yaw dampers' series nodes 2. "
    "Static wheel loads per wheelset from the masses (the KERF axle carries half of car1). Contact as kerf-half-car: "
    "S1002 wheels on UIC60 rails (RAILS), table in 0.02 mm steps, monotone interpolation, elastic normal contact "
    "(1e9 N/m), Shen-Hedrick-Elkins creep. Every mass, inertia, stiffness, damping and position is bifur's own "
    "choice for a 1970s suburban two-car set (the thesis does not print them), set once from typical values and "
    "not tuned to reproduce any figure. Generated by scripts/two_car_problem.py.")
SOURCE = ("Model structure: Slivsgaard (1995) section 8.1, fig. 8.2, eq. 8.1 (steering), chapter 5 (KERF bogie), "
          "eqs. 2.6-2.12; numbers: bifur's own (see description); profiles: Manchester benchmark "
          "(problems/profiles/README.md)")

def flipped(problem):
    """The vehicle running the other way: every longitudinal position and
    attachment point mirrored (x -> -x), so the KERF bogie trails."""
    p = json.loads(json.dumps(problem))
    for b in p["model"]["bodies"]:
        if "x" in b:
            b["x"] = r(-b["x"]) + 0.0
        if "link" in b:
            b["link"]["at"][0] = r(-b["link"]["at"][0]) + 0.0
    for e in p["model"]["suspension"]:
        for key in ("at", "at2"):
            e[key][0] = r(-e[key][0]) + 0.0
    for sensor in p["model"].get("sensors", []):
        sensor["at"][0] = r(-sensor["at"][0]) + 0.0
    return p

# The moving track of kerf-half-car-track (thesis section 7.1).
MOVING_TRACK = {"kind": "moving", "mass": 500, "stiffness": {"y": 25000000.0, "z": 100000000.0},
                "damping": {"y": 45000.0, "z": 90000.0}}

def variant(name, rails, inclination, extra_description, curve=None, trailing=False, parameters=None,
            track=None, arm=False):
    """One problem file: `parameters` maps a name to (default value, unit); `arm` makes the angle rods'
    output arm the parameter steering_arm."""
    p = json.loads(json.dumps(problem))
    if arm:
        for e in p["model"]["suspension"]:
            if e["name"] == "steering":
                e["at"][1] = "steering_arm"
    p["name"] = name
    p["description"] = DESCRIPTION.replace("RAILS", rails) + extra_description
    p["model"]["contact"]["inclination"] = inclination
    if curve:
        p["model"]["curve"] = curve
    if track:
        p["model"]["track"] = track
    for key, (value, unit) in (parameters or {}).items():
        p["parameters"][key] = value
        p["units"][key] = unit
    if trailing:
        p = flipped(p)
    return p

def dump(o, ind=0):
    pad = "  " * ind
    if isinstance(o, dict) and ind <= 1:
        items = [f"{pad}  {json.dumps(k)}: {dump(v, ind + 1)}" for k, v in o.items()]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(o, list) and o and isinstance(o[0], dict):
        return "[\n" + ",\n".join(pad + "  " + json.dumps(v) for v in o) + "\n" + pad + "]"
    return json.dumps(o)

problem["source"] = SOURCE
# The bundled rail is already canted 1:40 (problems/profiles/README.md): 1:20
# turns it by the difference.
TO_1_20 = r(math.atan(1 / 20) - math.atan(1 / 40))
variants = [
    variant("two-car-test-vehicle", "inclined 1:40", 0.0, ""),
    variant("two-car-test-vehicle-1-20", "inclined 1:20", TO_1_20,
            " This variant: the rails at 1:20 (the bundled 1:40 profile turned by atan(1/20) - atan(1/40); "
            "its lower gauge face then overhangs, which the contact search handles), the thesis's inclination "
            "for figs 8.3-8.6 and 8.16-8.22."),
    variant("two-car-test-vehicle-trailing", "inclined 1:40", 0.0,
            " This variant: the train runs the other way (every longitudinal position mirrored), so the KERF "
            "bogie trails at the rear of car1; the wheelsets keep their names (ws1 is still the KERF wheelset).",
            trailing=True),
    variant("two-car-test-vehicle-curve", "inclined 1:20", TO_1_20,
            " This variant: a steady right-hand curve of radius R (default 500 m) with 150 mm cant at 30 m/s "
            "(a cant deficiency of about 125 mm) on rails at 1:20, as thesis fig. 8.20; the quasi-static "
            "position by `bifur eq` (scripts/two_car_curves.sh: along V to a user point at 30 m/s, then "
            "along c_steering; docs/thesis-chapter8.md).",
            curve={"radius": "R", "cant": 0.15},
            parameters={"V": (30.0, "m/s"), "R": (500.0, "m, positive for a right-hand curve")}),
    variant("two-car-test-vehicle-curve-1-40", "inclined 1:40", 0.0,
            " This variant: the steady curve of two-car-test-vehicle-curve (R = 500 m, 150 mm cant, 30 m/s) "
            "on rails at 1:40, whose conicity with S1002 at the centre (0.110) is the one nearest the thesis's "
            "DSB82/UIC60 at 1:20 (0.109, table 3.2; 0.102 at 1:40); bifur's S1002/UIC60 at 1:20 is nearly cylindrical "
            "(docs/thesis.md).",
            curve={"radius": "R", "cant": 0.15},
            parameters={"V": (30.0, "m/s"), "R": (500.0, "m, positive for a right-hand curve")}),
]
S_CURVE = {
    "sections": [{"length": 50.0}, {"length": 100.0, "radius": 300.0},
                 {"length": 100.0, "radius": -300.0}, {"length": 100.0}],
    "start": 40.0,
}
S_CURVE_TEXT = (
    " This variant: the S-curve of thesis section 8.4 (fig. 8.21): radii 300 m right then left, no cant, "
    "no transition curves (the curvature jumps), at 14 m/s (a cant deficiency of 100 mm) with c_steering "
    "750 kN/m, as the thesis. Layout from s = 0: 50 m straight, 100 m right-hand curve, 100 m left-hand "
    "curve, 100 m straight; car1's centre starts at s = 40 m, so ws1 (7 m ahead of it) is 3 m before the "
    "first curve and the rear wheelsets 29 m behind it on the straight. The right-hand side depends on time "
    "(the track under the train changes): a problem for `bifur simulate`; the angle of attack is a "
    "wheelset's psi (its yaw from its radial line, fig. 8.22). ")
S_PARAMETERS = {"V": (14.0, "m/s"), "c_steering": (750000.0, "N/m"),
                "steering_arm": (ARM_OUT, "m: the angle rods' output arm, which sets the gear (the KERF bogie "
                                 "turns by 0.348 x steering_arm / 0.35 of the cars' relative yaw; 0 leaves it "
                                 "held in yaw by c_steering alone)")}
S_ARM_TEXT = (" The angle rods' output arm is the parameter steering_arm (default 0.35 m): the bogie's yaw "
              "stiffness on the gear, 2 c_steering (1.25 m)^2, does not change with it, the gear's ratio does.")
variants += [
    variant("two-car-test-vehicle-s-curve", "inclined 1:20", TO_1_20,
            S_CURVE_TEXT + "Rails at 1:20, as the thesis." + S_ARM_TEXT, curve=S_CURVE,
            parameters=S_PARAMETERS, arm=True),
    variant("two-car-test-vehicle-s-curve-1-40", "inclined 1:40", 0.0,
            S_CURVE_TEXT + "Rails at 1:40: the contact nearest the thesis's 1:20 (see "
            "two-car-test-vehicle-curve-1-40)." + S_ARM_TEXT, curve=S_CURVE, parameters=S_PARAMETERS, arm=True),
    variant("two-car-test-vehicle-s-curve-1-40-track", "inclined 1:40", 0.0,
            S_CURVE_TEXT + "Rails at 1:40, and under every wheelset the moving track of kerf-half-car-track "
            "(thesis section 7.1: a 500 kg track body on 25 MN/m lateral and 100 MN/m vertical springs, damped "
            "at 20 % of critical): on rigid track the wheelsets in flange contact bounce on the undamped "
            "contact stiffness and are thrown off (docs/thesis-chapter8.md); 149 states." + S_ARM_TEXT,
            curve=S_CURVE, parameters=S_PARAMETERS, track=MOVING_TRACK, arm=True),
]
# Ride on irregular track (thesis chapter 9): the ORE/ERRI B176 low-level
# track of kerf-half-car-ride under every wheelset, accelerometers where the
# thesis's test runs had them (section 9.1) and the KERF yaw damper's stroke.
ride = variant("two-car-test-vehicle-ride", "inclined 1:40", 0.0,
               " This variant: 1200 m of random track with the ORE/ERRI B176 low-level spectrum "
               "(tracks/erri-low-1200m.csv, as kerf-half-car-ride), car1's centre at s = 40 m at t = 0 "
               "(ws1 at 47 m, the last wheelset at 10.75 m), with accelerometers on car1 above the KERF bogie "
               "and above its two-axle bogie (car1_over_kerf, car1_over_bogie2: 0.5 m below car1's centre "
               "of gravity), on the KERF frame and on bogie2's frame (thesis section 9.1: 'the lateral "
               "accelerations on the single-axle bogie, on the two-axle bogie on the same car and on the car "
               "body above the two bogies were measured'), and the right KERF yaw damper's stroke "
               "(kerf_yaw_damper_r.dx, figs. 9.12/9.13). The right-hand side depends on time: simulate only; "
               "ws1 reaches the track's end taper after about 37 s at 30 m/s.",
               parameters={"V": (30.0, "m/s")})
ride["model"]["irregularities"] = {"file": "tracks/erri-low-1200m.csv", "start": 40.0}
ride["model"]["sensors"] = [
    {"name": "car1_over_kerf", "body": "car1", "at": [X_KERF - X_CAR1, 0.0, 0.5]},
    {"name": "car1_over_bogie2", "body": "car1", "at": [X_BOGIE2 - X_CAR1, 0.0, 0.5]},
    {"name": "kerf_frame", "body": "kerf", "at": [0.0, 0.0, 0.0]},
    {"name": "bogie2_frame", "body": "bogie2", "at": [0.0, 0.0, 0.0]},
]
ride["model"]["displacements"] = ["kerf_yaw_damper_r"]
# The same run the other way (section 9.1.1: "the accelerations are bigger
# when the single-axle bogie is placed at the front"): the KERF bogie
# trails, on the same track from the same start.
ride_trailing = flipped(ride)
ride_trailing["name"] = "two-car-test-vehicle-ride-trailing"
ride_trailing["description"] = ride["description"] + (
    " This variant: the train runs the other way (every longitudinal position mirrored, as "
    "two-car-test-vehicle-trailing), so the KERF bogie trails at the rear of car1; ws1 is then at "
    "33 m at t = 0 and the leading wheelset at 69.25 m.")
variants += [ride, ride_trailing]
# A change of ballast (thesis section 8.5, figs 8.23/8.24): the rails as
# vertical Euler-Bernoulli beams on discrete sleepers (section 7.2), the
# ballast 200 MN/m, 20 MN/m for 25 m from 12.5 m ahead of ws1's start, the
# car bodies with pitch. The track numbers other than the two ballast
# stiffnesses and the UIC60 rail's are chosen (the thesis does not print
# them): pad 200 MN/m and 50 kN s/m per rail and sleeper, ballast damping
# 60 kN s/m, sleepers 150 kg every 0.625 m (as kerf-half-car-beam).
BALLAST_START = 2.0 - (X_BOGIE4 - HALF_BASE - X_CAR1)   # car1 centre when ws7 is 2 m along
WS1_START = BALLAST_START + X_KERF
SOFT_FROM, SOFT_TO = r(WS1_START + 12.5), r(WS1_START + 37.5)
BALLAST_TRACK = {
    "kind": "beam", "length": 160.0, "modes": 256, "mass_per_length": 60.0,
    "sleeper_spacing": 0.625, "sleeper_mass": 150.0, "start": r(BALLAST_START),
    "vertical": {
        "bending_stiffness": r(2.1e11 * 3.055e-5),
        "pad": {"stiffness": 2.0e8, "damping": 5.0e4},
        "ballast": {"stiffness": 2.0e8, "damping": 6.0e4},
        "ballast_sections": [{"from": SOFT_FROM, "to": SOFT_TO, "stiffness": 2.0e7}],
    },
    "probes": [{"name": "soft_point", "x": r((SOFT_FROM + SOFT_TO) / 2)},
               {"name": "hard_point", "x": 100.0}],
}
ballast = variant(
    "two-car-test-vehicle-ballast", "inclined 1:20", TO_1_20,
    " This variant: a change in the vertical flexibility of the track (thesis section 8.5, figs 8.23/8.24) "
    "at 30 m/s with c_steering 750 kN/m on rails at 1:20, as the thesis. The rails are Euler-Bernoulli "
    "beams vertically (section 7.2, eqs. 7.2-7.7; rigid laterally, as the thesis's vertical case): 160 m "
    "pinned at both ends, 256 modes per rail, UIC60 (60 kg/m, E I_y = 2.1e11 x 3.055e-5 N m2), sleepers "
    "every 0.625 m; the ballast under a sleeper is 200 MN/m, and 20 MN/m for the 25 m from 12.5 m to "
    f"37.5 m ahead of ws1's start ({SOFT_FROM}-{SOFT_TO} m along the track), the thesis's numbers; the pad "
    "(200 MN/m, 50 kN s/m per rail and sleeper), the ballast damping (60 kN s/m), the sleeper mass "
    "(150 kg) are bifur's own choices. The car bodies pitch (chi; pitch inertia taken equal to the yaw "
    "inertia, a long box), which the thesis adds for this study; accelerometers on car1's floor above "
    "the KERF bogie and above bogie2, and on car2 above bogie3 (section 8.5: 'a vertical acceleration in "
    "the car body above the single-axle bogie ... and over the two-axle bogie'); the track probes "
    "soft_point and hard_point give the rails' displacement at a fixed point of each kind of ballast "
    "(fig. 8.24). At t = 0 the train is at its static equilibrium on rigid rails (ws7 2 m along the "
    "track) and settles into the flexible track in the first 12.5 m. 1661 states: the train's 121, the "
    "car bodies' pitch (4) and the track's 4 x 256 modal and 2 x 256 sleeper states. The right-hand side depends on "
    "time: simulate only (scripts/two_car_ballast.sh).",
    parameters={"V": (30.0, "m/s"), "c_steering": (750000.0, "N/m")}, track=BALLAST_TRACK)
for b in ballast["model"]["bodies"]:
    if b["kind"] == "car_body":
        b["dofs"] = b["dofs"] + ["chi"]
        b["inertia"]["y"] = b["inertia"]["z"]
ballast["model"]["sensors"] = [
    {"name": "car1_over_kerf", "body": "car1", "at": [X_KERF - X_CAR1, 0.0, Z_UNDERFRAME]},
    {"name": "car1_over_bogie2", "body": "car1", "at": [X_BOGIE2 - X_CAR1, 0.0, Z_UNDERFRAME]},
    {"name": "car2_over_bogie3", "body": "car2", "at": [X_BOGIE3 - X_CAR2, 0.0, Z_UNDERFRAME]},
]
variants.append(ballast)
for p in variants:
    path = os.path.join("problems", p["name"] + ".json")
    with open(path, "w") as f:
        f.write(dump(p) + "\n")
    print("wrote", path)
