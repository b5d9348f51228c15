"""The pipeline: a validated problem in, the results mapping out.

Each stage is a library function returning a frozen result; this module only sequences
them and lays their results out under the public results.json keys.
"""

from __future__ import annotations

import platform
import time
from collections.abc import Callable
from importlib import metadata

import numpy as np

from studio import __version__
from studio.compare import compare_coefficients
from studio.plant.analysis import HomAnalysis, analyse_hom
from studio.plant.build import Plant, build_plant
from studio.plant.discretise import zoh, zoh_dc_check
from studio.problem import Problem
from studio.problem.semantics import check_against_plant

# the reduction (casadi) and control (cvxpy) stages are imported when a problem asks for them

Progress = Callable[[str], None]
_DEPENDENCIES = ("numpy", "scipy", "control", "slycot", "casadi", "cvxpy", "pydantic", "matplotlib")


def solve(problem: Problem, source: str = "<problem>", progress: Progress = lambda _: None, on_generation=None) -> dict:
    """Run every stage the problem asks for and return the results mapping.

    ``on_generation(generation, generations, best)`` is called once per GA generation.
    """
    timings: dict[str, float] = {}
    results: dict = {"problem": problem.model_dump(mode="json")}

    with _timed(timings, "plant"):
        progress("building and analysing the high-order model")
        plant, hom = prepare_plant(problem, source)
    results["hom"] = _hom_results(plant.hom, hom, plant.delay)
    checks = [{"stage": "plant", **c} for c in hom.checks]
    if plant.chain is not None:
        results["physical"] = {
            signal: _tf(getattr(plant.chain, signal))
            for signal in ("spool_displacement", "actuator_extension", "output")
        }

    reduction = None
    if problem.reduction is not None:
        from studio.reduction import reduce_model
        from studio.reduction.results import reduction_results

        spec = problem.reduction
        progress(
            f"reducing to order {spec.order} by {spec.criterion.upper()}: GA {spec.ga.population} x {spec.ga.generations}"
            + (", then IPOPT" if spec.refine.enabled else "")
        )
        with _timed(timings, "reduction"):
            reduction = reduce_model(plant.hom, hom.hankel_singular_values, spec, on_generation)
        results["reduction"] = reduction_results(reduction)
        if plant.delay:
            results["reduction"]["notes"].append(
                f"the plant's input delay of {plant.delay:.6g} s is kept exactly by every ROM: a common delay shifts the "
                "impulse-response error in time, so every norm is that of the rational parts"
            )
        checks += [{"stage": "reduction", **c} for c in reduction.checks]

    if problem.control is not None:
        from studio.control import Models, design_controllers
        from studio.control.results import control_results

        ts = problem.control.sampling_time
        with _timed(timings, "discretise"):
            progress(f"ZOH discretisation at Ts = {ts:g} s")
            tau = plant.delay
            hom_d = zoh(plant.hom, ts, tau)
            rom_d = zoh(reduction.rom, ts, tau) if reduction is not None else None
            published_d = {k: zoh(reduction.baselines[k].tf, ts, tau) for k in reduction.published} if reduction else {}
        results["discrete"] = _discrete_results(problem, hom_d, rom_d, published_d, reduction)
        checks.append({"stage": "discretise", "model": "hom", **zoh_dc_check(plant.hom, hom_d)})
        if rom_d is not None:
            checks.append({"stage": "discretise", "model": "rom", **zoh_dc_check(reduction.rom, rom_d)})

        if problem.control.designs:
            progress(f"RST designs: {', '.join(problem.control.designs)}")
            outputs = {}
            if plant.chain is not None:
                outputs = {"actuator_extension": plant.chain.actuator_extension, "roll_moment": plant.chain.roll_moment}
            models = Models(
                hom=plant.hom,
                hom_d=hom_d,
                rom=reduction.rom if reduction is not None else None,
                rom_d=rom_d,
                outputs=outputs,
                published=published_d,
                plant_delay=plant.delay,
            )
            seed = problem.simulation.seed if problem.simulation is not None else 0
            with _timed(timings, "control"):
                control = design_controllers(problem.control, models, problem.simulation, np.random.default_rng(seed))
            results["control"] = control_results(control)

    results["checks"] = checks
    failed = [c for c in checks if c.get("passed") is False]
    if failed:
        progress(f"warning: {len(failed)} failed check(s): " + "; ".join(f"{c['name']} ({c.get('model', c['stage'])})" for c in failed[:5]))
    from studio.paper import paper_comparison

    comparison = paper_comparison(problem, results)
    if comparison:
        results["paper_comparison"] = comparison
    results["provenance"] = _provenance(timings)
    return results


