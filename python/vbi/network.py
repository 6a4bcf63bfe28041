"""A network assessment: a portfolio of bridges → one ranked table of the members at risk, and each
bridge's own report.

    python -m vbi.network PORTFOLIO.toml -o OUT [--cache DIR] [--ray [ADDRESS]]

A portfolio (TOML) lists bridges, each a table `[[bridge]]`:

    [[bridge]]
    name = "pontelagoscuro"        # unique; the report goes to OUT/<name>/
    kind = "3d"                    # "3d" (a frame) or "2d" (the seed's equivalent beam)
    frame = "spans/x.frame"        # the frame file, relative to the portfolio (3d; default: the
                                   # reconstructed Pontelagoscuro span)
    [bridge.beam]                  # 2d: a beam of its own (span, ei, mass_per_length, elements,
                                   # modes, ..., and w or height; default: the seed's beam)
    evidence = "x.evidence"        # optional: the evidence of the frame's posterior
    mix = "standard"               # standard, heavy, abcd or a mix file (relative to the portfolio)
    [bridge.options]               # optional: vbi.assess's options (speed_cov, draws, seed,
    monte_carlo = true             # seed_rules, sensitivity, bounds, direct_check, monte_carlo)

Every entry is checked before any work (its files exist and parse, its mix has trains that run,
its options are known), an error naming the portfolio, the entry and the field. Bridges then run
one after the other (with `--ray`, each one's passages fanned out over the cluster first); a bridge
that fails is reported with its error and the others go on; `OUT/network.md` and
`OUT/network.csv` rank every member of every finished bridge by its damage over the service life
(the worse of the two curves) and name the bridges that failed.
"""
import argparse
import csv
import pathlib
import sys

import vbi

OPTIONS = {"seed_rules", "monte_carlo", "draws", "seed", "speed_cov", "sensitivity", "bounds", "direct_check"}
FIELDS = {"name", "kind", "frame", "beam", "evidence", "mix", "options"}


class PortfolioError(ValueError):
    """A portfolio that cannot be run: `file`, `entry` (the bridge's name or index), `field`."""

    def __init__(self, file, entry, field, reason):
        super().__init__(f"{file}: bridge {entry}: field '{field}': {reason}")
        self.file, self.entry, self.field, self.reason = str(file), entry, field, reason


def _toml(path):
    try:
        import tomllib
    except ModuleNotFoundError:  # Python < 3.11
        import tomli as tomllib
    with open(path, "rb") as f:
        return tomllib.load(f)


def load(path):
    """The portfolio's bridges, each checked (module docs): a list of dicts with `name`, `kind`,
    `frame` (a vbi.Frame or None), `evidence` (a path or None), `mix` (a name or path), `options`."""
    path = pathlib.Path(path)
    try:
        doc = _toml(path)
    except OSError as e:
        raise PortfolioError(path, "-", "file", str(e)) from None
    except Exception as e:  # a TOML syntax error names its line
        raise PortfolioError(path, "-", "syntax", str(e)) from None
    entries = doc.get("bridge")
    if not isinstance(entries, list) or not entries:
        raise PortfolioError(path, "-", "bridge", "no [[bridge]] entries")
    out, names = [], set()
    for k, e in enumerate(entries, 1):
        name = e.get("name", f"#{k}")
        bad = lambda field, why: PortfolioError(path, name, field, why)  # noqa: E731
        if not isinstance(name, str) or not name or "/" in name or name in names:
            raise bad("name", "a unique name without '/' is needed")
        names.add(name)
        unknown = set(e) - FIELDS
        if unknown:
            raise bad(sorted(unknown)[0], f"unknown field (known: {', '.join(sorted(FIELDS))})")
        kind = e.get("kind", "3d")
        if kind not in ("3d", "2d"):
            raise bad("kind", f"'{kind}': 3d or 2d")
        frame = None
        if "frame" in e:
            if kind != "3d":
                raise bad("frame", "a frame file is for kind = 3d")
            fp = path.parent / e["frame"]
            if not fp.is_file():
                raise bad("frame", f"{fp}: no such file")
            try:
                frame = vbi.Frame(path=str(fp))
            except vbi.VbiError as err:
                raise bad("frame", str(err)) from None
        beam = e.get("beam")
        if beam is not None:
            if kind != "2d":
                raise bad("beam", "a beam is for kind = 2d")
            try:
                vbi.Bridge("2d", beam=dict(beam), workdir=None)
            except (vbi.VbiError, TypeError) as err:
                raise bad("beam", str(err)) from None
        evidence = None
        if "evidence" in e:
            evidence = path.parent / e["evidence"]
            if not evidence.is_file():
                raise bad("evidence", f"{evidence}: no such file")
        mix = e.get("mix")
        if mix is None:
            raise bad("mix", "every bridge needs its traffic")
        if mix not in ("standard", "heavy", "abcd"):
            mix = str(path.parent / mix)
        try:
            trains = vbi.mix(mix)
        except vbi.VbiError as err:
            raise bad("mix", str(err)) from None
        if not trains or sum(n for _, n in trains) <= 0:
            raise bad("mix", "no train runs over this bridge")
        options = dict(e.get("options", {}))
        if set(options) - OPTIONS:
            raise bad("options", f"unknown option '{sorted(set(options) - OPTIONS)[0]}' (known: {', '.join(sorted(OPTIONS))})")
        out.append(dict(name=name, kind=kind, frame=frame, beam=beam, evidence=evidence, mix=mix, options=options))
    return out


