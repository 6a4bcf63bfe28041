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


def read_lateral(path):
    lat, roll = [], []
    for line in path.read_text().splitlines():
        c = line.split("#")[0].strip().split(",")
        if c[0] == "lateral":
            lat.append([float(v) for v in c[1:]])
        elif c[0] == "roll":
            roll.append([float(v) for v in c[1:]])
    return np.array(lat), np.array(roll)


def test_the_3d_track_bridge_fmu_validates_and_its_lateral_and_roll_statics_follow_the_file(tmp_path):
    # the 3D contract: contact[i].Fy / .Mx in, .y / .rx out; a constant lateral force and roll
    # moment at 20 m settle at Σ ψ(x)ψᵀF/ω² (lateral) and Σ χ(x)χᵀM/ω² (roll), from the file's rows
    modal = tmp_path / "p3dl.modal.csv"
    run(BIN / "vbi", "frame", "--model", ROOT / "crates/vbi-frame/data/pontelagoscuro.calibrated.frame",
        "--modes", "8", "--export", modal, "--lateral")
    f, zeta, xs, phi, pts = read_modal(modal)
    lat, roll = read_lateral(modal)
    assert lat.shape == (133, 9) and roll.shape == (133, 9) and "midspan_y" in pts
    (tmp_path / "b.toml").write_text('name = "pontelagoscuro_3d_track"\nchannels = 2\nmodal_file = "p3dl.modal.csv"\n')
    fmu = tmp_path / "b3dl.fmu"
    run(BIN / "vbi-fmu", "bridge", "--spec", tmp_path / "b.toml", "-o", fmu)
    assert validate_fmu(str(fmu)) == []
    x, fy, mx = 20.0, 50e3, 20e3
    r = simulate_fmu(str(fmu), stop_time=80.0,
                     start_values={"contact[1].x": x, "contact[1].Fy": fy, "contact[2].x": x, "contact[2].Mx": mx},
                     output=["contact[1].y", "contact[2].rx", "midspan_y.w", "contact[1].z"])
    omega2 = (2 * np.pi * f) ** 2
    psi = np.array([np.interp(x, lat[:, 0], lat[:, j + 1]) for j in range(len(f))])
    chi = np.array([np.interp(x, roll[:, 0], roll[:, j + 1]) for j in range(len(f))])
    q = (psi * fy + chi * mx) / omega2
    for got, want in [(r["contact[1].y"][-1], psi @ q), (r["contact[2].rx"][-1], chi @ q), (r["midspan_y.w"][-1], pts["midspan_y"] @ q)]:
        assert abs(got - want) <= 1e-4 * abs(want), (got, want)
    assert r["contact[1].y"][-1] > 0.0, "a force to the right moves the track to the right"


def test_a_27dof_vehicle_fmu_validates_and_stands_in_static_equilibrium(tmp_path):
    fmu = tmp_path / "tb.fmu"
    run(BIN / "vbi-fmu", "vehicle", "--train", "train-b", "--model", "27dof", "-o", fmu)
    assert validate_fmu(str(fmu)) == []
    r = simulate_fmu(str(fmu), stop_time=0.5, output=["contact[1].Fz", "contact[1].Fy", "contact[1].Mx", "car[1].y"])
    # on a rigid straight rail (all rail inputs 0): the static axle load, no lateral force or moment
    assert np.allclose(r["contact[1].Fz"], r["contact[1].Fz"][0]) and r["contact[1].Fz"][0] > 1e5
    assert np.all(r["contact[1].Fy"] == 0.0) and np.all(r["contact[1].Mx"] == 0.0) and np.all(r["car[1].y"] == 0.0)
