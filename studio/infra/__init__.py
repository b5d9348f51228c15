"""Infrastructure every layer may use: atomic writes, one-line messages, staged output folders
and the exit-code mapping. It imports nothing of studio but :mod:`studio.errors`."""
