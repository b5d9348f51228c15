"""One-line messages: what the CLI prints, a batch reports and a sweep records per sample."""

from __future__ import annotations

MESSAGE_LIMIT = 400


def one_line(value: object, limit: int | None = MESSAGE_LIMIT) -> str:
    """``value`` (an exception or text) on one line, whitespace collapsed, at most ``limit`` characters.

    Examples
    --------
    >>> one_line(ValueError("bad\\n   value"))
    'bad value'
    >>> one_line("x" * 10, limit=4)
    'xxxx'
    """
    text = " ".join(str(value).split())
    return text if limit is None else text[:limit]


def described(exc: BaseException, limit: int = MESSAGE_LIMIT) -> str:
    """``Type: message`` on one line (the message alone when it is empty: the type)."""
    text = one_line(exc, limit)
    return f"{exc.__class__.__name__}: {text}" if text else exc.__class__.__name__
