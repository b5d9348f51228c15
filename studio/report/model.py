"""The report as a data model: sections of tables, figures and findings, built from results.json.

The template only lays this out; every number comes from results.json (re-rendering a saved
results file gives the same report).
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
from dataclasses import dataclass, field

import numpy as np

from studio.report import plots
from studio.report.responses import complex_list, tf_of

SECTIONS = ("summary", "hom", "reduction", "discrete", "rst", "simulations", "paper", "provenance")


@dataclass
class Table:
    header: list[str]
    rows: list[list]
    status: list[str | None] = field(default_factory=list)  # per row: "pass", "fail" or None
    caption: str = ""


@dataclass
class Figure:
    """A figure to draw: ``plot`` is a function of :mod:`studio.report.plots` and its arguments;
    ``svg`` is filled in by :func:`draw_figures`, in parallel."""

    plot: str
    args: tuple
    caption: str
    svg: str = ""


@dataclass
class Section:
    id: str
    title: str
    text: list[str] = field(default_factory=list)
    tables: list[Table] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    subsections: list["Section"] = field(default_factory=list)


@dataclass
class Report:
    name: str
    description: str | None
    sections: list[Section]
    targets: list[tuple[str, bool, str]]


def fmt(x, digits: int = 6) -> str:
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, float):
        if x == 0:
            return "0"
        if not np.isfinite(x):
            return "∞"
        return f"{x:.{digits}g}"
    return str(x)


def cz(z: complex) -> str:
    return f"{z.real:.5g} {'+' if z.imag >= 0 else '−'} {abs(z.imag):.5g}j" if abs(z.imag) > 0 else f"{z.real:.6g}"


def poly_str(p, var: str = "q⁻¹") -> str:
    terms = []
    for i, c in enumerate(p):
        if c == 0 and i:
            continue
        power = "" if i == 0 else (f" {var}" if i == 1 else f" {var}^{i}")
        terms.append(f"{c:+.5g}{power}")
    return " ".join(terms).lstrip("+")


def poly_s(coefficients) -> str:
    """A continuous polynomial, coefficients in descending powers of s, written as such."""
    n = len(coefficients) - 1
    terms = []
    for i, c in enumerate(coefficients):
        k = n - i
        if c == 0:
            continue
        power = "" if k == 0 else (" s" if k == 1 else f" s^{k}")
        terms.append(f"{c:+.5g}{power}")
    return " ".join(terms).lstrip("+") or "0"


def build_report(results: dict, workers: int | None = None, draw: bool = True, sweep=None) -> Report:
    """Build the report model from a results mapping, drawing its figures on ``workers``
    processes (default: one per core, at most 4); ``draw=False`` leaves them to the caller
    (:class:`FigurePool`). ``sweep`` (a :class:`studio.uncertainty.campaign.SweepData`) adds
    the "Robustness over uncertainty" section."""
    problem = results["problem"]
    targets = _targets(results)
    sections = [
        _summary(results, targets),
        _hom(results),
        _reduction(results),
        _discrete(results),
        _rst(results),
        _simulations(results),
        _paper(results),
        _provenance(results),
    ]
    if sweep is not None:
        from studio.report.uncertainty import uncertainty_section

        sections.insert(-1, uncertainty_section(sweep))
    if draw:
        draw_figures(sections, workers)
    return Report(name=problem["name"], description=problem.get("description"), sections=sections, targets=targets)


def all_figures(sections):
    """Every figure of the sections, in document order."""
    for s in sections:
        yield from s.figures
        yield from all_figures(s.subsections)


def _draw(job):
    plot, args = job
    return getattr(plots, plot)(*args)


def _die_with_parent() -> None:
    """Pool workers end with the process that started them, even on kill -9 (Linux prctl
    PR_SET_PDEATHSIG); elsewhere they end when their task queue closes."""
    try:
        import ctypes
        import signal

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


class FigurePool:
    """Draws figures on worker processes, in document order, as soon as it is created, so the
    caller can lay out the PDF while they are drawn (``svg(i)`` waits for figure ``i``).

    One process (no pool) where there is one core or few figures, and inside a daemon process
    (a Dask or multiprocessing worker), which may not start children.
    """

    def __init__(self, figures: list[Figure], workers: int | None = None):
        self.figures = figures
        jobs = [(f.plot, f.args) for f in figures]
        workers = min(os.cpu_count() or 1, 4) if workers is None else workers
        nested = multiprocessing.current_process().daemon
        self._pool = None
        if workers > 1 and len(jobs) > 4 and not nested:
            context = multiprocessing.get_context("fork") if "fork" in multiprocessing.get_all_start_methods() else None
            self._pool = concurrent.futures.ProcessPoolExecutor(workers, mp_context=context, initializer=_die_with_parent)
            self._futures = [self._pool.submit(_draw, job) for job in jobs]
        else:
            self._jobs = jobs
            self._done: dict[int, str] = {}

    def svg(self, i: int) -> str:
        if self._pool is not None:
            return self._futures[i].result()
        if i not in self._done:
            self._done[i] = _draw(self._jobs[i])
        return self._done[i]

    def fill(self) -> None:
        """Wait for every figure and put its SVG into the model."""
        for i, f in enumerate(self.figures):
            f.svg = self.svg(i)

    def __enter__(self) -> FigurePool:
        return self

    def __exit__(self, *exc) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)


def draw_figures(sections, workers: int | None = None) -> None:
    """Fill in every figure's SVG; figures are independent, so they are drawn in parallel."""
    figures = list(all_figures(sections))
    with FigurePool(figures, workers) as pool:
        pool.fill()


