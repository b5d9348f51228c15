"""Shared infrastructure: atomic writers, staged output folders, one-line messages, exit codes."""

from __future__ import annotations

import os

import numpy as np
import pytest

from studio.errors import NumericalError, ProblemError
from studio.infra.atomic import write_atomic, write_npz, write_parquet
from studio.infra.exits import classify
from studio.infra.messages import described, one_line
from studio.infra.output import staged_output


def test_every_writer_leaves_the_whole_file_and_no_temporary(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq

    write_atomic(tmp_path / "a.txt", "é\n")
    write_atomic(tmp_path / "b.bin", b"\x00\x01")
    write_npz(tmp_path / "c.npz", x=np.arange(3.0))
    write_parquet(tmp_path / "d.parquet", pa.table({"v": [1.5, None]}))
    assert (tmp_path / "a.txt").read_text(encoding="utf-8") == "é\n" and (
        tmp_path / "b.bin"
    ).read_bytes() == b"\x00\x01"
    with np.load(tmp_path / "c.npz") as data:
        np.testing.assert_array_equal(data["x"], [0.0, 1.0, 2.0])
    assert pq.read_table(tmp_path / "d.parquet").column("v").to_pylist() == [1.5, None]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.bin", "c.npz", "d.parquet"]
    umask = os.umask(0)
    os.umask(umask)
    assert (tmp_path / "a.txt").stat().st_mode & 0o777 == 0o666 & ~umask


def test_a_failed_write_keeps_the_old_file(tmp_path, monkeypatch):
    write_atomic(tmp_path / "a.txt", "old")

    def broken(table, where):
        where.write_bytes(b"PAR1 half")
        raise OSError("disk full")

    import pyarrow.parquet as pq

    monkeypatch.setattr(pq, "write_table", broken)
    with pytest.raises(OSError):
        write_parquet(tmp_path / "a.txt", None)
    assert (tmp_path / "a.txt").read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_staged_output_commits_whole_or_not_at_all(tmp_path):
    target = tmp_path / "out"
    with staged_output(target) as folder:
        (folder.staging / "results.json").write_text("1")
    assert (target / "results.json").read_text() == "1"
    with pytest.raises(RuntimeError), staged_output(target) as folder:
        (folder.staging / "results.json").write_text("2")
        raise RuntimeError("stop")
    assert (target / "results.json").read_text() == "1"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # the staging folder is gone
    (tmp_path / "afile").write_text("x")
    with pytest.raises(ProblemError, match="^out .*not a folder") as info:
        staged_output(tmp_path / "afile").__enter__()
    assert info.value.key == "out"


def test_messages_and_exit_codes():
    assert (
        one_line("a\n\tb   c") == "a b c"
        and one_line("x" * 500) == "x" * 400
        and one_line("x" * 500, None) == "x" * 500
    )
    assert described(KeyError("k")) == "KeyError: 'k'" and described(ValueError()) == "ValueError"
    assert classify(ProblemError("p")) == (2, "bad input")
    assert classify(NumericalError("n")) == (1, "numerical failure")
    assert classify(np.linalg.LinAlgError("singular")) == (1, "numerical failure")
    assert classify(KeyboardInterrupt()) == (130, "interrupted")
    assert classify(MemoryError()) == (1, "internal error")
