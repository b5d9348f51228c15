"""Well-conditioned state-space realisations of a transfer function.

A companion (``tf2ss``) realisation of a plant whose coefficients span twelve decades, as
eq. (5) does, has a controllability matrix with condition number ~1e31: its ranks and
Gramians are numerical noise. And partial fractions of nearly equal poles lose every digit
(np.roots splits an n-fold root by about eps^(1/n)). Studio therefore starts from a balanced
companion form (or, for a plant given by zeros and poles, a cascade of first- and
second-order sections), reduces it to real Schur form and splits it into modes and dense
clusters by Sylvester decoupling (:mod:`studio.plant.blocks`). Only well-separated poles are
treated as modes; a Jordan-like cluster stays one block.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from studio.plant.blocks import BlockModal, block_modal
from studio.plant.transfer import TransferFunction

UNSTABLE_TOLERANCE = 1e-9  # fallback without a Schur form: Re p > -tol·max|p| is unstable or marginal
MARGIN_FACTOR = 10.0  # safety factor on the first-order eigenvalue error bound
ISOLATED_DEGREE = 200  # the denominators whose roots are isolated in ball arithmetic (under 0.2 s at 200)


def eigenvalue_error_bound(bm: BlockModal):
    """A function giving, for eigenvalues of ``bm``, their computed error bound: a pole counts as
    unstable or marginal only when its real part is within it of zero.

    The bound is first-order perturbation theory on the Schur form the realisation came from:
    ``factor · n · eps · ‖T‖_F · κ(λ)``, κ the eigenvalue's condition number 1/|y^H x|. For the
    eigenvalues of a cluster of ``k`` (a dense block: repeated or clustered poles, where κ
    means nothing) it is at most Hölder's ``(factor · n · eps)^(1/k) · ‖A_block‖_F``, the error of a
    defective eigenvalue of multiplicity k. It never depends on how fast the other poles are (a
    pole at -1e-4 beside one at -1e6 is stable), and it is never above ``1e-9 · max|λ|`` (a
    non-normal realisation, such as a long cascade, makes κ pessimistic).

    Examples
    --------
    >>> g = TransferFunction.from_zpk([], [-1e-4, -1e6], 1.0)
    >>> bool(block_realisation(g).poles.real.max() < -eigenvalue_error_bound(block_realisation(g))(np.array([-1e-4]))[0])
    True
    """
    if bm.schur is None or bm.schur[0].size == 0:
        lam = bm.eigenvalues
        tol = UNSTABLE_TOLERANCE * max(float(np.max(np.abs(lam))) if lam.size else 1.0, 1e-300)
        return lambda values: np.full(np.shape(values), tol)
    T = bm.schur[0]
    w, vl, vr = scipy.linalg.eig(T, left=True, right=True)
    s = np.abs(np.sum(vl.conj() * vr, axis=0)) / (np.linalg.norm(vl, axis=0) * np.linalg.norm(vr, axis=0))
    kappa = 1.0 / np.maximum(s, np.finfo(float).tiny)
    scale = MARGIN_FACTOR * T.shape[0] * np.finfo(float).eps * np.linalg.norm(T)
    tol_w = scale * kappa

    relative = MARGIN_FACTOR * T.shape[0] * np.finfo(float).eps
    # a non-normal realisation (a long cascade of sections) makes kappa pessimistic: the bound is
    # never looser than the old relative rule, so a pole is marginal only where both say so
    ceiling = UNSTABLE_TOLERANCE * max(float(np.max(np.abs(w))), 1e-300)

    def bound(values, cluster: int = 1, scale: float | None = None) -> np.ndarray:
        values = np.asarray(values, complex).ravel()
        if not values.size:
            return np.zeros(0)
        nearest = np.argmin(np.abs(values[:, None] - w[None, :]), axis=1)
        tol = np.minimum(tol_w[nearest], ceiling)
        if cluster > 1:
            return np.minimum(tol, relative ** (1.0 / cluster) * (np.linalg.norm(T) if scale is None else scale))
        return tol

    return bound


@dataclass(frozen=True)
class StateSpace:
    """x' = A x + B u, y = C x + D u (B a column, C a row, D a scalar)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: float
    form: str

    def as_tuple(self) -> tuple:
        return self.A, self.B, self.C, np.array([[self.D]])