def _targets(results: dict) -> list[tuple[str, bool, str]]:
    out = []
    red = results.get("reduction")
    if red and "hybrid" in red:
        hy = red["hybrid"]["error"]
        out.append(("hybrid no worse than GA alone", hy <= red["ga"]["error"], f"{fmt(hy)} vs {fmt(red['ga']['error'])}"))
        bt = red["baselines"]["balanced_truncation"]["error"]
        out.append(("hybrid better than balanced truncation", hy < bt, f"{fmt(hy)} vs {fmt(bt)}"))
        for name, b in red["baselines"].items():
            if name != "balanced_truncation" and b.get("error") is not None:
                out.append((f"hybrid better than {plots.label(name)}", hy < b["error"], f"{fmt(hy)} vs {fmt(b['error'])}"))
    ctl = results.get("control")
    if ctl:
        tg = ctl["targets"]
        for name, d in ctl["designs"].items():
            for model in ("rom", "hom"):
                m = d["margins"].get(model)
                if m is None:
                    continue
                detail = (f"max |pole| {m['max_pole_modulus']:.4f}, ΔM {fmt(m['modulus_margin'], 3)}, "
                          f"Δτ {fmt(m['delay_margin'], 3)} s")
                out.append((f"{name} on the {model.upper()}: stable, ΔM ≥ {tg['modulus_margin']}, Δτ ≥ {tg['delay_margin']:g} s",
                            bool(m["meets_targets"]), detail))
    return out


