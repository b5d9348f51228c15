"""State-space plants: matrices from the problem file or from a model file, checked, one SISO channel.

A model file is untrusted input like the YAML: regular files only, a size limit, ``.npz`` read
with ``allow_pickle=False`` (an object array is refused, never unpickled), a MATLAB v7.3
(HDF5) file or a file that is not what its extension says refused, each with one line naming
the key and the value.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

import numpy as np

from studio.errors import ProblemError
from studio.infra.files import checked_regular_file
from studio.infra.messages import one_line
from studio.problem.schema import MAX_STATE_SPACE_ORDER, StateSpaceSpec

MAX_MODEL_BYTES = 512 * 1024**2
KEY = "plant.state_space"
# dense n x n work arrays alive at once: A, its Schur form and vectors, both Gramians and their
# square-root factors, the Krylov matrix, LAPACK workspaces, complex Schur forms. Measured: the
# whole FOM solve (n = 1006) peaks at 274 MB resident, about 15 doubles per n^2 above the
# interpreter; 70 leaves room for the other paths (2.2 GB at the order limit of 2000)
WORK_ARRAYS = 70


def available_memory() -> int | None:
    """Bytes of memory available to this process (Linux MemAvailable), or None where unknown."""
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def check_memory(n: int, where: str) -> None:
    """Refuse, before any work, a state space whose dense factorisations would not fit in memory."""
    need = WORK_ARRAYS * 8 * n * n
    have = available_memory()
    if have is not None and need > have:
        raise ProblemError(
            f"{where}: order {n} needs about {need / 1024**3:.2g} GB for its dense Gramians and factorisations, "
            f"above the {have / 1024**3:.2g} GB available (got an A of {n} x {n})"
        )


def state_space_matrices(
    spec: StateSpaceSpec, base: Path | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(A, B, C, D) of the SISO channel the spec names, scaled by its ``gain`` and ``time_scale``:
    A n x n, B n x 1, C 1 x n, D a number.

    Examples
    --------
    >>> spec = StateSpaceSpec(A=[[-1.0, 0.0], [0.0, -2.0]], B=[[1.0], [1.0]], C=[[1.0, 1.0]])
    >>> A, B, C, D = state_space_matrices(spec)
    >>> A.shape, B.shape, C.shape, D
    ((2, 2), (2, 1), (1, 2), 0.0)
    """
    if spec.file is not None:
        path = Path(spec.file)
        if not path.is_absolute() and base is not None:
            path = base / path
        mats = read_model_file(path, spec.file)
        where = f"{KEY}.file {spec.file!r}"
    else:
        mats = {k: getattr(spec, k) for k in ("A", "B", "C", "D") if getattr(spec, k) is not None}
        where = KEY
    A = _matrix(mats.get("A"), "A", where)
    n = A.shape[0]
    if A.shape != (n, n):
        raise ProblemError(f"{where}: A must be square (got {A.shape[0]} x {A.shape[1]})")
    if n > MAX_STATE_SPACE_ORDER:
        raise ProblemError(f"{where}: order {n} is above the supported {MAX_STATE_SPACE_ORDER}")
    check_memory(n, where)
    B = _matrix(mats.get("B"), "B", where, column=True)
    C = _matrix(mats.get("C"), "C", where)
    if B.shape[0] != n:
        raise ProblemError(f"{where}: B must have {n} rows, the order of A (got {B.shape[0]})")
    if C.shape[1] != n:
        raise ProblemError(f"{where}: C must have {n} columns, the order of A (got {C.shape[1]})")
    m, p = B.shape[1], C.shape[0]
    D = np.zeros((p, m)) if mats.get("D") is None else _matrix(mats["D"], "D", where)
    if D.size == 1 and (p, m) != (1, 1) and float(D.ravel()[0]) == 0:
        D = np.zeros((p, m))  # D: 0 for a MIMO file
    if D.shape != (p, m):
        raise ProblemError(f"{where}: D must be {p} x {m} (outputs x inputs) (got {D.shape[0]} x {D.shape[1]})")
    if spec.input >= m:
        raise ProblemError(f"{KEY}.input: the model has {m} input(s), numbered from 0 (got {spec.input})")
    if spec.output >= p:
        raise ProblemError(f"{KEY}.output: the model has {p} output(s), numbered from 0 (got {spec.output})")
    b, c = B[:, [spec.input]], C[[spec.output], :]
    if not np.any(b) or not np.any(c):
        raise ProblemError(
            f"{where}: the chosen channel has B or C identically zero (input {spec.input}, output {spec.output})"
        )
    return scaled_realisation(A, b, c, float(D[spec.output, spec.input]), spec.gain, spec.time_scale)


