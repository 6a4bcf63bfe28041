"""A bridge FMU built from a modal model *file* (linear interpolation between track stations,
frequencies and damping chosen by the user, as for measured modes with FE shapes)."""
import math

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import BIN, run


def test_bridge_from_modal_file_static_response_matches_its_own_modes(tmp_path):
    span, n_st = 40.0, 81
    xs = np.linspace(0.0, span, n_st)
    m_per_l = 5000.0
    freqs = [3.857, 14.2, 31.0]  # e.g. a measured first frequency with FE-like higher ones
    zeta = [0.0087, 0.02, 0.02]
    # mass-normalised sine modes of a uniform beam: φ_j = sqrt(2/(mL)) sin(jπx/L)
    amp = math.sqrt(2.0 / (m_per_l * span))
    lines = ["vbi-modal,1", "name,file test", "interpolation,linear",
             "frequency_hz," + ",".join(map(str, freqs)), "damping_ratio," + ",".join(map(str, zeta))]
    for x in xs:
        phis = [amp * math.sin((j + 1) * math.pi * x / span) for j in range(3)]
        lines.append("station," + ",".join(map(repr, [float(x)] + phis)))
    lines.append("point,quarter," + ",".join(repr(amp * math.sin((j + 1) * math.pi / 4)) for j in range(3)))
    (tmp_path / "b.modal.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "b.toml").write_text('name = "from_file"\nchannels = 4\nmodal_file = "b.modal.csv"\n')
    fmu = tmp_path / "b.fmu"
    run(BIN / "vbi-fmu", "bridge", "--spec", tmp_path / "b.toml", "-o", fmu)
    assert validate_fmu(str(fmu)) == []
    x_load, p = 13.0, 50e3  # between stations: linear interpolation of the shapes
    r = simulate_fmu(str(fmu), stop_time=60.0, start_values={"contact[2].x": x_load, "contact[2].Fz": p},
                     output=["quarter.w", "contact[2].z", "mode[1].q"])

    def phi_lin(j, x):
        return np.interp(x, xs, [amp * math.sin((j + 1) * math.pi * s / span) for s in xs])

    omegas = [2 * math.pi * f for f in freqs]
    q_static = [phi_lin(j, x_load) * p / omegas[j] ** 2 for j in range(3)]
    z_static = sum(phi_lin(j, x_load) * q_static[j] for j in range(3))
    quarter = sum(amp * math.sin((j + 1) * math.pi / 4) * q_static[j] for j in range(3))
    # transient left after 60 s: e^{-ζ₁ω₁t} = e^{-12.6} ≈ 3e-6 of the dynamic overshoot
    assert abs(r["contact[2].z"][-1] - z_static) <= 1e-5 * abs(z_static)
    assert abs(r["quarter.w"][-1] - quarter) <= 1e-5 * abs(quarter)
    assert abs(r["mode[1].q"][-1] - q_static[0]) <= 1e-5 * abs(q_static[0])


def test_bad_modal_file_is_rejected_with_file_line_and_field(tmp_path):
    (tmp_path / "b.modal.csv").write_text("vbi-modal,1\ninterpolation,linear\nfrequency_hz,3.0\ndamping_ratio,0.02\nstation,0,0\nstation,-1,0.1\n")
    (tmp_path / "b.toml").write_text('modal_file = "b.modal.csv"\n')
    import subprocess
    p = subprocess.run([str(BIN / "vbi-fmu"), "bridge", "--spec", str(tmp_path / "b.toml"), "-o", str(tmp_path / "b.fmu")],
                       capture_output=True, text=True)
    assert p.returncode != 0
    assert "b.modal.csv:6" in p.stderr and "station.x" in p.stderr, p.stderr
    assert not (tmp_path / "b.fmu").exists()