def _summary(results: dict, targets) -> Section:
    hom = results["hom"]
    s = Section("summary", "Summary")
    p = results["problem"]
    s.text.append(f"Plant of order {hom['order']}, DC gain {fmt(hom['dc_gain'])}, "
                  f"{'stable' if hom['stable'] else 'UNSTABLE'}; {hom['minimality']['verdict']}")
    rows = []
    red = results.get("reduction")
    if red:
        rows.append([f"{red['criterion'].upper()} error, hybrid ROM (order {red['order']})", fmt(red.get("hybrid", red["ga"])["error"])])
        rows.append(["… GA alone", fmt(red["ga"]["error"])])
        for name, b in red["baselines"].items():
            rows.append([f"… {plots.label(name)}", fmt(b["error"])])
        if red["lower_bound"] is not None:
            rows.append(["Hankel lower bound σ_{r+1} (gap of the hybrid)", f"{fmt(red['lower_bound'])} ({100 * red['gap']:.1f}%)"])
    if "control" in results:
        for name, d in results["control"]["designs"].items():
            hm = d["margins"].get("hom")
            if hm:
                rows.append([f"design '{name}' on the HOM", "stable" if hm["stable"] else f"UNSTABLE (max |pole| {hm['max_pole_modulus']:.4f})"])
    s.tables.append(Table(["headline", "value"], rows, caption=f"Problem '{p['name']}'"))
    s.tables.append(Table(["target", "result", "detail"], [[t, "pass" if ok else "fail", d] for t, ok, d in targets],
                          status=["pass" if ok else "fail" for _, ok, _ in targets], caption="Targets"))
    checks = results.get("checks", [])
    failed = [c for c in checks if c.get("passed") is False]
    rows = [[c["stage"], c.get("model", ""), c["name"], "FAIL", c["detail"]] for c in failed]
    s.tables.append(Table(
        ["stage", "model", "check", "result", "detail"],
        rows or [["all", "", f"{sum(c.get('passed') is True for c in checks)} checks", "pass", "every number's second method or inequality holds"]],
        status=["fail"] * len(rows) if rows else ["pass"],
        caption=f"Self-checks: {len(failed)} failed of {len(checks)} (failed ones listed; a failed check marks a number not to trust)",
    ))
    return s


def _hom(results: dict) -> Section:
    hom = results["hom"]
    s = Section("hom", "The high-order model")
    poles, zeros = complex_list(hom["poles"]), complex_list(hom["zeros"])
    rows = [[cz(complex_list([m["pole"]])[0]), fmt(m["natural_frequency"], 5), fmt(m["damping"], 4),
             fmt(d, 3)] for m, d in zip(hom["modes"], hom["minimality"]["pole_zero_distance"])]
    s.tables.append(Table(["pole", "ω_n (rad/s)", "ζ", "distance to nearest zero (rel.)"], rows, caption="Poles and modes"))
    s.tables.append(Table(["zero"], [[cz(z)] for z in zeros] or [["none"]], caption="Zeros"))
    m = hom["minimality"]
    s.text.append(f"Minimality: {m['verdict']}")
    s.text.append(f"Gramians computed in the {hom['realisation']} realisation (condition number {fmt(m['gramian_condition'], 3)}).")
    if hom["hankel_singular_values"]:
        order = results.get("reduction", {}).get("order")
        s.figures.append(Figure("hsv_bars", (np.asarray(hom["hankel_singular_values"]), order), "Hankel singular values"))
    tf = tf_of(hom)
    w = _bode_grid([tf])
    s.figures.append(Figure("bode_overlay", ({"hom": tf}, w), "Bode plot of the HOM (paper fig. 1)"))
    s.figures.append(Figure("pole_zero", (poles, zeros), "Poles and zeros of the HOM"))
    return s


def _bode_grid(tfs) -> np.ndarray:
    mags = np.concatenate([np.abs(t.poles()) for t in tfs])
    mags = mags[(mags > 0) & np.isfinite(mags)]  # integrators have no frequency of their own
    if not mags.size:
        mags = np.ones(1)
    return np.logspace(np.log10(mags.min() / 30), np.log10(mags.max() * 10), 500)


