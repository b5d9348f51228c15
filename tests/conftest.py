from pathlib import Path

import numpy as np
import pytest
import yaml

from studio.plant import TransferFunction

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"

# Paper eq. (5), as printed.
EQ5_NUM = [1.135e4, 1.135e7, 1.897e9, 1.897e12]
EQ5_DEN = [1, 122.1, 2.175e5, 2.421e7, 8.836e8, 4.288e9, 1.046e11, 1.167e11, 3.271e10]


@pytest.fixture
def eq5() -> TransferFunction:
    return TransferFunction.from_coefficients(EQ5_NUM, EQ5_DEN)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


def fast_copy(tmp_path: Path, name: str = "antiroll_bar", report: bool = False, **ga) -> Path:
    """A shipped problem with a small GA budget (tests stay fast; full budgets live in benchmarks/),
    and no report unless asked for."""
    data = yaml.safe_load((PROBLEMS / f"{name}.yaml").read_text())
    if not report:
        data["report"] = {"formats": []}
    if "reduction" in data:
        data["reduction"]["ga"] = {
            **data["reduction"].get("ga", {}),
            "population": 40,
            "generations": 40,
            "elite": 4,
            **ga,
        }
    ss = data.get("plant", {}).get("state_space", {})
    if "file" in ss:  # the copy lives elsewhere: the model file by its absolute path
        ss["file"] = str((PROBLEMS / ss["file"]).resolve())
    if ss and "reduction" in data:  # a benchmark model: IPOPT's rounds capped too (its full run is in benchmarks/)
        data["reduction"]["refine"] = {**data["reduction"].get("refine", {}), "max_iterations": 100}
    if (data.get("uncertainty") or {}).get("worst_case"):  # a looser certificate (the 1 % one is in benchmarks/)
        data["uncertainty"]["worst_case"] = {"tolerance": 0.1, "max_seconds": 2}
    for design in data.get("control", {}).get("designs", {}).values():
        if design.get("type") == "synthesis":  # a narrower search, fewer scenarios and held-out plants
            design["scenarios"] = min(design.get("scenarios", 200), 20)
            design["validation_samples"] = min(design.get("validation_samples", 2000), 50)
            nyquist = 3.141592653589793 / data["control"]["sampling_time"]
            frequencies = [nyquist / 100 * (40 ** (k / 4)) for k in range(5)]  # 5 of the default range's values
            design["search"] = {
                **design.get("search", {}),
                "natural_frequencies": frequencies,
                "dampings": [1.0],
                "auxiliary": [0.2],
                "refine": False,
            }
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def strip_timings(value):
    """Results without wall-clock entries, for determinism comparisons."""
    if isinstance(value, dict):
        return {k: strip_timings(v) for k, v in value.items() if k not in ("seconds", "provenance")}
    if isinstance(value, list):
        return [strip_timings(v) for v in value]
    return value


def write_problem(tmp_path: Path, text: str, name: str = "p.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


MINIMAL = """
name: tiny
plant:
  transfer_function:
    num: [1.0]
    den: [1.0, 3.0, 2.0]
"""
