"""The report: every section, self-contained HTML, a PDF with the key numbers, a real browser."""

import json
import re
import shutil
import subprocess

import pypdf
import pytest
import yaml

from studio import cli
from studio.report import SECTIONS
from tests.conftest import fast_copy


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("report")
    out = tmp / "out"
    assert cli.main(["solve", str(fast_copy(tmp, report=True)), "--out", str(out)]) == 0
    return out


def test_writes_all_three_files(solved):
    for name in ("results.json", "report.html", "report.pdf"):
        assert (solved / name).stat().st_size > 0


def test_every_section_is_there_in_order(solved):
    html = (solved / "report.html").read_text()
    positions = [html.index(f'<section id="{sid}">') for sid in SECTIONS]
    assert positions == sorted(positions)
    for design in ("paper", "printed", "robust"):
        assert f'id="rst-{design}"' in html and f'id="sim-{design}"' in html


def test_html_is_self_contained(solved):
    html = (solved / "report.html").read_text()
    assert "<img" not in html and "<link" not in html and "<iframe" not in html
    markup = re.sub(r"<script\b.*?</script>", "", html, flags=re.S)  # the page, its inline scripts aside
    assert not re.search(r"""\b(src|href)\s*=\s*["']?(https?:)?//""", markup)  # nothing fetched (the browser test
    assert not re.search(r"<script\b[^>]*\bsrc=", html)  # also resolves no host at all)
    figures = re.findall(r"<figure[ >]", html)
    assert len(figures) >= 20
    specs = re.findall(r'<script type="application/json" class="plot-spec" data-target="plot-(\d+)">', html)
    assert len(specs) == len(figures)  # every figure an interactive plot with its data inline
    assert len(re.findall(r"<script\b", html)) == len(figures) + 2  # + the library once + the start-up
    assert html.count("Plotly.newPlot") >= 1 and len(html) > 4_000_000  # plotly.js inlined, once


def test_html_parses(solved):
    from html.parser import HTMLParser

    class Tags(HTMLParser):
        def __init__(self):
            super().__init__()
            self.open, self.seen = [], []

        def handle_starttag(self, tag, attrs):
            self.seen.append(tag)
            if tag in ("section", "body", "table", "figure"):
                self.open.append(tag)

        def handle_endtag(self, tag):
            if tag in ("section", "body", "table", "figure"):
                assert self.open and self.open[-1] == tag, f"</{tag}> closes <{self.open[-1] if self.open else None}>"
                self.open.pop()

    parser = Tags()
    parser.feed((solved / "report.html").read_text())
    parser.close()
    assert "body" in parser.seen and not parser.open
    assert parser.seen.count("section") >= len(SECTIONS)


def test_pdf_has_the_pages_and_the_key_numbers(solved):
    results = json.loads((solved / "results.json").read_text())
    reader = pypdf.PdfReader(solved / "report.pdf")
    assert len(reader.pages) >= len(SECTIONS) + 1  # a cover, then each section starts a page
    text = " ".join(page.extract_text() for page in reader.pages)
    text = " ".join(text.split())
    hybrid = results["reduction"]["hybrid"]["error"]
    for needle in (
        "Paper against studio",
        "Provenance",
        "4.7147225",
        f"{hybrid:.6g}",
        "Bezout residual",
        "UNSTABLE",
        "page 1 of",
    ):
        assert needle in text, needle


def test_report_command_rerenders(solved, capsys):
    (solved / "report.html").unlink()
    assert cli.main(["report", str(solved)]) == 0
    assert (solved / "report.html").is_file()
    assert cli.main(["report", str(solved / "results.json")]) == 0


def test_report_command_bad_input(tmp_path, capsys):
    assert cli.main(["report", str(tmp_path)]) == 2
    assert "results.json: no such file" in capsys.readouterr().err
    (tmp_path / "results.json").write_text("{not json")
    assert cli.main(["report", str(tmp_path)]) == 2
    (tmp_path / "results.json").write_text("[1, 2]")
    assert cli.main(["report", str(tmp_path)]) == 2
    assert "not a studio results.json" in capsys.readouterr().err


def _variant(tmp_path, **changes):
    path = fast_copy(tmp_path, "hutton_friedland4", report=True)
    data = yaml.safe_load(path.read_text())
    data.update(changes)
    path.write_text(yaml.safe_dump(data))
    return path


def test_hostile_text_is_escaped(tmp_path):
    path = _variant(tmp_path, name="<script>alert(1)", description="<b>bold</b> & <img src=x onerror=alert(2)>")
    out = tmp_path / "out"
    assert (
        cli.main(
            [
                "solve",
                str(path),
                "--out",
                str(out),
            ]
        )
        == 0
    )
    html = (out / "report.html").read_text()
    assert "<script>alert" not in html and "<img" not in html and "<b>bold" not in html
    assert len(re.findall(r"<script\b", html)) == len(re.findall(r"<figure[ >]", html)) + 2  # only studio's own scripts
    assert "&lt;script&gt;alert(1)" in html and "&lt;b&gt;bold&lt;/b&gt; &amp;" in html


