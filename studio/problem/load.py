"""Read a problem file: YAML text -> validated :class:`~studio.problem.schema.Problem`."""

from __future__ import annotations

import re
from pathlib import Path

import yaml
from pydantic import ValidationError

from studio.errors import ProblemError
from studio.infra.files import checked_regular_file
from studio.infra.messages import one_line
from studio.problem.schema import Problem

_MAX_SHOWN = 60
MAX_FILE_BYTES = 4 * 1024 * 1024  # a problem file is text of a few kB; 4 MB leaves room for long coefficient lists
MAX_ALIASES = 50  # YAML aliases (*name) per file: enough for shared settings, far too few for an alias bomb


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, reading floats as YAML 1.2 does, refusing duplicate keys and
    more than ``MAX_ALIASES`` aliases.

    YAML 1.1 (PyYAML's default) reads ``1.135e4`` and ``1e-6`` as strings; engineers write
    them as numbers. No tags are added.
    """

    def __init__(self, stream):
        super().__init__(stream)
        self._aliases = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                mark = self.peek_event().start_mark
                raise yaml.YAMLError(f"more than {MAX_ALIASES} aliases (line {mark.line + 1}): refused")
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            try:
                duplicate = key in seen
            except TypeError:
                continue  # an unhashable key: the base constructor reports it
            if duplicate:
                raise yaml.constructor.ConstructorError(None, None, f"duplicate key {_shown(key)}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


_Loader.yaml_implicit_resolvers = {k: list(v) for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def load_problem(path: str | Path) -> Problem:
    """Load and validate a problem file.

    Parameters
    ----------
    path : str or Path
        The YAML problem file.

    Returns
    -------
    Problem
        The validated problem.

    Raises
    ------
    ProblemError
        One line naming the file, the key path and the bad value.
    """
    return read_problem_file(path)[0]


def read_problem_file(path: str | Path) -> tuple[Problem, str]:
    """The validated problem and the file's text (read once), as :func:`load_problem` reads it."""
    path = Path(path)
    text = read_text_file(path, MAX_FILE_BYTES)
    return parse_problem(text, source=_shown_path(path)), text


def read_text_file(path: Path, limit: int) -> str:
    """UTF-8 text of a regular file of at most ``limit`` bytes, or a one-line ProblemError.

    FIFOs, devices and folders are refused before anything is read (a FIFO would block and
    /dev/zero never ends).
    """
    where = _shown_path(path)
    checked_regular_file(path, where, limit)
    try:
        with open(path, "rb") as handle:
            data = handle.read(limit + 1)
    except OSError as exc:
        raise ProblemError(
            f"{where}: cannot read: {exc.__class__.__name__}: {_flat(exc.strerror or str(exc))}"
        ) from None
    if len(data) > limit:
        raise ProblemError(f"{where}: file above the {limit}-byte limit")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        raise ProblemError(f"{where}: cannot read: not UTF-8 text") from None


def _shown_path(path) -> str:
    text = str(path)
    return text if len(text) <= 120 else text[:117] + "..."


def parse_problem(text: str, source: str = "<string>") -> Problem:
    """Validate problem-file text; see :func:`load_problem`."""
    if len(text) > MAX_FILE_BYTES:
        raise ProblemError(f"{source}: text of {len(text)} characters is above the {MAX_FILE_BYTES}-character limit")
    try:
        data = yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        where = getattr(exc, "problem_mark", None)
        at = f" at line {where.line + 1}, column {where.column + 1}" if where is not None else ""
        what = getattr(exc, "problem", None) or str(exc) or exc.__class__.__name__
        raise ProblemError(f"{source}: not valid YAML{at}: {_flat(str(what))}") from None
    except (RecursionError, MemoryError):
        raise ProblemError(f"{source}: not valid YAML: nesting too deep or too large") from None
    if not isinstance(data, dict):
        raise ProblemError(f"{source}: the top level must be a mapping of keys, got {_shown(data)}")
    try:
        return Problem.model_validate(data)
    except ValidationError as exc:
        raise ProblemError(f"{source}: {describe_validation_error(exc)}") from None
    except (RecursionError, MemoryError):
        raise ProblemError(f"{source}: structure nested too deep or too large (recursive YAML aliases?)") from None


_KEYED = re.compile(r"^[A-Za-z_][\w.\[\]<>-]*: .*\(got .*\)$", re.S)


def describe_validation_error(exc: ValidationError) -> str:
    """The first validation error as 'key.path: message (got value)'."""
    errors = exc.errors(include_url=False)
    first = errors[0]
    key = _key_path(first["loc"])
    message = first["msg"].removeprefix("Value error, ")
    more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
    if first["type"] == "missing":
        return f"{key}: required key is missing{more}"
    if first["type"] == "extra_forbidden":
        return f"{key}: unknown key{more}"
    if key == "<top level>" and _KEYED.match(message):
        return f"{_flat(message)}{more}"  # a check across sections names its own key and value
    return f"{key}: {_flat(message)} (got {_shown(first.get('input'))}){more}"


def _key_path(loc: tuple) -> str:
    parts: list[str] = []
    for item in loc:
        if parts and str(item) == parts[-1]:
            continue  # a discriminated union's tag repeats the key it is read from
        if isinstance(item, int) and parts:
            parts[-1] += f"[{item}]"
        else:
            parts.append(str(item))
    return ".".join(parts) or "<top level>"


def _shown(value: object) -> str:
    text = _flat(repr(value))
    return text if len(text) <= _MAX_SHOWN else text[: _MAX_SHOWN - 3] + "..."


def _flat(text: str) -> str:
    return one_line(text, limit=None)


def validate_mapping(data, source: str = "<mapping>") -> Problem:
    """Validate a problem given as a mapping (the keys of a problem file)."""
    try:
        return Problem.model_validate(dict(data))
    except ValidationError as exc:
        raise ProblemError(f"{source}: {describe_validation_error(exc)}") from None
