"""Lossless compaction of matplotlib's SVG (smaller HTML and PDF, faster to draw in a browser).

A renderer's time (a browser's, Typst's) grows with the number of SVG nodes and of ``style``
declarations, not with what is drawn. The rewrite below draws the same picture with fewer,
simpler nodes:

* the document-wide ``* {stroke-linejoin; stroke-linecap}`` rule becomes attributes on the
  elements that do not set their own (inline style always won over it);
* inline ``style="k: v; ..."`` becomes SVG presentation attributes;
* ``<g>`` wrappers that carry nothing but an ``id`` are dissolved into their parent;
* ``rotate(-0 x y)`` transforms (identities) are dropped.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

_IDENTITY_ROTATE = re.compile(r"^rotate\(-?0(\.0*)? [-0-9.e]+ [-0-9.e]+\)$")
_DEFAULTS_RULE = re.compile(r"\*\s*\{([^}]*)\}")
_DRAWN = {"path", "use", "rect", "circle", "ellipse", "line", "polyline", "polygon", "text"}


def compact_svg(svg: str) -> str:
    """The same drawing as ``svg`` (one ``<svg>`` element, no XML prologue), with fewer nodes."""
    root = ET.fromstring(svg)
    defaults = {}
    for defs in root.iter("defs"):
        for style in list(defs.findall("style")):
            rule = _DEFAULTS_RULE.fullmatch((style.text or "").strip())
            if rule is None:
                return svg  # a stylesheet this rewrite does not understand: leave the figure alone
            defaults.update(_declarations(rule.group(1)))
            defs.remove(style)
    _rewrite(root, defaults)
    return ET.tostring(root, encoding="unicode", short_empty_elements=True)


def _declarations(style: str) -> dict[str, str]:
    out = {}
    for decl in style.split(";"):
        if ":" in decl:
            key, value = decl.split(":", 1)
            out[key.strip()] = value.strip()
    return out


def _rewrite(parent: ET.Element, defaults: dict[str, str]) -> None:
    children: list[ET.Element] = []
    for child in parent:
        _rewrite(child, defaults)
        if "style" in child.attrib:
            child.attrib.update(_declarations(child.attrib.pop("style")))
        if _IDENTITY_ROTATE.match(child.get("transform", "")):
            del child.attrib["transform"]
        if child.tag == "g" and set(child.attrib) <= {"id"}:
            children.extend(child)  # a bare group: its children take its place
            continue
        if child.tag in _DRAWN:
            for key, value in defaults.items():
                child.attrib.setdefault(key, value)
        if child.tag == "defs" and len(child) == 0:
            continue
        children.append(child)
    parent[:] = children
