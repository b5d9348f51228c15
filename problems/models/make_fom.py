"""Write fom.npz: the FOM benchmark (n = 1006) of the SLICOT model-reduction collection.

Penzl's example (T. Penzl, "Algorithms for model reduction of large dynamical systems", Linear
Algebra Appl. 415, 2006; Chahlaoui and Van Dooren, SLICOT Working Note 2002-2, section "FOM"):
A = blkdiag(A1, A2, A3, A4) with Ak = [[-1, wk], [-wk, -1]] for wk = 100, 200, 400 and
A4 = diag(-1, ..., -1000); B = [10 x 6, 1 x 1000]^T; C = B^T; D = 0. It is defined by these
formulas, so the file is generated here rather than copied:

    python problems/models/make_fom.py
"""

from pathlib import Path

import numpy as np


def fom() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    blocks = [np.array([[-1.0, w], [-w, -1.0]]) for w in (100.0, 200.0, 400.0)]
    A = np.zeros((1006, 1006))
    for k, blk in enumerate(blocks):
        A[2 * k : 2 * k + 2, 2 * k : 2 * k + 2] = blk
    A[6:, 6:] = np.diag(-np.arange(1.0, 1001.0))
    B = np.concatenate([np.full(6, 10.0), np.ones(1000)]).reshape(-1, 1)
    return A, B, B.T.copy()


if __name__ == "__main__":
    A, B, C = fom()
    np.savez_compressed(Path(__file__).with_name("fom.npz"), A=A, B=B, C=C)
