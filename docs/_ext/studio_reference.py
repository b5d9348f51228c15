"""Reference pages generated from the code: the problem file, results.json, the CLI and the API.

The problem file's page is rendered from the pydantic schema (its JSON Schema: each field's
type, default, constraints and description), results.json's from the result records (each
field's key, type and attribute docstring), the CLI's from the argument parser, the API's
from ``studio.__all__`` (autosummary then renders each name's numpydoc docstring). Sphinx calls
:func:`write_all` when a build starts; ``tests/docs`` checks the pages against the code.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import json
import textwrap
import types
import typing
from functools import cache
from pathlib import Path

GENERATED = Path(__file__).resolve().parents[1] / "reference"


# ------------------------------------------------------------------------------ the problem file


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _ref_name(ref: str) -> str:
    return ref.rsplit("/", 1)[-1]


def _type_of(schema: dict) -> str:
    """A field's JSON Schema as a short type, with links to the sections of nested mappings."""
    if "$ref" in schema:
        name = _ref_name(schema["$ref"])
        return f"[{name}](#{name.lower()})"
    if "const" in schema:
        return f"`{schema['const']}`"
    if "enum" in schema:
        return " \\| ".join(f"`{v}`" for v in schema["enum"])
    for union in ("anyOf", "oneOf"):
        if union in schema:
            return " or ".join(_type_of(s) for s in schema[union])
    kind = schema.get("type")
    if kind == "array":
        items = schema.get("items")
        if isinstance(items, dict) and items:
            return f"list of {_type_of(items)}"
        prefix = schema.get("prefixItems")
        if prefix:
            return "[" + ", ".join(_type_of(s) for s in prefix) + "]"
        return "list"
    if kind == "object":
        values = schema.get("additionalProperties")
        if isinstance(values, dict):
            return f"mapping name → {_type_of(values)}"
        return "mapping"
    if kind == "null":
        return "null"
    return {"number": "number", "integer": "int", "string": "str", "boolean": "bool"}.get(kind, "any")


_BOUNDS = (
    ("exclusiveMinimum", "> {}"),
    ("minimum", "≥ {}"),
    ("exclusiveMaximum", "< {}"),
    ("maximum", "≤ {}"),
    ("minLength", "length ≥ {}"),
    ("maxLength", "length ≤ {}"),
    ("minItems", "≥ {} items"),
    ("maxItems", "≤ {} items"),
    ("minProperties", "≥ {} entries"),
    ("maxProperties", "≤ {} entries"),
)


def _constraints(schema: dict) -> str:
    """The numeric and size bounds of a field, its union members' and its items' included."""
    found: list[str] = []

    def visit(s: dict, where: str) -> None:
        for key, fmt in _BOUNDS:
            if key in s:
                text = (where + fmt.format(s[key])).strip()
                if text not in found:
                    found.append(text)
        for union in ("anyOf", "oneOf"):
            for member in s.get(union, ()):
                visit(member, where)
        if isinstance(s.get("items"), dict):
            visit(s["items"], "each ")

    visit(schema, "")
    return ", ".join(found)


def _default(field: dict, required: bool) -> str:
    if required:
        return "required"
    if "default" not in field:
        return ""
    value = field["default"]
    if value is None:
        return "null"
    text = json.dumps(value)
    return f"`{text}`" if len(text) <= 40 else "see below"


def problem_schema() -> dict:
    """The problem file's JSON Schema, every nested mapping under ``$defs``."""
    from studio.problem.schema import Problem

    return Problem.model_json_schema(by_alias=True)


def _section_paths(schema: dict) -> dict[str, list[str]]:
    """Where each nested mapping sits in a problem file: its key paths, breadth first."""
    paths: dict[str, list[str]] = {}
    queue = [("Problem", schema, "")]
    while queue:
        name, node, path = queue.pop(0)
        for key, field in node.get("properties", {}).items():
            here = f"{path}.{key}" if path else key
            for ref, suffix in _refs(field):
                target = _ref_name(ref)
                where = here + suffix
                if target not in paths:
                    paths[target] = [where]
                    queue.append((target, schema["$defs"][target], where))
                elif where not in paths[target] and len(paths[target]) < 4:
                    paths[target].append(where)
    return paths


def _refs(field: dict, suffix: str = "") -> list[tuple[str, str]]:
    out = []
    if "$ref" in field:
        out.append((field["$ref"], suffix))
    for union in ("anyOf", "oneOf"):
        for member in field.get(union, ()):
            out += _refs(member, suffix)
    if isinstance(field.get("items"), dict):
        out += _refs(field["items"], suffix + "[]")
    if isinstance(field.get("additionalProperties"), dict):
        out += _refs(field["additionalProperties"], suffix + ".<name>")
    return out


