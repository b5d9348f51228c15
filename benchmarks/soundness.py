"""Soundness benchmark (issue 25): certified bounds against dense grids of plants and frequencies.

    python benchmarks/soundness.py [--families 30] [--grid 58] [--frequencies 10000] [--seed 0]

Each family is a random first- or second-order plant with two uncertain coefficients, in a PI
loop stable at its nominal plant. studio certifies its worst-case modulus and delay margins over
the box; then every plant of a grid over the box (``grid``² per family: 30 × 58² ≥ 10⁵ plants)
is evaluated on ``frequencies`` frequencies by an independent zero-order hold (the matrix
exponential of the companion realisation, batched) and its loop analysed: ΔM = min |1 + L| on the
grid, every gain crossover bracketed on the grid and refined by bisection, Δτ = least PM/ω. No
plant may go below a certified bound, every grid loop must be stable where the box is certified
stable, and each critical plant is rebuilt from its parameters. ``tests/robustness`` runs this in
a quick mode.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass

import numpy as np
import scipy.linalg

import studio
from studio.robustness.family import plant_family
from studio.robustness.objectives import Budget
from studio.robustness.stage import worst_case

T = 0.1
CHUNK = 64  # plants evaluated at once on the whole frequency grid


@dataclass(frozen=True)
class Family:
    """``K / den(s)`` with ``den`` monic of order 1 or 2; ``names`` the two uncertain coefficients."""

    num: float
    den: tuple[float, ...]
    names: tuple[str, str]
    relative: tuple[float, float]
    R: np.ndarray
    S: np.ndarray

    def problem(self):
        parameters = {n: {"relative": r} for n, r in zip(self.names, self.relative)}
        return studio.parse_problem(
            {"name": "sound", "plant": {"transfer_function": {"num": [self.num], "den": list(self.den)}},
             "control": {"sampling_time": T, "designs": {"pi": {"type": "given", "model": "hom", "R": list(self.R),
                                                                  "S": list(self.S)}}},
             "uncertainty": {"parameters": parameters}}
        )  # fmt: skip

    def coefficients(self, values: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """(K, den) per plant: arrays of shape (P,) and (P, order + 1)."""
        size = next(iter(values.values())).size
        K = np.full(size, self.num) if "num[0]" not in values else values["num[0]"]
        den = np.tile(np.asarray(self.den, float), (size, 1))
        for name, v in values.items():
            if name.startswith("den["):
                den[:, int(name[4:-1])] = v
        return K, den


def random_family(rng: np.random.Generator) -> Family:
    """A stable first- or second-order plant and a PI loop stable at its nominal plant."""
    if rng.random() < 0.5:
        den: tuple[float, ...] = (1.0, float(rng.uniform(0.3, 3.0)))
        num, names = float(rng.uniform(0.5, 2.0)), ("num[0]", "den[1]")
    else:
        w, zeta = rng.uniform(0.5, 4.0), rng.uniform(0.1, 0.9)
        den, names = (1.0, float(2 * zeta * w), float(w * w)), ("den[1]", "den[2]")
        num = float(rng.uniform(0.5, 2.0) * w * w)
    relative = (float(rng.uniform(0.05, 0.3)), float(rng.uniform(0.05, 0.3)))
    S = np.array([1.0, -1.0])
    while True:
        gain = rng.uniform(0.05, 0.6) / (num / den[-1])
        R = np.array([gain, -gain * rng.uniform(0.5, 0.95)])
        family = Family(num, den, names, relative, R, S)
        if np.all(grid_stable(family, 9)):  # an unstable box's certified bound is 0: nothing to test
            return family


def _grid(family: Family, grid: int) -> np.ndarray:
    lows = [v * (1 - r) for v, r in zip(_nominal(family), family.relative)]
    highs = [v * (1 + r) for v, r in zip(_nominal(family), family.relative)]
    mesh = np.meshgrid(*[np.linspace(lo, hi, grid) for lo, hi in zip(lows, highs)], indexing="ij")
    return np.stack([m.ravel() for m in mesh], -1)


def grid_stable(family: Family, grid: int) -> np.ndarray:
    K, den = family.coefficients(dict(zip(family.names, _grid(family, grid).T)))
    return stable_loops(*sampled(K, den), family.R, family.S)


def _nominal(family: Family) -> list[float]:
    return [family.num if n == "num[0]" else family.den[int(n[4:-1])] for n in family.names]


def sampled(K: np.ndarray, den: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Φ, Γ, C) of the ZOH of each K/den(s), by the matrix exponential of [[A, B], [0, 0]]·T."""
    n = den.shape[1] - 1
    M = np.zeros((K.size, n + 1, n + 1))
    M[:, n - 1, :n] = -den[:, :0:-1]  # companion form: x_n' = -a_n x_1 - ... - a_1 x_n + u
    for i in range(n - 1):
        M[:, i, i + 1] = 1.0
    M[:, n - 1, n] = 1.0
    E = scipy.linalg.expm(M * T)
    C = np.zeros((K.size, n))
    C[:, 0] = K
    return E[:, :n, :n], E[:, :n, n], C


