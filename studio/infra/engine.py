"""Where independent pieces of work run: here, one after another, or on a Dask cluster.

Synthesis candidates, held-out validation plants, sweep samples and batch files are
independent work items. Every stage that has such work takes one :class:`Engine` and asks it
to run a function on a list of argument tuples; results come back in the order given (or, from
:meth:`Engine.as_completed`, as they finish, each with its index), so the answer is the same
for any number of workers. The engine holds a ``distributed.Client`` (an embedded
``LocalCluster`` or a scheduler's cluster, made by :func:`studio.uncertainty.engine.engine`) or
nothing at all; this module imports no Dask.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import Any

CHUNKS_PER_WORKER = 4  # work lists per worker: the slowest list decides the wall time


class Engine:
    """Runs independent work items, in this process (``client=None``) or on a Dask client's workers.

    Examples
    --------
    >>> Engine().starmap(pow, [(2, 3), (3, 2)])
    [8, 9]
    >>> Engine().kind, Engine().workers
    ('in-process', 1)
    """

    def __init__(self, client: Any = None):
        self.client = client

    @property
    def kind(self) -> str:
        """``"dask"`` or ``"in-process"`` (recorded in results.json where work was spread)."""
        return "dask" if self.client is not None else "in-process"

    @property
    def workers(self) -> int:
        if self.client is None:
            return 1
        return max(1, len(self.client.scheduler_info().get("workers", {})))

    @property
    def chunks(self) -> int:
        """How many lists to cut a batch of small work items into."""
        return CHUNKS_PER_WORKER * self.workers if self.client is not None else 1

    def starmap(self, fn: Callable[..., Any], arguments: Iterable[tuple], retries: int = 2) -> list:
        """``[fn(*args) for args in arguments]``, on the workers where there are some; a task
        lost with its worker is retried ``retries`` times."""
        if self.client is None:
            return [fn(*args) for args in arguments]
        futures = [self.client.submit(fn, *args, pure=False, retries=retries) for args in arguments]
        return self.client.gather(futures)

    def as_completed(
        self, fn: Callable[..., Any], arguments: Iterable[tuple], retries: int = 3, capture: bool = False
    ) -> Iterator[tuple[int, Any]]:
        """``(index, fn(*args))`` for each argument tuple, as each finishes (in order, here).

        With ``capture``, a task that raised (or whose worker was lost) yields its exception as
        its result, and the others go on.
        """
        if self.client is None:
            for i, args in enumerate(arguments):
                try:
                    yield i, fn(*args)
                except Exception as exc:
                    if not capture:
                        raise
                    yield i, exc
            return
        from distributed import as_completed

        futures = {self.client.submit(fn, *args, pure=False, retries=retries): i for i, args in enumerate(arguments)}
        for future in as_completed(list(futures)):
            index = futures[future]
            try:
                result = future.result()
            except Exception as exc:
                if not capture:
                    raise
                result = exc
            future.release()
            yield index, result


LOCAL = Engine()