def _reduction(results: dict) -> Section:
    s = Section("reduction", "Model reduction")
    red = results.get("reduction")
    if not red:
        s.text.append("No reduction section in the problem.")
        return s
    models = {"ga": red["ga"], **({"hybrid": red["hybrid"]} if "hybrid" in red else {}), **red["baselines"]}
    rows = []
    for name, m in models.items():
        n = red["norms"][name]
        seconds = m.get("seconds")
        evals = red["ga"]["evaluations"] if name in ("ga", "hybrid") else None
        rows.append([plots.label(name), fmt(n["l1"]), fmt(n["ise"]), fmt(n["h2"]), fmt(n["hinf"]),
                     fmt(n["steady_state_error"], 4), fmt(seconds, 3), fmt(evals), fmt(m.get("published_error"))])
    s.tables.append(Table(["model", "L1", "ISE", "H2", "H∞", "G(0) − Gr(0)", "time (s)", "GA evaluations", "published"], rows,
                          caption=f"Every norm of every model (criterion {red['criterion'].upper()}, accurate evaluator)"))
    s.tables.append(Table(["model", "numerator", "denominator"],
                          [[plots.label(k), poly_s(m["num"]), poly_s(m["den"])] for k, m in models.items()],
                          caption="Reduced models"))
    if red["lower_bound"] is not None:
        s.text.append(f"Lower bound: σ_{red['order'] + 1} = {fmt(red['lower_bound'])} ≤ ‖G − G_r‖∞ ≤ ‖g − g_r‖₁ for every "
                      f"order-{red['order']} model; the hybrid is {100 * red['gap']:.1f}% above it.")
    if "hybrid" in red:
        ip = red["hybrid"]["ipopt"]
        s.text.append(f"IPOPT: {ip['status']}, {ip['iterations']} iterations in {ip['rounds']} rounds, {ip['seconds']:.3f} s; "
                      f"started from {red['hybrid']['start']}; accurate-gradient norm at the optimum "
                      f"{fmt(red['hybrid']['gradient_norm'], 3)}; improvement over the GA "
                      f"{100 * red['hybrid']['improvement_over_ga']:.3f}%.")
    for note in red.get("notes", []):
        s.text.append(f"Note: {note}")
    history = red["ga"]["history"]
    ipopt_steps = red.get("hybrid", {}).get("ipopt", {}).get("history", [])
    s.figures.append(Figure("convergence", (np.asarray(history["best"]), np.asarray(history["mean"]), ipopt_steps, red["criterion"]),
                            "GA convergence, then the IPOPT refinement steps (accurate criterion)"))
    hom = tf_of(results["hom"])
    tfs = {"hom": hom, **{k: tf_of(m) for k, m in models.items()}}
    horizon = red["norms"].get("hybrid", red["norms"]["ga"])["horizon"] or 30.0
    decays = np.abs(np.real(complex_list(results['hom']['poles'])))
    decays = decays[decays > 0]
    t = np.linspace(0, min(horizon, 10 / max(float(decays.min()) if decays.size else 1.0, 1e-3)), 600)
    s.figures.append(Figure("time_overlay", (tfs, t, "impulse"), "Impulse responses (paper fig. 2)"))
    s.figures.append(Figure("time_overlay", (tfs, t, "step"), "Step responses (paper fig. 3)"))
    s.figures.append(Figure("bode_overlay", (tfs, _bode_grid([hom])), "Bode plots (paper fig. 4)"))
    roms = {k: tfs[k] for k in ("hybrid", "paper") if k in tfs} or {"ga": tfs["ga"]}
    s.figures.append(Figure("error_signal", (hom, roms, t), "Impulse-response error e(t)"))
    return s


def _discrete(results: dict) -> Section:
    s = Section("discrete", "Discrete models")
    d = results.get("discrete")
    if not d:
        s.text.append("No control section: no discretisation.")
        return s
    s.text.append(f"ZOH at Ts = {d['sampling_time']:g} s; coefficients in descending powers of z (= ascending powers of q⁻¹).")
    for key, label in (("hom", "HOM"), ("rom", "ROM")):
        m = d.get(key)
        if not m:
            continue
        rows = [[i, fmt(n, 6), fmt(dd, 6)] for i, (n, dd) in enumerate(zip(m["num"], m["den"]))]
        s.tables.append(Table(["power of q⁻¹", "numerator", "denominator"], rows, caption=f"ZOH {label}"
                              + (f" ({m['model']})" if "model" in m else "")))
        comp = m.get("paper")
        if comp:
            for part in ("num", "den"):
                c = comp[part]
                rows = [[fmt(p, 5), fmt(v, 6), f"{100 * r:+.2f}%" if r is not None else "–"]
                        for p, v, r in zip(c["printed"], c["studio"], c["relative_difference"])]
                s.tables.append(Table(["printed", "studio", "difference"], rows,
                                      caption=f"{label} {part}: paper section 4.1 against studio"))
    return s


