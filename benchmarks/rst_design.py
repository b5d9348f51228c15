"""Control benchmark: design times and the margins of every design on the ROM and the HOM.

    python benchmarks/rst_design.py   (not control.py: that name would shadow python-control)

Floor (issue 4): the robust design stabilises the HOM with dM >= 0.5 and dtau >= Ts on both
models, in <= 2 s.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from studio.problem import load_problem  # noqa: E402
from studio.workflows.solve import solve  # noqa: E402


def main():
    problem = load_problem(ROOT / "problems" / "antiroll_bar.yaml")
    t0 = time.perf_counter()
    results = solve(problem).to_dict()
    total = time.perf_counter() - t0
    control = results["control"]
    print("## designs on antiroll_bar (ROM = hybrid, HOM = eq. 5, both ZOH at Ts = 0.1 s)\n")
    print("| design | model | stable | max pole | dM | dtau s | dtau samples | GM | PM deg | meets targets |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    fmt = lambda x, f="{:.4g}": "-" if x is None else f.format(x)  # noqa: E731
    for name, d in control["designs"].items():
        for model, m in d["margins"].items():
            print(
                f"| {name} | {model} | {m['stable']} | {m['max_pole_modulus']:.4f} | {fmt(m['modulus_margin'])} | "
                f"{fmt(m['delay_margin'])} | {fmt(m['delay_margin_samples'])} | {fmt(m['gain_margin'])} | "
                f"{fmt(m['phase_margin'])} | {m['meets_targets']} |"
            )
    print("\n## simulations (settling 2%, overshoot, disturbance rejection)\n")
    print("| design | model | settling s | overshoot % | rejection s | peak u |")
    print("|---|---|---|---|---|---|")
    for name, d in control["designs"].items():
        for model, runs in d["simulation"].items():
            m = runs["disturbed"]["metrics"]
            print(
                f"| {name} | {model} | {fmt(m['settling_time'])} | {m['overshoot']:.3g} | "
                f"{fmt(m['disturbance_rejection_time'])} | {m['peak_u']:.4g} |"
            )
    robust = control["designs"]["robust"]["robust"]
    plant, reduction = reduced(problem)
    reps = []
    for _ in range(5):
        t = time.perf_counter()
        control_stage(problem, plant, reduction)
        reps.append(time.perf_counter() - t)
    print(
        f"\nrobust design (cvxpy {robust['solver']}, {robust['grid_points']} frequencies, status {robust['status']}): "
        f"{robust['seconds']:.3f} s inside the pipeline"
    )
    print(f"control stage (every design and its margins on every model): median {np.median(reps):.3f} s over 5 runs")
    print(f"whole solve including the Table 1 GA: {total:.2f} s")


def reduced(problem):
    from studio.reduction import reduce_model
    from studio.workflows.check import prepare_plant

    plant, hom = prepare_plant(problem)
    spec = problem.reduction.model_copy(update={"ga": problem.reduction.ga.model_copy(update={"generations": 60})})
    return plant, reduce_model(plant.hom, hom.hankel_singular_values, spec)


def control_stage(problem, plant, reduction):
    """The control stage alone (designs and margins), on an already reduced model."""
    from studio.control import Models, design_controllers
    from studio.plant import zoh

    ts = problem.control.sampling_time
    models = Models(
        hom=plant.hom,
        hom_d=zoh(plant.hom, ts),
        rom=reduction.rom,
        rom_d=zoh(reduction.rom, ts),
        published={"paper": zoh(reduction.baselines["paper"].tf, ts)},
    )
    return design_controllers(problem.control, models)


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
