"""Our rainflow counting (`vbi rainflow`) against PyPI's `rainflow` package (ASTM E1049-85,
residue as half cycles): identical cycles — range, mean, count and the indices of both reversals,
in the same order — on 1200 random histories (floats, integer random walks with plateaus and
repeated values, coarsely rounded signals)."""
import json
import random

import rainflow

from conftest import BIN, run


def histories():
    rng = random.Random(20261215)
    out = {}
    for k in range(600):
        n = rng.randint(3, 400)
        out[f"float{k}"] = [rng.gauss(0.0, 50.0) for _ in range(n)]
    for k in range(300):
        n, x, walk = rng.randint(3, 300), 0, []
        for _ in range(n):
            x += rng.choice([-2, -1, 0, 0, 1, 2])
            walk.append(float(x))
        out[f"walk{k}"] = walk
    for k in range(300):
        n = rng.randint(3, 300)
        out[f"round{k}"] = [round(rng.uniform(-5.0, 5.0), 0) for _ in range(n)]
    return out


def test_identical_cycles_to_the_rainflow_package(tmp_path):
    h = histories()
    names = list(h)
    longest = max(len(v) for v in h.values())
    rows = [",".join(names)]
    for i in range(longest):
        rows.append(",".join(repr(h[n][i]) if i < len(h[n]) else "" for n in names))
    (tmp_path / "h.csv").write_text("\n".join(rows) + "\n")
    run(BIN / "vbi", "rainflow", tmp_path / "h.csv", "-o", tmp_path / "c.json")
    ours = json.loads((tmp_path / "c.json").read_text())
    assert len(ours) == len(h)
    total = 0
    for n in names:
        theirs = [list(c) for c in rainflow.extract_cycles(h[n])]
        assert ours[n] == theirs, n
        total += len(theirs)
    assert total > 50_000
