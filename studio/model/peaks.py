"""Two estimates of one supremum, and what a direct evaluation says of them.

Every method studio uses for a peak of |F(jω)| (AB13DD, a refined frequency sweep) reports a
value and the frequency where it was attained, so each is a lower estimate of the supremum: a
method that reads lower than another has missed the top, it is not contradicted. A
disagreement is resolved by evaluating F at each method's own frequency. The pair passes when
each value is reproduced there within the evaluation's accuracy; the reported peak is the
largest value attained, and the lower method is named as the one that missed.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

EVALUATION_ACCURACY = 1e-9  # relative: one frequency response evaluated by two algorithms agrees to this


@dataclass(frozen=True)
class PeakEstimate:
    """One method's peak: its value, the frequency it names (rad/s) and |F| evaluated there."""

    method: str
    value: float
    frequency: float
    evaluated: float

    def scaled(self, gain: float, frequency: float) -> PeakEstimate:
        """The same estimate with |F| times ``gain`` and frequencies times ``frequency``."""
        return replace(self, value=self.value * gain, frequency=self.frequency * frequency,
                       evaluated=self.evaluated * gain)  # fmt: skip

    def reproduction_error(self) -> float:
        """|value - evaluated| relative to the larger of the two."""
        scale = max(abs(self.value), abs(self.evaluated), 1e-300)
        return abs(self.value - self.evaluated) / scale


@dataclass(frozen=True)
class PeakResolution:
    """Two (or more) estimates of one peak resolved by direct evaluation.

    ``value`` and ``frequency`` are the largest |F| attained by refining about each estimate's
    frequency: the number reported.

    Examples
    --------
    >>> a = PeakEstimate("AB13DD", 0.999, 10.0, 0.999)
    >>> b = PeakEstimate("sweep", 1.0, 10.01, 1.0)
    >>> r = PeakResolution(1.0, 10.01, 1e-9, (a, b))
    >>> r.passed, r.missed
    (True, ('AB13DD',))
    """

    value: float
    frequency: float
    accuracy: float
    estimates: tuple[PeakEstimate, ...]

    def scaled(self, gain: float, frequency: float) -> PeakResolution:
        """The same resolution in other units: |F| times ``gain``, frequencies times ``frequency``."""
        return replace(
            self,
            value=self.value * gain,
            frequency=self.frequency * frequency,
            estimates=tuple(e.scaled(gain, frequency) for e in self.estimates),
        )

    @property
    def unreproduced(self) -> tuple[PeakEstimate, ...]:
        """The estimates whose value |F| does not take at their own frequency."""
        return tuple(e for e in self.estimates if e.reproduction_error() > self.accuracy)

    @property
    def unexplained(self) -> tuple[PeakEstimate, ...]:
        """The estimates above every value a direct evaluation attained."""
        return tuple(e for e in self.estimates if e.value > self.value * (1 + self.accuracy))

    @property
    def passed(self) -> bool:
        return not self.unreproduced and not self.unexplained

    @property
    def missed(self) -> tuple[str, ...]:
        """The methods whose value is below the peak attained by more than the accuracy."""
        return tuple(e.method for e in self.estimates if e.value < self.value * (1 - self.accuracy))

    @property
    def worst_reproduction(self) -> float:
        return max((e.reproduction_error() for e in self.estimates), default=0.0)

    def detail(self, unit: str = "rad/s") -> str:
        """One sentence a reviewer can check: each method's value and frequency, and the verdict."""
        said = ", ".join(f"{e.method} {e.value:.10g} at {e.frequency:.10g} {unit}" for e in self.estimates)
        if self.unreproduced:
            bad = "; ".join(
                f"{e.method}'s {e.value:.10g} is not reproduced at its frequency: |F| = {e.evaluated:.10g} there "
                f"(relative gap {e.reproduction_error():.2g} > {self.accuracy:.0e})"
                for e in self.unreproduced
            )
            return f"{said}: {bad}"
        if self.unexplained:
            bad = "; ".join(f"{e.method}'s {e.value:.10g}" for e in self.unexplained)
            return f"{said}: no direct evaluation reaches {bad} (the largest attained is {self.value:.10g})"
        verdict = f"each reproduced at its own frequency to {self.accuracy:.0e}"
        if not self.missed:
            return f"{said}: {verdict}, and they agree"
        short = "; ".join(
            f"{e.method} missed the peak by {(1 - e.value / self.value) * 100:.3g} %"
            for e in self.estimates
            if e.method in self.missed
        )
        return f"{said}: {verdict}; {short}: {self.value:.10g} at {self.frequency:.10g} {unit} is reported (attained)"
