"""The Python package `vbi` (python/, built by scripts/build-wheel.sh into the test venv): the same
numbers as the Rust library and the CLI, errors with their fields, an abi3 wheel that imports in a
fresh venv."""
import json
import subprocess
import sys
import venv

import numpy as np
import pytest
import rainflow as pypi_rainflow

import vbi
from conftest import BIN, ROOT, run


def wheel():
    ws = sorted((ROOT / "target" / "wheels").glob("vbi-*-cp39-abi3-*.whl"))
    assert ws, "scripts/build-wheel.sh builds the abi3 wheel into target/wheels"
    return ws[-1]


def test_the_abi3_wheel_imports_in_a_fresh_venv(tmp_path):
    venv.create(tmp_path / "v", with_pip=True)
    py = tmp_path / "v" / "bin" / "python"
    run(py, "-m", "pip", "install", "-q", "--no-deps", "--no-index", wheel())
    out = run(py, "-c", "import vbi; print(vbi.__version__, len(vbi.trains()), vbi.Frame().name)").stdout
    assert out.startswith(vbi.__version__) and "Pontelagoscuro" in out, out


def test_a_bad_frame_raises_a_vbi_error_naming_file_line_and_field():
    with pytest.raises(vbi.VbiError) as e:
        vbi.Frame(text="vbi-frame,1\nname,x\nnode,a,1,2\n", name="bad.frame")
    assert (e.value.kind, e.value.file, e.value.line, e.value.field) == ("File", "bad.frame", 3, "node")
    with pytest.raises(vbi.VbiError) as e:
        vbi.Bridge("2d").passage("no-such-train")
    assert "no-such-train" in str(e.value) and e.value.file is None
    with pytest.raises(vbi.VbiError) as e:
        vbi.Bridge("2d").passage("ec1-1", speed_factor=float("nan"))
    assert e.value.kind == "Argument"
    with pytest.raises(vbi.VbiError):
        vbi.rainflow(np.array([0.0, float("nan"), 1.0]))


def test_rainflow_equals_pypi_rainflow():
    x = np.cumsum(np.random.default_rng(7).normal(size=2000))
    ours = vbi.rainflow(x)
    theirs = sorted((r, m, c) for r, m, c, _, _ in pypi_rainflow.extract_cycles(x))
    mine = sorted(zip(ours["range"], ours["mean"], ours["count"]))
    assert len(mine) == len(theirs)
    assert np.allclose(np.array(mine), np.array(theirs), rtol=0, atol=1e-12)


def test_sn_curves_and_miner():
    c = vbi.SnCurve.ec3(71)
    n = c.cycles_to_failure(np.array([71.0, 52.31, 20.0]), np.zeros(3), np.array([71.0, 52.31, 20.0]))
    assert n[0] == pytest.approx(2e6, rel=1e-12) and n[1] == pytest.approx(5e6, rel=1e-3) and np.isinf(n[2])
    # Miner on EN 1993-1-9 category 71 (full ranges), recomputed from PyPI rainflow's cycles
    x = 20 * np.cumsum(np.random.default_rng(3).normal(size=3000)) / 30
    dd, dl = 0.4 ** (1 / 3) * 71, 0.05 ** 0.2 * 0.4 ** (1 / 3) * 71

    def n_of(r):
        return 2e6 * (71 / r) ** 3 if r >= dd else 5e6 * (dd / r) ** 5 if r >= dl else np.inf

    want = sum(cnt / n_of(r) for r, _, cnt, _, _ in pypi_rainflow.extract_cycles(x))
    assert want > 0 and c.damage(x) == pytest.approx(want, rel=1e-12)
    with pytest.raises(vbi.VbiError):
        vbi.SnCurve.ec3(70)


def test_a_frame_gives_its_modes_as_arrays():
    m = vbi.Frame().modes(n=4)
    f, s = m["frequency_hz"], m["shapes"]
    assert f.shape == (4,) and np.all(np.diff(f) >= 0) and f[0] > 1
    assert s.shape[1] == 4 and s.shape[0] > 1000
    assert vbi.beam_frequencies({"span": 20.0, "ei": 1e10, "mass_per_length": 5000, "elements": 20, "modes": 2})[0] == \
        pytest.approx(np.pi / (2 * 20.0**2) * np.sqrt(1e10 / 5000), rel=1e-4)


def test_passages_and_the_assessment_equal_the_cli(tmp_path):
    run(BIN / "vbi", "assess", "--bridge", "2d", "--mix", "heavy", "--seed-rules", "--no-monte-carlo", "--no-cache",
        "-o", tmp_path / "cli")
    cli = json.loads((tmp_path / "cli" / "stresses.json").read_text())
    b = vbi.Bridge("2d", workdir=str(tmp_path / "work"))
    assert [p for p, _ in b.points()] == ["midspan lower chord", "midspan upper chord"]
    for h in cli:
        p = b.passage(h["train"])
        s = b.stresses(p)
        assert np.array_equal(p.t, np.array(h["time"])), h["train"]
        assert np.array_equal(s[0], np.array(h["stress_mpa"]["midspan lower chord"])), h["train"]
    a = vbi.assess("2d", mix="heavy", seed_rules=True, monte_carlo=False, workdir=str(tmp_path / "work2"))
    rows = (tmp_path / "cli" / "results.csv").read_text().splitlines()[1:]
    assert len(rows) == len(a.results())
    for row, r in zip(rows, a.results()):
        head, numbers = row.split('",', 1)
        point, member, curve = head.split(",", 2)
        service, past = (float(v) for v in numbers.split(",")[:2])
        assert (point, member, curve[1:]) == (r["point"], r["member"], r["curve"])
        assert (service, past) == (r["damage_service"], r["damage_past"]), (row, r)
    df = vbi.results_frame(a)
    assert {"point", "member", "curve", "damage_service", "remaining_years"} <= set(df.columns)
    assert len(df) == len(rows)


