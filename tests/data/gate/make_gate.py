"""Write the gate files: results.json of every shipped problem, as solved by this checkout.

Run once before a refactor (``python tests/data/gate/make_gate.py``); the gate test then solves
every shipped problem again and compares key by key. Generated at commit c6087f0 (before the
issue-15 refactor), so the files are studio's own output *before* the change, not after it.

Regenerated once for issue 16, after checking key by key against the c6087f0 files that the
only differences were new keys (hom.gain, hom.form, problem.plant.state_space) and one new
reduction note ("the GA alone ... is worse than balanced truncation ...") on the eight
problems where the GA alone loses to balanced truncation: every number was unchanged. Then
routh_ks3, servo_integrator and shamash8 once more for a second new note ("IPOPT was not
started from ga: its error is more than 10x that of the best start"), numbers unchanged.

Regenerated for issue 16's margin work, after checking key by key against the previous files
(the gate compares numbers to 1e-7 relative since, closed-loop poles as sets): the only
changes were (1) new keys (margins: gain_margins, phase_margins and their crossover
frequencies, closed_loop_poles_from; discrete.hom: zeros, gain, coefficient_error) and two
new checks (zoh_coefficients on the HOM and the ROM); (2) grid_points and the decimated
curves, where the frequency grid now reaches a hundredth of the loop's slowest root and no
longer densifies around a real root split into a complex pair by rounding; (3) the peaks
syp/sup/typ_max_db, now refined between grid points: each rose by at most 1.3e-4 dB (the grid
maximum was below the peak); (4) the HOM's closed-loop poles, now eigenvalues of the
closed-loop state matrix: the same poles to 1e-9, in another order. Every margin, ROM,
controller and simulation number agreed to 1e-7. Then the three antiroll_bar files once more:
the naive controllability matrix is now built column by column, A^k B = A (A^(k-1) B), as
MATLAB's ctrb does (it was n matrix powers, O(n^4): 3 s on the beam); its condition number,
~5e31 and set by rounding, moved in the second digit; its rank and every other number did not.
Then antiroll_bar*, servo_integrator: spurious crossings left the new gain_margins lists (a
Nyquist crossing listed twice; on servo_integrator, 67 "crossings" below 1e-6 rad/s where the
double integrator keeps L real to rounding, and a DC "gain margin" of 5e-14 from a rounded
S(1)); the ROM grid of servo_integrator no longer reaches down to 1.4e-8 rad/s (the roots of A
and S are taken apart: their product split the integrator's double root at z = 1); the 2x2
blocks' exp(At) in closed form moved servo_integrator's IPOPT path (170 iterations, was 160)
with the reduction's numbers equal to 1e-7.

Regenerated for issue 18 (antiroll_bar and antiroll_bar_physical only), after the gate test
listed the differences: ``paper_comparison`` is now built from the problem files' new
``paper.claims`` (rows keyed by results.json paths, findings "consistent"/"differs by ..."
followed by the claim's note, lists compared item by item) instead of sentences in
studio/paper.py, and the problem echo has ``paper.claims`` in place of ``paper.values``.
Every other key (every ROM, controller, margin and simulation number) was unchanged.

Regenerated for issue 18's resonance-dense curves (antiroll_bar, antiroll_bar_physical,
antiroll_bar_uncertain, servo_integrator: the problems whose designs' curves moved): each
design's ``curves`` now also hold the analysis grid's peak of |Syp|, |Sup| and |Typ| with a
neighbour on each side (400 -> 403..409 points). Checked before writing: every earlier point
(frequency and every curve's value) is in the new arrays unchanged, to 1e-9; a plotted peak rose
by at most 0.01 dB; every key outside ``curves`` was unchanged.

Regenerated for issue 24 (every problem), after listing the differences with the new fitted
tolerances (``tests/integration/gate_tolerance.py``): (1) the GA ranks scores to 30 bits
(ties by position, so that BLAS kernels cannot reorder near-equal children): the GA's
trajectory, its model and its checks changed on antiroll_bar, nmp_resonant4 and routh_ks3, and
with them ``improvement_over_ga``; (2) the hybrid's start is balanced truncation where the two
refinements tie to 1e-9, and the note "the refinement from balanced truncation (4.70851) beat
the one from the GA's best (4.70851)" is no longer written for a tie; (3) two wrong numbers left:
the ROM "gain margin" of 1.4e-13 at DC of the paper and printed designs of antiroll_bar (L at
z = 1 is infinite through S's integrator; rounding made it finite), and 199 grid points
densified about a root at rounding level from z = 0 (servo_integrator's robustified ROM loop,
whose angle pi was read as a mode at Nyquist). Every other number agreed to the tolerances.
Then every problem once more, after a run under SandyBridge kernels differed only in words: the
note on the hybrid's start no longer quotes what the GA's own refinement reached (an IPOPT path
that ends in another local optimum under other kernels), and a minimality verdict whose smallest
HSV is within 10x of the two methods' disagreement says so instead of printing its span.

Regenerated (all nine) when the H-infinity self-check began resolving its two methods by direct
evaluation: the changes, listed by the gate test and checked key by key, were the
``hinf_two_methods`` checks' value, limit and detail (now the worst reproduction error against
1e-9, and a sentence naming each method's value and frequency), new keys (``hinf_resolution``,
the margins' ``peak_resolutions`` and the ``syp_peak_two_methods``/``sup_peak_two_methods``
checks), and ``hinf_frequency`` on two flat peaks (repeated_poles12's GA ROM, shamash8's Padé
ROM: 4e-6 and 3e-6 relative, the values equal to 1e-12). Every H-infinity value, margin and
other number agreed within the gate's tolerances.

Regenerated (all nine) when every time-domain figure began to be measured against the true
steady state: the simulations' ``settling_time`` and ``disturbance_rejection_time`` at the
sampling instants, about the loop's final value, within 2 % of the step that causes each
response (the disturbance's size for rejection, no longer the reference's), for ever after (a
bound on the remaining response). The changes, listed by the gate test: those two metrics on
every design (the sampling instants: 2.06 -> 2.1 s; the rejection band ten times narrower:
0.42 -> 0.8 s, 0.7 -> 1.5 s), the paper-comparison rows that quote them, and new keys
(time constants, the slowest mode's amplitude, the integral_action checks, the metrics' notes
and final values). Every other number agreed within the gate's tolerances.

Regenerated (antiroll_bar, antiroll_bar_physical, antiroll_bar_uncertain) when robust designs
began to hold their margins on the HOM's own closed loop instead of the small-gain envelope on
G_HOM/G_ROM - 1: the changes, listed by the gate test, were the ``robust`` design's keys and its
checks only (its Q and polynomials, margins, curves, simulations; the peak of |Sup| on the ROM
-3.08 -> -3.43 dB, the HOM's modulus margin 0.619 -> 0.628 and delay margin 0.713 -> 0.396 s,
both above their goals 0.5 and 0.1 s) and new keys (``robust_over``, ``models``,
``simulation.disturbance.through``). Every other number agreed within the gate's tolerances.
"""

import gzip
import json
import sys
from pathlib import Path

import studio

HERE = Path(__file__).parent
ROOT = HERE.parents[2]


def main(names=None) -> None:
    names = names or [p.name.removesuffix(".json.gz") for p in HERE.glob("*.json.gz")]  # the gate's problems
    for path in sorted((ROOT / "problems").glob("*.yaml")):
        if path.stem not in names:
            continue
        data = studio.solve(path).to_dict()
        text = json.dumps(data, indent=None, sort_keys=True, allow_nan=False)
        with gzip.open(HERE / f"{path.stem}.json.gz", "wt", encoding="utf-8", compresslevel=9) as handle:
            handle.write(text)
        print(path.stem, len(text))


if __name__ == "__main__":
    main(sys.argv[1:])
