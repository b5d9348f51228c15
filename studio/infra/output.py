"""Output folders that change as a whole.

A run writes every file into a staging folder beside the output folder, then swaps the two
in one ``renameat2(RENAME_EXCHANGE)`` system call (Linux), so that a reader, or a kill -9 at
any moment, finds either the previous complete set or the new complete set. Where the
exchange is not available, two renames leave a window of microseconds without a folder, never
a mix of two runs.

The folder is checked before the solve starts: an output path that is a file, lies under a
file, cannot be created, or holds files studio did not write is bad input (exit 2).
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import shutil
import tempfile
from pathlib import Path

from studio.errors import ProblemError

STUDIO_FILES = {"results.json", "report.html", "report.pdf", "curves.parquet", "sweep"}
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


class OutputFolder:
    """Stage files for ``target``; :meth:`commit` swaps them in, :meth:`abort` discards them.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> out = OutputFolder(root / "demo")
    >>> _ = (out.staging / "results.json").write_text("{}")
    >>> out.commit()
    >>> sorted(p.name for p in (root / "demo").iterdir())
    ['results.json']
    """

    def __init__(self, target: str | Path, keep: tuple[str, ...] = ()):
        self.target = Path(target)
        self._check_target()
        parent = self.target.parent
        self._prefix = f".{self.target.name[:40]}.{os.getpid()}."
        try:
            parent.mkdir(parents=True, exist_ok=True)
            _remove_stale(parent, self.target.name[:40])
            self.staging = Path(tempfile.mkdtemp(prefix=self._prefix, suffix=".staging", dir=parent))
        except OSError as exc:
            raise ProblemError(
                f"out {_shown(self.target)}: cannot create the output folder: {exc.strerror or exc}", key="out"
            ) from None
        for name in keep:  # files and folders of the previous set carried into the new one (``studio report``)
            source = self.target / name
            if source.is_file():
                shutil.copy2(source, self.staging / name)
            elif source.is_dir():
                shutil.copytree(source, self.staging / name)

    def _check_target(self) -> None:
        t = self.target
        if str(t) in ("", "."):
            raise ProblemError("out: an empty path or '.' is not an output folder: name a folder", key="out")
        for part in t.parts:
            if len(part.encode("utf-8", "surrogateescape")) > 255:
                raise ProblemError(f"out {_shown(t)}: a path component is longer than 255 bytes", key="out")
        for ancestor in [t, *t.parents]:
            if ancestor.exists() and not ancestor.is_dir():
                what = "is" if ancestor == t else f"lies under {_shown(ancestor)}, which is"
                raise ProblemError(f"out {_shown(t)}: {what} not a folder", key="out")
        if t.is_dir():
            foreign = sorted(p.name for p in t.iterdir() if p.name not in STUDIO_FILES)
            if foreign:
                raise ProblemError(
                    f"out {_shown(t)}: the folder holds files studio did not write ({', '.join(foreign[:3])}"
                    f"{', ...' if len(foreign) > 3 else ''}); studio replaces its output folder whole, so choose an "
                    "empty or studio-made folder",
                    key="out",
                )

    def commit(self) -> None:
        """Swap the staged set in; the previous set, if any, is removed afterwards."""
        for path in self.staging.rglob("*"):
            if path.is_file():
                with open(path, "rb") as handle:
                    os.fsync(handle.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(self.staging, 0o777 & ~umask)  # mkdtemp's 0700 would outlive the swap
        if self.target.exists():
            if _exchange(self.staging, self.target):
                shutil.rmtree(self.staging, ignore_errors=True)  # now holds the previous set
                return
            old = Path(tempfile.mkdtemp(prefix=self._prefix, suffix=".old", dir=self.target.parent))
            os.rmdir(old)
            os.rename(self.target, old)
            os.rename(self.staging, self.target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(self.staging, self.target)

    def abort(self) -> None:
        """Discard the staged files; the target is left as it was."""
        shutil.rmtree(self.staging, ignore_errors=True)


@contextlib.contextmanager
def staged_output(target: str | Path | OutputFolder, keep: tuple[str, ...] = ()):
    """Stage a new set of files for ``target``: committed when the block ends, discarded on any error.

    Yields the :class:`OutputFolder`; write into its ``staging`` folder.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> root = pathlib.Path(tempfile.mkdtemp())
    >>> with staged_output(root / "demo") as folder:
    ...     _ = (folder.staging / "results.json").write_text("{}")
    >>> [p.name for p in (root / "demo").iterdir()]
    ['results.json']
    """
    folder = target if isinstance(target, OutputFolder) else OutputFolder(target, keep)
    try:
        yield folder
        folder.commit()
    except BaseException:
        folder.abort()
        raise


def _remove_stale(parent: Path, name: str) -> None:
    """Staging folders of runs that were killed (their process is gone) are removed."""
    for path in parent.glob(f".{name}.*.staging"):
        pid = path.name[len(name) + 2 :].split(".", 1)[0]
        if pid.isdigit() and not _alive(int(pid)):
            shutil.rmtree(path, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _exchange(a: Path, b: Path) -> bool:
    """Atomically exchange two paths (Linux renameat2); False where unsupported."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    result = renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    return result == 0


def _shown(path) -> str:
    text = str(path)
    return repr(text) if len(text) <= 80 else repr(text[:77] + "...")
