"""The master couples our bridge FMU with a vehicle FMU made by another tool (pythonfmu)."""
import csv
import os
import pathlib
import subprocess
import sys
import sysconfig

import numpy as np

from conftest import BIN, run

HERE = pathlib.Path(__file__).resolve().parent


def test_pythonfmu_vehicle_couples_with_our_bridge_and_matches_monolithic(fmus, tmp_path):
    subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(HERE / "sprung_mass_fmu.py"), "-d", str(tmp_path), "--handle-state"],
                   check=True, capture_output=True, text=True)
    fmu = tmp_path / "SprungMass.fmu"
    assert fmu.exists()
    sc = tmp_path / "sc.toml"
    sc.write_text(f"""
[[fmu]]
name = "bridge"
path = "{fmus / 'bridge.fmu'}"
[[fmu]]
name = "vehicle"
path = "{fmu}"
parameters = {{ speed = 30.0, x0 = 0.0 }}
[time]
step = 0.001
end = 2.5
[record]
variables = ["bridge.midspan.w", "vehicle.contact[1].Fz"]
""")
    env = dict(os.environ)
    # pythonfmu's binary expects libpython's symbols in the host process and its package on sys.path
    env["LD_PRELOAD"] = str(pathlib.Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("LDLIBRARY"))
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    out = tmp_path / "out"
    run(BIN / "vbi", "run", sc, "-o", out, env=env)
    co = list(csv.DictReader(open(out / "timeseries.csv")))
    ref = tmp_path / "mono.csv"
    run(BIN / "vbi", "mono", "--sprung", "40000,2000,1.2e6,2e4", "--speed", "30", "--dt", "0.001", "-o", ref)
    mo = list(csv.DictReader(open(ref)))
    n = len(co)
    w_co = np.array([float(r["bridge.midspan.w"]) for r in co])
    w_mo = np.array([float(r["midspan.w"]) for r in mo[:n]])
    f_co = np.array([float(r["vehicle.contact[1].Fz"]) for r in co])
    f_mo = np.array([float(r["contact[1].Fz"]) for r in mo[:n]])
    t_co = np.array([float(r["time"]) for r in co])
    t_mo = np.array([float(r["time"]) for r in mo[:n]])
    assert np.allclose(t_co, t_mo, atol=1e-9)
    assert np.max(np.abs(w_co - w_mo)) <= 1e-6 * np.max(np.abs(w_mo))
    assert np.max(np.abs(f_co - f_mo)) <= 1e-6 * f_mo[0]
