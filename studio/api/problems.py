"""Problems: load, parse and check them; the exit status of an error."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from studio.errors import ProblemError
from studio.problem.load import load_problem as _load_problem
from studio.problem.load import parse_problem as _parse_problem
from studio.problem.load import read_problem_file, validate_mapping
from studio.problem.schema import Problem


def load_problem(path: str | Path) -> Problem:
    """Load and validate a YAML problem file.

    Parameters
    ----------
    path : str or Path
        The problem file.

    Returns
    -------
    Problem
        The validated, frozen problem (pydantic model).

    Raises
    ------
    ProblemError
        With the one-line message ``studio check`` prints (file, key, value).

    Examples
    --------
    >>> import studio
    >>> studio.load_problem("problems/antiroll_bar.yaml").reduction.order
    2
    """
    return _load_problem(path)


def parse_problem(source: str | Mapping, name: str = "<string>") -> Problem:
    """Validate a problem given as YAML text or as a mapping (the keys of a problem file).

    Parameters
    ----------
    source : str or mapping
        YAML text, or a dict with the problem-file keys.
    name : str
        What error messages call the source.

    Returns
    -------
    Problem

    Raises
    ------
    ProblemError
        One line naming the key and the bad value.

    Examples
    --------
    >>> import studio
    >>> p = studio.parse_problem({"name": "tiny", "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}}})
    >>> p.name
    'tiny'
    """
    if isinstance(source, Mapping):
        return validate_mapping(source, name)
    if not isinstance(source, str):
        raise ProblemError(f"{name}: a problem is YAML text or a mapping, got {type(source).__name__}")
    return _parse_problem(source, source=name)


def check(problem: Problem | str | Path) -> Problem:
    """Validate a problem and check it against its plant, as ``studio check`` does (nothing is solved).

    Parameters
    ----------
    problem : Problem, str or Path
        A validated problem, or the path of a problem file.

    Returns
    -------
    Problem
        The problem, once every check has passed.

    Raises
    ------
    ProblemError
        The first problem found (file, key, value).

    Examples
    --------
    >>> import studio
    >>> studio.check("problems/antiroll_bar.yaml").name
    'antiroll_bar'
    """
    from studio.workflows.check import prepare_discrete_plant, prepare_plant

    problem, source, _ = as_problem(problem, "check")
    if problem.plant.sampling_time is not None:
        prepare_discrete_plant(problem, source)
    else:
        prepare_plant(problem, source)
    return problem


def as_problem(problem, where: str) -> tuple[Problem, str, str | None]:
    """(problem, what messages call it, the file's text or None) from a Problem or a path."""
    if isinstance(problem, (str, Path)):
        parsed, text = read_problem_file(Path(problem))
        return parsed, str(problem), text
    if not isinstance(problem, Problem):
        raise ProblemError(f"{where}: expected a Problem or a path, got {type(problem).__name__}")
    return problem, "<problem>", None


def exit_status(exc: BaseException) -> tuple[int, str]:
    """The exit code and verdict of an exception, as the CLI and ``studio batch`` report them.

    Parameters
    ----------
    exc : BaseException

    Returns
    -------
    (int, str)
        0 ok, 1 numerical failure or internal error, 2 bad input, 130 interrupted; and the verdict.

    Examples
    --------
    >>> import studio
    >>> studio.exit_status(studio.ProblemError("x"))
    (2, 'bad input')
    """
    from studio.infra.exits import classify

    return classify(exc)
