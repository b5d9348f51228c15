"""The report model typeset as a PDF by Typst (the ``typst`` package: a compiled typesetter).

The same :class:`~studio.report.document.Report` the HTML template renders, written as Typst
markup: page 1 holds the title, the summary and its headline figure, then a table of contents;
every section starts a page, tables break between rows with their header repeated, pages are
numbered "page n of N". Text goes in as Typst string literals (never parsed as markup, so no
user text can inject any); cells marked as mathematics (:class:`~studio.report.document.Math`)
are typeset as formulas. The fonts are matplotlib's DejaVu files (a dependency already) and
Typst's own embedded ones, system fonts ignored: a fresh machine typesets the same PDF.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from studio.report.document import Math, Report, Rich, Section, Table

VERDICT = {"pass": 'rgb("#1b7f3b")', "fail": 'rgb("#b3261e")'}

PREAMBLE = r"""
#set document(title: TITLE)
#set page(paper: "a4", margin: (x: 14mm, top: 16mm, bottom: 18mm),
  footer: context align(center, text(8pt, fill: rgb("#5f6368"))[page #counter(page).display() of #counter(page).final().first()]))
#set text(font: "DejaVu Sans", size: 9pt, fallback: true)
#set par(justify: false, leading: 0.55em)
#set heading(numbering: none)
#show heading.where(level: 1): it => { pagebreak(weak: true); block(below: 0.8em, text(14pt, weight: "bold", it.body)); line(length: 100%, stroke: 1.2pt) }
#show heading.where(level: 2): it => block(above: 1.1em, below: 0.6em, text(11pt, weight: "bold", it.body))
#show figure: set block(breakable: false)
#show figure.caption: set text(7.5pt, fill: rgb("#5f6368"))
#show table.cell.where(y: 0): set text(weight: "bold")
#set table(stroke: (x: none, y: 0.4pt + rgb("#d0d4d9")), inset: (x: 4pt, y: 2.6pt), fill: (_, y) => if y == 0 { rgb("#f1f3f4") })
#show table: set text(7.5pt)
"""


def render_pdf(report: Report, problem_file: str | None, figures: list[str]) -> bytes:
    """The PDF of ``report``; ``figures[i]`` is the SVG of the i-th figure in document order."""
    import typst

    with tempfile.TemporaryDirectory(prefix="studio-typst-") as tmp:
        root = Path(tmp)
        for i, svg in enumerate(figures):
            (root / f"figure-{i}.svg").write_text(_standalone(svg), encoding="utf-8")
        (root / "report.typ").write_text(markup(report, problem_file), encoding="utf-8")
        return typst.compile(
            str(root / "report.typ"), root=str(root), font_paths=[_font_folder()], ignore_system_fonts=True
        )


def markup(report: Report, problem_file: str | None) -> str:
    """The Typst source of the report (figures referenced as ``figure-<i>.svg``, in order)."""
    counter = iter(range(1_000_000))
    out = [PREAMBLE.replace("TITLE", _string(f"studio report: {report.name}"))]
    out.append(f'#text(18pt, weight: "bold", {_string("studio report: " + report.name)})\n')
    if report.description:
        out.append(f'#text(fill: rgb("#5f6368"), {_string(report.description)})\n')
    summary, rest = report.sections[0], report.sections[1:]
    out.append(_section_body(summary, counter, problem_file, figures_first=True))  # the headline figure on page 1
    out.append("#pagebreak()\n#outline(title: [Contents], depth: 2)\n")
    for section in rest:
        out.append(_section(section, 1, counter, problem_file))
    return "\n".join(out)


def _section(s: Section, level: int, counter, problem_file) -> str:
    return f"{'=' * level} #{_string(s.title)} <{_label(s.id)}>\n" + _section_body(s, counter, problem_file, level)


def _section_body(s: Section, counter, problem_file, level: int = 1, figures_first: bool = False) -> str:
    out = []
    for para in s.text:
        if para == "__problem_file__":
            out.append(
                f'{"=" * (level + 1)} Problem file\n#block(fill: rgb("#f6f8fa"), inset: 6pt, width: 100%, '
                f"text(6.5pt, raw({_string(problem_file or '(not recorded)')})))\n"
            )
        else:
            out.append(f"#par({_inline(para)})\n")
    figures = [
        f'#figure(image("figure-{next(counter)}.svg", width: {_width(f)}), caption: {_inline(f.caption)})\n'
        for f in s.figures
    ]
    tables = [_table(t) for t in s.tables]
    out += figures + tables if figures_first else tables + figures
    out += [_section(sub, level + 1, counter, problem_file) for sub in s.subsections]
    return "\n".join(out)


TEXT_WIDTH_IN = (210 - 2 * 14) / 25.4  # A4 less the page's 14 mm side margins (PREAMBLE)


def _width(f) -> str:
    """A figure at its drawn size, never wider than the text."""
    return "100%" if f.width is None else f"{min(f.width, TEXT_WIDTH_IN):.3f}in"


def _table(t: Table) -> str:
    cols = len(t.header)
    cells = [f"table.header({', '.join(_cell(h) for h in t.header)})"]
    for i, row in enumerate(t.rows):
        status = t.status[i] if i < len(t.status) else None
        for j, cell in enumerate(row):
            c = _cell(cell)
            if cell in VERDICT:
                c = f'text(fill: {VERDICT[cell]}, weight: "bold", {_string(cell)})'
            elif j == 0 and status in VERDICT:
                c = f"table.cell(stroke: (left: 2pt + {VERDICT[status]}), {c})"
            cells.append(c)
    body = ",\n  ".join(cells)
    caption = f'#block(below: 0.3em, sticky: true, text(weight: "bold", {_string(t.caption)}))\n' if t.caption else ""
    return f"{caption}#table(columns: {cols},\n  {body})\n"


def _cell(value) -> str:
    return _inline(value) if isinstance(value, (Math, Rich)) else _string(str(value))


def _inline(value) -> str:
    """A paragraph or caption: a string, a formula, or running text mixing both."""
    if isinstance(value, Math):
        return f"[${value.typst}$]"
    if isinstance(value, Rich):
        return (
            "[" + "".join(f"${v.typst}$" if isinstance(v, Math) else f"#{_string(str(v))}" for v in value.parts) + "]"
        )
    return _string(str(value))


def _string(text: str) -> str:
    """A Typst string literal: shown verbatim, never read as markup."""
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\r", "")
    return f'"{escaped}"'


def _label(section_id: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in section_id) or "section"


def _standalone(svg: str) -> str:
    return svg if "xmlns=" in svg[:200] else svg.replace("<svg", '<svg xmlns="http://www.w3.org/2000/svg"', 1)


def _font_folder() -> str:
    import matplotlib

    return str(Path(matplotlib.get_data_path()) / "fonts" / "ttf")
