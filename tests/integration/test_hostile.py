"""Hostile input: every case exits 0, 1 or 2 with one line and no traceback."""

import os
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from studio import cli
from tests.conftest import MINIMAL, write_problem


def _run(argv, capsys):
    code = cli.main(argv)
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err


@pytest.mark.parametrize(
    "text, pattern",
    [
        (MINIMAL.replace("name: tiny", "name: tiny\nname: again"), r"duplicate key 'name'"),
        (MINIMAL + "reduction: {order: 1, ga: {seed: -1}}\n", r"reduction\.ga\.seed"),
        (MINIMAL + "reduction: {order: 1, ga: {population: 10000000}}\n", r"reduction\.ga\.population"),
        (MINIMAL.replace("num: [1.0]", "num: [1.0e308]"), r"plant\.transfer_function\.num\[0\]"),
        (
            MINIMAL + "control: {sampling_time: 0.1}\nsimulation: {duration: 1.0e9}\n",
            r"simulation\.duration: .* above the 200000 limit",
        ),
        (MINIMAL.replace("name: tiny", "name: " + "é" * 200), r"name: name is 400 bytes"),
        (MINIMAL + "report: {formats: [exe]}\n", r"report\.formats\[0\]"),
        (
            MINIMAL + "reduction: {order: 1, published: {p: {num: [1.0], den: [1.0, 1.0], label: [1, 2]}}}\n",
            r"reduction\.published\.p\.label",
        ),
        (
            MINIMAL
            + "reduction: {order: 1, published: {p: {num: [1.0], den: [1.0, 1.0], label: "
            + "x" * 201
            + "}}}\n",
            r"reduction\.published\.p\.label",
        ),
        ("a: &a [1, 2]\n" + "".join(f"b{i}: &b{i} [*a, *a]\n" for i in range(60)), r"more than 50 aliases"),
        (MINIMAL.replace("    den: [1.0, 3.0, 2.0]\n", "    den: [1.0, 3.0, 2.0]\n  delay: -0.1\n"), r"plant\.delay"),
        (
            MINIMAL.replace("    den: [1.0, 3.0, 2.0]\n", "    den: [1.0, 3.0, 2.0]\n  delay: 20.0\n")
            + "control: {sampling_time: 0.1}\n",
            r"plant\.delay: 200 sampling periods",
        ),
        (
            "name: z\nplant:\n  zpk: {zeros: [-1, -2], poles: [-3], gain: 1.0}\n",
            r"plant\.zpk: .*improper: 2 zeros > 1 poles",
        ),
        (
            "name: z\nplant:\n  zpk: {poles: [[-1, 0]], gain: 1.0}\n",
            r"plant\.zpk: .*poles\[0\] = \[-1\.0, 0\.0\] has a zero imaginary part",
        ),
        ("name: z\nplant:\n  zpk: {poles: [-1], gain: 0.0}\n", r"plant\.zpk: .*gain must be non-zero"),
        (
            "name: z\nplant:\n  zpk: {poles: [-1], gain: 1.0}\n  transfer_function: {num: [1.0], den: [1.0, 1.0]}\n",
            r"give exactly one of transfer_function, zpk, state_space, physical or discrete",
        ),
    ],
)
def test_bad_problem_files(tmp_path, capsys, text, pattern):
    code, err = _run(["check", str(write_problem(tmp_path, text))], capsys)
    assert code == 2 and re.search(pattern, " ".join(err.split())), err
    assert len(err.strip().splitlines()) == 1


def test_special_files_are_refused(tmp_path, capsys):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    for path, pattern in ((fifo, "not a regular file"), ("/dev/zero", "not a regular file"), (tmp_path, "is a folder")):
        code, err = _run(["check", str(path)], capsys)
        assert code == 2 and pattern in err


def test_oversized_file_is_refused(tmp_path, capsys):
    big = tmp_path / "big.yaml"
    big.write_text(MINIMAL + "#" * (5 * 1024 * 1024))
    code, err = _run(["check", str(big)], capsys)
    assert code == 2 and "limit" in err


@pytest.mark.parametrize("kind", ["file", "under_file", "proc", "empty", "foreign", "long"])
def test_bad_output_folders_fail_before_the_solve(tmp_path, capsys, kind, monkeypatch):
    problem = write_problem(tmp_path, MINIMAL + "report: {formats: []}\n")
    (tmp_path / "afile").write_text("x")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep me")
    out = {
        "file": tmp_path / "afile",
        "under_file": tmp_path / "afile" / "out",
        "proc": "/proc/studio-out",
        "empty": "",
        "foreign": tmp_path / "mine",
        "long": tmp_path / ("x" * 300),
    }[kind]
    called = []
    monkeypatch.setattr(__import__("studio.workflows.solve").workflows.solve, "solve", lambda *a, **k: called.append(1))
    code, err = _run(["solve", str(problem), "--out", str(out)], capsys)
    assert code == 2 and "--out" in err and not called
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep me"


def test_report_on_incomplete_results_names_the_key(tmp_path, capsys):
    assert (
        cli.main(
            ["solve", str(write_problem(tmp_path, MINIMAL + "report: {formats: []}\n")), "--out", str(tmp_path / "o")]
        )
        == 0
    )
    import json

    data = json.loads((tmp_path / "o" / "results.json").read_text())
    del data["hom"]["modes"]
    (tmp_path / "o" / "results.json").write_text(json.dumps(data))
    code, err = _run(["report", str(tmp_path / "o")], capsys)
    assert code == 2 and "hom.modes: required key is missing" in err


