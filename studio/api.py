"""The public Python API: python-control objects in, python-control objects out.

A thin layer over the stages; the command line is written on it, so a script and
``studio solve`` take the same path and give the same numbers.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from studio import _API as _PUBLIC
from studio.errors import ProblemError
from studio.problem.load import load_problem as _load_problem
from studio.problem.load import parse_problem as _parse_problem
from studio.problem.schema import Problem

__all__ = sorted(_PUBLIC)  # the names studio/__init__.py exports (one list, there)


def load_problem(path: str | Path) -> Problem:
    """Load and validate a YAML problem file.

    Parameters
    ----------
    path : str or Path
        The problem file.

    Returns
    -------
    Problem
        The validated, frozen problem (pydantic model).

    Raises
    ------
    ProblemError
        With the one-line message ``studio check`` prints (file, key, value).

    Examples
    --------
    >>> import studio
    >>> studio.load_problem("problems/antiroll_bar.yaml").reduction.order
    2
    """
    return _load_problem(path)


def parse_problem(source: str | Mapping, name: str = "<string>") -> Problem:
    """Validate a problem given as YAML text or as a mapping (the keys of a problem file).

    Parameters
    ----------
    source : str or mapping
        YAML text, or a dict with the problem-file keys.
    name : str
        What error messages call the source.

    Returns
    -------
    Problem

    Raises
    ------
    ProblemError
        One line naming the key and the bad value.

    Examples
    --------
    >>> import studio
    >>> p = studio.parse_problem({"name": "tiny", "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}}})
    >>> p.name
    'tiny'
    """
    if isinstance(source, Mapping):
        from pydantic import ValidationError

        from studio.problem.load import _describe

        try:
            return Problem.model_validate(dict(source))
        except ValidationError as exc:
            raise ProblemError(f"{name}: {_describe(exc)}") from None
    if not isinstance(source, str):
        raise ProblemError(f"{name}: a problem is YAML text or a mapping, got {type(source).__name__}")
    return _parse_problem(source, source=name)


# --------------------------------------------------------------------------- results


def _tf(entry: Mapping, dt=None):
    import control

    num, den = np.asarray(entry["num"], float), np.asarray(entry["den"], float)
    return control.tf(num, den) if dt is None else control.tf(num, den, dt)


@dataclass(frozen=True)
class ReducedModel:
    """A reduced-order model: ``rom`` (continuous control.TransferFunction) and its accurate ``error``.

    Examples
    --------
    >>> import control, studio
    >>> red = studio.reduce(control.tf([1.0], [1.0, 3.0, 2.0]), order=1, ga={"population": 20, "generations": 10, "elite": 2})
    >>> red.ga.rom.dt, bool(red.ga.error >= red.hybrid.error)
    (0, True)
    """

    rom: object
    error: float | None
    seconds: float | None = None
    ipopt: Mapping | None = None


@dataclass(frozen=True)
class Reduction:
    """The reduction stage's results (the ``reduction`` key of results.json).

    Examples
    --------
    >>> import control, studio
    >>> red = studio.reduce(control.tf([1.0], [1.0, 3.0, 2.0]), order=1, ga={"population": 20, "generations": 10, "elite": 2})
    >>> red.criterion, red.order, sorted(red.baselines)
    ('l1', 1, ['balanced_truncation'])
    """

    criterion: str
    order: int
    ga: ReducedModel
    hybrid: ReducedModel | None
    baselines: Mapping[str, ReducedModel]
    lower_bound: float | None
    notes: tuple[str, ...] = ()
    checks: tuple[Mapping, ...] = ()

    @property
    def rom(self):
        """The ROM the later stages use (the hybrid, else the GA's)."""
        return (self.hybrid or self.ga).rom

    @property
    def error(self) -> float | None:
        return (self.hybrid or self.ga).error


@dataclass(frozen=True)
class Margins:
    """Robustness of one loop, with results.json's definitions (``control.designs.<d>.margins.<model>``).

    Examples
    --------
    >>> import control, studio
    >>> gd = control.c2d(control.tf([1.0], [1.0, 1.0]), 0.1)
    >>> m = studio.analyse_loop(gd, studio.place_rst(gd, [0.8]))
    >>> m.stable, m.modulus_margin is not None
    (True, True)
    """

    stable: bool
    max_pole_modulus: float
    modulus_margin: float | None
    delay_margin: float | None
    gain_margin: float | None
    phase_margin: float | None
    closed_loop_poles: np.ndarray = field(default_factory=lambda: np.empty(0, complex))


LoopInfo = Margins


@dataclass(frozen=True)
class Design:
    """An RST design: R, S, T, P in ascending powers of q^-1, and its margins per model.

    Examples
    --------
    >>> import studio
    >>> p = studio.parse_problem({"name": "d", "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}},
    ...     "control": {"sampling_time": 0.1, "designs": {"pp": {"type": "pole_placement", "model": "hom",
    ...     "closed_loop": {"poles": [0.8]}}}}})
    >>> d = studio.solve(p).designs["pp"]
    >>> d.margins["hom"].stable, d.loop("hom").dt
    (True, 0.1)
    """

    name: str
    R: np.ndarray
    S: np.ndarray
    T: np.ndarray
    P: np.ndarray
    margins: Mapping[str, Margins]
    _plants: Mapping[str, tuple] = field(repr=False, default_factory=dict)
    sampling_time: float = 1.0
    delay: int = 0

    def loop(self, model: str = "hom"):
        """The open loop L(z) = q^-d B R / (A S) on ``model`` as a discrete control.TransferFunction."""
        if model not in self._plants:
            raise ProblemError(f"design {self.name!r}: no model {model!r} (have {sorted(self._plants)})")
        A, B = self._plants[model]
        return _loop_tf(A, B, self.R, self.S, self.delay, self.sampling_time)


def _loop_tf(A, B, R, S, delay, ts):
    import control

    from studio.control import polynomials as poly

    num = poly.shift(poly.mul(B, R), delay)
    den = poly.mul(A, S)
    n = max(num.size, den.size)
    num, den = np.pad(num, (0, n - num.size)), np.pad(den, (0, n - den.size))
    return control.tf(num, den, ts)  # equal lengths: ascending q^-1 read as descending z


def _reduction_view(red: Mapping) -> Reduction:
    """The ``reduction`` block of results.json as API objects."""

    def model(entry):
        return ReducedModel(_tf(entry), entry.get("error"), entry.get("seconds"), entry.get("ipopt"))

    return Reduction(
        criterion=red["criterion"],
        order=red["order"],
        ga=model(red["ga"]),
        hybrid=model(red["hybrid"]) if "hybrid" in red else None,
        baselines=MappingProxyType({k: model(v) for k, v in red["baselines"].items()}),
        lower_bound=red.get("lower_bound"),
        notes=tuple(red.get("notes", ())),
        checks=tuple(red.get("checks", ())),
    )


def _margins(entry: Mapping) -> Margins:
    poles = entry.get("closed_loop_poles") or []
    return Margins(
        stable=bool(entry["stable"]),
        max_pole_modulus=float(entry["max_pole_modulus"]),
        modulus_margin=entry.get("modulus_margin"),
        delay_margin=entry.get("delay_margin"),
        gain_margin=entry.get("gain_margin"),
        phase_margin=entry.get("phase_margin"),
        closed_loop_poles=np.array([complex(*p) for p in poles]) if poles else np.empty(0, complex),
    )


@dataclass(frozen=True)
class Results:
    """Everything a solve computed. ``to_dict()`` is exactly results.json.

    Attributes
    ----------
    problem : Problem
    hom : control.TransferFunction
        The continuous high-order model.
    reduction : Reduction or None
    designs : mapping of name to Design

    Examples
    --------
    >>> import studio
    >>> res = studio.solve(studio.parse_problem({"name": "r", "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 1.0]}}}))
    >>> res.hom.dt, res.reduction is None, res.to_dict()["hom"]["order"]
    (0, True, 1)
    """

    problem: Problem
    _data: Mapping = field(repr=False)

    @property
    def hom(self):
        return _tf(self._data["hom"])

    @property
    def reduction(self) -> Reduction | None:
        red = self._data.get("reduction")
        return None if red is None else _reduction_view(red)

    @property
    def designs(self) -> Mapping[str, Design]:
        ctl = self._data.get("control")
        if not ctl:
            return MappingProxyType({})
        disc = self._data.get("discrete", {})
        plants = {}
        for model in ("hom", "rom"):
            if model in disc:
                plants[model] = (np.asarray(disc[model]["den"], float), np.asarray(disc[model]["num"], float))
        out = {}
        for name, d in ctl["designs"].items():
            out[name] = Design(
                name=name,
                R=np.asarray(d["R"], float),
                S=np.asarray(d["S"], float),
                T=np.asarray(d["T"], float),
                P=np.asarray(d["P"], float),
                margins=MappingProxyType({m: _margins(v) for m, v in d["margins"].items() if m in plants}),
                _plants=MappingProxyType(plants),
                sampling_time=float(ctl["sampling_time"]),
                delay=int(ctl.get("delay", 0)),
            )
        return MappingProxyType(out)

    @property
    def checks(self) -> tuple[Mapping, ...]:
        return tuple(self._data.get("checks", ()))

    def to_dict(self) -> dict:
        """A deep copy of the mapping written to results.json (plain JSON values)."""
        return copy.deepcopy(dict(self._data))

    def write(self, out_dir: str | Path, formats=("html", "pdf")) -> Path:
        """Write results.json and the report into ``out_dir`` as one atomic swap, as the CLI does.

        Raises
        ------
        ProblemError
            If ``out_dir`` is a file, lies under one, cannot be created, or holds files studio
            did not write.
        """
        from studio.output import OutputFolder

        formats = tuple(formats)
        bad = [f for f in formats if f not in ("html", "pdf")]
        if bad:
            raise ProblemError(f"formats: must be 'html' or 'pdf' (got {bad[0]!r})")
        self.write_into(OutputFolder(out_dir), formats)
        return Path(out_dir)

    def write_into(self, folder, formats=("html", "pdf"), on_report: Callable[[], None] | None = None, renderer=None) -> None:
        """Write into a checked :class:`studio.output.OutputFolder` and swap it in (the CLI's path);
        ``renderer`` (a :class:`studio.report.renderer.ReportRenderer`) renders in its own process."""
        from studio.results import dump_results, write_atomic

        data = self.to_dict()
        try:
            if formats:
                if on_report is not None:
                    on_report()
                if renderer is not None:
                    timings = renderer.render(data, folder.staging, formats)
                else:
                    from studio.report import write_report

                    timings = write_report(data, folder.staging, formats)
                data["provenance"]["seconds"].update(timings)
            write_atomic(folder.staging / "results.json", dump_results(data))
            folder.commit()
        except BaseException:
            folder.abort()
            raise

    def _repr_html_(self) -> str:
        """The report's summary: headline numbers, targets and failed checks (no figures)."""
        from studio.report.model import build_summary

        return build_summary(self._data)

    def __repr__(self) -> str:
        red = self.reduction
        tail = f", {red.criterion} error {red.error:.6g}" if red is not None and red.error is not None else ""
        return f"<studio.Results {self.problem.name!r}: HOM order {self._data['hom']['order']}{tail}, designs {list(self._data.get('control', {}).get('designs', {}))}>"


def _progress_printer(progress):
    if progress is True:
        from rich.console import Console

        console = Console(stderr=True, highlight=False)
        return lambda msg: console.print(f"  {msg}")
    if callable(progress):
        return progress
    return lambda _msg: None


def solve(
    problem: Problem | str | Path,
    *,
    progress: bool | Callable[[str], None] = False,
    source: str | None = None,
    ga_bar: bool | None = None,
    problem_file: str | None = None,
) -> Results:
    """Run every stage a problem asks for.

    Parameters
    ----------
    problem : Problem, str or Path
        A validated problem, or the path of a problem file.
    progress : bool or callable
        ``True``: a line per stage and a GA progress bar on stderr; a callable receives each
        stage's line; ``False`` (default): silent.
    ga_bar : bool, optional
        Show the GA progress bar (default: when ``progress`` is True).
    source, problem_file : str, optional
        What messages call the problem, and its text for the provenance (both set from the
        file when ``problem`` is a path).

    Returns
    -------
    Results

    Raises
    ------
    ProblemError
        Bad input (the same one-line message as the CLI).
    NumericalError
        A computation that could not be carried out soundly.

    Examples
    --------
    >>> import studio
    >>> p = studio.parse_problem({"name": "tiny", "plant": {"transfer_function": {"num": [1.0], "den": [1.0, 3.0, 2.0]}}})
    >>> round(studio.solve(p).to_dict()["hom"]["dc_gain"], 12)
    0.5
    """
    from studio.pipeline import solve as run
    from studio.results import to_jsonable

    if isinstance(problem, (str, Path)):
        from studio.problem.load import MAX_FILE_BYTES, read_text_file

        path = Path(problem)
        problem_file = read_text_file(path, MAX_FILE_BYTES)
        source = source or str(path)
        problem = _parse_problem(problem_file, source=source)
    if not isinstance(problem, Problem):
        raise ProblemError(f"solve: expected a Problem or a path, got {type(problem).__name__}")
    say = _progress_printer(progress)
    bar = _ga_bar(problem) if (progress is True if ga_bar is None else ga_bar) and problem.reduction is not None else None
    try:
        data = run(problem, source=source or "<problem>", progress=say, on_generation=bar.update if bar else None)
    finally:
        if bar:
            bar.close()
    data = to_jsonable(data)
    if problem_file is not None:
        data["provenance"]["problem_file"] = problem_file
    return Results(problem, MappingProxyType(data))


class _ga_bar:
    """A rich progress bar for the GA: generation and best fitness."""

    def __init__(self, problem: Problem):
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        self.progress = Progress(
            TextColumn("  GA"), BarColumn(), TextColumn("{task.completed}/{task.total}"), TextColumn("best {task.fields[best]}"),
            TimeElapsedColumn(), transient=True, auto_refresh=False,  # a refresh thread would contend for the GIL
        )
        total = problem.reduction.ga.generations if problem.reduction is not None else 1
        self.task = self.progress.add_task("ga", total=total, best="-")
        self.started = False
        self.last = 0.0

    def update(self, generation: int, generations: int, best: float) -> None:
        if not self.started:
            self.progress.start()
            self.started = True
        now = time.perf_counter()
        if now - self.last > 0.05 or generation + 1 == generations:
            self.progress.update(self.task, completed=generation + 1, best=f"{best:.6g}", refresh=True)
            self.last = now

    def close(self) -> None:
        if self.started:
            self.progress.stop()


# --------------------------------------------------------------------------- reduce


def _as_plant(plant, where: str = "plant"):
    """A continuous SISO control.TransferFunction / StateSpace or (num, den) -> studio TransferFunction."""
    import control

    from studio.plant.transfer import TransferFunction

    if isinstance(plant, tuple) and len(plant) == 2:
        num, den = (np.atleast_1d(np.asarray(x, dtype=float)) for x in plant)
    elif isinstance(plant, (control.TransferFunction, control.StateSpace)):
        if plant.ninputs != 1 or plant.noutputs != 1:
            raise ProblemError(f"{where}: must be SISO (got {plant.noutputs} outputs x {plant.ninputs} inputs)")
        if plant.dt not in (0, None):
            raise ProblemError(f"{where}: must be continuous (got a discrete system, dt = {plant.dt})")
        tf = control.ss2tf(plant) if isinstance(plant, control.StateSpace) else plant
        num, den = np.ravel(tf.num[0][0]).astype(float), np.ravel(tf.den[0][0]).astype(float)
    else:
        raise ProblemError(f"{where}: expected a control.TransferFunction, control.StateSpace or (num, den), got {type(plant).__name__}")
    # the same validation as a problem file's plant.transfer_function
    parse_problem({"name": "api", "plant": {"transfer_function": {"num": [float(x) for x in num], "den": [float(x) for x in den]}}}, where)
    return TransferFunction.from_coefficients(num, den)


def reduce(
    plant,
    order: int,
    criterion: str = "l1",
    seed: int = 0,
    ga: Mapping | None = None,
    refine: bool | Mapping = True,
    match_dc_gain: bool = False,
    horizon: float | None = None,
) -> Reduction:
    """Reduce a continuous SISO plant by the GA, then IPOPT (the hybrid), as ``reduction`` does.

    Parameters
    ----------
    plant : control.TransferFunction, control.StateSpace or (num, den)
        Continuous, SISO; coefficients in descending powers of s.
    order : int
        ROM order (counting any unstable poles, which are kept exactly).
    criterion : {'l1', 'ise', 'h2', 'hinf'}
    seed : int
        The GA's seed (``reduction.ga.seed``).
    ga : mapping, optional
        Other ``reduction.ga`` keys (population, generations, ...; the paper's Table 1 by default).
    refine : bool or mapping
        IPOPT refinement on/off, or ``reduction.refine`` keys.
    match_dc_gain, horizon
        As in the problem file.

    Returns
    -------
    Reduction
        ``.rom`` and ``.error`` (the hybrid's, else the GA's), ``.ga``, ``.hybrid``,
        ``.baselines``, ``.lower_bound``.

    Raises
    ------
    ProblemError
        For a MIMO, discrete or non-finite plant, or a bad setting.

    Examples
    --------
    >>> import control, studio
    >>> g = control.tf([2.0, 8.0], [1.0, 7.0, 14.0, 8.0])
    >>> red = studio.reduce(g, order=1, ga={"population": 20, "generations": 20, "elite": 2})
    >>> bool(red.error <= red.baselines["balanced_truncation"].error)
    True
    """
    from studio.pipeline import prepare_plant
    from studio.reduction import reduce_model
    from studio.reduction.results import reduction_results
    from studio.results import to_jsonable

    tf = _as_plant(plant)
    spec = {"order": order, "criterion": criterion, "match_dc_gain": match_dc_gain, "ga": {**(ga or {}), "seed": seed}}
    if horizon is not None:
        spec["horizon"] = horizon
    spec["refine"] = dict(refine) if isinstance(refine, Mapping) else {"enabled": bool(refine)}
    problem = parse_problem(
        {"name": "api", "plant": {"transfer_function": {"num": tf.num.tolist(), "den": tf.den.tolist()}}, "reduction": spec}, "reduce"
    )
    built, hom = prepare_plant(problem, source="reduce")
    red = to_jsonable(reduction_results(reduce_model(built.hom, hom.hankel_singular_values, problem.reduction)))
    return _reduction_view(red)


# --------------------------------------------------------------------------- control


@dataclass(frozen=True)
class Controller:
    """R, S, T and the closed-loop polynomial P, ascending powers of q^-1.

    Examples
    --------
    >>> import control, studio
    >>> c = studio.place_rst(control.c2d(control.tf([1.0], [1.0, 1.0]), 0.1), [0.8])
    >>> float(c.S[0]), round(float(sum(c.S)), 12)  # S(1) = 0: the integrator
    (1.0, 0.0)
    """

    R: np.ndarray
    S: np.ndarray
    T: np.ndarray
    P: np.ndarray
    condition_number: float | None = None


def _discrete_plant(plant_d, where: str = "plant_d"):
    import control

    if not isinstance(plant_d, (control.TransferFunction, control.StateSpace)):
        raise ProblemError(f"{where}: expected a discrete control.TransferFunction, got {type(plant_d).__name__}")
    if plant_d.ninputs != 1 or plant_d.noutputs != 1:
        raise ProblemError(f"{where}: must be SISO")
    if plant_d.dt in (0, None) or plant_d.dt is True:
        raise ProblemError(f"{where}: must be discrete with a sampling time (got dt = {plant_d.dt})")
    tf = control.ss2tf(plant_d) if isinstance(plant_d, control.StateSpace) else plant_d
    num, den = np.ravel(tf.num[0][0]).astype(float), np.ravel(tf.den[0][0]).astype(float)
    if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))) or den[0] == 0:
        raise ProblemError(f"{where}: coefficients must be finite with a non-zero leading denominator coefficient")
    n = den.size
    if num.size > n:
        raise ProblemError(f"{where}: improper (numerator degree {num.size - 1} > denominator degree {n - 1})")
    num = np.pad(num, (n - num.size, 0)) / den[0]
    return den / den[0], num, float(plant_d.dt)  # A, B ascending q^-1