def _rst(results: dict) -> Section:
    s = Section("rst", "RST designs")
    c = results.get("control")
    if not c or not c["designs"]:
        s.text.append("No RST designs in the problem.")
        return s
    tg = c["targets"]
    rows, status = [], []
    for name, d in c["designs"].items():
        for model, m in d["margins"].items():
            rows.append([name, model.upper(), fmt(m["stable"]), f"{m['max_pole_modulus']:.4f}", fmt(m["modulus_margin"], 4),
                         fmt(m["delay_margin"], 4), fmt(m["delay_margin_samples"], 3), fmt(m["gain_margin"], 4),
                         fmt(m["phase_margin"], 4), "pass" if m["meets_targets"] else "fail"])
            status.append("pass" if m["meets_targets"] else "fail")
    s.tables.append(Table(["design", "model", "stable", "max |pole|", "ΔM", "Δτ (s)", "Δτ (samples)", "GM", "PM (deg)", "targets"],
                          rows, status, caption=f"Margins, design × model (targets ΔM ≥ {tg['modulus_margin']}, Δτ ≥ {tg['delay_margin']:g} s)"))
    for name, d in c["designs"].items():
        sub = Section(f"rst-{name}", f"Design '{name}' ({d['type']}, design model {d['design_model']})")
        prow = [[k, poly_str(d[k])] for k in ("R", "S", "T", "P", "Am", "Bm", "H_S", "H_R")]
        sub.tables.append(Table(["polynomial", "ascending powers of q⁻¹"], prow))
        if d.get("bezout_residual") is not None:
            sub.text.append(f"Bezout residual max|A S + q^-d B R − P| = {fmt(d['bezout_residual'], 3)}; "
                            f"Sylvester condition number {fmt(d['sylvester_condition_number'], 3)}.")
        if d.get("bezout_against"):
            sub.text.append(f"Against the P of design '{d['bezout_against']['design']}': residual "
                            f"{fmt(d['bezout_against']['residual'], 4)}.")
        if d.get("robust"):
            r = d["robust"]
            sub.text.append(f"cvxpy/{r['solver']}: {r['status']} in {r['seconds']:.3f} s on {r['grid_points']} frequencies; "
                            f"peak |Sup| {r['sup_peak_db']:.2f} dB; Q = {poly_str(r['Q'])}.")
        for model, m in d["margins"].items():
            if m["note"]:
                sub.text.append(f"{model.upper()}: {m['note']}.")
        poles = {m: complex_list(v["closed_loop_poles"]) for m, v in d["margins"].items() if m in ("rom", "hom")}
        sub.figures.append(Figure("discrete_pole_map", (poles,), "Closed-loop poles and the unit circle"))
        curves = {m: v for m, v in d["curves"].items() if m in ("rom", "hom")}
        sub.figures.append(Figure("sensitivities", (curves, tg["modulus_margin"], tg["delay_margin"]), "Sensitivity functions with their templates (ΔM and Δτ)"))
        s.subsections.append(sub)
    return s


