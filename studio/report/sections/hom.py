"""The high-order model: poles and modes, zeros, minimality, HSV, Bode (paper fig. 1), pole-zero map."""

from __future__ import annotations

import numpy as np

from studio.plant.frequency import resonance_grid
from studio.report.document import Figure, Section, Table, cz, fmt
from studio.report.responses import SampledModel, tf_of


def bode_grid(tfs) -> np.ndarray:
    """A log grid from 1/30 of the models' slowest pole frequency to 10 x their fastest, packed
    with 41 points across each lightly damped pole's peak (the 100 least damped), so that a
    zoom into the interactive plot shows the true peak."""
    poles = np.concatenate([np.asarray(t.poles(), complex) for t in tfs])
    poles = poles[np.isfinite(poles)]
    w = resonance_grid(poles, 500, below=30.0, spread=4.0, per_mode=41, modes=100)
    nyquist = min((np.pi / t.plant.sampling_time for t in tfs if isinstance(t, SampledModel)), default=np.inf)
    return w[(w > 0) & (w <= nyquist)]  # a discrete model's response repeats beyond the Nyquist frequency


def hom_section(results) -> Section:
    hom = results.analysis
    s = Section("hom", "The high-order model")
    poles, zeros = np.asarray(hom.poles), np.asarray(hom.zeros)
    rows = [
        [cz(complex(m.pole)), fmt(m.natural_frequency, 5), fmt(m.damping, 4), fmt(float(d), 3)]
        for m, d in zip(hom.modes, hom.minimality.pole_zero_distance)
    ]
    s.tables.append(
        Table(["pole", "ω_n (rad/s)", "ζ", "distance to nearest zero (rel.)"], rows, caption="Poles and modes")
    )
    origin = int(np.sum(zeros == 0)) if hom.sampling_time is not None else 0
    rows = [[cz(z)] for z in zeros if hom.sampling_time is None or z != 0]
    if origin:
        rows.append([f"0 (× {origin}: A's degree in q⁻¹ above B's, not a dynamic)"])
    s.tables.append(Table(["zero"], rows or [["none"]], caption="Zeros"))
    if hom.sampling_time is not None and hom.delay_samples:
        plural = "s" if hom.delay_samples > 1 else ""
        s.text.append(
            f"Delay: q⁻{_superscript(hom.delay_samples)} ({hom.delay_samples} whole sample{plural}, {fmt(hom.delay, 4)} s) in "
            "front of the rational part; its states are not listed among the poles."
        )
    m = hom.minimality
    s.text.append(f"Minimality: {m.verdict}")
    s.text.append(
        f"Gramians computed in the {hom.realisation} realisation (condition number {fmt(m.gramian_condition, 3)})."
    )
    if hom.hankel_singular_values is not None and hom.hankel_singular_values.size:
        order = results.reduction.order if results.reduction is not None else None
        s.figures.append(Figure("hsv_bars", (np.asarray(hom.hankel_singular_values), order), "Hankel singular values"))
    tf = tf_of(hom)
    s.figures.append(Figure("bode_overlay", ({"hom": tf}, bode_grid([tf])), "Bode plot of the HOM (paper fig. 1)"))
    s.figures.append(Figure("pole_zero", (poles, zeros), "Poles and zeros of the HOM"))
    return s


def _superscript(n: int) -> str:
    return str(n).translate(str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹"))
