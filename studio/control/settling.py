"""The settling rule every time-domain metric of studio uses: the last exit from a 2 % band."""

from __future__ import annotations

import numpy as np

SETTLING_BAND = 0.02


def last_exit(t, err, band):
    """The time after which |err| stays within ``band``; None if it is outside at the end.

    >>> last_exit(np.arange(4.0), np.array([1.0, 0.5, 0.01, 0.0]), 0.02)
    2.0
    """
    outside = np.nonzero(np.abs(err) > band)[0]
    if not outside.size:
        return float(t[0])
    last = outside[-1]
    if last == t.size - 1:
        return None
    return float(t[last + 1])
