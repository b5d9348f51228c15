"""The plant stage's record: the HOM and its analysis as results.json ``hom`` holds them."""

from __future__ import annotations

from studio.model.hom import Hom, Minimality, Mode, Polynomials
from studio.plant.analysis import HomAnalysis
from studio.plant.transfer import TransferFunction


def hom_record(tf: TransferFunction, hom: HomAnalysis, delay: float = 0.0, form: str | None = None) -> Hom:
    """The :class:`~studio.model.hom.Hom` record of a built and analysed HOM (``form``: how it was given)."""
    m = hom.minimality
    accurate = tf.coefficients_accurate
    return Hom(
        num=tf.num if accurate else None,
        den=tf.den if accurate else None,
        order=tf.order,
        poles=hom.poles,
        zeros=hom.zeros,
        dc_gain=hom.dc_gain,
        stable=hom.stable,
        modes=tuple(Mode(complex(x.pole), x.natural_frequency, x.damping) for x in hom.modes),
        hankel_singular_values=hom.hankel_singular_values,
        realisation=hom.realisation.form,
        realisation_condition=hom.realisation_condition,
        delay=delay,
        unstable_order=hom.unstable_order,
        minimality=Minimality(
            minimal=m.minimal,
            verdict=m.verdict,
            pole_zero_distance=m.pole_zero_distance,
            hsv_ratio=m.hsv_ratio,
            gramian_condition=m.gramian_condition,
            naive_ctrb_rank=m.naive_ctrb_rank,
            naive_ctrb_condition=m.naive_ctrb_condition,
        ),
        gain=tf.gain,
        form=form,
    )


def polynomials(tf: TransferFunction) -> Polynomials:
    """Coefficients of a continuous transfer function."""
    return Polynomials(tf.num, tf.den)