def test_a_beam_of_its_own_is_a_2d_bridge(tmp_path):
    seed = {"span": 59.4, "ei": 2e11 * 1.3645, "mass_per_length": 3790.81, "elements": 25, "modes": 10}
    # the seed's beam given as a dict: the built-in 2D bridge's stresses, exactly
    a, b = vbi.Bridge("2d", beam=dict(seed, height=7.5), workdir=str(tmp_path)), vbi.Bridge("2d", workdir=str(tmp_path))
    pa, pb = a.passage("ec1-2"), b.passage("ec1-2")
    assert np.array_equal(a.stresses(pa), b.stresses(pb))
    short = vbi.Bridge("2d", beam=dict(seed, span=30.0, w=0.5), workdir=str(tmp_path))
    # the same 25 elements over 30 m: every frequency × (59.4/30)², exactly as the FE model scales
    assert "30.00 m" in short.title
    assert short.frequencies_hz()[0] == pytest.approx((59.4 / 30.0) ** 2 * b.frequencies_hz()[0], rel=1e-9)
    with pytest.raises(vbi.VbiError):
        vbi.Bridge("2d", beam=dict(seed))  # no w, no height


def test_passages_from_threads_sharing_one_bridge_equal_serial_ones(tmp_path):
    # the GIL is released during a passage, so a user's thread pool runs passages at once on one
    # bridge and one work directory: its FMU is written once without a clash, the records serial's
    from concurrent.futures import ThreadPoolExecutor

    b = vbi.Bridge("2d", workdir=str(tmp_path / "w"))
    jobs = [("ec1-2", 1.0), ("ec1-2", 0.9), ("ec1-5", 1.0), ("ec1-5", 1.1)]
    with ThreadPoolExecutor(4) as ex:
        threaded = list(ex.map(lambda j: b.passage(j[0], speed_factor=j[1]), jobs))
    serial = vbi.Bridge("2d", workdir=str(tmp_path / "s"))
    for (train, speed), p in zip(jobs, threaded):
        q = serial.passage(train, speed_factor=speed)
        assert np.array_equal(p.q, q.q) and np.array_equal(p.fz, q.fz)


GIRDERS = (
    "vbi-frame,1\nname,two girders\nmaterial,steel,E=2e11,nu=0.3,rho=7850\n"
    "section,g,ishape,b=0.30,h=0.80,tf=0.020,tw=0.012\nsection,x,ishape,b=0.20,h=0.40,tf=0.012,tw=0.008\n"
    "group,main,material=steel\ngroup,cross,material=steel,density=1\n"
    "node,l0,0,0.75,0\nnode,l1,12,0.75,0\nnode,r0,0,-0.75,0\nnode,r1,12,-0.75,0\n"
    "member,Gl,l0,l1,section=g,group=main,divide=8\nmember,Gr,r0,r1,section=g,group=main,divide=8\n"
    "member,X0,l0,r0,section=x,group=cross\nmember,X1,l1,r1,section=x,group=cross\n"
    "support,l0,dofs=ux;uy;uz;rx\nsupport,r0,dofs=ux;uy;uz;rx\nsupport,l1,dofs=uy;uz;rx\nsupport,r1,dofs=uy;uz;rx\n"
    "rail,left,y=0.75,z=0\nrail,right,y=-0.75,z=0\n"
    "vary,thickness,section=g,sigma=0.5,range=4\nvary,thickness,section=x,sigma=0.5,range=4\n"
)


def test_a_reconstruction_equals_the_clis(tmp_path):
    # two girders whose mass (1 %) says 1.2× the file's: the girders' plates are found thicker,
    # the same fit, report and file as `vbi explain --frame --evidence`; bad evidence is named
    frame = vbi.Frame(text=GIRDERS, name="girders.frame")
    (tmp_path / "g.frame").write_text(GIRDERS)
    ev = tmp_path / "e.evidence"
    m = 1.2 * frame.mass_kg
    ev.write_text(f"vbi-evidence,1\nmass,{m},unit=kg,sigma={0.01 * m},kind=measurement,source=synthetic\n")
    r = vbi.reconstruct(frame, str(ev), at_once=True)
    assert r["converged"] and isinstance(r["frame"], vbi.Frame), r["report"]
    # within the evidence's 1 % (the prior, σ ln 1.65 per factor, pulls by far less)
    assert abs(r["frame"].mass_kg / m - 1) < 0.01, r["frame"].mass_kg
    run(BIN / "vbi", "explain", "--frame", tmp_path / "g.frame", "--evidence", ev, "--at-once", "-o", tmp_path / "out")
    cli = json.loads((tmp_path / "out" / "reconstruction.json").read_text())
    assert r["result"]["x"] == cli["x"] and r["result"]["tensions"] == cli["tensions"]
    written = (tmp_path / "out" / "reconstructed.frame").read_text()
    assert r["frame_text"].split("\n", 1)[1] == written.split("\n", 1)[1]
    assert r["frame_text"].startswith("# reconstructed by vbi.reconstruct from")
    (tmp_path / "bad.evidence").write_text("vbi-evidence,1\nmass,225,sigma=4,kind=model,source=x\n")
    with pytest.raises(vbi.VbiError) as e:
        vbi.reconstruct(frame, str(tmp_path / "bad.evidence"))
    assert (e.value.file, e.value.line, e.value.field) == (str(tmp_path / "bad.evidence"), 2, "unit")
