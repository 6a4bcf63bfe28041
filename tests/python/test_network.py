"""The network assessment (vbi.network): a portfolio of bridges → one ranked table of the members
at risk and each bridge's report; bad entries named before any work; a bridge that fails at run
time reported, the others kept."""
import pathlib

import pytest

import vbi
import vbi.network as net
from conftest import ROOT

EXAMPLE = ROOT / "examples" / "portfolio"
QUICK = "[bridge.options]\nmonte_carlo = false\nsensitivity = false\nbounds = false\ndirect_check = false\n"


def portfolio(tmp_path, text):
    p = tmp_path / "p.toml"
    p.write_text(text)
    return p


def test_a_portfolio_gives_one_ranked_table_and_each_bridges_report(tmp_path):
    (tmp_path / "t.frame").write_text((EXAMPLE / "truss-45m.frame").read_text())
    p = portfolio(tmp_path, f"""
[[bridge]]
name = "beam"
kind = "2d"
mix = "heavy"
{QUICK}
[[bridge]]
name = "truss"
frame = "t.frame"
mix = "heavy"
{QUICK}""")
    rows, failed = net.run(p, tmp_path / "out", progress=lambda *_: None)
    assert failed == []
    assert [r["bridge"] for r in rows].count("beam") == 2 and [r["bridge"] for r in rows].count("truss") == 8
    d = [r["damage_service"] for r in rows]
    assert d == sorted(d, reverse=True), "ranked by damage"
    for r in rows:
        assert r["verdict"] == ("exhausted" if r["damage_past"] >= 1 else "inspect" if r["damage_service"] >= 1 else "OK")
    for b in ("beam", "truss"):
        assert (tmp_path / "out" / b / "report.html").is_file()
    md = (tmp_path / "out" / "network.md").read_text()
    assert "| 1 | " in md and "truss" in md and "beam" in md
    assert len((tmp_path / "out" / "network.csv").read_text().splitlines()) == len(rows) + 1
    # the example portfolio loads (its files exist, its mixes run)
    assert [b["name"] for b in net.load(EXAMPLE / "portfolio.toml")] == \
        ["pontelagoscuro", "pontelagoscuro-2d", "truss-45m", "truss-74m", "girder-30m"]


@pytest.mark.parametrize("entry, field, says", [
    ('name = "a"\nkind = "3d"\nframe = "missing.frame"\nmix = "heavy"', "frame", "no such file"),
    ('name = "a"\nkind = "2d"', "mix", "traffic"),
    ('name = "a"\nkind = "2d"\nmix = "m.mix"', "mix", "ec1-77"),
    ('name = "a"\nkind = "2d"\nmix = "heavy"\n[bridge.options]\nspeedcov = 0', "options", "speedcov"),
    ('name = "a"\nkind = "4d"\nmix = "heavy"', "kind", "4d"),
    ('name = "a"\nkind = "2d"\nmix = "heavy"\n[bridge.beam]\nspan = 30.0', "beam", "beam"),
])
def test_a_bad_entry_is_named_before_any_work(tmp_path, entry, field, says):
    (tmp_path / "m.mix").write_text("vbi-mix,1\ntrain,ec1-5,2\ntrain,ec1-77,1\n")
    p = portfolio(tmp_path, '[[bridge]]\nname = "fine"\nkind = "2d"\nmix = "heavy"\n\n[[bridge]]\n' + entry + "\n")
    with pytest.raises(net.PortfolioError) as e:
        net.run(p, tmp_path / "out", progress=lambda *_: None)
    assert (e.value.entry, e.value.field) == ("a", field) and says in str(e.value) and str(p) in str(e.value)
    assert not (tmp_path / "out" / "fine").exists(), "nothing ran"


def test_a_bridge_that_fails_is_reported_and_the_others_kept(tmp_path):
    text = (EXAMPLE / "truss-45m.frame").read_text()
    (tmp_path / "nocheck.frame").write_text("\n".join(l for l in text.splitlines() if not l.startswith("check,")) + "\n")
    p = portfolio(tmp_path, f"""
[[bridge]]
name = "broken"
frame = "nocheck.frame"
mix = "heavy"
{QUICK}
[[bridge]]
name = "beam"
kind = "2d"
mix = "heavy"
{QUICK}""")
    rows, failed = net.run(p, tmp_path / "out", progress=lambda *_: None)
    assert [n for n, _ in failed] == ["broken"] and "check" in failed[0][1]
    assert {r["bridge"] for r in rows} == {"beam"}
    md = (tmp_path / "out" / "network.md").read_text()
    assert "Bridges that failed" in md and "**broken**" in md
    assert net.main([str(p), "-o", str(tmp_path / "out2")]) == 1, "a partial run exits non-zero"


def test_an_unreachable_ray_cluster_is_named(tmp_path):
    p = portfolio(tmp_path, f'[[bridge]]\nname = "beam"\nkind = "2d"\nmix = "heavy"\n{QUICK}')
    with pytest.raises(ConnectionError) as e:
        net.run(p, tmp_path / "out", ray_address="127.0.0.1:9", progress=lambda *_: None)
    assert "127.0.0.1:9" in str(e.value)
