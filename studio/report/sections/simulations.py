"""Simulations: the metrics table and figs. 6-7 per design."""

from __future__ import annotations

from studio.report.document import Figure, Section, Table, fmt


def simulations_section(results) -> Section:
    s = Section("simulations", "Simulations")
    c = results.control
    if c is None or not any(d.simulation for d in c.designs.values()):
        s.text.append("No simulation section in the problem.")
        return s
    spec = results.problem.simulation
    dist = spec.disturbance if spec is not None else None
    s.text.append(
        f"Reference step {spec.reference if spec is not None else 1.0}; output disturbance "
        + (f"of {dist.size} × reference at t = {dist.time} s" if dist else "none")
        + (
            ", filtered by each model's 1/A at the samples and held between them (rejection: within 2 % of its "
            "peak effect)"
            if dist is not None and dist.through == "plant_denominator"
            else ""
        )
        + "; continuous models simulated behind a ZOH, output at 10 points per sample; discrete ones at the samples."
    )
    rows = []
    physical = results.physical is not None
    for name, d in c.designs.items():
        for model, runs in (d.simulation or {}).items():
            for scenario, run in runs.items():
                m = run.metrics
                rows.append(
                    [
                        name,
                        model.upper(),
                        scenario,
                        fmt(m.settling_time, 3),
                        fmt(m.overshoot, 3),
                        fmt(m.steady_state_error, 3),
                        fmt(m.disturbance_rejection_time, 3),
                        fmt(m.peak_u, 4),
                        fmt(m.intersample_ripple, 3),
                    ]
                )
                for label, note in (("settling", m.settling_note), ("rejection", m.rejection_note)):
                    if note and scenario == ("disturbed" if label == "rejection" else "nominal"):
                        s.text.append(f"'{name}' on the {model.upper()}, {label}: {note}.")
        if d.simulation:
            sub = Section(f"sim-{name}", f"Design '{name}'")
            sub.figures.append(
                Figure(
                    "simulation_panel",
                    (d.simulation, "nominal", physical),
                    f"'{name}' without disturbance (paper fig. 6)",
                )
            )
            if dist:
                sub.figures.append(
                    Figure(
                        "simulation_panel",
                        (d.simulation, "disturbed", physical),
                        f"'{name}' with the output disturbance (paper fig. 7)",
                    )
                )
            s.subsections.append(sub)
    s.tables.insert(
        0,
        Table(
            [
                "design",
                "model",
                "run",
                "settling 2% (s)",
                "overshoot %",
                "steady error",
                "rejection (s)",
                "peak |u|",
                "inter-sample ripple",
            ],
            rows,
            caption=(
                "Closed-loop metrics. Settling: the reference step's last exit from ±2 % of the step about its "
                "final value; rejection: the disturbance's, ±2 % of its size; both at the sampling instants and "
                "for ever after (simulated beyond the window until a bound on the remaining response says so)"
            ),
        ),
    )
    return s
