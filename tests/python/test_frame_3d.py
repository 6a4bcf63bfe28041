"""The 3D Pontelagoscuro frame as a bridge FMU (the vertical 2D contract: mean of the two rails),
and a vehicle FMU carrying a vehicle data file, in fmpy: zero validation problems, and the static
response under a constant force equals the one the modal model's own shapes predict."""
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import BIN, run

ROOT = Path(__file__).resolve().parents[2]


def read_modal(path):
    f, z, st, pts = None, None, [], {}
    for line in path.read_text().splitlines():
        c = line.split("#")[0].strip().split(",")
        if c[0] == "frequency_hz":
            f = np.array([float(v) for v in c[1:]])
        elif c[0] == "damping_ratio":
            z = np.array([float(v) for v in c[1:]])
        elif c[0] == "station":
            st.append([float(v) for v in c[1:]])
        elif c[0] == "point":
            pts[c[1]] = np.array([float(v) for v in c[2:]])
    st = np.array(st)
    return f, z, st[:, 0], st[:, 1:], pts


def test_the_calibrated_3d_frame_runs_in_fmpy_as_a_bridge_fmu(tmp_path):
    modal = tmp_path / "p3d.modal.csv"
    run(BIN / "vbi", "frame", "--model", ROOT / "crates/vbi-frame/data/pontelagoscuro.calibrated.frame",
        "--modes", "8", "--export", modal, "--measured")
    f, zeta, xs, phi, pts = read_modal(modal)
    assert len(xs) == 133 and "midspan" in pts and "B3a_y" in pts
    (tmp_path / "b.toml").write_text('name = "pontelagoscuro_3d"\nchannels = 4\nmodal_file = "p3d.modal.csv"\n')
    fmu = tmp_path / "b3d.fmu"
    run(BIN / "vbi-fmu", "bridge", "--spec", tmp_path / "b.toml", "-o", fmu)
    assert validate_fmu(str(fmu)) == []
    x_load, p = 29.7, 100e3
    r = simulate_fmu(str(fmu), stop_time=80.0, start_values={"contact[1].x": x_load, "contact[1].Fz": p},
                     output=["midspan.w", "contact[1].z"])
    omega = 2 * np.pi * f
    phi_x = np.array([np.interp(x_load, xs, phi[:, j]) for j in range(len(f))])
    q = phi_x * p / omega**2
    # after 80 s the transient of the least damped mode (0.54 %, 4.3 Hz) is e^{-11.7} ≈ 8e-6 of it
    assert abs(r["midspan.w"][-1] - pts["midspan"] @ q) <= 1e-4 * abs(pts["midspan"] @ q)
    assert abs(r["contact[1].z"][-1] - phi_x @ q) <= 1e-4 * abs(phi_x @ q)
    assert r["midspan.w"][-1] > 0.0, "a downward force deflects the track centre downward"


def test_a_vehicle_fmu_with_a_vehicle_data_file_validates(tmp_path):
    fmu = tmp_path / "t7.fmu"
    run(BIN / "vbi-fmu", "vehicle", "--train", "ec1-7", "--vehicles", ROOT / "crates/vbi-core/data/vehicles.toml", "-o", fmu)
    assert validate_fmu(str(fmu)) == []
    import zipfile
    assert "resources/vehicles.toml" in zipfile.ZipFile(fmu).namelist()
