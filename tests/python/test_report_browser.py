"""The assessment's report as its reader sees it: report.html rendered in a real headless
Chromium (Debian's chromium-headless-shell, installed by scripts/test.sh), driven over the
DevTools protocol; the page parsed by html5lib's strict parser; the PDF printed by `--pdf`.

The report comes from one 3D assessment (the heavy mix, speeds at their catalogue values, no
bounds or sensitivity, the rest the defaults). The screenshots are kept in target/test-artefacts/ (the first screen at 1280 px
and the whole page)."""
import base64
import json
import os
import pathlib
import re
import shutil
import signal
import subprocess
import tempfile
import time
import urllib.request

import html5lib
import pytest
import websocket

from conftest import BIN, ROOT, run

ARTEFACTS = ROOT / "target" / "test-artefacts"
WIDTH = 1280
BROWSERS = ["chromium-headless-shell", "chromium", "chromium-browser", "google-chrome"]


def browser():
    for b in BROWSERS:
        p = shutil.which(b)
        if p:
            return p
    return None


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """One 3D assessment with its PDF: (directory, results.json)."""
    if browser() is None:
        pytest.skip("no headless Chromium (scripts/test.sh installs chromium-headless-shell with apt; "
                    "it could not be installed here)")
    d = tmp_path_factory.mktemp("report")
    # the heavy mix at catalogue speeds, without the bounds' and the sensitivity's reruns (their
    # sections are checked in tests/tests/assess_cli.rs): the page's figures and tables are all there
    run(BIN / "vbi", "assess", "--mix", "heavy", "--speed-cov", "0", "--no-bounds", "--no-sensitivity", "--pdf",
        "-o", d, "--cache", d / "cache")
    return d, json.loads((d / "results.json").read_text())


