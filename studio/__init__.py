"""studio: a design studio for control engineers.

High-order plant in, best low-order model out, a digital RST controller designed on it and
proven on the real plant, and a report a reviewer can trust.

Conventions, written once and kept everywhere:

* Continuous transfer functions: coefficients in **descending powers of s** (numpy,
  python-control). ``num=[1, 2]`` is ``s + 2``.
* Discrete transfer functions in results: coefficients in **descending powers of z**, with
  numerator and denominator padded to the same length, which is the same list as ascending
  powers of q^-1 (Landau's RST convention) once the common factor z^n is taken out.
* Units are SI unless a key says otherwise; times in seconds, frequencies in rad/s.

The public API (the documentation's API reference)::

    import control, studio
    res = studio.solve("problems/antiroll_bar.yaml")
    red = studio.reduce(control.tf(num, den), order=2)
    tuned = studio.synthesise("problems/antiroll_bar_synthesis.yaml", goals={"modulus_margin": 0.5})
"""

from studio.infra.version import __version__ as __version__

_API = {
    "Controller",
    "Design",
    "LoopInfo",
    "Margins",
    "ReducedModel",
    "Reduction",
    "Results",
    "WorstCase",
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
}
_ERRORS = {"NumericalError", "ProblemError", "StudioError"}


def __getattr__(name: str):
    """Import the API on first use, so that ``studio --help`` does not load every stage."""
    if name in _API:
        from studio import api

        return getattr(api, name)
    if name in _ERRORS:
        from studio import errors

        return getattr(errors, name)
    raise AttributeError(f"module 'studio' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | _API | _ERRORS)


__all__ = sorted(_API | _ERRORS | {"__version__"})
