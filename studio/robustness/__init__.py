"""Worst-case robustness over an uncertainty box, with certified bounds (ball arithmetic).

:func:`studio.robustness.stage.worst_case` is the entry point; :mod:`.enclosure` encloses the
sampled loop's frequency response over a box of parameters and frequencies, :mod:`.hurwitz`
proves the continuous plants stable, :mod:`.branch` runs the branch and bound.
"""
