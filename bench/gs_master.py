"""A strongly coupled Gauss-Seidel master with rollback written in Python over fmpy, for the
benchmark against the Rust master: the same algorithm (bridge first, then train; quadratic
predictor; Aitken relaxation on tolerance-scaled residuals, its factor carried over from the
previous step; |ũ−u| ≤ atol + rtol·|ũ|) and the same
tolerances. Usage: python gs_master.py BRIDGE.fmu TRAIN.fmu T_END DT  → prints JSON.
"""
import json
import sys
import time

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ATOL = {".Fz": 1e-3, ".x": 1e-9, ".z": 1e-13, ".vz": 1e-11, ".az": 1e-9}
RTOL = 1e-8


def load(path, name):
    md = read_model_description(path)
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    return s, {v.name: v for v in md.modelVariables}


def atol_for(name):
    best = max((k for k in ATOL if name.endswith(k)), key=len, default=None)
    return ATOL[best] if best else 1e-10


def main():
    bpath, tpath, t_end, dt = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
    b, bv = load(bpath, "bridge")
    t, tv = load(tpath, "train")
    # connections by identical names
    t_to_b = [n for n, v in bv.items() if v.causality == "input" and n in tv and tv[n].causality == "output"]
    b_to_t = [n for n, v in tv.items() if v.causality == "input" and n in bv and bv[n].causality == "output"]
    vr_tb_src = [tv[n].valueReference for n in t_to_b]
    vr_tb_dst = [bv[n].valueReference for n in t_to_b]
    vr_bt_src = [bv[n].valueReference for n in b_to_t]
    vr_bt_dst = [tv[n].valueReference for n in b_to_t]
    atol = np.array([atol_for(n) for n in t_to_b])
    mid = bv["midspan.w"].valueReference
    for _ in range(2):
        b.setReal(vr_tb_dst, t.getReal(vr_tb_src))
        t.setReal(vr_bt_dst, b.getReal(vr_bt_src))
    b.exitInitializationMode()
    t.exitInitializationMode()
    hist = [np.array(t.getReal(vr_tb_src))]
    sb = st = None
    now = 0.0
    steps = 0
    iters = 0
    wmax = 0.0
    last_omega = None
    t0 = time.perf_counter()
    # the time grid t_k = k·dt (not a running sum), as the Rust master; exactly n_steps steps
    n_steps = round(t_end / dt) if abs(t_end / dt - round(t_end / dt)) <= 1e-9 * max(round(t_end / dt), 1) else int(np.ceil(t_end / dt))
    while steps < n_steps:
        now = steps * dt
        h = (steps + 1) * dt - now
        sb = b.getFMUstate() if sb is None else (b.freeFMUstate(sb), b.getFMUstate())[1]
        st = t.getFMUstate() if st is None else (t.freeFMUstate(st), t.getFMUstate())[1]
        if len(hist) >= 3:
            u = 3 * hist[-1] - 3 * hist[-2] + hist[-3]
        elif len(hist) == 2:
            u = 2 * hist[-1] - hist[-2]
        else:
            u = hist[-1].copy()
        omega, pr = (last_omega if last_omega is not None else 1.0), None
        for it in range(1, 51):
            if it > 1:
                b.setFMUstate(sb)
                t.setFMUstate(st)
            b.setReal(vr_tb_dst, list(u))
            b.doStep(now, h, noSetFMUStatePriorToCurrentPoint=False)
            t.setReal(vr_bt_dst, b.getReal(vr_bt_src))
            t.doStep(now, h, noSetFMUStatePriorToCurrentPoint=False)
            ut = np.array(t.getReal(vr_tb_src))
            r = (ut - u) / (atol + RTOL * np.abs(ut))
            if np.max(np.abs(r)) <= 1.0:
                if it > 2:
                    last_omega = min(max(omega, 0.05), 1.5)
                break
            if it == 50:
                raise RuntimeError(f"no convergence at t = {now + dt}")
            if pr is not None:
                dr = r - pr
                den = dr @ dr
                if den > 0:
                    omega = -omega * (pr @ dr) / den
            u = u + omega * (ut - u)
            pr = r
        iters += it
        hist = (hist + [ut])[-3:]
        steps += 1
        wmax = max(wmax, b.getReal([mid])[0])
    wall = time.perf_counter() - t0
    print(json.dumps({"steps": steps, "iterations": iters, "wall_s": wall, "max_midspan_w": wmax}))


if __name__ == "__main__":
    main()