def place_rst(plant_d, poles, integrator: bool = True, auxiliary=None, delay: int = 0) -> Controller:
    """RST pole placement on a discrete plant, as a ``pole_placement`` design does.

    Parameters
    ----------
    plant_d : control.TransferFunction
        Discrete SISO plant (its ``dt`` is the sampling time).
    poles : list
        Dominant closed-loop poles in z: a number is real, a complex number (or ``[re, im]``)
        adds its conjugate.
    integrator : bool
        H_S = 1 - q^-1 (zero steady-state error).
    auxiliary : list, optional
        Further real poles; by default poles at z = 0 fill P up to the Bezout degree.
    delay : int
        Extra delay in samples (``control.delay``).

    Returns
    -------
    Controller
        R, S, T (= P/B(1)) and P, ascending powers of q^-1.

    Raises
    ------
    ProblemError
        For a non-discrete plant, poles outside the unit circle, or a common root of A and B.

    Examples
    --------
    >>> import control, studio
    >>> gd = control.c2d(control.tf([1.0], [1.0, 1.0]), 0.1)
    >>> c = studio.place_rst(gd, [0.8])
    >>> [round(float(x), 6) for x in c.P]
    [1.0, -0.8, 0.0]
    """
    from studio.control import polynomials as poly
    from studio.control.bezout import solve_bezout

    A, B, ts = _discrete_plant(plant_d)
    pole_list = []
    for p in poles:
        if isinstance(p, (list, tuple)):
            p = complex(p[0], p[1])
        p = complex(p)
        if not np.isfinite(p) or abs(p) >= 1:
            raise ProblemError(f"poles: {p} is not inside the unit circle")
        pole_list += [p] if p.imag == 0 else [p, p.conjugate()]
    for a in auxiliary or []:
        if not np.isfinite(a) or abs(a) >= 1:
            raise ProblemError(f"auxiliary: {a} is not inside the unit circle")
        pole_list.append(complex(a))
    H_S = np.array([1.0, -1.0]) if integrator else np.ones(1)
    A1 = poly.trim(poly.mul(A, H_S))
    B1 = poly.trim(poly.shift(B, delay))
    degree = (A1.size - 1) + (B1.size - 1) - 1
    P = np.real(np.poly(pole_list)) if pole_list else np.ones(1)
    if P.size - 1 < degree:
        P = np.pad(P, (0, degree - (P.size - 1)))  # auxiliary poles at z = 0
    sol = solve_bezout(A, B, delay, H_S, np.ones(1), P, where="place_rst")
    T = P / poly.at_one(B)
    return Controller(R=sol.R, S=sol.S, T=T, P=np.asarray(P, float), condition_number=sol.condition_number)