def responses(Phi, Gamma, C, w: np.ndarray) -> np.ndarray:
    """G_d(e^{jωT}) = C (zI − Φ)^{-1} Γ, shape (P, F); ``w`` of shape (F,) or (P, F)."""
    z = np.exp(1j * np.asarray(w) * T)
    z = np.broadcast_to(z, (Phi.shape[0], z.shape[-1]))
    n = Phi.shape[1]
    if n == 1:
        return C[:, :1] * Gamma[:, :1] / (z - Phi[:, 0, :1])
    a, b, c, d = (Phi[:, i, j][:, None] for i, j in ((0, 0), (0, 1), (1, 0), (1, 1)))
    det = (z - a) * (z - d) - b * c
    x1 = ((z - d) * Gamma[:, :1] + b * Gamma[:, 1:2]) / det  # first row of the inverse times Γ
    return C[:, :1] * x1


def loop(Phi, Gamma, C, R, S, w) -> np.ndarray:
    q = np.exp(-1j * np.asarray(w) * T)
    return responses(Phi, Gamma, C, w) * np.polyval(R[::-1], q) / np.polyval(S[::-1], q)


def stable_loops(Phi, Gamma, C, R, S) -> np.ndarray:
    """Whether each closed loop is stable: the eigenvalues of its sampled state-space closed loop."""
    n = Phi.shape[1]
    # controller state (integrator form): u_k = -(r0 y_k + r1 y_{k-1}) + u_{k-1} (S = 1 - q^-1)
    # state [x_k, u_{k-1}, y_{k-1}]: x_{k+1} = Φ x_k + Γ u_k, u_k = u_{k-1} - r0 C x_k - r1 y_{k-1}
    r0, r1 = R
    P = Phi.shape[0]
    A = np.zeros((P, n + 2, n + 2))
    u_row = np.concatenate([-r0 * C, np.ones((P, 1)), -r1 * np.ones((P, 1))], axis=1)
    A[:, :n, :n] = Phi
    A[:, :n, :] += Gamma[:, :, None] * u_row[:, None, :]
    A[:, n, :] = u_row
    A[:, n + 1, :n] = C
    return np.max(np.abs(np.linalg.eigvals(A)), axis=1) < 1


