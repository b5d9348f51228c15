"""Reading user files as untrusted input: regular files only, under a size limit."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from studio.errors import ProblemError
from studio.infra.messages import one_line


def checked_regular_file(path: Path, where: str, limit: int, missing: str = "") -> os.stat_result:
    """``os.stat`` of ``path`` if it is a regular file of at most ``limit`` bytes; else a one-line
    ProblemError starting with ``where`` (FIFOs, devices and folders are refused before any read:
    a FIFO would block and /dev/zero never ends). ``missing`` is added to "no such file"."""
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise ProblemError(f"{where}: no such file{missing}") from None
    except ValueError:  # a NUL byte: no file can have that name
        raise ProblemError(f"{where}: not a file name (it holds a NUL byte)") from None
    except OSError as exc:
        raise ProblemError(
            f"{where}: cannot read: {exc.__class__.__name__}: {one_line(exc.strerror or exc, None)}"
        ) from None
    if stat.S_ISDIR(info.st_mode):
        raise ProblemError(f"{where}: is a folder, not a file")
    if not stat.S_ISREG(info.st_mode):
        raise ProblemError(f"{where}: not a regular file (a device, FIFO or socket)")
    if info.st_size > limit:
        raise ProblemError(f"{where}: file of {info.st_size} bytes is above the {limit}-byte limit")
    return info
