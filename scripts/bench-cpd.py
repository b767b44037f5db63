#!/usr/bin/env python3
"""Non-rigid CPD benchmark: chairlift-perception register against PyPI pycpd
(and probreg, if it imports) on the same clouds, same lambda, beta, iterations.

Clouds: ../shared/cpd (template_M*.xyz, target_N*.xyz, template_M*_gt.xyz; see
its README). Error = mean distance from the warped template points to their
ground-truth rows; fit = mean distance to the nearest target point.

Two settings are run by every implementation:
  paper     lambda = beta = 3 in metres, w = 0, 30 iterations, CPD's initial sigma2
  chairlift chairlift's default (joint normalisation by the target's centroid and
            RMS radius, lambda = 0.37, beta = 14, sigma2_init = 0.08, 30 iterations,
            truncated E-step); peers get the same normalised clouds and parameters.
  chairlift dense  the same with the dense E-step (--truncation 0), chairlift only.
Time: wall seconds of the registration itself (the binary's own "seconds"; for the
Python peers the register() call), median of --repeat runs, plus CPU seconds;
the machine is shared, so wall time includes waiting for a core.

    scripts/bench-cpd.py [--m 500] [--n 5000] [--repeat 3] [--bin PATH] [--json]

The venv: python3 -m venv .venv-bench && .venv-bench/bin/pip install -r scripts/requirements-bench.txt
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VENV = os.path.join(ROOT, ".venv-bench")
DATA = os.path.normpath(os.path.join(ROOT, "..", "shared", "cpd"))

SETTINGS = {
    "paper": dict(lam=3.0, beta=3.0, w=0.0, iterations=30, normalize=False, sigma2=None, args=["--paper"]),
    "chairlift": dict(lam=0.37, beta=14.0, w=0.0, iterations=30, normalize=True, sigma2=0.08, args=[]),
    # The same with every (template, target) pair in the E-step: what the
    # truncation saves (peers are exact anyway, so only chairlift runs it).
    "chairlift dense": dict(lam=0.37, beta=14.0, w=0.0, iterations=30, normalize=True, sigma2=0.08,
                            args=["--truncation", "0"], peers=False),
}


def ensure_venv():
    try:
        import numpy  # noqa: F401
        import pycpd  # noqa: F401
    except ImportError:
        py = os.path.join(VENV, "bin", "python")
        if os.path.abspath(sys.executable) == os.path.abspath(py):
            sys.exit("bench-cpd: pycpd/numpy missing in .venv-bench: pip install -r scripts/requirements-bench.txt")
        if not os.path.exists(py):
            subprocess.check_call([sys.executable, "-m", "venv", VENV])
            subprocess.check_call([py, "-m", "pip", "install", "-q", "-r", os.path.join(ROOT, "scripts", "requirements-bench.txt")])
        os.execv(py, [py] + sys.argv)


def find_bin(arg):
    if arg:
        return arg
    for d in [os.environ.get("CARGO_TARGET_DIR"), os.path.join(ROOT, "target")]:
        if d and os.path.exists(os.path.join(d, "release", "chairlift-perception")):
            return os.path.join(d, "release", "chairlift-perception")
    sys.exit("bench-cpd: no release chairlift-perception: cargo build --release -p perception (or --bin PATH)")


def normalise(Y, X):
    import numpy as np
    mean = X.mean(0)
    s = float(np.sqrt(((X - mean) ** 2).sum(1).mean()))
    return (Y - mean) / s, (X - mean) / s, mean, s


def metrics(W, GT, X):
    import numpy as np
    err = float(np.linalg.norm(W - GT, axis=1).mean())
    # nearest target point, in blocks to bound memory
    fit = 0.0
    for i in range(0, len(W), 256):
        d = ((W[i:i + 256, None, :] - X[None, :, :]) ** 2).sum(2)
        fit += float(np.sqrt(d.min(1)).sum())
    return err, fit / len(W)


def run_chairlift(binary, tpl, tgt, gt, s):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "w.xyz")
        cmd = [binary, "register", "--template", tpl, "--target", tgt, "--out", out, "--ground-truth", gt,
               "--lambda", str(s["lam"]), "--beta", str(s["beta"]), "--iterations", str(s["iterations"]),
               "--w", str(s["w"]), "--tolerance", "0", "--json"] + s["args"]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        r = subprocess.run(cmd, capture_output=True, text=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if r.returncode != 0:
            sys.exit("bench-cpd: chairlift-perception failed: " + r.stderr.strip())
        j = json.loads(r.stdout)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        return dict(seconds=j["seconds"], cpu=cpu, iterations=j["iterations"], error=j["error"], fit=j["fit"])


def run_pycpd(Y, X, GT, s):
    import numpy as np
    from pycpd import DeformableRegistration
    Yr, Xr, mean, scale = normalise(Y, X) if s["normalize"] else (Y, X, 0.0, 1.0)
    kw = dict(X=Xr, Y=Yr, alpha=s["lam"], beta=s["beta"], w=s["w"], max_iterations=s["iterations"], tolerance=0.0)
    if s["sigma2"] is not None:
        kw["sigma2"] = s["sigma2"]
    reg = DeformableRegistration(**kw)
    t, c = time.perf_counter(), time.process_time()
    TY, _ = reg.register()
    secs, cpu = time.perf_counter() - t, time.process_time() - c
    W = np.asarray(TY) * scale + mean
    err, fit = metrics(W, GT, X)
    return dict(seconds=secs, cpu=cpu, iterations=reg.iteration, error=err, fit=fit)


def run_probreg(Y, X, GT, s):
    import numpy as np
    from probreg import cpd
    Yr, Xr, mean, scale = normalise(Y, X) if s["normalize"] else (Y, X, 0.0, 1.0)
    reg = cpd.NonRigidCPD(Yr, beta=s["beta"], lmd=s["lam"], use_cuda=False)
    t, c = time.perf_counter(), time.process_time()
    res = reg.registration(Xr, w=s["w"], maxiter=s["iterations"], tol=0.0)
    secs, cpu = time.perf_counter() - t, time.process_time() - c
    W = np.asarray(res.transformation.transform(Yr)) * scale + mean
    err, fit = metrics(W, GT, X)
    return dict(seconds=secs, cpu=cpu, iterations=s["iterations"], error=err, fit=fit)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--m", type=int, default=500)
    ap.add_argument("--n", type=int, default=5000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--peer-repeat", type=int, default=1, help="runs of the (slow) Python peers")
    ap.add_argument("--bin")
    ap.add_argument("--data", default=DATA)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    ensure_venv()
    import numpy as np
    tpl = os.path.join(a.data, f"template_M{a.m}.xyz")
    tgt = os.path.join(a.data, f"target_N{a.n}.xyz")
    gt = os.path.join(a.data, f"template_M{a.m}_gt.xyz")
    for f in (tpl, tgt, gt):
        if not os.path.exists(f):
            sys.exit(f"bench-cpd: {f} is missing")
    binary = find_bin(a.bin)
    Y, X, GT = np.loadtxt(tpl), np.loadtxt(tgt), np.loadtxt(gt)
    try:
        import probreg  # noqa: F401
        have_probreg = True
    except ImportError:
        have_probreg = False
        print("bench-cpd: probreg does not import (no wheel for this Python); skipped", file=sys.stderr)
    impls = [("chairlift", lambda s: run_chairlift(binary, tpl, tgt, gt, s), a.repeat),
             ("pycpd", lambda s: run_pycpd(Y, X, GT, s), a.peer_repeat)]
    if have_probreg:
        impls.append(("probreg", lambda s: run_probreg(Y, X, GT, s), a.peer_repeat))
    rows = []
    for sname, s in SETTINGS.items():
        for name, fn, reps in impls:
            if name != "chairlift" and not s.get("peers", True):
                continue
            runs = [fn(s) for _ in range(max(1, reps))]
            med = dict(runs[0])
            med["seconds"] = statistics.median(r["seconds"] for r in runs)
            med["cpu"] = statistics.median(r["cpu"] for r in runs)
            rows.append(dict(setting=sname, impl=name, m=a.m, n=a.n, **med))
            print(f"  {sname:9s} {name:9s} done", file=sys.stderr)
    if a.json:
        print(json.dumps({"rows": rows, "load": os.getloadavg()}, indent=2))
        return
    print(f"M = {a.m}, N = {a.n}; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"| setting | implementation | wall s | CPU s | iterations | error mm | fit mm |")
    print(f"|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['setting']} | {r['impl']} | {r['seconds']:.3f} | {r['cpu']:.3f} | {r['iterations']} | "
              f"{r['error'] * 1e3:.1f} | {r['fit'] * 1e3:.1f} |")


if __name__ == "__main__":
    main()
