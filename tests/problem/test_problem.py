"""The problem-file loader: valid files load, every bad input is one clear ProblemError."""

import math

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from studio.errors import ProblemError
from studio.problem import load_problem, parse_problem
from studio.problem.schema import Problem
from tests.conftest import MINIMAL, PROBLEMS


@pytest.mark.parametrize("path", sorted(PROBLEMS.glob("*.yaml")), ids=lambda p: p.name)
def test_shipped_problems_load(path):
    problem = load_problem(path)
    assert isinstance(problem, Problem)
    assert problem.name == path.stem


def test_minimal_problem_skips_optional_stages():
    problem = parse_problem(MINIMAL)
    assert problem.reduction is None and problem.control is None and problem.simulation is None


def test_exponent_floats_are_numbers():
    # PyYAML alone (YAML 1.1) would read these as strings.
    problem = parse_problem(MINIMAL.replace("[1.0, 3.0, 2.0]", "[1e0, 3.0E+0, 2e-0]"))
    assert problem.plant.transfer_function.den == [1.0, 3.0, 2.0]


def _with(replacement_old, replacement_new):
    return MINIMAL.replace(replacement_old, replacement_new)


BAD = {
    "unknown key": (MINIMAL + "colour: blue\n", r"p\.yaml: colour: unknown key"),
    "unknown nested key": (
        _with("num: [1.0]", "num: [1.0]\n    gain: 2"),
        r"plant\.transfer_function\.gain: unknown key",
    ),
    "wrong type": (_with("num: [1.0]", "num: 1.0"), r"plant\.transfer_function\.num: .*list.*\(got 1\.0\)"),
    "string coefficient": (_with("num: [1.0]", "num: ['1.0']"), r"num\[0\]: .*number.*\(got '1\.0'\)"),
    "non-numeric": (_with("num: [1.0]", "num: [abc]"), r"num\[0\]: .*\(got 'abc'\)"),
    "nan": (_with("num: [1.0]", "num: [.nan]"), r"num\[0\]: .*finite.*\(got nan\)"),
    "inf": (_with("den: [1.0, 3.0, 2.0]", "den: [1.0, .inf, 2.0]"), r"den\[1\]: .*finite.*\(got inf\)"),
    "empty num": (_with("num: [1.0]", "num: []"), r"num: .*at least 1.*\(got \[\]\)"),
    "empty den": (_with("den: [1.0, 3.0, 2.0]", "den: []"), r"den: .*at least 1"),
    "zero leading den": (_with("den: [1.0, 3.0, 2.0]", "den: [0.0, 3.0, 2.0]"), r"den\[0\] must be non-zero"),
    "improper": (
        _with("num: [1.0]", "num: [1.0, 0.0, 0.0, 1.0]"),
        r"improper.*numerator degree 3 > denominator degree 2",
    ),
    "zero numerator": (_with("num: [1.0]", "num: [0.0]"), r"identically zero"),
    "missing plant": ("name: x\n", r"plant: required key is missing"),
    "two plants": (
        _with("plant:\n", "plant:\n  physical: {model: antiroll_bar_actuator}\n"),
        r"plant: give exactly one of transfer_function, zpk, state_space, physical or discrete",
    ),
    "unknown physical model": (
        "name: x\nplant:\n  physical: {model: bicycle}\n",
        r"plant\.physical\.model: .*antiroll_bar_actuator.*\(got 'bicycle'\)",
    ),
    "negative physical parameter": (
        "name: x\nplant:\n  physical: {model: antiroll_bar_actuator, parameters: {A_p: -1}}\n",
        r"plant\.physical\.parameters\.A_p: .*greater than 0.*\(got -1\)",
    ),
    "zero sampling time": (
        MINIMAL + "control: {sampling_time: 0}\n",
        r"control\.sampling_time: .*greater than 0.*\(got 0\)",
    ),
    "negative sampling time": (
        MINIMAL + "control: {sampling_time: -0.1}\n",
        r"control\.sampling_time: .*\(got -0\.1\)",
    ),
    "negative horizon": (MINIMAL + "reduction: {order: 1, horizon: -5}\n", r"reduction\.horizon: .*\(got -5\)"),
    "unknown criterion": (MINIMAL + "reduction: {order: 1, criterion: l7}\n", r"reduction\.criterion: .*\(got 'l7'\)"),
    "elite too large": (
        MINIMAL + "reduction: {order: 1, ga: {population: 10, elite: 10}}\n",
        r"reduction\.ga: elite \(10\)",
    ),
    "path in name": (MINIMAL.replace("name: tiny", "name: ../evil"), r"name: .*folder name.*\(got '\.\./evil'\)"),
    "not a mapping": ("- 1\n- 2\n", r"top level must be a mapping"),
    "not yaml": ("name: [unclosed\n", r"not valid YAML at line"),
    "empty file": ("", r"top level must be a mapping.*None"),
}


@pytest.mark.parametrize("case", sorted(BAD), ids=str)
def test_bad_input_is_one_clear_line(case):
    text, pattern = BAD[case]
    with pytest.raises(ProblemError, match=pattern) as info:
        parse_problem(text, source="p.yaml")
    message = str(info.value)
    assert "\n" not in message and message.startswith("p.yaml: ")


def test_missing_file(tmp_path):
    with pytest.raises(ProblemError, match=r"nofile\.yaml: no such file"):
        load_problem(tmp_path / "nofile.yaml")


def test_binary_file(tmp_path):
    path = tmp_path / "bin.yaml"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(ProblemError, match=r"bin\.yaml: cannot read"):
        load_problem(path)


def test_recursive_alias_is_refused():
    with pytest.raises(ProblemError):
        parse_problem("name: &a [*a]\nplant: 1\n")


def test_unsafe_tags_are_refused():
    with pytest.raises(ProblemError, match="not valid YAML"):
        parse_problem("name: !!python/object/apply:os.system ['true']\n")


_scalars = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=True), st.text(max_size=8))
_values = st.recursive(
    _scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=6), inner, max_size=4),
    max_leaves=12,
)
_keys = st.sampled_from(["name", "plant", "reduction", "control", "simulation", "report", "paper", "x"])


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(_keys, _values, max_size=6))
def test_random_mappings_never_crash(data):
    text = yaml.safe_dump(data)
    try:
        parse_problem(text)
    except ProblemError as exc:
        assert "\n" not in str(exc)


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=st.characters(codec="utf-8"), max_size=80))
def test_random_text_never_crashes(text):
    try:
        parse_problem(text)
    except ProblemError as exc:
        assert "\n" not in str(exc)


def test_defaults_are_table_1():
    ga = parse_problem(MINIMAL + "reduction: {order: 1}\n").reduction.ga
    # paper Table 1
    assert (ga.population, ga.generations, ga.elite, ga.stall_generations) == (150, 1500, 10, 1500)
    assert math.isclose(ga.crossover_fraction, 0.8) and ga.selection == "roulette"