def block_realisation(tf: TransferFunction) -> BlockModal:
    """The block-modal realisation of ``tf`` (cached on the transfer function).

    Examples
    --------
    >>> g = TransferFunction.from_coefficients([1.0], [1.0, 2.0, 1.0])  # 1/(s+1)^2
    >>> bm = block_realisation(g)
    >>> [b.A.shape for b in bm.blocks], bm.poles.size
    ([(2, 2)], 0)
    """
    cached = tf.__dict__.get("_block_realisation")
    if cached is None:
        A, B, C, D = source_realisation(tf)
        cached = block_modal(A, B, C, D)
        object.__setattr__(tf, "_block_realisation", cached)
    return cached


def source_realisation(tf: TransferFunction):
    """The realisation the decomposition starts from: the user's state space if given, the zpk
    cascade if known, else the companion form."""
    if tf.ss is not None:
        return tf.ss
    if tf.order == 0:
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), float(tf.num[-1])
    if tf.zpk is not None:
        return _cascade(*tf.zpk)
    return controllable_canonical(tf.num, tf.den)


def controllable_canonical(num, den):
    """The companion realisation of num/den, exactly as given.

    Written here rather than taken from ``scipy.signal.tf2ss``, whose ``normalize`` drops
    numerator coefficients below 1e-14 in absolute value: a plant with a gain of 1e-15 would
    lose its numerator, and results would depend on units.
    """
    num = np.asarray(num, dtype=float)
    den = np.asarray(den, dtype=float)
    a = den / den[0]
    b = np.pad(num / den[0], (a.size - num.size, 0))
    n = a.size - 1
    D = float(b[0])
    A = np.zeros((n, n))
    if n:
        A[0, :] = -a[1:]
        A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    if n:
        B[0, 0] = 1.0
    C = (b[1:] - D * a[1:]).reshape(1, -1)
    return A, B, C, D


def modal_realisation(tf: TransferFunction) -> StateSpace:
    """Real block-diagonal realisation of ``tf``: 1x1 and 2x2 modal blocks, dense clusters.

    Each block's input and output weights have equal norms, so the Gramians are well scaled.

    Examples
    --------
    >>> g = TransferFunction.from_coefficients([1.0], [1.0, 3.0, 2.0])
    >>> modal_realisation(g).A.shape
    (2, 2)
    """
    bm = block_realisation(tf)
    A, B, C, D = bm.state_space()
    form = "block-diagonal (Schur + Sylvester)" if bm.blocks else "modal (Schur + Sylvester)"
    return StateSpace(A, B, C, D, form if tf.order else "static")


@dataclass(frozen=True)
class StableSplit:
    """G = G_stable + G_unstable: the stable part is reduced, the unstable part kept exactly."""

    stable: BlockModal
    unstable: TransferFunction  # strictly proper; 0 when the plant is stable
    unstable_poles: np.ndarray

    @property
    def unstable_order(self) -> int:
        return self.unstable.order if self.unstable_poles.size else 0


def stable_split(tf: TransferFunction) -> StableSplit:
    """Split ``tf`` into its stable part and its unstable (or marginal: integrators) part.

    Examples
    --------
    >>> g = TransferFunction.from_coefficients([1.0], [1.0, 1.0, 0.0])  # 1/(s(s+1)) = 1/s - 1/(s+1)
    >>> split = stable_split(g)
    >>> split.unstable_order, [round(float(c), 12) for c in split.unstable.num]
    (1, [1.0])
    """
    bm = block_realisation(tf)
    bound = eigenvalue_error_bound(bm)
    keep = bm.poles.real < -bound(bm.poles)
    bounded = lambda b: bool(np.all(b.eigenvalues.real < -bound(b.eigenvalues, b.A.shape[0], np.linalg.norm(b.A))))  # noqa: E731
    if np.all(keep) and all(bounded(b) for b in bm.blocks):
        proved = lambda values: np.ones(np.shape(values), bool)  # noqa: E731 - the bounds already say stable
    else:  # only then are the denominator's roots isolated
        proved = _proved_stable(tf)
        keep |= proved(bm.poles)

    def stable_block(b) -> bool:
        return bounded(b) or bool(np.all(proved(b.eigenvalues)))

    blocks_stable = tuple(b for b in bm.blocks if stable_block(b))
    blocks_unstable = tuple(b for b in bm.blocks if not stable_block(b))
    stable = BlockModal(bm.poles[keep], bm.residues[keep], blocks_stable, bm.D, bm.condition)
    unstable_bm = BlockModal(bm.poles[~keep], bm.residues[~keep], blocks_unstable, 0.0)
    if unstable_bm.order == 0:
        return StableSplit(stable, TransferFunction.from_coefficients([0.0], [1.0]), np.empty(0, complex))
    A, B, C, _ = unstable_bm.state_space()
    # SISO: C (sI - A)^-1 B = (det(sI - A + B C) - det(sI - A)) / det(sI - A)
    den = np.real(np.poly(A))
    num = np.real(np.poly(A - B @ C)) - den
    unstable = TransferFunction.from_coefficients(num, den)
    return StableSplit(stable, unstable, unstable_bm.eigenvalues)


