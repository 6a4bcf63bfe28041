"""Shared fixtures: the project's binaries (built by scripts/test.sh) and FMUs built from them."""
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = ROOT / "target" / "release"


def run(*args, **kw):
    return subprocess.run([str(a) for a in args], check=True, capture_output=True, text=True, **kw)


@pytest.fixture(scope="session")
def fmus(tmp_path_factory):
    d = tmp_path_factory.mktemp("fmus")
    run(BIN / "vbi-fmu", "bridge", "-o", d / "bridge.fmu")
    run(BIN / "vbi-fmu", "all", "--model", "3dof", "-o", d)
    run(BIN / "vbi-fmu", "vehicle", "--train", "ec1-5", "--model", "moving-load", "-o", d / "ec1_5_ml.fmu")
    run(BIN / "vbi-fmu", "vehicle", "--train", "hslm-a1", "--model", "2dof", "-o", d / "hslm_a1_2dof.fmu")
    run(BIN / "vbi-fmu", "vehicle", "--train", "ec1-9", "--model", "sprung-mass", "-o", d / "ec1_9_sm.fmu")
    (d / "joints.track").write_text("vbi-track,1\ndips,3.0,12.0,0.002,1.5\n")
    run(BIN / "vbi-fmu", "vehicle", "--train", "ec1-9", "--model", "3dof", "--irregularity", d / "joints.track",
        "-o", d / "ec1_9_3dof_dipped_joints.fmu")
    return d
