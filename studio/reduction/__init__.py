"""The reduction stage: error norms, GA, IPOPT refinement, baselines and bounds."""

from studio.reduction.baselines import balanced_truncation, hankel_lower_bound
from studio.reduction.ga import GAResult, run_ga
from studio.reduction.norms import ErrorSignal, Norms, l1_norm
from studio.reduction.refine import RefineResult, refine
from studio.reduction.rom import RomParametrisation
from studio.reduction.stage import ReductionRun, RunModel, reduce_model
from studio.reduction.target import error_norms

__all__ = [
    "ErrorSignal",
    "GAResult",
    "Norms",
    "RunModel",
    "ReductionRun",
    "RefineResult",
    "RomParametrisation",
    "balanced_truncation",
    "error_norms",
    "hankel_lower_bound",
    "l1_norm",
    "reduce_model",
    "refine",
    "run_ga",
]