class Page:
    """A page target of a headless Chromium, over the DevTools protocol."""

    def __init__(self, width, height):
        self.profile = tempfile.mkdtemp(prefix="vbi-chromium-")
        self.proc = subprocess.Popen(
            [browser(), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--remote-debugging-port=0", f"--user-data-dir={self.profile}",
             f"--window-size={width},{height}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)
        port = None
        t0 = time.time()
        while port is None and time.time() - t0 < 60:
            line = self.proc.stderr.readline()
            if "DevTools listening on ws://" in line:
                port = int(line.split("ws://")[1].split("/")[0].split(":")[1])
        assert port, "the browser did not open its DevTools port"
        targets = json.loads(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list").read())
        page = next(t for t in targets if t["type"] == "page")
        self.ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=120)
        self.id = 0
        self.events = []
        for domain in ["Page", "Runtime", "Log"]:
            self.call(f"{domain}.enable")
        self.call("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1, mobile=False)

    def call(self, method, **params):
        self.id += 1
        self.ws.send(json.dumps({"id": self.id, "method": method, "params": params}))
        while True:
            m = json.loads(self.ws.recv())
            if m.get("id") == self.id:
                assert "error" not in m, f"{method}: {m['error']}"
                return m["result"]
            self.events.append(m)

    def wait_for(self, event, timeout=60):
        t0 = time.time()
        while time.time() - t0 < timeout:
            if any(e.get("method") == event for e in self.events):
                return
            self.events.append(json.loads(self.ws.recv()))
        raise AssertionError(f"no {event} within {timeout} s")

    def evaluate(self, js):
        r = self.call("Runtime.evaluate", expression=js, returnByValue=True)
        assert "exceptionDetails" not in r, r
        return r["result"]["value"]

    def errors(self):
        """Console errors, uncaught exceptions and the browser's own error log entries."""
        out = []
        for e in self.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.exceptionThrown":
                out.append(p["exceptionDetails"].get("text"))
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append(str(p.get("args")))
            elif m == "Log.entryAdded" and p["entry"]["level"] == "error":
                out.append(p["entry"]["text"])
        return out

    def close(self):
        try:
            self.ws.close()
        finally:
            # the Debian command is a shell script that starts the browser: end the whole group
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.proc.wait()
            shutil.rmtree(self.profile, ignore_errors=True)


def test_the_report_renders_in_a_real_browser_without_errors_or_overflow(report):
    d, results = report
    page = Page(WIDTH, 900)
    try:
        page.call("Page.navigate", url=(d / "report.html").as_uri())
        page.wait_for("Page.loadEventFired")
        assert page.errors() == [], page.errors()
        # every figure has a size on the page
        sizes = page.evaluate("[...document.querySelectorAll('svg')].map(s => { const r = s.getBoundingClientRect(); return [r.width, r.height]; })")
        assert len(sizes) >= 2 + 2 + 2 * 8, f"drawings, damage charts and two figures a member: {len(sizes)}"
        assert all(w > 100 and h > 100 for w, h in sizes), sizes
        # no table wider than its place, no page wider than the window
        wide = page.evaluate("""[...document.querySelectorAll('table')]
            .filter(t => t.scrollWidth > t.parentElement.clientWidth + 1)
            .map(t => [t.rows[0].innerText.slice(0, 80), t.scrollWidth, t.parentElement.clientWidth])""")
        assert wide == [], f"tables overflowing at {WIDTH} px: {wide}"
        assert page.evaluate("document.documentElement.scrollWidth") <= WIDTH
        # every member's verdict, in the summary table's verdict column
        members = sorted({r["member"] for r in results["results"]})
        verdicts = page.evaluate("""(() => { const t = [...document.querySelectorAll('table')]
            .find(t => t.rows[0].cells.length > 1 && t.rows[0].cells[1].innerText.trim() === 'verdict');
            return t ? Object.fromEntries([...t.rows].slice(1).map(r => [r.cells[0].innerText.trim(), r.cells[1].innerText.trim()])) : {}; })()""")
        assert sorted(verdicts) == members, verdicts
        assert all(v in ("OK", "inspect", "exhausted") for v in verdicts.values()), verdicts
        # the screenshots: the first screen, and the whole page
        ARTEFACTS.mkdir(parents=True, exist_ok=True)
        first = page.call("Page.captureScreenshot", format="png")
        (ARTEFACTS / "report-first-screen.png").write_bytes(base64.b64decode(first["data"]))
        height = page.evaluate("document.documentElement.scrollHeight")
        whole = page.call("Page.captureScreenshot", format="png", captureBeyondViewport=True,
                          clip={"x": 0, "y": 0, "width": WIDTH, "height": height, "scale": 0.5})
        (ARTEFACTS / "report-whole-page.png").write_bytes(base64.b64decode(whole["data"]))
        assert (ARTEFACTS / "report-first-screen.png").stat().st_size > 10_000
    finally:
        page.close()


def test_the_report_is_valid_html(report):
    d, _ = report
    parser = html5lib.HTMLParser(strict=True, namespaceHTMLElements=False)
    with open(d / "report.html", "rb") as f:
        parser.parse(f)
    assert parser.errors == []


def tables(html_path):
    """Every table of the page as rows of cell texts (header row first)."""
    doc = html5lib.parse(html_path.read_bytes(), namespaceHTMLElements=False)
    return [[["".join(c.itertext()).strip() for c in tr if c.tag in ("td", "th")] for tr in t.iter("tr")]
            for t in doc.iter("table")]


def md_tables(md):
    """Every Markdown table as rows of cell texts (header row first, the separator dropped)."""
    out, cur = [], None
    for line in md.splitlines():
        if line.startswith("|"):
            if line.startswith("|---"):
                continue
            cur = cur if cur is not None else []
            cur.append([c.strip().replace("**", "").replace("`", "") for c in line.strip().strip("|").split("|")])
        elif cur is not None:
            out.append(cur)
            cur = None
    if cur is not None:
        out.append(cur)
    return out


def test_html_markdown_csv_and_json_carry_the_same_numbers_and_verdicts(report):
    d, results = report
    html, md = tables(d / "report.html"), md_tables((d / "report.md").read_text())
    assert html == md, "the HTML's tables are the Markdown's, cell for cell"
    summary = next(t for t in html if t[0][:2] == ["member", "verdict"])
    past = 65
    by_point = {(r["point"], r["curve"]): r for r in results["results"]}
    curves = list(dict.fromkeys(r["curve"] for r in results["results"]))
    csv_rows = (d / "results.csv").read_text().splitlines()[1:]
    csv = {}
    for row in csv_rows:
        point, member, rest = row.split(",", 2)
        curve, numbers = rest[1:].split('",', 1)
        csv[(point, curve)] = [float(x) for x in numbers.split(",")[:2]]
    for row in summary[1:]:
        member, verdict = row[0], row[1]
        worst = []
        # columns: member, verdict, then per curve its worst point, (σ_G on the first), D, D_past, RFL
        for k, curve in enumerate(curves):
            cells = row[2:7] if k == 0 else row[7:11]
            point = cells[0]
            d_s, d_p = (cells[2], cells[3]) if k == 0 else (cells[1], cells[2])
            r = by_point[(point, curve)]
            assert r["member"] == member
            # three significant digits: within half a unit of the third
            for shown, value in [(d_s, r["life"]["service"]), (d_p, r["life"]["past"])]:
                assert abs(float(shown) - value) <= 5e-3 * abs(value) + 1e-300, (member, curve, shown, value)
            assert csv[(point, curve)] == [r["life"]["service"], r["life"]["past"]], (point, curve)
            worst.append(r)
        w = max(worst, key=lambda r: r["life"]["service"])
        want = "exhausted" if w["life"]["past"] >= 1 else "inspect" if w["life"]["service"] >= 1 else "OK"
        assert verdict == want, (member, verdict, want)


def test_the_pdf_is_printed_on_a4_pages(report):
    d, _ = report
    pdf = (d / "report.pdf").read_bytes()
    assert pdf.startswith(b"%PDF")
    pages = pdf.count(b"/Type /Page") - pdf.count(b"/Type /Pages")
    assert pages >= 3, pages
    # every page A4: 210 × 297 mm = 595.3 × 841.9 points
    boxes = re.findall(rb"/MediaBox \[0 0 ([0-9.]+) ([0-9.]+)\]", pdf)
    assert len(boxes) == pages, (len(boxes), pages)
    for w, h in boxes:
        assert abs(float(w) - 595.3) < 1 and abs(float(h) - 841.9) < 1, (w, h)
