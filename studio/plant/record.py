"""The plant stage's record: the HOM and its analysis as results.json ``hom`` holds them."""

from __future__ import annotations

from studio.model.hom import Hom, Minimality, Mode, Polynomials
from studio.plant.analysis import HomAnalysis
from studio.plant.transfer import TransferFunction


def hom_record(tf: TransferFunction, hom: HomAnalysis, delay: float = 0.0, form: str | None = None) -> Hom:
    """The :class:`~studio.model.hom.Hom` record of a built and analysed HOM (``form``: how it was given)."""
    accurate = tf.coefficients_accurate
    coefficients = (tf.num, tf.den) if accurate else None
    return analysis_record(hom, coefficients, tf.order, delay, tf.gain, form)


def analysis_record(hom: HomAnalysis, coefficients, order: int, delay: float, gain, form, **discrete) -> Hom:
    """The record of an analysis with the plant's own facts: its coefficients (or None where they are
    not accurate), order, delay (s), gain, form, and a discrete plant's ``sampling_time`` and
    ``delay_samples``."""
    return Hom(
        num=coefficients[0] if coefficients is not None else None,
        den=coefficients[1] if coefficients is not None else None,
        order=order,
        poles=hom.poles,
        zeros=hom.zeros,
        dc_gain=hom.dc_gain,
        stable=hom.stable,
        modes=modes_record(hom),
        hankel_singular_values=hom.hankel_singular_values,
        realisation=hom.realisation.form,
        realisation_condition=hom.realisation_condition,
        delay=delay,
        unstable_order=hom.unstable_order,
        minimality=minimality_record(hom),
        gain=gain,
        form=form,
        **discrete,
    )


def modes_record(hom: HomAnalysis) -> tuple[Mode, ...]:
    """The analysis's modes as the record holds them."""
    return tuple(Mode(complex(x.pole), x.natural_frequency, x.damping) for x in hom.modes)


def minimality_record(hom: HomAnalysis) -> Minimality:
    """The analysis's minimality verdict as the record holds it."""
    m = hom.minimality
    return Minimality(
        minimal=m.minimal,
        verdict=m.verdict,
        pole_zero_distance=m.pole_zero_distance,
        hsv_ratio=m.hsv_ratio,
        gramian_condition=m.gramian_condition,
        naive_ctrb_rank=m.naive_ctrb_rank,
        naive_ctrb_condition=m.naive_ctrb_condition,
    )


def polynomials(tf: TransferFunction) -> Polynomials:
    """Coefficients of a continuous transfer function."""
    return Polynomials(tf.num, tf.den)
