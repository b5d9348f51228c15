"""Write identified_servo.npz: an ARX(4, 4, 1) model of a lightly damped servo, identified from
simulated data, with the covariance of its estimate.

The servo G(s) = 9/(s² + 0.6 s + 9) · 2/(s + 2) · 10/(s + 10) (a resonance at 3 rad/s, damping
0.1) is sampled by its ZOH at Ts = 0.3 s and driven by a random binary input of 2000 samples;
its output carries ARX noise e/A with e white, standard deviation 0.001 (seed 42). The least
squares estimate θ of A[1..4], B[1..4] and its covariance σ² (ΦᵀΦ)^-1 (σ² from the residuals)
are what an identification tool (MATLAB's ``arx``, the SIPPY toolbox) reports:

    python problems/models/make_identified_servo.py

writes the file (``theta``, ``covariance``) and prints the problem file's coefficients and
standard deviations, rounded as the problem file gives them.
"""

from pathlib import Path

import numpy as np
import scipy.signal

SAMPLING_TIME = 0.3
SAMPLES, NOISE, SEED = 2000, 0.001, 42


def servo() -> tuple[np.ndarray, np.ndarray]:
    """A and B (ascending q^-1) of the servo's ZOH at :data:`SAMPLING_TIME`."""
    num = np.polymul([9.0], np.polymul([2.0], [10.0]))
    den = np.polymul([1.0, 0.6, 9.0], np.polymul([1.0, 2.0], [1.0, 10.0]))
    b, a, _ = scipy.signal.cont2discrete((num, den), SAMPLING_TIME, method="zoh")
    b = np.trim_zeros(np.ravel(b), "f")
    return a / a[0], np.concatenate([[0.0], b / a[0]])


def identify() -> tuple[np.ndarray, np.ndarray]:
    """θ = (A[1..4], B[1..4]) by least squares on the simulated data, and its covariance."""
    A, B = servo()
    rng = np.random.default_rng(SEED)
    u = np.sign(rng.standard_normal(SAMPLES))
    y = scipy.signal.lfilter(B, A, u) + scipy.signal.lfilter([1.0], A, NOISE * rng.standard_normal(SAMPLES))
    rows = [np.concatenate([-y[t - 4 : t][::-1], u[t - 4 : t][::-1]]) for t in range(5, SAMPLES)]
    phi, target = np.array(rows), y[5:]
    theta = np.linalg.lstsq(phi, target, rcond=None)[0]
    residual = target - phi @ theta
    variance = residual @ residual / (target.size - theta.size)
    return theta, variance * np.linalg.inv(phi.T @ phi)


if __name__ == "__main__":
    theta, covariance = identify()
    np.savez(Path(__file__).with_name("identified_servo.npz"), theta=theta, covariance=covariance)
    sigma = np.sqrt(np.diag(covariance))
    rounded = lambda v, d: [float(f"{x:.{d}g}") for x in v]  # noqa: E731
    print("A:", [1.0, *rounded(theta[:4], 6)], "B:", [0.0, *rounded(theta[4:], 6)])
    print("sigma A:", [0.0, *rounded(sigma[:4], 3)], "sigma B:", [0.0, *rounded(sigma[4:], 3)])
