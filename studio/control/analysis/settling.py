"""The settling rule every time-domain figure of studio uses, against the true steady state.

A step response of a stable discrete system x+ = M x + b u, y = c x + d u (x_0 = 0, u = 1) is

    y_k = y_inf - c M^k (I - M)^-1 b,   y_inf = c (I - M)^-1 b + d,

so its final value is the DC gain, and from any sample K on |y_k - y_inf| <= sqrt(e' Q e), with
e = x_K - x_inf and Q the observability Gramian (the deviation's energy bounds each of its terms). The settling time is the last exit from a band of
``SETTLING_BAND`` times the step that causes the response, about y_inf: the response is computed
sample by sample until the tail bound is inside the band, so the exit found is the last one for
ever after. A response the bound does not bring inside the band within ``MAX_SAMPLES`` samples
is not settled, and says so: it is never reported as settled.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SETTLING_BAND = 0.02
MAX_SAMPLES = 200_000
MODAL_CONDITION = 1e8  # eigenvectors up to this condition number: the modal tail bound is used too


def last_exit(t, err, band):
    """The time after which |err| stays within ``band``; None if it is outside at the end.

    >>> last_exit(np.arange(4.0), np.array([1.0, 0.5, 0.01, 0.0]), 0.02)
    2.0
    """
    outside = np.nonzero(np.abs(err) > band)[0]
    if not outside.size:
        return float(t[0])
    last = outside[-1]
    if last == t.size - 1:
        return None
    return float(t[last + 1])


@dataclass(frozen=True)
class Settling:
    """When a step response settles about its true final value.

    ``time`` (s after the step) is None where it has not settled within ``horizon`` s, with
    ``reason``; ``band`` is absolute (``SETTLING_BAND`` x the step); ``samples`` is the
    response at the sampling instants over the horizon decided on.
    """

    time: float | None
    final: float
    band: float
    horizon: float
    reason: str | None
    samples: np.ndarray


@dataclass(frozen=True)
class StepSystem:
    """A stable discrete SISO system (x+ = M x + b u, y = c x + d u) driven by a unit step."""

    M: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: float

    @property
    def steady_state(self) -> np.ndarray:
        """x_inf = (I - M)^-1 b, the state the unit step settles to."""
        cached = self.__dict__.get("_steady")
        if cached is None:
            cached = np.linalg.solve(np.eye(self.M.shape[0]) - self.M, self.b) if self.M.size else np.zeros(0)
            object.__setattr__(self, "_steady", cached)
        return cached

    @property
    def final(self) -> float:
        """y_inf = c (I - M)^-1 b + d: the DC gain."""
        return float(self.c @ self.steady_state + self.d) if self.M.size else float(self.d)

    def _gramian(self) -> np.ndarray:
        cached = self.__dict__.get("_gramian_q")
        if cached is None:
            import scipy.linalg

            cached = scipy.linalg.solve_discrete_lyapunov(self.M.T, np.outer(self.c, self.c))
            object.__setattr__(self, "_gramian_q", cached)
        return cached

    def _eigen(self) -> tuple[np.ndarray, float] | None:
        """(c V, V) of the eigenvectors V where they are well conditioned, else None."""
        cached = self.__dict__.get("_eigen_cv", False)
        if cached is False:
            _, V = np.linalg.eig(self.M)
            cached = (self.c @ V, V) if np.linalg.cond(V) <= MODAL_CONDITION else None
            object.__setattr__(self, "_eigen_cv", cached)
        return cached

    def tail_bound(self, x: np.ndarray) -> float:
        """A bound of |y_j - y_inf| for every j >= k, from the state x_k, e = x_k - x_inf.

        The smaller of two: with Q the observability Gramian (M' Q M - Q = -c' c),
        sum_j (y_{k+j} - y_inf)^2 = e' Q e, so no one term exceeds sqrt(e' Q e) (any stable M);
        and, where the eigenvectors V are well conditioned, the modes' envelopes
        sum_i |c v_i| |(V^-1 e)_i| (tighter for a lightly damped response, whose energy is
        spread over many samples)."""
        if not self.M.size:
            return 0.0
        e = x - self.steady_state
        bound = float(np.sqrt(max(e @ self._gramian() @ e, 0.0)))
        eigen = self._eigen()
        if eigen is not None:
            cV, V = eigen
            bound = min(bound, float(np.sum(np.abs(cV) * np.abs(np.linalg.solve(V, e.astype(complex))))))
        return bound

    def slowest_mode(self) -> tuple[complex | None, float]:
        """The pole of largest modulus p and the size of its mode in the unit step at k = 0,
        |c P x_inf| with P the spectral projector onto p and the poles within a tenth of |1 - p| of
        it and its conjugate (a near-repeated pole's own amplitudes are ill-determined, their sum is not): by a
        reordered Schur form decoupled by a Sylvester solve. (None, 0) for no state."""
        if not self.M.size:
            return None, 0.0
        import scipy.linalg

        poles = np.linalg.eigvals(self.M)
        p = complex(poles[int(np.argmax(np.abs(poles)))])
        radius = 0.1 * abs(1 - p) + 1e-12
        near = lambda z: abs(z - p) <= radius or abs(z - p.conjugate()) <= radius  # noqa: E731  (a pair as one mode)
        T, Z, s = scipy.linalg.schur(self.M.astype(complex), output="complex", sort=near)
        y = Z.conj().T @ self.steady_state
        if s < T.shape[0]:
            X = scipy.linalg.solve_sylvester(T[:s, :s], -T[s:, s:], -T[:s, s:])
            part = y[:s] - X @ y[s:]
        else:
            part = y[:s]
        return p, float(abs(self.c @ (Z[:, :s] @ part)))

    def response(self, samples: int, block: int = 1024) -> tuple[np.ndarray, np.ndarray]:
        """y_0 ... y_{samples-1} of the unit step and the state x_samples.

        In blocks of ``block`` samples, y_{k+j} = c M^j x_k + s_j (s the step response from rest)
        and x_{k+L} = M^L x_k + g_L; where the rounding of those products could exceed
        :data:`BLOCK_ACCURACY` of the response's size (a loop whose M^j grows far before it decays,
        such as clustered poles near z = 1), the block is stepped sample by sample instead.
        """
        n = self.M.shape[0]
        if n == 0:
            return np.full(samples, self.d), np.zeros(0)
        L = min(block, samples)
        rows = np.empty((L, n))
        s = np.empty(L)
        row, g = self.c.astype(float).copy(), np.zeros(n)
        for j in range(L):
            rows[j], s[j] = row, self.c @ g + self.d
            row, g = row @ self.M, self.M @ g + self.b
        ML = np.linalg.matrix_power(self.M, L)
        growth = (
            n * np.finfo(float).eps * max(float(np.abs(rows).sum(axis=1).max()), float(np.abs(ML).sum(axis=1).max()))
        )
        y = np.empty(samples)
        x = np.zeros(n)
        size = float(np.max(np.abs(s)))
        for start in range(0, samples, L):
            m = min(L, samples - start)
            if growth * float(np.max(np.abs(x))) > BLOCK_ACCURACY * max(size, 1e-300):
                y[start : start + m], x = self._stepped(x, m)
            else:
                y[start : start + m] = (rows @ x + s)[:m]
                x = ML @ x + g if m == L else self._stepped(x, m)[1]
            size = max(size, float(np.max(np.abs(y[start : start + m]))))
        return y, x

    def _stepped(self, x: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray]:
        """m samples from the state x, one step at a time, and the state after them."""
        y = np.empty(m)
        for j in range(m):
            y[j] = self.c @ x + self.d
            x = self.M @ x + self.b
        return y, x


BLOCK_ACCURACY = 1e-10  # the blocked products' rounding, relative to the response's largest value so far


def settle(
    system: StepSystem,
    step: float,
    sampling_time: float,
    band: float = SETTLING_BAND,
    at_least: int = 0,
    max_samples: int = MAX_SAMPLES,
) -> Settling:
    """The settling of ``step`` x the unit step of ``system`` about its final value.

    Examples
    --------
    >>> s = StepSystem(np.array([[0.5]]), np.array([1.0]), np.array([0.5]), 0.0)  # y_k = 1 - 0.5^k
    >>> r = settle(s, 1.0, 0.1)
    >>> round(r.final, 12), round(r.time, 12)   # 0.5^6 = 0.0156 is the first sample within 0.02
    (1.0, 0.6)
    """
    size = abs(step) * band
    unstable = system.M.size and np.max(np.abs(np.linalg.eigvals(system.M))) >= 1
    if unstable:
        return Settling(None, float("nan"), size, 0.0, "the closed loop is unstable", np.empty(0))
    final = system.final * step
    n = max(int(at_least), 64)
    while True:
        y, x = system.response(n)
        inside = system.tail_bound(x) * abs(step) <= size
        if inside or n >= max_samples:
            break
        n = min(2 * n, max_samples)
    y = y * step
    t = np.arange(n) * sampling_time
    if inside:  # every sample from n on is within the band: the last exit is among the first n
        exit_time = last_exit(t, y - final, size)
        return Settling(n * sampling_time if exit_time is None else exit_time, final, size, n * sampling_time, None, y)
    pole, _ = system.slowest_mode()
    tau = -sampling_time / np.log(abs(pole)) if pole is not None and 0 < abs(pole) < 1 else float("nan")
    reason = (
        f"not within ±{band * 100:g} % of the step about its final value {final:.6g} after {n * sampling_time:.6g} s "
        f"(slowest closed-loop pole |z| = {abs(pole) if pole is not None else 0:.6g}, τ = {tau:.4g} s)"
    )
    return Settling(None, final, size, n * sampling_time, reason, y)