def test_internal_error_is_one_line_and_debug_shows_it(tmp_path, capsys, monkeypatch):
    def boom(*a, **k):
        raise KeyError("surprise")

    monkeypatch.setattr(__import__("studio.workflows.check").workflows.check, "prepare_plant", boom)
    problem = str(write_problem(tmp_path, MINIMAL))
    code, err = _run(["check", problem], capsys)
    assert code == 1 and "internal error: KeyError" in err and "--debug" in err
    code = cli.main(["--debug", "check", problem])
    assert code == 1 and "Traceback" in capsys.readouterr().err


def test_an_interrupted_solve_leaves_the_previous_set_whole(tmp_path, capsys, monkeypatch):
    problem = write_problem(tmp_path, MINIMAL + "report: {formats: []}\n")
    out = tmp_path / "out"
    assert cli.main(["solve", str(problem), "--out", str(out)]) == 0
    before = (out / "results.json").read_text()

    def killed(*a, **k):
        raise MemoryError

    monkeypatch.setattr(__import__("studio.workflows.write").workflows.write, "dump_results", killed)
    code, err = _run(["solve", str(problem), "--out", str(out)], capsys)
    assert code == 1 and "out of memory" in err
    assert (out / "results.json").read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "p.yaml"]  # no staging folder left


_values = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**12), 10**12),
    st.floats(allow_nan=True),
    st.text(max_size=20),
    st.lists(st.floats(-1e3, 1e3), max_size=6),
)
_keys = st.sampled_from(
    [
        "name",
        "plant",
        "reduction",
        "control",
        "simulation",
        "report",
        "paper",
        "order",
        "ga",
        "population",
        "transfer_function",
        "num",
        "den",
        "zpk",
        "poles",
        "gain",
        "sampling_time",
        "designs",
        "criterion",
        "horizon",
        "x",
    ]
)
_tree = st.recursive(_values, lambda inner: st.dictionaries(_keys, inner, max_size=4), max_leaves=12)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(tree=st.dictionaries(_keys, _tree, max_size=5))
def test_fuzz_problem_structures(tmp_path, capsys, tree):
    import yaml

    path = tmp_path / "fuzz.yaml"
    path.write_text(
        yaml.safe_dump({"name": "f", "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}}, **tree})
    )
    code, err = _run(["check", str(path)], capsys)
    # 0, bad input (2) or a numerical failure (1) with its message; never an internal error
    assert code in (0, 1, 2) and "internal error" not in err and "Traceback" not in err


@pytest.mark.fuzz_long
@settings(max_examples=10_000, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(tree=st.dictionaries(_keys, _tree, max_size=5))
def test_fuzz_problem_structures_long(tmp_path, capsys, tree):
    test_fuzz_problem_structures.hypothesis.inner_test(tmp_path, capsys, tree)


def test_dev_null_as_output_is_refused(tmp_path, capsys):
    code, err = _run(["solve", str(write_problem(tmp_path, MINIMAL)), "--out", "/dev/null"], capsys)
    assert code == 2 and "is not a folder" in err


def test_report_refuses_an_unknown_format_in_results(tmp_path, capsys):
    out = tmp_path / "o"
    assert (
        cli.main(["solve", str(write_problem(tmp_path, MINIMAL + "report: {formats: []}\n")), "--out", str(out)]) == 0
    )
    import json

    data = json.loads((out / "results.json").read_text())
    data["problem"]["report"] = {"formats": ["exe"]}
    (out / "results.json").write_text(json.dumps(data))
    code, err = _run(["report", str(out)], capsys)
    assert code == 2 and "problem.report.formats[0]" in err
    assert not (out / "report.exe").exists()


_args = st.lists(
    st.one_of(
        st.sampled_from(
            [
                "solve",
                "report",
                "check",
                "--out",
                "--debug",
                "--help",
                "-x",
                "",
                ".",
                "/dev/zero",
                "/proc",
                "/nonexistent/p.yaml",
                "é" * 300,
                "--version",
            ]
        ),
        st.text(max_size=12),
    ),
    max_size=5,
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(argv=_args)
def test_fuzz_command_line_arguments(capsys, argv, tmp_path_factory):
    import os

    cwd = os.getcwd()
    os.chdir(tmp_path_factory.mktemp("argv"))  # nothing written where the tests run
    try:
        code = cli.main(argv)
    except SystemExit as exc:  # argparse: usage and one error line, exit 2 (0 for --help/--version)
        code = exc.code
    finally:
        os.chdir(cwd)
    err = capsys.readouterr().err
    assert code in (0, 1, 2) and "Traceback" not in err and "internal error" not in err


@pytest.mark.parametrize("command", ["solve", "check"])
def test_a_file_name_holding_a_nul_byte_is_refused_in_one_line(capsys, command):
    """The fuzzer's find: os.stat raises ValueError, not OSError, for a NUL in a path."""
    assert cli.main([command, "p\x00.yaml"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err
    assert "not a file name (it holds a NUL byte)" in err and len(err.strip().splitlines()) == 1


def test_ga_memory_budget_is_checked_before_work(tmp_path, capsys):
    text = """name: big
plant:
  zpk: {poles: [%s], gain: 1.0}
reduction: {order: 60, criterion: hinf, ga: {population: 10000}}
""".replace("%s", ", ".join(str(-1.0 - k) for k in range(80)))
    code, err = _run(["check", str(write_problem(tmp_path, text))], capsys)
    assert code == 2 and "reduction.ga.population" in err and "GiB" in err
    # the compiled L1 kernel streams its samples: the same population is within budget
    code, err = _run(["check", str(write_problem(tmp_path, text.replace("criterion: hinf", "criterion: l1")))], capsys)
    assert code == 0, err
