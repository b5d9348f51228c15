"""SVG compaction for the PDF: the same drawn elements with the same effective styles, fewer nodes."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from studio.report.svg import compact_svg

DRAWN = {"path", "use", "rect", "text", "tspan", "circle"}


def effective(svg: str) -> list[tuple]:
    """Every drawn element with its own attributes, inline style and the '*' rule resolved
    (independently of studio: CSS precedence is inline style > '*' rule > attribute)."""
    root = ET.fromstring(svg)
    star = {}
    for style in root.iter("style"):
        body = style.text.split("{", 1)[1].rsplit("}", 1)[0]
        star.update({k.strip(): v.strip() for k, v in (d.split(":", 1) for d in body.split(";") if ":" in d)})
    out = []
    for el in root.iter():
        if el.tag not in DRAWN:
            continue
        attrs = {k: v for k, v in el.attrib.items() if k not in ("style", "id")}
        if el.tag != "tspan":
            attrs.update(star)
        for d in el.get("style", "").split(";"):
            if ":" in d:
                k, v = d.split(":", 1)
                attrs[k.strip()] = v.strip()
        if attrs.get("transform", "").startswith("rotate(-0 "):
            del attrs["transform"]
        out.append((el.tag, (el.text or "").strip(), tuple(sorted(attrs.items()))))
    return out


def matplotlib_svg(kind: str) -> str:
    import io
    import re

    import matplotlib.pyplot as plt

    from studio.report.figures import figure

    fig, axes = figure(6.5, 2.6, ncols=2)
    w = np.logspace(-2, 3, 200)
    if kind == "log":
        axes[0, 0].semilogx(w, -20 * np.log10(np.abs(1 + 1j * w)), label="a")
        axes[0, 1].loglog(w, 1 / w, "--", label="b")
    else:
        axes[0, 0].plot(w, np.sin(w), "o-", ms=3, label="c")
        axes[0, 1].bar([1, 2, 3], [3, 1, 2])
    axes[0, 0].legend()
    axes[0, 0].set_title("title σ₃")
    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None})
    plt.close(fig)
    svg = buf.getvalue()
    svg = svg[svg.index("<svg") :]
    svg = re.sub(r'\s+xmlns(:xlink)?="[^"]*"', "", svg)
    return svg.replace("xlink:href", "href")


@pytest.mark.parametrize("kind", ["log", "linear"])
def test_compaction_keeps_every_drawn_element_and_its_style(kind):
    raw = matplotlib_svg(kind)
    compact = compact_svg(raw)
    assert effective(compact) == effective(raw)
    assert compact.count("<") < 0.75 * raw.count("<")
    assert "<style" not in compact and "style=" not in compact


def test_unknown_stylesheet_is_left_alone():
    svg = '<svg><defs><style>.a{fill: red}</style></defs><g id="x"><path class="a" d="M 0 0 L 1 1"/></g></svg>'
    assert compact_svg(svg) == svg
