"""What a long run tells its caller: one object carries every callback down the layers.

A solve reports a line per stage, each GA generation, the record of the plant and reduction
before the control stage (the report draws those figures meanwhile), and the start of the
report; a sweep, its samples as they finish. Each callback is optional; :data:`SILENT` has none.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Events:
    """The callbacks of one run, each optional.

    ``progress(line)``: a line per stage; ``generation(generation, generations, best)``: once per
    GA generation; ``partial(record)``: the record of the plant and the reduction, before the
    control stage; ``report(formats)``: the report starts rendering; ``samples(done, total,
    failed)``: a sweep's chunks of samples as they finish.

    Examples
    --------
    >>> lines = []
    >>> Events(progress=lines.append).say("reducing")
    >>> SILENT.say("nobody hears this"), lines
    (None, ['reducing'])
    """

    progress: Callable[[str], None] | None = None
    generation: Callable[[int, int, float], None] | None = None
    partial: Callable[[Any], None] | None = None
    report: Callable[[tuple[str, ...]], None] | None = None
    samples: Callable[[int, int, int], None] | None = None

    def say(self, line: str) -> None:
        if self.progress is not None:
            self.progress(line)


SILENT = Events()
