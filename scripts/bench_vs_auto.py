#!/usr/bin/env python3
"""Side-by-side timing of bifur and AUTO-07p on N Bautin oscillators coupled
through their mean (issue 3's benchmark):

    x_i' = f(x_i) + k (mean(x) - x_i),  k = 0.5,  f = Bautin normal form, beta = 1.

The synchronous orbit has the Hopf point at mu = 0 and the fold of cycles at
mu = -beta^2/4 whatever N. Each tool traces the periodic branch HB -> LPC ->
mu = 0.5; the table gives wall times of that branch (equilibria excluded) and
the fold each tool found.

Needs: target/release/bifur (cargo build --release) and AUTO-07p
(apt-get install -y gfortran auto-07p). Run from the repository root:
    python3 scripts/bench_vs_auto.py [N ...]
"""
import json, os, re, shutil, subprocess, sys, tempfile, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIFUR = os.path.join(ROOT, "target", "release", "bifur")
K = 0.5


def problem_json(n_osc, symmetric):
    states, eqs = [], {}
    mx = "(" + " + ".join(f"x{i}" for i in range(n_osc)) + f")/{n_osc}"
    my = "(" + " + ".join(f"y{i}" for i in range(n_osc)) + f")/{n_osc}"
    defs = {"mx": mx, "my": my}
    for i in range(n_osc):
        states += [f"x{i}", f"y{i}"]
        defs[f"g{i}"] = f"mu + beta*(x{i}^2 + y{i}^2) - (x{i}^2 + y{i}^2)^2"
        eqs[f"x{i}"] = f"g{i}*x{i} - y{i} + {K}*(mx - x{i})"
        eqs[f"y{i}"] = f"x{i} + g{i}*y{i} + {K}*(my - y{i})"
    model = {"kind": "ode", "states": states, "definitions": defs, "equations": eqs}
    if symmetric:
        model["symmetry"] = {s: "-" + s for s in states}
    return {"format": "bifur.problem/1", "name": f"bautin-mean-{n_osc}", "model": model,
            "parameters": {"mu": -0.1, "beta": 1.0}}


AUTO_F90 = """
SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,NDIM), DFDP(NDIM,*)
  INTEGER I, N
  DOUBLE PRECISION MX, MY, R2, G
  N = NDIM/2
  MX = 0.0D0
  MY = 0.0D0
  DO I = 1, N
    MX = MX + U(2*I-1)
    MY = MY + U(2*I)
  END DO
  MX = MX/N
  MY = MY/N
  DO I = 1, N
    R2 = U(2*I-1)**2 + U(2*I)**2
    G = PAR(1) + PAR(2)*R2 - R2**2
    F(2*I-1) = G*U(2*I-1) - U(2*I) + KCOUPLE*(MX - U(2*I-1))
    F(2*I) = U(2*I-1) + G*U(2*I) + KCOUPLE*(MY - U(2*I))
  END DO
END SUBROUTINE FUNC

SUBROUTINE STPNT(NDIM,U,PAR,T)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T
  U = 0.0D0
  PAR(1) = -0.1D0
  PAR(2) = 1.0D0
END SUBROUTINE STPNT

SUBROUTINE BCND
END SUBROUTINE BCND
SUBROUTINE ICND
END SUBROUTINE ICND
SUBROUTINE FOPT
END SUBROUTINE FOPT
SUBROUTINE PVLS
END SUBROUTINE PVLS
""".replace("KCOUPLE", f"{K}D0")

AUTO_SCRIPT = """
import time
eq = run('osc', c='osc', IPS=1, ICP=[1], UZSTOP={1: [-0.5, 0.45]}, NMX=200)
hb = eq('HB1')
start = time.time()
po = run(hb, IPS=2, ICP=[1, 11], ISW=1, NMX=2000, NPR=1000, UZSTOP={1: [-0.5, 0.5]})
print('AUTO_PO_SECONDS', time.time() - start)
for lp in po('LP'):
    print('AUTO_LP', lp['PAR(1)'])
print('AUTO_POINTS', sum(len(b) for b in po))
"""

