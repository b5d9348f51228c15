"""The exception family.

``ProblemError`` is bad input (exit code 2); ``NumericalError`` is a computation that could not
be carried out soundly (exit code 1). Soft findings (an unstable loop, a fragile solve) are not
exceptions: they go into the results.
"""


class StudioError(Exception):
    """Base class of every error studio raises on purpose."""


class ProblemError(StudioError, ValueError):
    """A problem file, or a value in it, is invalid.

    The message is one line naming the file, the key path and the bad value. ``key`` names the
    setting (``uncertainty.samples``, ``out``) where the value came from an argument rather
    than the file, so that the CLI can name its own flag instead.
    """

    def __init__(self, message: str, key: str | None = None):
        super().__init__(message)
        self.key = key


class NumericalError(StudioError, RuntimeError):
    """A numerical stage failed; ``status`` carries the solver's own word where there is one."""

    def __init__(self, message: str, status: str | None = None):
        super().__init__(message)
        self.status = status
