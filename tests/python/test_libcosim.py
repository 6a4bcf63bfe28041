"""Our FMUs coupled by a real third-party master: libcosim (libcosimpy, pinned) loads the `.ssp`
that `vbi ssp` writes and runs it with its fixed-step (Jacobi) algorithm. On cases where Jacobi
coupling is stable its results equal `vbi run` with `scheme = "weak-jacobi"` (the same data flow:
every FMU steps t_k → t_{k+1} on the others' outputs at t_k) to 1e-9 of the peak.

libcosim keeps time in integer nanoseconds, so the h it passes to fmi2DoStep wobbles in its last
bits; the FMUs must treat that as one step size."""
import csv
import zipfile

import numpy as np
import pytest

from conftest import BIN, run

libcosimpy = pytest.importorskip("libcosimpy")
from libcosimpy.CosimEnums import CosimVariableType  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402

NS = 1_000_000_000


def scenario(path, bridge, train, step, end, scheme="weak-jacobi"):
    path.write_text(
        f"""[[fmu]]
name = "bridge"
path = "{bridge}"
[[fmu]]
name = "train"
path = "{train}"
[time]
step = {step}
end = {end}
[coupling]
scheme = "{scheme}"
[record]
variables = ["bridge.midspan.w", "bridge.midspan.a", "train.contact[1].Fz"]
"""
    )
    return path


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def libcosim_run(ssp, step, end, variables):
    """Run the package in libcosim; returns {(instance, variable): samples at t_1 … t_n}."""
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(step * NS)))
    index = {s.name.decode(): s.index for s in ex.slave_infos()}
    ts = CosimObserver.create_time_series()
    ex.add_observer(ts)
    refs = {}
    for inst, var in variables:
        i = index[inst]
        vr = {v.name.decode(): v.reference for v in ex.slave_variables(i) if v.type == CosimVariableType.REAL.value}[var]
        refs[(inst, var)] = (i, vr)
        ts.start_time_series(i, vr, CosimVariableType.REAL)
    n = int(round(end / step))
    assert ex.simulate_until(int(round(end * NS))), "libcosim run failed"
    assert ex.status().current_time == int(round(end * NS))
    out = {}
    for key, (i, vr) in refs.items():
        # from step 1 (libcosimpy 0.0.6 drops the last sample when asked from step 0)
        t, steps, v = ts.time_series_real_samples(i, vr, 1, n + 5)
        assert len(v) == n, f"{key}: {len(v)} samples, expected {n}"
        assert abs(t[-1] - end * NS) <= 1, t[-1]
        out[key] = np.array(v)
    return out


@pytest.mark.parametrize(
    "train,model,step,end",
    [("ec1-5", "moving-load", 0.001, 4.0), ("ec1-1", "3dof", 0.0005, 3.0)],
)
def test_libcosim_runs_our_ssp_and_equals_weak_jacobi(tmp_path, train, model, step, end):
    b, t = tmp_path / "bridge.fmu", tmp_path / "train.fmu"
    run(BIN / "vbi-fmu", "bridge", "-o", b)
    run(BIN / "vbi-fmu", "vehicle", "--train", train, "--model", model, "-o", t)
    sc = scenario(tmp_path / "s.toml", b, t, step, end)
    ssp = tmp_path / "system.ssp"
    run(BIN / "vbi", "ssp", sc, "-o", ssp)
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
        assert {"SystemStructure.ssd", "resources/bridge.fmu", "resources/train.fmu"} <= names
        ssd = z.read("SystemStructure.ssd").decode()
        assert 'startConnector="contact[1].Fz"' in ssd and "FixedStepAlgorithm" in ssd
    run(BIN / "vbi", "run", sc, "-o", tmp_path / "out")
    ours = read_csv(tmp_path / "out" / "timeseries.csv")
    vars_ = [("bridge", "midspan.w"), ("bridge", "midspan.a"), ("train", "contact[1].Fz")]
    theirs = libcosim_run(ssp, step, end, vars_)
    for inst, var in vars_:
        a = ours[f"{inst}.{var}"][1:]
        c = theirs[(inst, var)]
        assert len(a) == len(c)
        peak = np.max(np.abs(a))
        err = np.max(np.abs(a - c)) / peak
        print(f"{train} {model} {inst}.{var}: libcosim vs vbi weak-jacobi {err:.2e} of peak {peak:.3e}")
        assert err <= 1e-9, f"{inst}.{var}: {err:.2e} of peak"


def test_ssp_to_an_existing_path_is_refused_and_nothing_is_written(tmp_path):
    out = tmp_path / "x.ssp"
    out.write_bytes(b"keep me")
    r = __import__("subprocess").run([str(BIN / "vbi"), "ssp", "-o", str(out)], capture_output=True, text=True)
    assert r.returncode != 0 and "already exists" in r.stderr
    assert out.read_bytes() == b"keep me"
    assert not list(tmp_path.glob("*.part"))