def analyse_loop(plant_d, ctrl: Controller, delay: int = 0) -> Margins:
    """Closed-loop poles and margins of an RST controller on a discrete plant.

    The definitions are those of results.json (``control.designs.<d>.margins``): modulus
    margin min |1 + L|, delay margin min PM/w_c (s), gain and phase margins.

    Parameters
    ----------
    plant_d : control.TransferFunction
        Discrete SISO plant.
    ctrl : Controller
        From :func:`place_rst`, or any object with R and S (ascending q^-1).
    delay : int
        Extra delay in samples.

    Returns
    -------
    LoopInfo
        ``.stable``, ``.max_pole_modulus``, ``.modulus_margin``, ``.delay_margin``,
        ``.gain_margin``, ``.phase_margin``.

    Raises
    ------
    ProblemError
        For a non-discrete plant.

    Examples
    --------
    >>> import control, studio
    >>> gd = control.c2d(control.tf([1.0], [1.0, 1.0]), 0.1)
    >>> info = studio.analyse_loop(gd, studio.place_rst(gd, [0.8]))
    >>> info.stable, round(info.max_pole_modulus, 6)
    (True, 0.8)
    """
    from studio.control.margins import analyse_loop as analyse

    A, B, ts = _discrete_plant(plant_d)
    a = analyse(np.asarray(ctrl.R, float), np.asarray(ctrl.S, float), A, B, delay, ts)
    return Margins(
        stable=a.stable,
        max_pole_modulus=a.max_pole_modulus,
        modulus_margin=a.modulus_margin,
        delay_margin=a.delay_margin,
        gain_margin=a.gain_margin,
        phase_margin=a.phase_margin,
        closed_loop_poles=np.asarray(a.poles),
    )