def _reachable(address, timeout=5.0):
    """Refuse at once an address `host:port` (or `ray://host:port`) nothing listens on (Ray's own
    connection retries last minutes)."""
    import socket

    hostport = address.split("://", 1)[-1]
    if ":" not in hostport:
        return  # "auto", "local" or empty: Ray's own lookup
    host, port = hostport.rsplit(":", 1)
    with socket.create_connection((host, int(port)), timeout=timeout):
        pass


def _worst_by_member(results):
    """Per member, its worst point's result over both curves (the larger damage over the service
    life)."""
    worst = {}
    for r in results:
        w = worst.get(r["member"])
        if w is None or r["damage_service"] > w["damage_service"]:
            worst[r["member"]] = r
    return worst


def _verdict(r):
    return "exhausted" if r["damage_past"] >= 1 else "inspect" if r["damage_service"] >= 1 else "OK"


def run(path, out, cache=None, ray_address=None, progress=print):
    """Assess every bridge of the portfolio at `path` into `out` (module docs); returns (the ranked
    rows, the failures as (bridge, error))."""
    bridges = load(path)
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if ray_address is not None:
        import ray

        try:
            _reachable(ray_address)
            ray.init(address=ray_address or None, ignore_reinit_error=True, log_to_driver=False)
        except Exception as e:
            raise ConnectionError(f"the Ray cluster at '{ray_address or 'a new local one'}' cannot be reached: {e}") from None
    rows, failed = [], []
    for b in bridges:
        progress(f"{b['name']}: {b['kind']}, {b['mix']}")
        try:
            kw = dict(frame=b["frame"], mix=b["mix"], evidence=str(b["evidence"]) if b["evidence"] else None, **b["options"])
            if b["beam"] is not None:
                kw["beam"] = dict(b["beam"])
            bcache = str(pathlib.Path(cache) / b["name"]) if cache else None
            if ray_address is not None:
                import vbi.cluster as vc

                a, _ = vc.assess(b["kind"], cache=bcache or str(out / b["name"] / "cache"), **kw)
            else:
                a = vbi.assess(b["kind"], cache=bcache, **kw)
            a.write_report(str(out / b["name"]))
        except (vbi.VbiError, OSError) as e:
            failed.append((b["name"], str(e)))
            progress(f"{b['name']}: failed: {e}")
            continue
        for member, r in _worst_by_member(a.results()).items():
            rows.append(dict(bridge=b["name"], member=member, point=r["point"], curve=r["curve"],
                             damage_service=r["damage_service"], damage_past=r["damage_past"],
                             remaining_years=r["remaining_years"], verdict=_verdict(r)))
    rows.sort(key=lambda r: -r["damage_service"])
    _write(out, rows, failed)
    return rows, failed


def _write(out, rows, failed):
    with open(out / "network.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["rank", "bridge", "member", "point", "curve", "damage_service",
                                          "damage_past", "remaining_years", "verdict"])
        w.writeheader()
        for k, r in enumerate(rows, 1):
            w.writerow(dict(rank=k, **{**r, "remaining_years": "inf" if r["remaining_years"] == float("inf") else r["remaining_years"]}))
    md = ["# Network assessment: the members at risk, ranked", "",
          "Every member of every assessed bridge, ranked by its worst point's damage over the service life (the worse "
          "of the two S-N curves); each bridge's report is in its own directory.", "",
          "| rank | bridge | member | worst point | curve | D service | D past | RFL (years) | verdict |",
          "|---|---|---|---|---|---|---|---|---|"]
    for k, r in enumerate(rows, 1):
        life = "∞" if r["remaining_years"] == float("inf") else "exhausted" if r["remaining_years"] == 0 else f"{r['remaining_years']:.0f}"
        md.append(f"| {k} | {r['bridge']} | {r['member']} | {r['point']} | {r['curve']} | {r['damage_service']:.3g} | "
                  f"{r['damage_past']:.3g} | {life} | {r['verdict']} |")
    if failed:
        md += ["", "Bridges that failed (the others are above):", ""] + [f"* **{n}**: {e}" for n, e in failed]
    (out / "network.md").write_text("\n".join(md) + "\n")


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m vbi.network", description=__doc__.split("\n\n")[0])
    p.add_argument("portfolio")
    p.add_argument("-o", "--out", required=True)
    p.add_argument("--cache", help="the passage cache (a directory; per bridge a subdirectory)")
    p.add_argument("--ray", nargs="?", const="", default=None, metavar="ADDRESS",
                   help="fan each bridge's passages out over Ray (an address, or none: a local cluster)")
    a = p.parse_args(argv)
    try:
        rows, failed = run(a.portfolio, a.out, cache=a.cache, ray_address=a.ray)
    except (PortfolioError, ConnectionError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{len(rows)} members of {len({r['bridge'] for r in rows})} bridges ranked in {a.out}/network.md"
          + (f"; {len(failed)} bridges failed: {', '.join(n for n, _ in failed)}" if failed else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