def _proved_stable(tf: TransferFunction):
    """For a plant given by its coefficients: a function telling, for computed poles, which are
    proved stable, each matched to a root of the denominator as stored, isolated in ball
    arithmetic (python-flint) with its enclosure strictly left of the imaginary axis.

    The eigenvalue bounds of a realisation are pessimistic where the realisation is non-normal
    (a balanced companion of coefficients spanning decades); the roots of the polynomial itself
    are not. A repeated root (roots cannot be isolated), a degree above
    :data:`ISOLATED_DEGREE`, or a plant given by poles or matrices proves nothing here."""
    never = lambda values: np.zeros(np.shape(values), bool)  # noqa: E731
    if tf.zpk is not None or tf.ss is not None or not 0 < tf.den.size - 1 <= ISOLATED_DEGREE:
        return never
    from flint import acb_poly  # 0.1 s to import: only for a plant given by its coefficients

    try:
        roots = acb_poly([float(c) for c in tf.den[::-1]]).roots()
    except ValueError:  # repeated roots, or not enough precision to isolate them
        return never
    centres = np.array([complex(float(r.real.mid()), float(r.imag.mid())) for r in roots])
    left = np.array([float(r.real.upper()) < 0 for r in roots])

    def proved(values) -> np.ndarray:
        values = np.asarray(values, complex).ravel()
        if not values.size:
            return np.zeros(0, bool)
        nearest = np.argmin(np.abs(values[:, None] - centres[None, :]), axis=1)
        one_to_one = np.unique(nearest).size == nearest.size
        return left[nearest] & one_to_one

    return proved


def companion_realisation(tf: TransferFunction) -> StateSpace:
    """The naive controllable-canonical realisation (as ``tf2ss``), for comparison only."""
    A, B, C, D = controllable_canonical(tf.num, tf.den)
    return StateSpace(A, B, C, D, "companion")


def _cascade(zeros: np.ndarray, poles: np.ndarray, gain: float):
    """Series connection of real first/second-order sections: no polynomial ever expanded."""
    sections = _sections(zeros, poles)
    # each section scaled to unit gain at its own natural frequency, the rest of the gain spread
    # evenly: no state carries 60 decades of gain that the next must undo
    scaled, rest = [], abs(gain)
    for num, den in sections:
        w = abs(den[-1]) ** (1 / (den.size - 1)) if den[-1] != 0 else 1.0
        level = float(abs(np.polyval(num, 1j * w) / np.polyval(den, 1j * w))) or 1.0
        scaled.append((num / level, den))
        rest *= level
    share = rest ** (1 / max(len(sections), 1))
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.array([[np.sign(gain)]])
    for num, den in scaled:
        a, b, c, d = controllable_canonical(num * share, den)
        d = np.array([[d]])
        n0, n1 = A.shape[0], a.shape[0]
        A_new = np.zeros((n0 + n1, n0 + n1))
        A_new[:n0, :n0] = A
        A_new[n0:, :n0] = b @ C
        A_new[n0:, n0:] = a
        B = np.vstack([B, b @ D])
        C = np.hstack([d @ C, c])
        D = d @ D
        A = A_new
    return A, B, C, float(D[0, 0])


def _sections(zeros, poles) -> list[tuple[np.ndarray, np.ndarray]]:
    """Pair real zero factors with real pole factors so that every section is proper."""
    dens = _real_factors(poles)
    nums = _real_factors(zeros)
    quad_nums = [z for z in nums if z.size == 3]
    lin_nums = [z for z in nums if z.size == 2]
    # a quadratic zero needs a quadratic pole factor: merge linear pole factors if short of them
    while sum(d.size == 3 for d in dens) < len(quad_nums):
        lin = [i for i, d in enumerate(dens) if d.size == 2]
        i, j = lin[0], lin[1]
        merged = np.polymul(dens[i], dens[j])
        dens = [d for k, d in enumerate(dens) if k not in (i, j)] + [merged]
    assigned = [np.ones(1) for _ in dens]
    for z in quad_nums:
        k = next(i for i, d in enumerate(dens) if d.size == 3 and assigned[i].size == 1)
        assigned[k] = z
    for z in lin_nums:
        k = next(i for i, d in enumerate(dens) if assigned[i].size < d.size)
        assigned[k] = np.polymul(assigned[k], z)
    return list(zip(assigned, dens))


