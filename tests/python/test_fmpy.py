"""Our FMUs in fmpy, a real third-party importer (pinned in tests/requirements.txt)."""
import math
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, extract, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

SPAN, EI, M = 59.4, 2e11 * 1.3645, 3790.81


def all_fmus(d):
    return sorted(d.glob("*.fmu"))


def test_every_fmu_validates_with_zero_problems(fmus):
    files = all_fmus(fmus)
    assert len(files) >= 17
    for f in files:
        problems = validate_fmu(str(f))
        assert problems == [], f"{f.name}: {problems}"


def test_binaries_export_the_full_fmi2_symbol_set(fmus, tmp_path):
    for f in ["bridge.fmu", "ec1_1_3dof.fmu"]:
        d = extract(str(fmus / f), str(tmp_path / f))
        md = read_model_description(str(fmus / f))
        so = f"{d}/binaries/linux64/{md.coSimulation.modelIdentifier}.so"
        out = subprocess.run(["nm", "-D", "--defined-only", so], check=True, capture_output=True, text=True).stdout
        syms = {line.split()[-1] for line in out.splitlines() if " T fmi2" in line}
        assert len(syms) == 44, sorted(syms)
        for s in ["fmi2DoStep", "fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
                  "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2GetStringStatus"]:
            assert s in syms


def static_truncation_bound(n_modes):
    # relative error of the modal static midspan deflection under a midspan load, modes > n_modes:
    # (96/π⁴) Σ_{odd j > n} 1/j⁴ (symmetric modes only contribute at midspan)
    return 96 / math.pi**4 * sum(1 / j**4 for j in range(n_modes + 1, 2001) if j % 2 == 1)


def test_bridge_under_constant_midspan_force_converges_to_pl3_48ei(fmus):
    p = 100e3
    r = simulate_fmu(str(fmus / "bridge.fmu"), stop_time=40.0,
                     start_values={"contact[1].x": SPAN / 2, "contact[1].Fz": p}, output=["midspan.w", "contact[1].z"])
    exact = p * SPAN**3 / (48 * EI)
    w = r["midspan.w"][-1]
    # error budget: modal truncation (10 modes) + the FE's missing local deflection inside the loaded
    # element (the load sits mid-element with 25 elements: P h³/192EI, i.e. (h/L)³/4 relative; nodal
    # values of Hermite elements are exact) + the decayed transient e^{-ζω₁t} (ζ = 2 %, t = 40 s: 1e-8)
    tol = static_truncation_bound(10) + (1 / 25) ** 3 / 4 + 1e-7
    assert abs(w - exact) / exact <= tol, (w, exact, tol)
    assert r["contact[1].z"][-1] == pytest.approx(w, rel=1e-12)
    assert r["midspan.w"].max() > 1.5 * exact  # the sudden load overshoots


def test_vehicle_on_rigid_rail_returns_static_axle_loads(fmus):
    import csv, io, zipfile
    for name in ["ec1_1_3dof.fmu", "ec1_5_3dof.fmu", "etr500y_3dof.fmu", "hslm_a1_2dof.fmu", "ec1_9_sm.fmu", "ec1_5_ml.fmu"]:
        f = fmus / name
        rows = list(csv.DictReader(io.StringIO(zipfile.ZipFile(f).read("resources/train.csv").decode())))
        names = [f"contact[{i + 1}].Fz" for i in range(len(rows))]
        r = simulate_fmu(str(f), stop_time=2.0, output=names)
        for i, row in enumerate(rows):
            q = float(row["load_kN"]) * 1e3
            assert np.all(r[names[i]] == q), (name, i, r[names[i]][:3], q)


def slave(fmus, name, inst):
    f = fmus / name
    d = extract(str(f))
    md = read_model_description(str(f))
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=inst)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    return s, vr, md


def start(s):
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()


def test_save_restore_replays_a_step_bit_identically_in_fmpy(fmus):
    s, vr, _ = slave(fmus, "bridge.fmu", "b1")
    start(s)
    x, f, w = vr["contact[1].x"], vr["contact[1].Fz"], vr["midspan.w"]
    s.setReal([x, f], [20.0, 1e5])
    t = 0.0
    for _ in range(40):
        s.doStep(t, 2e-3)
        t += 2e-3
    state = s.getFMUstate()
    s.setReal([x], [21.0])
    s.doStep(t, 2e-3, noSetFMUStatePriorToCurrentPoint=False)
    first = s.getReal([w])[0]
    s.setFMUstate(state)
    s.setReal([x], [40.0])
    s.doStep(t, 2e-3, noSetFMUStatePriorToCurrentPoint=False)
    assert s.getReal([w])[0] != first
    s.setFMUstate(state)
    s.setReal([x], [21.0])
    s.doStep(t, 2e-3, noSetFMUStatePriorToCurrentPoint=False)
    assert s.getReal([w])[0] == first
    # serialize → deserialize into a fresh instance
    blob = s.serializeFMUstate(state)
    s2, _, _ = slave(fmus, "bridge.fmu", "b2")
    start(s2)
    st2 = s2.deSerializeFMUstate(blob)
    s2.setFMUstate(st2)
    s2.setReal([x], [21.0])
    s2.doStep(t, 2e-3)
    assert s2.getReal([w])[0] == first
    s.freeFMUstate(state)
    s2.freeFMUstate(st2)
    for q in (s, s2):
        q.terminate()
        q.freeInstance()


def test_misuse_from_fmpy_is_reported_not_crashing(fmus):
    s, vr, md = slave(fmus, "ec1_1_3dof.fmu", "m1")
    start(s)
    with pytest.raises(FMICallException):
        s.setReal([vr["contact[1].Fz"]], [1.0])  # an output
    with pytest.raises(FMICallException):
        s.setReal([vr["contact[1].z"]], [float("nan")])
    with pytest.raises(FMICallException):
        s.setReal([10**6], [0.0])  # unknown value reference
    with pytest.raises(FMICallException):
        s.doStep(0.5, 1e-3)  # not the current time
    with pytest.raises(FMICallException):
        s.doStep(0.0, -1e-3)
    with pytest.raises(FMICallException):
        s.deSerializeFMUstate(b"\x00" * 64)
    s.doStep(0.0, 1e-3)  # still usable
    s.terminate()
    s.freeInstance()
    bad = FMU2Slave(guid="{wrong}", unzipDirectory=extract(str(fmus / "ec1_1_3dof.fmu")), modelIdentifier=md.coSimulation.modelIdentifier, instanceName="m2")
    with pytest.raises(Exception):
        bad.instantiate()
