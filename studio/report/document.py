"""The report's document model: sections of tables, figures and text, and the cell formatters."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Math:
    """A formula: ``text`` in Unicode (the HTML, plain text), ``typst`` its Typst math source (the PDF)."""

    text: str
    typst: str

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class Rich:
    """Running text mixing strings and :class:`Math` (a table cell, a paragraph)."""

    parts: tuple

    def __str__(self) -> str:
        return "".join(str(p) for p in self.parts)


@dataclass
class Table:
    header: list[str]
    rows: list[list]
    status: Sequence[str | None] = field(default_factory=list)  # per row: "pass", "fail" or None
    caption: str = ""


@dataclass
class Figure:
    """A figure to draw: ``plot`` is a function of :mod:`studio.report.plots` and its arguments;
    ``svg`` is filled in by :func:`draw_figures`, in parallel."""

    plot: str
    args: tuple
    caption: str
    svg: str = ""
    interactive: str = ""  # the Plotly figure as JSON (the HTML), from the drawn figure's curves
    key: int = 0  # its place in the document

    @property
    def width(self) -> float | None:
        """The drawn figure's width in inches: both formats show it at that size (or narrower),
        so a small figure keeps the type size of a wide one."""
        size = getattr(self.svg, "size", None)
        return float(size[0]) if size else None


@dataclass
class Section:
    id: str
    title: str
    text: list[str | Rich] = field(default_factory=list)  # a paragraph, or one with formulas
    tables: list[Table] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    subsections: list[Section] = field(default_factory=list)


@dataclass
class Report:
    name: str
    description: str | None
    sections: list[Section]
    targets: list[tuple[str, bool, str]]


def fmt(x, digits: int = 6) -> str:
    if x is None:
        return "–"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, float):
        if x == 0:
            return "0"
        if not np.isfinite(x):
            return "∞"
        return f"{x:.{digits}g}"
    return str(x)


def cz(z: complex) -> str:
    return f"{z.real:.5g} {'+' if z.imag >= 0 else '−'} {abs(z.imag):.5g}j" if abs(z.imag) > 0 else f"{z.real:.6g}"


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def poly_str(p, var: str = "q⁻¹") -> Math:
    """A polynomial in q⁻¹ (ascending powers): ``1 − 0.5 q⁻¹ + 0.06 q⁻²`` as text, and as a formula.

    >>> str(poly_str([1.0, -0.5, 0.06])), poly_str([1.0, -0.5, 0.06]).typst
    ('1 −0.5 q⁻¹ +0.06 q⁻²', '1 - 0.5 q^(-1) + 0.06 q^(-2)')
    """
    text: list[str] = []
    formula: list[str] = []
    for i, c in enumerate(p):
        if c == 0 and i:
            continue
        power = "" if i == 0 else (f" {var}" if i == 1 else f" q{('-' + str(i)).translate(_SUPERSCRIPT)}")
        text.append(f"{c:+.5g}".replace("-", "−") + power)
        sign = "-" if c < 0 else "+"
        term = _typst_number(abs(c)) + ("" if i == 0 else f" q^(-{i})")
        formula.append(term if not formula and sign == "+" else f"{sign} {term}")
    return Math(" ".join(text).lstrip("+") or "0", " ".join(formula) or "0")


def _typst_number(x: float) -> str:
    """A number for Typst math: 1.5e-07 as 1.5 times 10^(-7)."""
    s = f"{x:.5g}"
    if "e" not in s:
        return s
    mantissa, exponent = s.split("e")
    return f"{mantissa} times 10^({int(exponent)})"


def poly_s(coefficients) -> Math:
    """A continuous polynomial, coefficients in descending powers of s, written as such.

    >>> str(poly_s([1.0, 0.5, 2.0])), poly_s([1.0, 0.5, 2.0]).typst
    ('1 s² +0.5 s +2', '1 s^(2) + 0.5 s + 2')
    """
    n = len(coefficients) - 1
    text: list[str] = []
    formula: list[str] = []
    for i, c in enumerate(coefficients):
        k = n - i
        if c == 0:
            continue
        power = "" if k == 0 else (" s" if k == 1 else f" s{str(k).translate(_SUPERSCRIPT)}")
        text.append(f"{c:+.5g}".replace("-", "−") + power)
        term = _typst_number(abs(c)) + ("" if k == 0 else (" s" if k == 1 else f" s^({k})"))
        formula.append(term if not formula and c > 0 else f"{'-' if c < 0 else '+'} {term}")
    return Math(" ".join(text).lstrip("+") or "0", " ".join(formula) or "0")


def sigma(index) -> Math:
    """σ with a subscript: σ₃, or σᵣ₊₁ for the symbolic r + 1."""
    sub = str(index)
    text = sub.translate(str.maketrans("0123456789+r", "₀₁₂₃₄₅₆₇₈₉₊ᵣ"))
    return Math(f"σ{text}", f"sigma_({sub})")