# --------------------------------------------------------------------------- sweep


def sweep(
    problem: Problem | str | Path,
    out: str | Path,
    *,
    samples: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    client=None,
    formats=("html", "pdf"),
    progress: bool = False,
) -> dict:
    """Solve the nominal problem, then check its fixed designs on every perturbed plant.

    The same engine as ``studio sweep``: an embedded Dask ``LocalCluster`` of ``workers``
    single-threaded processes (default: one per core), or the cluster at ``scheduler``
    (``"tcp://host:8786"``), or a ``distributed.Client`` you pass. A script that starts the
    embedded cluster must guard its entry point (``if __name__ == "__main__":``), as any
    multiprocessing program: the workers import the main module.

    Parameters
    ----------
    problem : Problem, str or Path
        A problem with an ``uncertainty`` section, or its file.
    out : str or Path
        The output folder: results.json, the reports and ``sweep/``; written whole.
    samples : int, optional
        Overrides ``uncertainty.samples``.

    Returns
    -------
    dict
        The content of ``sweep/sweep.json``; the table is ``sweep/samples.parquet``.

    Examples
    --------
    >>> import studio  # doctest: +SKIP
    >>> summary = studio.sweep("problems/antiroll_bar_uncertain.yaml", "reports/u", samples=200)  # doctest: +SKIP
    >>> summary["designs"]["robust"]["p_stable"]  # doctest: +SKIP
    1.0
    """
    from studio.uncertainty.campaign import run_campaign, with_samples

    problem_file = None
    if isinstance(problem, (str, Path)):
        from studio.problem.load import read_problem_file

        source = str(problem)
        problem, problem_file = read_problem_file(Path(problem))
    else:
        source = "<problem>"
    if not isinstance(problem, Problem):
        raise ProblemError(f"sweep: expected a Problem or a path, got {type(problem).__name__}")
    problem = with_samples(problem, samples, source)
    say = _progress_printer(progress)
    return run_campaign(problem, Path(out), source=source, problem_file=problem_file, workers=workers, scheduler=scheduler,
                        client=client, formats=tuple(formats), say=say, bar=bool(progress))
