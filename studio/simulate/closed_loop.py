"""Sampled-data closed-loop simulation: a continuous plant behind a ZOH, a discrete RST controller.

Per sample k the controller computes

    S(q^-1) u_k = T(q^-1) y*_k - R(q^-1) y_m,k,     y* = (Bm/Am) r,

from the measured output y_m,k = y(t_k) + d(t_k) + noise_k; u is held over [t_k, t_{k+1}) and the
plant state is propagated exactly (matrix exponential) at ``substeps`` points inside each
period, so the inter-sample output is exact, not interpolated.

The output disturbance is a step of ``size x reference`` added to the plant output at
``time`` (the paper's "10% of the plant input" is read as 10% of the reference amplitude,
the input of the closed loop).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from studio.control.analysis.settling import Settling
from studio.control.design.rst import RST
from studio.plant.discrete import DiscretePlant
from studio.plant.realisation import modal_realisation
from studio.plant.transfer import TransferFunction


@dataclass(frozen=True)
class Simulation:
    t: np.ndarray  # fine grid
    y: np.ndarray  # plant output plus disturbance, on the fine grid
    u: np.ndarray  # held control, on the fine grid
    reference: np.ndarray  # r, on the fine grid
    y_star: np.ndarray  # reference model output, at the samples
    t_samples: np.ndarray
    y_samples: np.ndarray  # measured output at the samples
    u_samples: np.ndarray
    extra: dict  # other plant signals driven by u (e.g. actuator extension), on the fine grid


@dataclass(frozen=True)
class Metrics:
    settling_time: float | None  # s: the reference step within 2 % of it about its final value, for ever after
    overshoot: float  # %, about the final value, before the disturbance
    steady_state_error: float  # r - y at the end of the undisturbed stretch
    final_error: float  # r - y at the end of the run
    disturbance_rejection_time: float | None  # s after the disturbance: within 2 % of its size, for ever after
    peak_u: float
    intersample_ripple: float  # max |y(t) - linear interpolation of the sampled y|: what the samples hide
    settling_note: str | None = None  # why settling_time is None
    rejection_note: str | None = None
    final_value: float | None = None


class _ZohPropagator:
    """x(t_k + tau_j) for the sub-sample times tau_j: x_j = Phi_j x + G_old_j u_old + G_new_j u_new.

    ``theta`` is the fractional part of a plant input delay: over [t_k, t_k + theta) the plant
    still sees the previous held value u_old, then u_new (exact, no interpolation).
    """

    def __init__(self, tf: TransferFunction, sampling_time: float, substeps: int, theta: float = 0.0):
        ss = modal_realisation(tf)
        n = ss.A.shape[0]
        self.C, self.D, self.n = ss.C, ss.D, n
        self.theta = theta
        self.taus = [sampling_time * j / substeps for j in range(1, substeps + 1)]

        def step(tau):
            M = np.zeros((n + 1, n + 1))
            M[:n, :n], M[:n, n:] = ss.A * tau, ss.B * tau
            E = scipy.linalg.expm(M)
            return E[:n, :n], E[:n, n]

        self.phis, self.g_old, self.g_new = [], [], []
        phi_theta, gamma_theta = step(theta)
        for tau in self.taus:
            phi, gamma = step(tau)
            self.phis.append(phi)
            if tau <= theta:
                self.g_old.append(gamma)
                self.g_new.append(np.zeros(n))
            else:
                phi_rest, gamma_rest = step(tau - theta)
                self.g_old.append(phi_rest @ gamma_theta)
                self.g_new.append(gamma_rest)
        self.gammas = self.g_new  # without a fractional delay, the usual ZOH input matrices

    _cache: dict = {}

    @classmethod
    def of(cls, tf: TransferFunction, sampling_time: float, substeps: int, theta: float = 0.0) -> _ZohPropagator:
        """The propagator of (plant, sampling time, substeps, theta), built once per process: every
        design and scenario simulated on the same plant shares its matrix exponentials."""
        given = tf.ss[0].tobytes() + tf.ss[2].tobytes() if tf.ss is not None else b""  # a state space: its own matrices
        key = (tf.num.tobytes(), tf.den.tobytes(), given, float(sampling_time), int(substeps), float(theta))
        if key not in cls._cache:
            if len(cls._cache) >= 64:
                cls._cache.pop(next(iter(cls._cache)))
            cls._cache[key] = cls(tf, sampling_time, substeps, theta)
        return cls._cache[key]

    def states(self, x, u_old, u_new):
        return [phi @ x + go * u_old + gn * u_new for phi, go, gn in zip(self.phis, self.g_old, self.g_new)]

    def applied(self, j, u_old, u_new):
        return u_old if self.taus[j] <= self.theta else u_new


class _SampledPropagator:
    """x_{k+1} = A x_k + B u_k of a plant given in discrete time (its delay is the caller's): one
    step per sample, nothing between samples to show."""

    def __init__(self, plant: DiscretePlant):
        A, B, C, D = plant.rational.state_space()
        self.A, self.B, self.C, self.D, self.n = A, B[:, 0], C, float(D), A.shape[0]
        self.theta = 0.0
        self.phis = [A]
        self.taus = [plant.sampling_time]

    def states(self, x, u_old, u_new):
        return [self.A @ x + self.B * u_new]

    def applied(self, j, u_old, u_new):
        return u_new


def simulate(
    controller: RST,
    plant: TransferFunction | DiscretePlant,
    sampling_time: float,
    duration: float,
    reference: float,
    disturbance: tuple[float, float] | None,
    noise_std: float = 0.0,
    rng: np.random.Generator | None = None,
    delay: int = 0,
    outputs: dict[str, TransferFunction] | None = None,
    substeps: int = 10,
    plant_delay: float = 0.0,
    disturbance_filter: np.ndarray | None = None,
) -> Simulation:
    """Simulate the loop; ``outputs`` are further transfer functions from u to show (e.g. y_a).

    ``delay`` is the controller's delay in samples (``control.delay``); ``plant_delay`` a
    continuous input delay of the plant in seconds (``plant.delay``); ``disturbance_filter`` the
    plant's A (ascending q^-1): the disturbance step is filtered by 1/A at the samples and held
    between them (an identified model's noise), else it is a step at the output.
    """
    n_samples = int(round(duration / sampling_time))
    d_plant = int(np.floor(plant_delay / sampling_time + 1e-12))
    theta = max(plant_delay - d_plant * sampling_time, 0.0)
    if theta <= 1e-12 * sampling_time:
        theta = 0.0
    delay = delay + d_plant
    if isinstance(plant, DiscretePlant):  # given in discrete time: its own recursion, the samples only
        prop: _ZohPropagator | _SampledPropagator = _SampledPropagator(plant)
    else:
        prop = _ZohPropagator.of(plant, sampling_time, substeps, theta)
    extras = {
        name: _ZohPropagator.of(tf, sampling_time, substeps, theta)
        for name, tf in (outputs or {}).items()
        if not isinstance(plant, DiscretePlant)
    }
    x = np.zeros(prop.n)
    x_extra = {name: np.zeros(p.n) for name, p in extras.items()}
    R, S, T = (np.asarray(p, float) for p in (controller.R, controller.S, controller.T))
    Am, Bm = np.asarray(controller.Am, float), np.asarray(controller.Bm, float)
    noise = (rng.standard_normal(n_samples) * noise_std) if noise_std > 0 and rng is not None else np.zeros(n_samples)

    t_k = np.arange(n_samples) * sampling_time
    held = None
    if disturbance is not None and disturbance_filter is not None:
        steps = np.where(t_k >= disturbance[0] - 1e-12, disturbance[1] * reference, 0.0)
        held = _filter(np.ones(1), np.asarray(disturbance_filter, float), steps)

    def dist(t):
        if disturbance is None:
            return np.zeros_like(t)
        time, size = disturbance
        if held is not None:  # the sample's value, held until the next one
            k = np.clip(np.floor(t / sampling_time + 1e-9).astype(int), 0, n_samples - 1)
            return held[k]
        return np.where(t >= time - 1e-12, size * reference, 0.0)

    r_k = np.full(n_samples, reference)
    y_star = _filter(Bm, Am, r_k)
    u_hist = np.zeros(n_samples + delay)
    y_meas = np.zeros(n_samples)
    t_fine: list[float] = []
    y_fine: list[float] = []
    u_fine: list[float] = []
    extra_fine: dict[str, list[float]] = {name: [] for name in extras}
    y_now = float((prop.C @ x)[0]) if prop.n else 0.0
    for k in range(n_samples):
        y_meas[k] = y_now + dist(np.array([t_k[k]]))[0] + noise[k]
        # S u_k = T y*_k - R y_k, S(0) = 1 (u_hist[k] is u_k; the delay shifts its use)
        acc = _dot_past(T, y_star, k) - _dot_past(R, y_meas, k)
        acc -= sum(S[i] * u_hist[k - i] for i in range(1, S.size) if k - i >= 0)
        u_hist[k] = acc / S[0]
        u_applied = u_hist[k - delay] if k - delay >= 0 else 0.0
        u_before = u_hist[k - delay - 1] if k - delay - 1 >= 0 else 0.0
        for j, xj in enumerate(prop.states(x, u_before, u_applied)):
            tj = t_k[k] + sampling_time * (j + 1) / len(prop.phis)
            u_now = prop.applied(j, u_before, u_applied)
            t_fine.append(tj)
            y_fine.append(float((prop.C @ xj)[0]) + prop.D * u_now)
            u_fine.append(u_now)
        for name, p in extras.items():
            xs = p.states(x_extra[name], u_before, u_applied)
            for j, xj in enumerate(xs):
                extra_fine[name].append(float((p.C @ xj)[0]) + p.D * p.applied(j, u_before, u_applied))
            x_extra[name] = xs[-1]
        x = prop.states(x, u_before, u_applied)[-1]
        y_now = float((prop.C @ x)[0]) + prop.D * u_applied
    t_out = np.concatenate([[0.0], np.array(t_fine)])
    y_out = np.concatenate([[0.0], np.array(y_fine)]) + dist(t_out)
    u_out = np.concatenate([[u_hist[0] if delay == 0 else 0.0], np.array(u_fine)])
    extra = {name: np.concatenate([[0.0], np.array(v)]) for name, v in extra_fine.items()}
    return Simulation(
        t=t_out,
        y=y_out,
        u=u_out,
        reference=np.full(t_out.size, reference),
        y_star=y_star,
        t_samples=t_k,
        y_samples=y_meas,
        u_samples=u_hist[:n_samples],
        extra=extra,
    )


def _dot_past(p, signal, k):
    return sum(p[i] * signal[k - i] for i in range(p.size) if k - i >= 0)


def _filter(b, a, x):
    """y = (b/a) x for polynomials in q^-1 (a(0) = 1)."""
    y = np.zeros_like(x)
    for k in range(x.size):
        y[k] = _dot_past(b, x, k) - sum(a[i] * y[k - i] for i in range(1, a.size) if k - i >= 0)
    return y


def metrics(
    sim: Simulation,
    disturbance_time: float | None,
    sampling_time: float,
    tracking: Settling,
    rejection: Settling | None,
) -> Metrics:
    """Settling and rejection against the true steady state (``tracking`` and ``rejection``: the
    loop's own step responses, :func:`studio.control.analysis.settling.settle`), overshoot about the final
    value, the window's errors, the control peak and the inter-sample ripple."""
    r = sim.reference[0]
    t_end_clean = disturbance_time if disturbance_time is not None else sim.t[-1] + 1
    clean = sim.t < t_end_clean
    err = sim.y - sim.reference
    final = tracking.final if np.isfinite(tracking.final) else r
    scale = abs(final) if final else abs(r)
    peak = max(float(np.max(sim.y[clean])), float(np.max(tracking.samples)) if tracking.samples.size else -np.inf)
    overshoot = float(max(0.0, (peak - final) / scale * 100)) if scale else 0.0
    y_sampled = np.interp(sim.t_samples, sim.t, sim.y)
    between = np.interp(sim.t, sim.t_samples, y_sampled)
    return Metrics(
        settling_time=tracking.time,
        overshoot=overshoot,
        steady_state_error=float(-err[clean][-1]),
        final_error=float(-err[-1]),
        disturbance_rejection_time=rejection.time if rejection is not None else None,
        peak_u=float(np.max(np.abs(sim.u))),
        intersample_ripple=float(np.max(np.abs(sim.y - between)[sim.t <= sim.t_samples[-1]])),
        settling_note=tracking.reason,
        rejection_note=rejection.reason if rejection is not None else None,
        final_value=float(final),
    )