@pytest.mark.parametrize(
    "formats, expected",
    [([], set()), (["html"], {"report.html", "curves.parquet"}), (["pdf"], {"report.pdf", "curves.parquet"})],
)
def test_report_formats(tmp_path, formats, expected):
    path = _variant(tmp_path, report={"formats": formats})
    out = tmp_path / "out"
    assert cli.main(["solve", str(path), "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} == {"results.json"} | expected


def test_a_static_report_html_when_asked(tmp_path):
    """report.interactive: false: the figures as the PDF's SVGs, no Plotly (a small file to mail)."""
    path = _variant(tmp_path, report={"formats": ["html"], "interactive": False})
    out = tmp_path / "out"
    assert cli.main(["solve", str(path), "--out", str(out)]) == 0
    html = (out / "report.html").read_text()
    figures = len(re.findall(r"<figure[ >]", html))
    assert figures >= 5 and len(re.findall(r'<svg class="figure"', html)) == figures
    assert "Plotly" not in html and "plot-spec" not in html and len(html) < 1_500_000
    assert (out / "curves.parquet").stat().st_size > 0


def test_report_interactive_must_be_a_boolean(tmp_path, capsys):
    path = _variant(tmp_path, report={"interactive": "often"})
    assert cli.main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "report.interactive" in err and "often" in err and "Traceback" not in err


def test_report_without_control_or_reduction(tmp_path):
    from tests.conftest import MINIMAL, write_problem

    out = tmp_path / "out"
    assert cli.main(["solve", str(write_problem(tmp_path, MINIMAL)), "--out", str(out)]) == 0
    html = (out / "report.html").read_text()
    assert "No reduction section in the problem." in html


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")

PROBE = """<script>
window.__errors = [];
window.addEventListener('error', function (e) { window.__errors.push(String(e.message || e.type)); }, true);
window.addEventListener('load', function () {
  setTimeout(function () {
    var plots = Array.prototype.slice.call(document.querySelectorAll('figure > div.plot'));
    var empty = plots.filter(function (p) {
      var r = p.getBoundingClientRect();
      return !p.classList.contains('js-plotly-plot') || p.querySelectorAll('.trace').length === 0 || r.width < 50 || r.height < 50;
    });
    var traces = plots.reduce(function (n, p) { return n + (p.data ? p.data.length : 0); }, 0);
    document.title = 'PROBE ' + JSON.stringify({figures: plots.length, empty: empty.length, errors: window.__errors,
                                                 traces: traces});
  }, 500);
});
</script>"""


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed (.ci/run installs it)")
def test_report_renders_in_headless_chromium(solved, tmp_path):
    html = (solved / "report.html").read_text()
    probe = tmp_path / "probe.html"
    probe.write_text(html.replace("<head>", "<head>" + PROBE, 1))
    proc = subprocess.run(
        [
            CHROMIUM,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--host-resolver-rules=MAP * ~NOTFOUND",  # offline: a request for anything would fail and show
            f"--user-data-dir={tmp_path / 'profile'}",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=20000",
            "--window-size=1280,900",
            "--dump-dom",
            probe.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    match = re.search(r"<title>PROBE (\{.*?\})</title>", proc.stdout)
    assert match, proc.stderr[-2000:]
    probe_result = json.loads(match.group(1).replace("&quot;", '"'))
    n_figures = len(re.findall(r"<figure[ >]", html))
    specs = [
        json.loads(m.replace("\\u003c", "<").replace("\\u003e", ">").replace("\\u0026", "&"))
        for m in re.findall(r'class="plot-spec" data-target="plot-\d+">(.*?)</script>', html, flags=re.S)
    ]
    assert probe_result == {
        "figures": n_figures,
        "empty": 0,
        "errors": [],
        "traces": sum(len(s["data"]) for s in specs),
    }
    # the data a plot holds are the curves.parquet values, bit for bit (typed arrays, float64)
    import base64

    import numpy as np
    import pyarrow.parquet as pq

    curves = pq.read_table(solved / "curves.parquet").to_pylist()
    first = specs[0]["data"][0]
    ys = [r["y"] for r in curves if r["figure_index"] == 0 and r["curve"] == first["name"] and r["panel"] == 0]
    np.testing.assert_array_equal(np.frombuffer(base64.b64decode(first["y"]["bdata"]), "<f8"), ys)
    console = [line for line in proc.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    assert not [line for line in console if re.search(r"error|uncaught|failed", line, re.I)], console


def test_a_solve_after_a_render_in_the_same_process_does_not_hang(solved, tmp_path):
    """Typst's compiler runs threads; a process forked after it has run must not compile again
    (a fork copies no threads): the report process is then not forked, and the solve finishes."""
    import sys

    from tests.conftest import MINIMAL, write_problem

    small = write_problem(tmp_path, MINIMAL + "report: {formats: [html, pdf]}\n")
    script = (
        "import studio\n"
        f"studio.render_report({str(solved)!r})\n"
        f"studio.solve({str(small)!r}, out={str(tmp_path / 'again')!r})\n"
        "print('done')\n"
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0 and "done" in proc.stdout, proc.stderr[-2000:]
    assert (tmp_path / "again" / "report.pdf").stat().st_size > 0


def test_curves_parquet_holds_every_curve_of_every_figure(solved):
    """One row per point: every line, scatter and bar series the figures draw, with its figure,
    panel, axis labels and units; the Bode magnitude of the HOM redrawn from it matches the
    record's HOM evaluated independently at those frequencies."""
    import numpy as np
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pq.read_table(solved / "curves.parquet")
    assert set(table.column_names) >= {"figure", "curve", "x", "y", "x_unit", "y_unit", "panel"}
    types = {f.name: f.type for f in table.schema}
    assert types["x"] == types["y"] == pa.float64() and types["point"] == types["panel"] == pa.int32()
    assert all(types[k] == pa.string() for k in ("figure", "curve", "panel_title", "x_unit", "y_unit", "x_scale"))
    point = table.column("point").to_numpy()
    assert point[0] == 0 and np.all(
        (point[1:] == 0) | (point[1:] == point[:-1] + 1)
    )  # each curve's points 0, 1, 2, ...
    html = (solved / "report.html").read_text()
    captions = set(table.column("figure").to_pylist())
    assert len(set(table.column("figure_index").to_pylist())) == len(
        re.findall(r"<figure[ >]", html)
    )  # every figure has curves
    assert any("Bode" in c for c in captions)
    rows = table.to_pylist()
    unitless = {(r["figure"], r["panel"]) for r in rows if not r["x_unit"] or not r["y_unit"]}
    assert not unitless, sorted(unitless)[:5]  # units on every axis ("–" for a pure number)
    hom = [
        r
        for r in rows
        if r["figure"].startswith("Bode plots (paper fig. 4)") and r["panel"] == 0 and r["curve"] == "HOM"
    ]
    assert hom and hom[0]["x_unit"] == "rad/s" and hom[0]["y_unit"] == "dB"
    results = json.loads((solved / "results.json").read_text())
    num, den = results["hom"]["num"], results["hom"]["den"]
    w = np.array([r["x"] for r in hom])
    g = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
    np.testing.assert_allclose([r["y"] for r in hom], 20 * np.log10(np.abs(g)), atol=1e-6)


def test_html_and_pdf_show_the_same_numbers(solved):
    """Both formats render the one report model: every number of every table of the summary and
    the RST margin table appears in the HTML and in the PDF's text."""
    import html as html_lib

    from studio.report.model import build_report
    from studio.results import read_results

    record = read_results(json.loads((solved / "results.json").read_text()))
    report = build_report(record, draw=False)
    sections = {s.id: s for s in report.sections}
    numbers = set()
    for table in sections["summary"].tables + sections["rst"].tables[:1]:
        for row in table.rows:
            for cell in row:
                numbers |= set(re.findall(r"\d+\.\d+", str(cell)))
    assert len(numbers) > 30
    page = html_lib.unescape(re.sub(r"<[^>]+>", " ", (solved / "report.html").read_text()))
    pdf = " ".join(" ".join(p.extract_text() for p in pypdf.PdfReader(solved / "report.pdf").pages).split())
    assert [n for n in numbers if n not in page] == []
    assert [n for n in numbers if n not in pdf] == []


def test_the_self_checks_are_listed_by_stage(solved):
    from studio.report.sections.provenance import STAGES, checks_by_stage

    results = json.loads((solved / "results.json").read_text())
    from studio.model.check import Check
    from studio.model.codec import from_json

    table = checks_by_stage([from_json(Check, c) for c in results["checks"]])
    assert len(table.rows) == len(results["checks"])
    stages = [r[0] for r in table.rows if r[0]]
    assert stages == [s for s in STAGES if any(c["stage"] == s for c in results["checks"])]  # one group each, in order
    passed = sum(c.get("passed") is True for c in results["checks"])
    assert f"{passed} passed" in table.caption and table.caption in (solved / "report.html").read_text().replace(
        "&#39;", "'"
    )


def test_a_published_model_is_named_by_its_label_from_the_problem_file():
    import studio
    from studio.report import plots

    problem = studio.load_problem("problems/antiroll_bar.yaml")
    labels = plots.labels_of(problem)
    assert labels == {"paper": "paper ROM eq. (9)"}
    assert plots.label("paper", labels) == "paper ROM eq. (9)" and plots.label("paper") == "paper"
    assert plots.label("hybrid", labels) == "hybrid (GA + IPOPT)"