def scaled_realisation(A, B, C, D: float, gain: float = 1.0, time_scale: float = 1.0):
    """A realisation of gain·G(time_scale·s): C (k s I - A)^-1 B = C (s I - A/k)^-1 (B/k).

    Examples
    --------
    >>> A, B, C, D = scaled_realisation(np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]), 0.0, 2.0, 4.0)
    >>> float(A[0, 0]), float(B[0, 0]), float(C[0, 0])
    (-0.25, 0.25, 2.0)
    """
    if gain == 1.0 and time_scale == 1.0:
        return A, B, C, D
    return A / time_scale, B / time_scale, C * gain, D * gain


MATRICES = ("A", "B", "C", "D")


def read_model_file(path: Path, shown: str, names: tuple[str, ...] = MATRICES, key: str = KEY) -> dict:
    """The arrays ``names`` of a ``.mat`` or ``.npz`` file (``key``: the problem key that names it),
    checked as untrusted input."""
    where = f"{key}.file {shown!r}"
    checked_regular_file(path, where, MAX_MODEL_BYTES, missing=f" (looked for {str(path)[:200]})")
    suffix = path.suffix.lower()
    if suffix == ".npz":
        return _read_npz(path, where, names)
    if suffix == ".mat":
        return _read_mat(path, where, names)
    raise ProblemError(f"{where}: must be a .mat or .npz file (got {suffix or 'no extension'!r})")


def _read_npz(path: Path, where: str, names: tuple[str, ...]) -> dict:
    if not zipfile.is_zipfile(path):
        raise ProblemError(f"{where}: not a numpy .npz archive (not a zip file)")
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in names if k in data.files}
    except ValueError as exc:
        if "allow_pickle" in str(exc):
            raise ProblemError(
                f"{where}: holds an object array, which is never unpickled: store numeric arrays"
            ) from None
        raise ProblemError(f"{where}: not a readable .npz archive: {one_line(exc, 200)}") from None
    except (OSError, zipfile.BadZipFile, EOFError) as exc:
        raise ProblemError(f"{where}: not a readable .npz archive: {exc.__class__.__name__}") from None


def _read_mat(path: Path, where: str, names: tuple[str, ...]) -> dict:
    import scipy.io

    with open(path, "rb") as handle:
        head = handle.read(128)
    if b"MATLAB 7.3" in head[:116] or head[512:520] == b"\x89HDF\r\n\x1a\n":
        raise ProblemError(f"{where}: a MATLAB v7.3 (HDF5) file: save it with save(..., '-v7') or as .npz")
    try:
        data = scipy.io.loadmat(path, variable_names=list(names))
    except NotImplementedError:
        raise ProblemError(f"{where}: a MATLAB v7.3 (HDF5) file: save it with save(..., '-v7') or as .npz") from None
    except Exception as exc:  # noqa: BLE001 - scipy raises many kinds for a file that is not a MAT file
        raise ProblemError(f"{where}: not a readable MATLAB file ({exc.__class__.__name__})") from None
    return {k: data[k] for k in names if k in data}


def _matrix(value, name: str, where: str, column: bool = False) -> np.ndarray:
    if value is None:
        raise ProblemError(f"{where}: {name}: required matrix is missing")
    if hasattr(value, "toarray"):  # scipy.sparse
        value = value.toarray()
    try:
        a = np.asarray(value)
    except (ValueError, TypeError):
        raise ProblemError(f"{where}: {name}: not a numeric matrix (rows of different lengths?)") from None
    if a.dtype.kind not in "biuf":
        what = "complex" if a.dtype.kind == "c" else f"{a.dtype} data"
        raise ProblemError(f"{where}: {name}: must be a real numeric matrix (got {what})")
    a = a.astype(float)
    if a.ndim == 0:
        a = a.reshape(1, 1)
    elif a.ndim == 1:
        a = a.reshape(-1, 1) if column else a.reshape(1, -1)
    if a.ndim != 2 or a.size == 0:
        raise ProblemError(f"{where}: {name}: must be a non-empty 2-D matrix (got shape {a.shape})")
    if not np.all(np.isfinite(a)):
        raise ProblemError(f"{where}: {name}: entries must be finite (found NaN or inf)")
    return a
