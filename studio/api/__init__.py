"""The public Python API: python-control objects in, python-control objects out.

A thin layer over the workflows; the command line is written on it, so a script and
``studio solve`` take the same path and give the same numbers. ``studio/__init__.py``
re-exports these names.
"""

from studio.api.campaigns import batch, sweep
from studio.api.controllers import reduce_controller
from studio.api.loops import Controller, LoopInfo, analyse_loop, place_rst
from studio.api.problems import check, exit_status, load_problem, parse_problem
from studio.api.reduce import reduce
from studio.api.robustness import worst_case
from studio.api.solving import Results, output_folder, render_report, solve
from studio.api.synthesis import synthesise
from studio.model.control import Design
from studio.model.loop import Margins
from studio.model.reduction import ReducedModel, Reduction
from studio.model.worst_case import WorstCase

__all__ = [
    "Controller",
    "Design",
    "LoopInfo",
    "Margins",
    "ReducedModel",
    "Reduction",
    "WorstCase",
    "Results",
    "analyse_loop",
    "batch",
    "check",
    "exit_status",
    "load_problem",
    "output_folder",
    "parse_problem",
    "place_rst",
    "reduce",
    "reduce_controller",
    "render_report",
    "solve",
    "sweep",
    "synthesise",
    "worst_case",
]
