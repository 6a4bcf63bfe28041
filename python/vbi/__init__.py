"""vbi: remaining fatigue life of steel railway bridges under real trains, from Python.

A thin layer over the native module `vbi._vbi` (the Rust library, PyO3): frames and beams, their
modes (numpy arrays), passages co-simulated through the FMI master, stress histories, rainflow,
S-N curves and Miner's damage, the frame's reconstruction from an evidence set, and the whole assessment with its results as records for pandas.
Errors are `VbiError` with the library error's fields (`kind`, `file`, `line`, `field`).
"""
import json as _json
import os as _os
import pathlib as _pathlib

# The FMUs' shared libraries travel in the wheel (vbi/lib); the packager looks for them in
# VBI_FMU_LIB_DIR (a user's own setting wins).
_LIB = _pathlib.Path(__file__).resolve().parent / "lib"
if (_LIB / "libvbi_bridge.so").is_file() and "VBI_FMU_LIB_DIR" not in _os.environ:
    _os.environ["VBI_FMU_LIB_DIR"] = str(_LIB)

from ._vbi import (  # noqa: E402
    Assessment,
    Bridge,
    Frame,
    Passage,
    SnCurve,
    VbiError,
    __version__,
    assess,
    mix,
    planned_speeds,
    rainflow,
    reconstruct,
    trains,
)
from ._vbi import beam_frequencies as _beam_frequencies

__all__ = [
    "Assessment", "Bridge", "Frame", "Passage", "SnCurve", "VbiError", "__version__", "assess",
    "beam_frequencies", "mix", "planned_speeds", "rainflow", "reconstruct", "results_frame", "trains",
]


def beam_frequencies(spec):
    """The natural frequencies (Hz, numpy array) of a 2D beam given as a dict (`span`, `ei`,
    `mass_per_length`, `elements`, `modes`, optional `left`/`right` supports, `kv`, `kr`,
    `damping`, as a scenario's `[beam]`)."""
    return _beam_frequencies(_json.dumps(spec))


def results_frame(assessment):
    """An assessment's point results as a pandas DataFrame (one row per point and curve)."""
    import pandas as pd

    rows = assessment.results()
    for r in rows:
        for train, d in r.pop("damage_per_passage").items():
            r[f"damage_per_passage_{train}"] = d
    return pd.DataFrame(rows)