def _simulations(results: dict) -> Section:
    s = Section("simulations", "Simulations")
    c = results.get("control")
    if not c or not any("simulation" in d for d in c["designs"].values()):
        s.text.append("No simulation section in the problem.")
        return s
    sim_spec = results["problem"].get("simulation") or {}
    dist = sim_spec.get("disturbance")
    s.text.append(f"Reference step {sim_spec.get('reference', 1.0)}; output disturbance "
                  + (f"of {dist['size']} × reference at t = {dist['time']} s" if dist else "none")
                  + "; HOM and ROM simulated as continuous plants behind a ZOH, output at 10 points per sample.")
    rows = []
    physical = "physical" in results
    for name, d in c["designs"].items():
        for model, runs in d.get("simulation", {}).items():
            for scenario, run in runs.items():
                m = run["metrics"]
                rows.append([name, model.upper(), scenario, fmt(m["settling_time"], 3), fmt(m["overshoot"], 3),
                             fmt(m["steady_state_error"], 3), fmt(m["disturbance_rejection_time"], 3), fmt(m["peak_u"], 4),
                             fmt(m["intersample_ripple"], 3)])
        if "simulation" in d:
            sub = Section(f"sim-{name}", f"Design '{name}'")
            sub.figures.append(Figure("simulation_panel", (d["simulation"], "nominal", physical), f"'{name}' without disturbance (paper fig. 6)"))
            if dist:
                sub.figures.append(Figure("simulation_panel", (d["simulation"], "disturbed", physical), f"'{name}' with the output disturbance (paper fig. 7)"))
            s.subsections.append(sub)
    s.tables.insert(0, Table(["design", "model", "run", "settling 2% (s)", "overshoot %", "steady error", "rejection (s)",
                              "peak |u|", "inter-sample ripple"], rows, caption="Closed-loop metrics"))
    return s


def _paper(results: dict) -> Section:
    s = Section("paper", "Paper against studio")
    rows = results.get("paper_comparison") or []
    if not rows:
        s.text.append("The problem file carries no printed values.")
        return s
    body, status = [], []
    for r in rows:
        body.append([r["quantity"], fmt(r["paper"]), fmt(r["studio"]), r["unit"],
                     f"{100 * r['relative_difference']:+.2f}%" if r["relative_difference"] is not None else "–", r["finding"]])
        status.append("pass" if r["finding"] in ("consistent", "solved to rounding", "stable") else None)
    s.tables.append(Table(["quantity", "paper", "studio", "unit", "difference", "finding"], body, status))
    return s


def _provenance(results: dict) -> Section:
    s = Section("provenance", "Provenance")
    p = results["provenance"]
    rows = [["studio", p["studio_version"]], ["python", p["python"]]] + [[k, v or "–"] for k, v in p["dependencies"].items()]
    s.tables.append(Table(["package", "version"], rows, caption="Versions"))
    red = results.get("reduction")
    srows = []
    if red:
        srows.append(["GA seed", results["problem"]["reduction"]["ga"]["seed"]])
        srows.append(["GA stop", red["ga"]["stop_reason"]])
        if "hybrid" in red:
            srows.append(["IPOPT status", red["hybrid"]["ipopt"]["status"]])
    for name, d in results.get("control", {}).get("designs", {}).items():
        if d.get("robust"):
            srows.append([f"cvxpy ({name})", f"{d['robust']['solver']}: {d['robust']['status']}"])
    srows += [[f"wall time: {k}", f"{v:.3f} s"] for k, v in p["seconds"].items()]
    s.tables.append(Table(["item", "value"], srows, caption="Seeds, solver statuses, wall times"))
    s.text.append("__problem_file__")
    return s


def build_summary(results: dict) -> str:
    """The summary section alone as small, self-contained HTML (no figures): for notebooks."""
    import html

    s = _summary(results, _targets(results))
    esc = lambda v: html.escape(str(v), quote=True)  # noqa: E731
    colour = {"pass": "#1b7f3b", "fail": "#b00020"}
    parts = [f"<div class='studio-summary'><h3>studio: {esc(results['problem']['name'])}</h3>"]
    if results["problem"].get("description"):
        parts.append(f"<p><em>{esc(results['problem']['description'])}</em></p>")
    parts += [f"<p>{esc(t)}</p>" for t in s.text]
    for table in s.tables:
        parts.append(f"<table><caption>{esc(table.caption)}</caption><tr>" + "".join(f"<th>{esc(h)}</th>" for h in table.header) + "</tr>")
        for i, row in enumerate(table.rows):
            status = table.status[i] if i < len(table.status) else None
            style = f" style='color:{colour[status]}'" if status in colour else ""
            parts.append(f"<tr{style}>" + "".join(f"<td>{esc(c)}</td>" for c in row) + "</tr>")
        parts.append("</table>")
    parts.append("</div>")
    return "".join(parts)
