"""The report's document model: sections of tables, figures and text, and the cell formatters."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

@dataclass
class Table:
    header: list[str]
    rows: list[list]
    status: list[str | None] = field(default_factory=list)  # per row: "pass", "fail" or None
    caption: str = ""


@dataclass
class Figure:
    """A figure to draw: ``plot`` is a function of :mod:`studio.report.plots` and its arguments;
    ``svg`` is filled in by :func:`draw_figures`, in parallel."""

    plot: str
    args: tuple
    caption: str
    svg: str = ""


@dataclass
class Section:
    id: str
    title: str
    text: list[str] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    subsections: list["Section"] = field(default_factory=list)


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


def poly_str(p, var: str = "q⁻¹") -> str:
    terms = []
    for i, c in enumerate(p):
        if c == 0 and i:
            continue
        power = "" if i == 0 else (f" {var}" if i == 1 else f" {var}^{i}")
        terms.append(f"{c:+.5g}{power}")
    return " ".join(terms).lstrip("+")


def poly_s(coefficients) -> str:
    """A continuous polynomial, coefficients in descending powers of s, written as such."""
    n = len(coefficients) - 1
    terms = []
    for i, c in enumerate(coefficients):
        k = n - i
        if c == 0:
            continue
        power = "" if k == 0 else (" s" if k == 1 else f" s^{k}")
        terms.append(f"{c:+.5g}{power}")
    return " ".join(terms).lstrip("+") or "0"