def _real_factors(roots: np.ndarray) -> list[np.ndarray]:
    """Monic real factors (s - p) and (s^2 - 2 Re p s + |p|^2), slowest first."""
    roots = np.asarray(roots, dtype=complex)
    factors = []
    for r in sorted(roots, key=abs):
        if r.imag > 0:
            factors.append(np.array([1.0, -2 * r.real, abs(r) ** 2]))
        elif r.imag == 0:
            factors.append(np.array([1.0, -r.real]))
    return factors


def transmission_zeros(A, B, C, D: float) -> np.ndarray:
    """The invariant zeros of a SISO (A, B, C, D): SLICOT AB08ND's regular pencil, as MATLAB's ``tzero``.

    Examples
    --------
    >>> A = np.array([[-1.0, 0.0], [0.0, -2.0]]); B = np.ones((2, 1)); C = np.array([[1.0, 1.0]])
    >>> transmission_zeros(A, B, C, 0.0).round(12).tolist()  # 1/(s+1) + 1/(s+2) = (2s+3)/((s+1)(s+2))
    [(-1.5+0j)]
    """
    from slycot import ab08nd

    n = A.shape[0]
    if n == 0:
        return np.empty(0, complex)
    nu, *_, Af, Bf = ab08nd(
        n,
        1,
        1,
        np.asarray(A, float),
        np.asarray(B, float).reshape(n, 1),
        np.asarray(C, float).reshape(1, n),
        np.array([[float(D)]]),
        equil="S",
    )
    if nu == 0:
        return np.empty(0, complex)
    return scipy.linalg.eigvals(Af[:nu, :nu], Bf[:nu, :nu]).astype(complex)


def state_space_plant(A, B, C, D: float = 0.0) -> TransferFunction:
    """A SISO plant given by its state space, kept as such.

    Poles and zeros come from the state space (the block realisation's eigenvalues, SLICOT
    AB08ND), the gain from one frequency-response value; realisations, responses and norms
    start from the matrices. The coefficients are only expanded from the roots for results.json,
    where they are accurate (:attr:`TransferFunction.coefficients_accurate`).

    Examples
    --------
    >>> g = state_space_plant(np.array([[-1.0, 0.0], [0.0, -2.0]]), np.ones((2, 1)), np.array([[1.0, 1.0]]))
    >>> g.order, round(g.dc_gain, 12), round(g.gain, 12)
    (2, 1.5, 2.0)
    """
    A, B, C = (np.asarray(x, float) for x in (A, B, C))
    bm = block_modal(A, B, C, float(D))
    poles = bm.eigenvalues.astype(complex)
    zeros = transmission_zeros(*bm.state_space()) if poles.size else np.empty(0, complex)
    gain = _gain_from_response(bm, zeros, poles, float(D))
    with np.errstate(over="ignore", invalid="ignore"):
        num = gain * np.real(np.poly(zeros)) if zeros.size else np.array([gain])
        den = np.real(np.poly(poles)) if poles.size else np.ones(1)
    tf = TransferFunction(num=num, den=den, zpk=(zeros, poles, gain), ss=(A, B, C, float(D)))
    object.__setattr__(tf, "_block_realisation", bm)
    return tf


def _gain_from_response(bm: BlockModal, zeros: np.ndarray, poles: np.ndarray, D: float) -> float:
    """k = G(s0) prod(s0 - p) / prod(s0 - z) at a point s0 away from every root."""
    if zeros.size == poles.size:
        return D
    mags = np.abs(np.concatenate([poles, zeros]))
    mags = mags[mags > 0]
    w0 = float(np.exp(np.mean(np.log(mags)))) if mags.size else 1.0
    s0 = np.array([w0 * np.exp(0.7j)])  # off the axes, where no lightly damped root sits
    value = complex(bm(s0)[0])
    if value == 0:
        return 0.0
    # in logarithms: a high relative degree makes prod(s0 - p) / prod(s0 - z) over- or underflow
    log_k = np.log(value) + np.sum(np.log(s0[0] - poles)) - np.sum(np.log(s0[0] - zeros))
    with np.errstate(over="ignore"):
        return float(np.exp(log_k).real)
