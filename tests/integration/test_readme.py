"""The README's two commands, and its command that builds the docs, are the ones CI runs."""

import re

from tests.conftest import ROOT


def _readme_commands():
    blocks = re.findall(r"```bash\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
    return [line.strip() for block in blocks for line in block.strip().splitlines()]


def test_readme_has_exactly_two_commands():
    commands = _readme_commands()
    assert len(commands) == 2
    assert commands[0].startswith("pip install . && studio solve ")
    assert commands[1].startswith('pip install ".[test]" && pytest')


def test_ci_runs_the_readme_commands():
    ci_lines = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()]
    for command in _readme_commands():
        assert command in ci_lines


def test_ci_builds_the_docs_as_the_readme_says():
    blocks = re.findall(r"```console\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
    docs = [line.strip() for block in blocks for line in block.splitlines() if "sphinx-build" in line]
    assert len(docs) == 1 and "-W" in docs[0]
    ci_lines = [line.strip() for line in (ROOT / ".ci" / "run").read_text().splitlines()]
    assert docs[0] in ci_lines


def test_the_readme_is_a_front_door():
    lines = (ROOT / "README.md").read_text().splitlines()
    assert len(lines) <= 150, f"README.md has {len(lines)} lines: the rest belongs in docs/"


def test_the_from_python_example_runs(monkeypatch):
    import studio

    block = re.search(r"## From Python.*?```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S).group(1)
    monkeypatch.chdir(ROOT)
    namespace: dict = {}
    exec(compile(block, "README.md", "exec"), namespace)  # noqa: S102 - the README's own example
    assert namespace["info"].stable
    assert namespace["red"].error <= namespace["red"].ga.error
    assert isinstance(namespace["res"], studio.Results)