AUTO_CONSTANTS = """NDIM= {ndim}, IPS = 1, IRS = 0, ILP = 1
ICP = [1]
NTST= 20, NCOL= 4, IAD = 3, ISP = 2, ISW = 1, IPLT= 0, NBC= 0, NINT= 0
NMX= 200, NPR= 1000, MXBF= 10, IID = 0, ITMX= 8, ITNW= 7, NWTN= 3, JAC= 0
EPSL= 1e-07, EPSU = 1e-07, EPSS = 1e-05
DS = 0.01, DSMIN= 1e-05, DSMAX= 0.1, IADS= 1
NPAR= 2, THL = {{11: 0.0}}, THU = {{}}
"""


def run_bifur(workdir, n_osc, symmetric, monodromy):
    path = os.path.join(workdir, f"osc-{n_osc}-{int(symmetric)}.json")
    with open(path, "w") as f:
        json.dump(problem_json(n_osc, symmetric), f)
    eq = os.path.join(workdir, "eq.json")
    po = os.path.join(workdir, "po.json")
    subprocess.run([BIFUR, "eq", path, "--par", "mu", "--range", "-0.5:0.45", "--direction", "up", "-o", eq],
                   check=True, capture_output=True)
    start = time.time()
    out = subprocess.run([BIFUR, "continue", path, "--par", "mu", "--range", "-0.5:0.5", "--from", eq,
                          "--point", "HB1", "--monodromy", monodromy, "-o", po],
                         check=True, capture_output=True, text=True)
    seconds = time.time() - start
    branch = json.load(open(po))
    folds = [s["par"] for s in branch["special"] if s["type"] == "LPC"]
    return seconds, folds, len(branch["points"])


def run_auto(workdir, n_osc):
    if shutil.which("auto-07p") is None:
        return None
    d = os.path.join(workdir, f"auto-{n_osc}")
    os.makedirs(d, exist_ok=True)
    open(os.path.join(d, "osc.f90"), "w").write(AUTO_F90)
    open(os.path.join(d, "c.osc"), "w").write(AUTO_CONSTANTS.format(ndim=2 * n_osc))
    open(os.path.join(d, "bench.auto"), "w").write(AUTO_SCRIPT)
    env = dict(os.environ, AUTO_DIR="/usr/lib/auto-07p")
    out = subprocess.run(["auto-07p", "bench.auto"], cwd=d, env=env, capture_output=True, text=True, timeout=3600)
    text = out.stdout + out.stderr
    seconds = re.search(r"AUTO_PO_SECONDS ([0-9.eE+-]+)", text)
    folds = [float(v) for v in re.findall(r"AUTO_LP ([0-9.eE+-]+)", text)]
    points = re.search(r"AUTO_POINTS (\d+)", text)
    if seconds is None:
        sys.stderr.write(text[-3000:])
        return None
    return float(seconds.group(1)), folds, int(points.group(1)) if points else None


def main():
    oscillators = [int(a) for a in sys.argv[1:]] or [2, 8, 16, 32]
    print("| dim | bifur, symmetric shooting, variational (default) | bifur, no symmetry, IND | bifur, no symmetry, variational | AUTO-07p (NTST 20, NCOL 4) | AUTO / bifur (no symmetry, best) | LPC: bifur / AUTO |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as workdir:
        for n_osc in oscillators:
            sym = run_bifur(workdir, n_osc, True, "variational")
            ind = run_bifur(workdir, n_osc, False, "ind")
            var = run_bifur(workdir, n_osc, False, "variational")
            auto = run_auto(workdir, n_osc)
            best = min(ind[0], var[0])
            auto_cell = f"{auto[0]:.3f} s ({auto[2]} pts)" if auto else "not run"
            ratio = f"{auto[0] / best:.1f}" if auto else "-"
            fold_auto = f"{auto[1][0]:.8f}" if auto and auto[1] else "-"
            print(f"| {2 * n_osc} | {sym[0]:.3f} s ({sym[2]} pts) | {ind[0]:.3f} s ({ind[2]} pts) | {var[0]:.3f} s | {auto_cell} | {ratio} | {sym[1][0]:.10f} / {fold_auto} |", flush=True)


if __name__ == "__main__":
    main()
