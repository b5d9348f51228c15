"""Paper against studio: every printed number next to the studio's own, with a finding.

Works on the results record (after every stage), so it can only compare what was computed.
"""

from __future__ import annotations

import numpy as np

from studio.problem.schema import Problem
from studio.results import ResultsRecord

AGREE = 0.01  # relative difference under which a printed figure is called consistent


def paper_comparison(problem: Problem, results: ResultsRecord) -> list[dict]:
    """Rows ``{quantity, paper, studio, relative_difference, finding}``."""
    if problem.paper is None:
        return []
    rows: list[dict] = []
    values = problem.paper.values
    red = results.reduction
    base = red.baselines.get("paper") if red is not None else None

    def add(quantity, paper, studio, finding=None, unit=""):
        rel = None
        if paper is not None and studio is not None and np.isscalar(paper) and np.isscalar(studio) and paper != 0:
            rel = (studio - paper) / abs(paper)
        if finding is None:
            if studio is None:
                finding = "not computed"
            elif rel is None:
                finding = ""
            else:
                finding = "consistent" if abs(rel) <= AGREE else f"differs by {100 * rel:+.1f}%"
        rows.append({"quantity": quantity, "paper": paper, "studio": studio, "unit": unit,
                     "relative_difference": rel, "finding": finding})

    if base is not None and "l1_error" in values:
        add("L1 error of the paper's ROM, eq. (9)", values["l1_error"], base.error,
            finding=_l1_finding(values["l1_error"], base.error))
    if "l1_error" in values and red is not None and red.hybrid is not None:
        add("L1 error, best ROM found (hybrid)", values["l1_error"], red.hybrid.error,
            finding="studio's hybrid ROM is better than the printed figure" if red.hybrid.error < values["l1_error"] else None)
    if base is not None and "steady_state_error" in values:
        sse = red.norms["paper"].steady_state_error
        add("steady-state error G(0) - Gr(0) of eq. (9)", values["steady_state_error"], sse,
            finding=f"eq. (9) gives {sse:+.4f}; the printed 0.050 does not follow from eq. (9)"
            if abs(abs(sse) - values["steady_state_error"]) > AGREE * values["steady_state_error"] else None)

    disc = results.discrete
    for key, label in (("hom", "ZOH HOM"), ("rom", "ZOH ROM (eq. 9)")):
        model = getattr(disc, key) if disc is not None else None
        comp = model.paper if model is not None else None
        if comp:
            for part in ("den", "num"):
                c = comp[part]
                add(f"{label} {part}: largest coefficient difference", None, c["max_relative_difference"],
                    finding=f"{100 * c['max_relative_difference']:.2g}% at most")

    designs = results.control.designs if results.control is not None else {}
    paper_d, printed = designs.get("paper"), designs.get("printed")
    if paper_d is not None and problem.paper.closed_loop_polynomial is not None:
        printed_P = np.asarray(problem.paper.closed_loop_polynomial)
        ours = np.asarray(paper_d.P)
        k = min(printed_P.size, ours.size)
        add("P = A(1 - 0.5 q^-1): largest coefficient difference", None, float(np.max(np.abs(ours[:k] - printed_P[:k]))),
            finding="the printed P is not the product of the printed A and (1 - 0.5 q^-1)"
            if np.max(np.abs(ours[:k] - printed_P[:k])) > 1e-3 else "consistent")
    if paper_d is not None and printed is not None:
        for poly_name in ("R", "S", "T"):
            p, s = np.asarray(getattr(printed, poly_name)), np.asarray(getattr(paper_d, poly_name))
            k = min(p.size, s.size)
            rel = float(np.max(np.abs(s[:k] - p[:k]) / np.maximum(np.abs(p[:k]), 1e-12)))
            add(f"{poly_name}: largest relative coefficient difference, printed vs computed", None, rel,
                finding=f"{100 * rel:.1f}% at most")
        against = printed.bezout_against
        if against:
            add("Bezout residual of the printed R, S (max |A S + B R - P|)", 0.0, against.residual,
                finding="the printed R, S do not satisfy the paper's own Bezout equation"
                if against.residual > 1e-3 else "consistent")
        add("Bezout residual of the computed R, S", 0.0, paper_d.bezout_residual, finding="solved to rounding")
        for name, d in (("paper-mode", paper_d), ("printed", printed)):
            hom = d.margins.get("hom")
            if hom:
                add(f"{name} controller on the discretised HOM: max |closed-loop pole|", None, hom.max_pole_modulus,
                    finding="stable" if hom.stable else "UNSTABLE: the paper reports a working HOM loop")

    if paper_d is not None and paper_d.simulation:
        sims = paper_d.simulation
        rom_sim = sims.get("rom")
        if rom_sim and "settling_time" in values:
            add("settling time (2%), paper-mode design on the ROM", values["settling_time"],
                rom_sim["nominal"].metrics.settling_time, unit="s")
        for model in ("rom", "hom"):
            key = f"disturbance_rejection_time_{model}"
            run = sims.get(model, {}).get("disturbed")
            if run and key in values:
                add(f"disturbance rejection time, paper-mode design on the {model.upper()}", values[key],
                    run.metrics.disturbance_rejection_time, unit="s",
                    finding=None if run.metrics.disturbance_rejection_time is not None
                    else "never settles: the loop is unstable or oscillating")
        for label, d in (("paper-mode", paper_d), ("robust", designs.get("robust"))):
            if d is not None and d.simulation:
                stable = d.margins["hom"].stable
                _physical_rows(values, d.simulation, add, label, stable)
    return rows


def _physical_rows(values, sims, add, design: str, stable: bool):
    hom = sims.get("hom", {})
    pairs = [
        ("roll_moment_steady", "nominal", "roll_moment", "final", "roll moment, steady state", "N·m"),
        ("actuator_extension_steady", "nominal", "actuator_extension", "final", "actuator extension, steady state", "m"),
        ("roll_moment_peak_disturbed", "disturbed", "roll_moment", "peak", "roll moment, peak with disturbance", "N·m"),
        ("roll_moment_steady_disturbed", "disturbed", "roll_moment", "final", "roll moment, steady with disturbance", "N·m"),
        ("actuator_extension_peak_disturbed", "disturbed", "actuator_extension", "peak", "actuator extension, peak with disturbance", "m"),
        ("actuator_extension_steady_disturbed", "disturbed", "actuator_extension", "final", "actuator extension, steady with disturbance", "m"),
    ]
    for key, scenario, signal, which, label, unit in pairs:
        if key not in values:
            continue
        run = hom.get(scenario)
        series = run.signals.get(signal) if run else None
        if series is None:
            if design == "paper-mode":
                add(f"{label} (HOM)", values[key], None, unit=unit, finding="needs the physical model (antiroll_bar_physical)")
            continue
        series = np.asarray(series, float)
        studio = float(series[-1]) if which == "final" else float(series[np.argmax(np.abs(series))])
        finding = None if stable else f"meaningless: the {design} loop is unstable on the HOM and diverges"
        add(f"{label} (HOM, {design} design)", values[key], studio, unit=unit, finding=finding)


def _l1_finding(printed: float, accurate: float) -> str:
    rel = (accurate - printed) / printed
    if abs(rel) <= 1e-4:
        return "consistent"
    return (f"the accurate L1 of eq. (9) is {accurate:.6f}, {100 * rel:+.2f}% from the printed value "
            "(the paper integrated with a coarse trapezoid)")
