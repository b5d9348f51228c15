"""Exit codes, and the one mapping from an exception to (code, verdict) used by the CLI and batches."""

from __future__ import annotations

from studio.errors import NumericalError, ProblemError

EXIT_OK, EXIT_NUMERICAL, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


def classify(exc: BaseException) -> tuple[int, str]:
    """The exit code and verdict of an exception.

    Examples
    --------
    >>> classify(ProblemError("x"))
    (2, 'bad input')
    >>> classify(ZeroDivisionError())
    (1, 'internal error')
    """
    import numpy as np

    if isinstance(exc, ProblemError):
        return EXIT_BAD_INPUT, "bad input"
    if isinstance(exc, (NumericalError, np.linalg.LinAlgError, FloatingPointError)):
        return EXIT_NUMERICAL, "numerical failure"
    if isinstance(exc, KeyboardInterrupt):
        return EXIT_INTERRUPTED, "interrupted"
    return EXIT_NUMERICAL, "internal error"