def _field_table(node: dict) -> list[str]:
    required = set(node.get("required", ()))
    rows = [
        "| key | type | default | constraints | description |",
        "| --- | --- | --- | --- | --- |",
    ]
    for key, field in node.get("properties", {}).items():
        rows.append(
            f"| `{key}` | {_cell(_type_of(field))} | {_cell(_default(field, key in required))} "
            f"| {_cell(_constraints(field))} | {_cell(field.get('description', ''))} |"
        )
    return rows


def problem_file_markdown() -> str:
    """The problem-file reference: one section per mapping, one row per key."""
    schema = problem_schema()
    paths = _section_paths(schema)
    out = [
        "# Problem file reference",
        "",
        "Generated from studio's schema. A problem file is YAML, read with the safe loader; unknown",
        "keys are errors, numbers are never parsed from quoted strings, NaN and infinity are refused.",
        "Every error is one line, `FILE: key.path: what is wrong (got VALUE)`, with exit status 2.",
        "The schema itself, for an editor's YAML language server:",
        "{download}`problem-file.schema.json <problem-file.schema.json>`.",
        "",
        "## Problem",
        "",
        _cell(schema.get("description", "")),
        "",
        *_field_table(schema),
        "",
    ]
    for name in paths:
        node = schema["$defs"][name]
        where = ", ".join(f"`{p}`" for p in paths[name])
        out += [f"## {name}", "", f"At {where}.", ""]
        if node.get("description"):
            out += [textwrap.dedent(node["description"]).strip(), ""]
        out += [*_field_table(node), ""]
    return "\n".join(out)


# ------------------------------------------------------------------------------ results.json


@cache
def _attribute_docs(cls: type) -> dict[str, str]:
    """A dataclass's field descriptions: the docstring under a field, else its trailing comment."""
    try:
        source = textwrap.dedent(inspect.getsource(cls))
    except (OSError, TypeError):
        return {}
    lines = source.splitlines()
    body = ast.parse(source).body[0]
    docs: dict[str, str] = {}
    statements = getattr(body, "body", [])
    for i, st in enumerate(statements):
        if not (isinstance(st, ast.AnnAssign) and isinstance(st.target, ast.Name)):
            continue
        nxt = statements[i + 1] if i + 1 < len(statements) else None
        if isinstance(nxt, ast.Expr) and isinstance(nxt.value, ast.Constant) and isinstance(nxt.value.value, str):
            docs[st.target.id] = inspect.cleandoc(nxt.value.value)
        elif "  # " in lines[st.end_lineno - 1]:
            docs[st.target.id] = lines[st.end_lineno - 1].split("  # ", 1)[1].strip()
    return docs


def _record_type(hint, records: list[type]) -> str:
    """A field's annotation as results.json stores it; record classes are queued for their own section."""
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin is typing.Annotated:
        tag = args[1]
        return {"real": "list of numbers", "complex": "list of [re, im]", "json": "JSON"}.get(tag, "any")
    if dataclasses.is_dataclass(hint):
        if hint not in records:
            records.append(hint)
        return f"[{hint.__name__}](#{hint.__name__.lower()})"
    if origin in (typing.Union, types.UnionType):
        members = [a for a in args if a is not type(None)]
        text = " or ".join(_record_type(a, records) for a in members)
        return text + (" or null" if len(members) < len(args) else "")
    if origin is dict:
        return f"mapping name → {_record_type(args[1], records)}"
    if origin in (tuple, list):
        return f"list of {_record_type(args[0], records)}"
    if origin is typing.Literal:
        return " \\| ".join(f"`{a}`" for a in args)
    return {float: "number", int: "int", bool: "bool", str: "str"}.get(hint, getattr(hint, "__name__", str(hint)))


def result_records() -> list[type]:
    """Every record reachable from results.json's root, in the order the page lists them."""
    from studio.results.record import ResultsRecord

    records: list[type] = [ResultsRecord]
    i = 0
    while i < len(records):
        hints = typing.get_type_hints(records[i], include_extras=True)
        for f in _stored_fields(records[i]):
            _record_type(hints[f.name], records)
        i += 1
    return records


def _stored_fields(cls: type) -> list:
    return [f for f in dataclasses.fields(cls) if not f.metadata.get("context") and not f.name.startswith("_")]


def stored_key(f) -> str:
    """The key a record field is written under in results.json."""
    return f.metadata.get("key", f.name)


