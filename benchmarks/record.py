"""Every benchmark's run as a record: ``benchmarks/results/<name>.json``.

``python benchmarks/<name>.py`` prints its tables (Markdown) and, through :func:`run`, writes
them with the machine, the date and the wall time of the run. The documentation's performance
page is built from these records, so a figure there always names where and when it was measured.
"""

from __future__ import annotations

import contextlib
import datetime
import io
import json
import os
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "results"


def machine() -> dict:
    """What the numbers depend on: processor, cores, memory, Python, BLAS threads and the load."""
    memory = None
    with contextlib.suppress(OSError, ValueError):
        memory = round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30, 1)
    model = platform.processor() or platform.machine()
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    return {
        "processor": model,
        "cores": os.cpu_count(),
        "memory_gib": memory,
        "system": f"{platform.system()} {platform.release()}",
        "python": platform.python_version(),
        "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS", "default"),
        "load_average": _load(),
    }


def _load() -> float | None:
    """The 1-minute load average when the run starts: other work on the machine slows it."""
    with contextlib.suppress(OSError, AttributeError):
        return round(os.getloadavg()[0], 2)
    return None


class _Tee(io.TextIOBase):
    def __init__(self, *streams):
        self.streams = streams

    def write(self, text: str) -> int:
        for s in self.streams:
            s.write(text)
        return len(text)

    def flush(self) -> None:
        for s in self.streams:
            s.flush()


def run_recorded(main: Callable[..., object], script: str, *args) -> None:
    """Run a benchmark's ``main``, echo its output, and write its record atomically."""
    name = Path(script).stem
    captured = io.StringIO()
    started = datetime.datetime.now(datetime.UTC)
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(_Tee(sys.stdout, captured)):
        main(*args)
    record = {
        "benchmark": name,
        "command": f"python benchmarks/{name}.py " + " ".join(sys.argv[1:]),
        "date": started.strftime("%Y-%m-%d %H:%M UTC"),
        "seconds": round(time.perf_counter() - t0, 1),
        "machine": machine(),
        "output": captured.getvalue(),
    }
    RESULTS.mkdir(exist_ok=True)
    tmp = RESULTS / f".{name}.json.tmp"
    tmp.write_text(json.dumps(record, indent=1) + "\n")
    tmp.replace(RESULTS / f"{name}.json")
