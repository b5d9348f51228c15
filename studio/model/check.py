"""A self-check: one number set against a second method or an inequality (results.json ``checks``)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from studio.model.codec import OPTIONAL


@dataclass(frozen=True)
class Check:
    """One self-check of a stage; ``passed`` is None where the check does not apply.

    ``value`` is what was measured and ``limit`` what it is held to (a tolerance, or the other
    side of an inequality). Every stage returns its checks as these records; results.json, the
    report and the CLI's warning line read the same records.

    Examples
    --------
    >>> c = Check("zoh_dc_gain", True, "G_d(1) = G(0) to 1e-14", value=1e-14, limit=1e-6).at("discretise", "hom")
    >>> c.where, c.failed
    ('hom', False)
    """

    name: str
    passed: bool | None
    detail: str = ""
    model: str | None = field(default=None, metadata=OPTIONAL)
    value: float | None = field(default=None, metadata=OPTIONAL)
    limit: float | None = field(default=None, metadata=OPTIONAL)
    stage: str | None = field(default=None, metadata=OPTIONAL)

    def at(self, stage: str, model: str | None = None) -> Check:
        """The same check, placed in its stage (and model, where the stage has several)."""
        return replace(self, stage=stage, model=model if model is not None else self.model)

    @property
    def failed(self) -> bool:
        return self.passed is False

    @property
    def where(self) -> str:
        """The model it was made on, else its stage: the CLI's warning line names it so."""
        return self.model or self.stage or ""


def counts(checks) -> dict[str, int]:
    """How many of ``checks`` passed, failed and did not apply."""
    return {
        "passed": sum(c.passed is True for c in checks),
        "failed": sum(c.passed is False for c in checks),
        "skipped": sum(c.passed is None for c in checks),
    }