def results_markdown() -> str:
    """The results.json reference: one section per record, one row per key."""
    records = result_records()
    out = [
        "# results.json reference",
        "",
        "Generated from studio's result records. The same records serve the Python API",
        "(`studio.solve` returns them), the report and results.json. Complex numbers are stored as",
        "`[re, im]`, non-finite values as `null`; continuous polynomials in descending powers of s,",
        "discrete ones in descending powers of z (the same lists as ascending powers of q⁻¹). An",
        "*optional* key is written only when it has a value. Keys are extended, never renamed.",
        "",
    ]
    for cls in records:
        out += [f"## {cls.__name__}", ""]
        if cls is records[0]:
            out += ["results.json (the root).", ""]
        doc = inspect.getdoc(cls) or ""
        summary = doc.split("\n\n", 1)[0]
        if summary:
            out += [" ".join(summary.split()), ""]
        hints = typing.get_type_hints(cls, include_extras=True)
        docs = _attribute_docs(cls)
        out += ["| key | type | optional | description |", "| --- | --- | --- | --- |"]
        for f in _stored_fields(cls):
            optional = "yes" if f.metadata.get("optional") else ""
            out.append(
                f"| `{stored_key(f)}` | {_cell(_record_type(hints[f.name], []))} | {optional} "
                f"| {_cell(docs.get(f.name, ''))} |"
            )
        out.append("")
    return "\n".join(out)


# ------------------------------------------------------------------------------ the CLI


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, tuple[argparse.ArgumentParser, str]]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help for a in action._choices_actions}
            return {name: (sub, helps.get(name, "")) for name, sub in action.choices.items()}
    return {}


def _argument_rows(parser: argparse.ArgumentParser) -> list[str]:
    rows = ["| argument | default | description |", "| --- | --- | --- |"]
    for action in parser._actions:
        if action.help == argparse.SUPPRESS or isinstance(action, argparse._SubParsersAction):
            continue
        name = ", ".join(f"`{o}`" for o in action.option_strings) or f"`{action.dest}`"
        if action.metavar and action.option_strings:
            name += f" `{action.metavar}`"
        elif action.nargs not in (0, None) and action.option_strings:
            name += f" `{action.dest.upper()}`"
        default = action.default
        shown = "" if default in (None, False, argparse.SUPPRESS) or action.nargs == 0 else f"`{default}`"
        rows.append(f"| {name} | {shown} | {_cell(action.help or '')} |")
    return rows


def cli_parser() -> argparse.ArgumentParser:
    from studio.cli import _parser

    return _parser()


def cli_markdown() -> str:
    """The command-line reference: every command, argument and option of ``studio``."""
    parser = cli_parser()
    out = [
        "# Command-line reference",
        "",
        "Generated from studio's argument parser. Exit status: 0 success, 1 a numerical failure or an internal error,",
        "2 bad input or a goal that cannot be met (one line naming the file, the key and the value),",
        "130 interrupted.",
        "",
        f"`{parser.prog}`: {parser.description}",
        "",
        *_argument_rows(parser),
        "",
    ]
    for name, (sub, help_text) in _subcommands(parser).items():
        usage = " ".join(sub.format_usage().split())
        out += [f"## studio {name}", "", _cell(help_text[:1].upper() + help_text[1:]) + ".", ""]
        out += ["```text", usage.removeprefix("usage: "), "```", "", *_argument_rows(sub), ""]
    return "\n".join(out)


# ------------------------------------------------------------------------------ the API


def api_names() -> dict[str, list[str]]:
    """The public names of ``studio``, by kind: functions, result records, errors."""
    import studio

    kinds: dict[str, list[str]] = {"Functions": [], "Records": [], "Errors": []}
    for name in studio.__all__:
        if name.startswith("_"):
            continue
        obj = getattr(studio, name)
        if isinstance(obj, type) and issubclass(obj, Exception):
            kinds["Errors"].append(name)
        elif isinstance(obj, type):
            kinds["Records"].append(name)
        else:
            kinds["Functions"].append(name)
    return kinds


def api_markdown() -> str:
    """The API page: every name of ``studio.__all__``, each with its own page from its docstring."""
    out = [
        "# Python API",
        "",
        "Every public name of the `studio` package. Names are a public contract: extended, never",
        "renamed. Arguments follow the problem file's keys and defaults",
        "([problem file reference](problem-file.md)).",
        "",
    ]
    for kind, names in api_names().items():
        out += [f"## {kind}", "", "```{eval-rst}", ".. currentmodule:: studio", "", ".. autosummary::"]
        out += ["   :toctree: api", "   :nosignatures:", "", *[f"   {n}" for n in names], "```", ""]
    return "\n".join(out)


# ------------------------------------------------------------------------------ Sphinx


def write_all(folder: Path = GENERATED) -> list[Path]:
    """Write the four reference pages (and the problem file's JSON Schema) into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    pages = {
        "problem-file.md": problem_file_markdown(),
        "results.md": results_markdown(),
        "cli.md": cli_markdown(),
        "api.md": api_markdown(),
        "problem-file.schema.json": json.dumps(problem_schema(), indent=1) + "\n",
    }
    written = []
    for name, text in pages.items():
        path = folder / name
        if not path.exists() or path.read_text() != text:  # unchanged pages keep Sphinx's cache
            path.write_text(text)
        written.append(path)
    return written


def setup(app):
    app.connect("config-inited", lambda app, config: write_all())  # before autosummary reads api.md
    return {"parallel_read_safe": True}
