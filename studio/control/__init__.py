"""The control stage: RST pole placement, robustness analysis, robust (Youla) design."""

from importlib import import_module

from studio.control.analysis.margins import LoopAnalysis, analyse_loop
from studio.control.design.bezout import BezoutSolution, solve_bezout
from studio.control.design.rst import RST, given, pole_placement

# the robust design needs cvxpy (a large import): loaded when first asked for, so that analysing
# a loop (a sweep worker, say) does not pay for it
_LAZY = {
    "RobustResult": "studio.control.design.robust",
    "robust_design": "studio.control.design.robust",
    "ControlResult": "studio.control.stage",
    "DesignResult": "studio.control.stage",
    "Models": "studio.control.stage",
    "design_controllers": "studio.control.stage",
}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'studio.control' has no attribute {name!r}")


__all__ = [
    "RST",
    "BezoutSolution",
    "ControlResult",
    "DesignResult",
    "LoopAnalysis",
    "Models",
    "RobustResult",
    "analyse_loop",
    "design_controllers",
    "given",
    "pole_placement",
    "robust_design",
    "solve_bezout",
]