def prepare_plant(problem: Problem, source: str = "<problem>") -> tuple[Plant, HomAnalysis]:
    """Build and analyse the HOM, and check the problem against it (``studio check`` stops here)."""
    plant = build_plant(problem.plant)
    hom = analyse_hom(plant.hom)
    check_against_plant(problem, hom, plant.hom.order, source)
    return plant, hom


def _discrete_results(problem: Problem, hom_d, rom_d, published_d: dict, reduction) -> dict:
    """ZOH models, and the printed section 4.1 coefficients beside them where the file has them."""
    paper = problem.paper
    out = {"sampling_time": hom_d.sampling_time, "hom": {"num": hom_d.num, "den": hom_d.den, "poles": hom_d.poles()}}
    if paper is not None and paper.discrete_hom is not None:
        out["hom"]["paper"] = _printed_against(paper.discrete_hom, hom_d)
    if rom_d is not None:
        out["rom"] = {"model": reduction.rom_name, "num": rom_d.num, "den": rom_d.den, "poles": rom_d.poles(), "zeros": rom_d.zeros()}
        if paper is not None and paper.discrete_rom is not None:
            # the printed ROM is the paper's eq. (9) discretised: compare like with like when the file has it
            own = published_d.get("paper", rom_d)
            out["rom"]["paper"] = {
                **_printed_against(paper.discrete_rom, own),
                "compared_with": "paper ROM eq. (9), discretised by studio" if "paper" in published_d else reduction.rom_name,
            }
    return out


def _printed_against(printed, model) -> dict:
    return {"num": compare_coefficients(printed.num, model.num), "den": compare_coefficients(printed.den, model.den)}


def _hom_results(tf, hom: HomAnalysis, problem_delay: float = 0.0) -> dict:
    m = hom.minimality
    return {
        "num": tf.num,
        "den": tf.den,
        "order": tf.order,
        "poles": hom.poles,
        "zeros": hom.zeros,
        "dc_gain": hom.dc_gain,
        "stable": hom.stable,
        "modes": [
            {"pole": mode.pole, "natural_frequency": mode.natural_frequency, "damping": mode.damping}
            for mode in hom.modes
        ],
        "hankel_singular_values": hom.hankel_singular_values,
        "realisation": hom.realisation.form,
        "realisation_condition": hom.realisation_condition,
        "delay": problem_delay,
        "unstable_order": hom.unstable_order,
        "minimality": {
            "minimal": m.minimal,
            "verdict": m.verdict,
            "pole_zero_distance": m.pole_zero_distance,
            "hsv_ratio": m.hsv_ratio,
            "gramian_condition": m.gramian_condition,
            "naive_ctrb_rank": m.naive_ctrb_rank,
            "naive_ctrb_condition": m.naive_ctrb_condition,
        },
    }


def _tf(tf) -> dict:
    return {"num": tf.num, "den": tf.den}


def _provenance(timings: dict[str, float]) -> dict:
    versions = {}
    for name in _DEPENDENCIES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {
        "studio_version": __version__,
        "python": platform.python_version(),
        "dependencies": versions,
        "seconds": timings,
    }


class _timed:
    def __init__(self, timings: dict, name: str):
        self.timings, self.name = timings, name

    def __enter__(self):
        self.start = time.perf_counter()

    def __exit__(self, *exc):
        self.timings[self.name] = time.perf_counter() - self.start
        return False
