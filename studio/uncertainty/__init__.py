"""Uncertainty campaigns: perturbed plants, fixed designs analysed per sample, on Dask.

The problem file's ``uncertainty`` section names the parameters and their distributions;
:func:`draw_samples` turns it into one row of parameter values per sample (all drawn up
front from the seed), :func:`analyse_sample` checks every fixed design on one perturbed plant,
and :func:`run_sweep` runs the samples on a Dask cluster (embedded or remote), resumably.
"""

from studio.uncertainty.parameters import UncertainParameterInfo, check_uncertainty, parameter_space, perturbed_problem
from studio.uncertainty.sampling import draw_samples

__all__ = ["UncertainParameterInfo", "check_uncertainty", "draw_samples", "parameter_space", "perturbed_problem"]