def grid_margins(family: Family, grid: int, frequencies: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(points, ΔM, Δτ, stable) of every plant of a grid × grid over the family's box."""
    points = _grid(family, grid)
    w = np.linspace(math.pi / T / frequencies, math.pi / T, frequencies)
    margins, delays, stable = (np.empty(len(points)) for _ in range(3))
    for start in range(0, len(points), CHUNK):
        chunk = points[start : start + CHUNK]
        K, den = family.coefficients(dict(zip(family.names, chunk.T)))
        Phi, Gamma, C = sampled(K, den)
        L = loop(Phi, Gamma, C, family.R, family.S, w)
        part = slice(start, start + len(chunk))
        margins[part] = np.min(np.abs(1 + L), axis=1)
        delays[part] = _least_delays(Phi, Gamma, C, family.R, family.S, w, np.log(np.abs(L)))
        stable[part] = stable_loops(Phi, Gamma, C, family.R, family.S)
    return points, margins, delays, stable.astype(bool)


def _least_delays(Phi, Gamma, C, R, S, w, log_gain) -> np.ndarray:
    """Least PM/ω over each loop's gain crossovers: brackets on the grid, 50 bisection steps."""
    plant, k = np.nonzero(np.signbit(log_gain[:, :-1]) != np.signbit(log_gain[:, 1:]))
    out = np.full(Phi.shape[0], np.inf)
    if not plant.size:
        return out
    lo, hi = w[k], w[k + 1]
    sub = (Phi[plant], Gamma[plant], C[plant])
    sign_lo = np.signbit(log_gain[plant, k])
    for _ in range(50):
        mid = (lo + hi) / 2
        s = np.signbit(np.log(np.abs(loop(*sub, R, S, mid[:, None])[:, 0])))
        left = s == sign_lo
        lo, hi = np.where(left, mid, lo), np.where(left, hi, mid)
    crossing = (lo + hi) / 2
    L = loop(*sub, R, S, crossing[:, None])[:, 0]
    pm = np.mod(np.angle(L) + math.pi, 2 * math.pi)
    pm = np.where(pm == 0, 2 * math.pi, pm)  # PM in (0, 2π]
    np.minimum.at(out, plant, pm / crossing)
    return out


def check(family: Family, grid: int, frequencies: int, tolerance: float, max_seconds: float, max_boxes: int) -> dict:
    """One family: its certified bounds, the grid's least margins, and the critical plants rebuilt."""
    problem = family.problem()
    f = plant_family(problem)
    t0 = time.perf_counter()
    case = worst_case(f, family.R, family.S, 0, T, Budget(tolerance, max_boxes, max_seconds))
    seconds = time.perf_counter() - t0
    points, margins, delays, stable = grid_margins(family, grid, frequencies)
    m, tau = case.modulus_margin, case.delay_margin
    critical = np.array([[m.critical.parameters[n] for n in family.names]])
    K, den = family.coefficients(dict(zip(family.names, critical.T)))
    rebuilt = float(np.abs(1 + loop(*sampled(K, den), family.R, family.S, np.array([m.critical.frequency])))[0, 0])
    return {
        "certified_modulus": m.lower,
        "attained_modulus": m.upper,
        "grid_modulus": float(np.min(np.where(stable, margins, 0.0))),
        "rebuilt_modulus": rebuilt,  # |1 + L| of the critical plant at its frequency
        "certified_delay": tau.lower,
        "attained_delay": tau.upper,
        "grid_delay": float(np.min(np.where(stable, delays, 0.0))),
        "stable_over_box": case.stable_over_box,
        "all_grid_stable": bool(np.all(stable)),
        "plants": len(points),
        "seconds": seconds,
    }


def violations(r: dict) -> list[str]:
    """What a family's result contradicts; empty when sound."""
    out = []
    slack = 1 - 1e-9  # the reference's own rounding
    if r["stable_over_box"] and not r["all_grid_stable"]:
        out.append("a grid plant is unstable in a box certified stable")
    if r["grid_modulus"] < r["certified_modulus"] * slack:
        out.append(f"grid ΔM {r['grid_modulus']:.9g} below the certified {r['certified_modulus']:.9g}")
    if r["certified_delay"] is not None and r["grid_delay"] < r["certified_delay"] * slack:
        out.append(f"grid Δτ {r['grid_delay']:.9g} below the certified {r['certified_delay']:.9g}")
    if abs(r["rebuilt_modulus"] - r["attained_modulus"]) > 1e-9 + 1e-7 * r["attained_modulus"]:
        out.append(f"the critical plant rebuilt has |1 + L| = {r['rebuilt_modulus']:.9g} at its frequency, "
                   f"not the attained {r['attained_modulus']:.9g}")  # fmt: skip
    return out


def run(families: int, grid: int, frequencies: int, seed: int, tolerance: float = 0.01, max_seconds: float = 20.0,
        max_boxes: int = 40_000) -> list[dict]:  # fmt: skip
    """Every family's :func:`check`; a smaller budget gives looser bounds, which must hold all the same."""
    rng = np.random.default_rng(seed)
    return [check(random_family(rng), grid, frequencies, tolerance, max_seconds, max_boxes) for _ in range(families)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--families", type=int, default=30)
    parser.add_argument("--grid", type=int, default=58)
    parser.add_argument("--frequencies", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--tolerance", type=float, default=0.01)
    args = parser.parse_args()
    t0 = time.perf_counter()
    results = run(args.families, args.grid, args.frequencies, args.seed, args.tolerance)
    print("family  ΔM certified  grid min   attained   Δτ certified  grid min   attained   B&B s")
    bad = 0
    for i, r in enumerate(results):
        problems = violations(r)
        bad += bool(problems)
        print(
            f"{i:6d}  {r['certified_modulus']:.6f}    {r['grid_modulus']:.6f}   {r['attained_modulus']:.6f}   "
            f"{_f(r['certified_delay'])}      {_f(r['grid_delay'])}   {_f(r['attained_delay'])}   {r['seconds']:.1f}"
            + ("  " + "; ".join(problems) if problems else "")
        )
    plants = sum(r["plants"] for r in results)
    print(f"{len(results)} families, {plants} plants × {args.frequencies} frequencies, {bad} unsound, "
          f"{time.perf_counter() - t0:.0f} s")  # fmt: skip


def _f(x) -> str:
    return "   ∞    " if x is None or not math.isfinite(x) else f"{x:.6f}"


if __name__ == "__main__":
    from record import run_recorded

    run_recorded(main, __file__)
