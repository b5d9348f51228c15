"""RST design, margins, robust design and the control stage."""

import control
import numpy as np
import pytest
import scipy.signal
from hypothesis import given, settings
from hypothesis import strategies as st

from studio.control import analyse_loop, solve_bezout
from studio.control import polynomials as poly
from studio.control.design.robust import robust_design
from studio.control.design.rst import pole_placement
from studio.errors import ProblemError
from studio.plant import TransferFunction, zoh
from studio.problem import parse_problem
from studio.problem.schema import ClosedLoopPoles, PolePlacementDesign, RobustDesign
from tests.conftest import EQ5_DEN, EQ5_NUM, MINIMAL

TS = 0.1


def test_digital_pi_closed_form():
    """First-order plant b q^-1/(1 + a q^-1) with an integrator: the digital PI of
    Landau & Zito, Digital Control Systems (2006), ch. 3, in closed form:
    r0 = (p1 - a + 1)/b, r1 = (p2 + a)/b, S = 1 - q^-1."""
    a, b, p1, p2 = -0.8, 0.2, -1.2, 0.4
    sol = solve_bezout([1, a], [0, b], 0, [1, -1], [1], [1, p1, p2])
    np.testing.assert_allclose(sol.R, [(p1 - a + 1) / b, (p2 + a) / b], rtol=1e-12)
    np.testing.assert_allclose(sol.S, [1, -1], rtol=1e-12, atol=1e-14)


def test_deadbeat_double_integrator_textbook():
    """Astrom & Wittenmark, Computer-Controlled Systems: deadbeat control of the ZOH double
    integrator (h = 1): u(k) = -0.75 u(k-1) - 2.5 y(k) + 1.5 y(k-1)."""
    A, B = [1, -2, 1], [0, 0.5, 0.5]
    sol = solve_bezout(A, B, 0, [1], [1], [1])
    np.testing.assert_allclose(sol.S, [1, 0.75], rtol=1e-12)
    np.testing.assert_allclose(sol.R, [2.5, -1.5], rtol=1e-12)
    # and the double integrator's B, A are what studio's ZOH gives
    gd = zoh(TransferFunction.from_coefficients([1.0], [1.0, 0.0, 0.0]), 1.0)
    A2, B2 = poly.plant_polynomials(gd)
    np.testing.assert_allclose(A2, A, atol=1e-12)
    np.testing.assert_allclose(B2, B, atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(
    st.lists(st.floats(-0.95, 0.95), min_size=1, max_size=3),
    st.lists(st.floats(-2, 2), min_size=1, max_size=3),
    st.lists(st.floats(-0.9, 0.9), min_size=1, max_size=3),
    st.integers(0, 2),
)
def test_bezout_solutions_satisfy_the_equation(a_roots, b_coeffs, p_roots, delay):
    A = poly.from_roots(a_roots)
    B = np.concatenate([[0.0], b_coeffs])
    if abs(B[1]) < 1e-3:
        B[1] = 1.0
    P = poly.from_roots(p_roots)
    try:
        sol = solve_bezout(A, B, delay, [1, -1], [1], P)
    except ProblemError:
        return  # common roots or an unreachable P: reported, not solved
    achieved = poly.add(poly.mul(A, sol.S), poly.shift(poly.mul(B, sol.R), delay))
    n = max(achieved.size, P.size)
    achieved, expected = np.pad(achieved, (0, n - achieved.size)), np.pad(P, (0, n - P.size))
    np.testing.assert_allclose(achieved, expected, atol=1e-12 * sol.condition_number)
    assert abs(poly.at_one(sol.S)) < 1e-9  # the integrator survives


def test_common_root_is_refused():
    # A and B share the root z = 0.5
    with pytest.raises(ProblemError, match="common root at z = 0.5"):
        solve_bezout([1, -0.5], [0, 1, -0.5], 0, [1], [1], [1, -0.2])


def test_integrator_against_a_plant_integrator_is_refused():
    # a plant pole at z = 1 and H_S = 1 - q^-1: A H_S has a double root at 1 but B has none,
    # fine; a plant *zero* at z = 1 with an integrator in S is the refused case
    with pytest.raises(ProblemError, match="common root at z = 1"):
        solve_bezout([1, -0.5], [0, 1, -1], 0, [1, -1], [1], [1, -0.2])


def test_unreachable_pole_placement():
    with pytest.raises(ProblemError, match="unreachable pole placement: P has degree 5, at most 2"):
        solve_bezout([1, -0.5], [0, 1], 0, [1, -1], [1], poly.from_roots([0.1, 0.2, 0.3, 0.4, 0.5]))


def test_pole_outside_the_unit_circle_is_a_problem_error():
    with pytest.raises(ProblemError, match=r"auxiliary\[0\] = 1.2 is not inside the unit circle"):
        parse_problem(
            MINIMAL + "reduction: {order: 1}\ncontrol:\n  sampling_time: 0.1\n  designs:\n"
            "    a: {type: pole_placement, closed_loop: {auxiliary: [1.2]}}\n"
        )


def test_robust_central_must_exist():
    with pytest.raises(ProblemError, match=r"designs.r.central must name a pole_placement design"):
        parse_problem(MINIMAL + "control:\n  sampling_time: 0.1\n  designs:\n    r: {type: robust, central: nope}\n")


def test_continuous_specification_maps_to_discrete_poles():
    from studio.control.design.poles import continuous_pair_to_discrete

    z = continuous_pair_to_discrete(2.0, 0.7, TS)
    s = np.log(z) / TS  # closed form: s = -zeta w +- j w sqrt(1 - zeta^2)
    np.testing.assert_allclose(sorted(s.imag), [-2 * np.sqrt(1 - 0.49), 2 * np.sqrt(1 - 0.49)], rtol=1e-12)
    np.testing.assert_allclose(s.real, -1.4, rtol=1e-12)


def _loop():
    """G(z) = 0.1/(z - 0.9) with a PI controller, as q^-1 polynomials."""
    A, B = [1.0, -0.9], [0.0, 0.1]
    R, S = [2.0, -1.6], [1.0, -1.0]
    return A, B, R, S


def test_margins_against_python_control():
    A, B, R, S = _loop()
    a = analyse_loop(R, S, A, B, 0, TS)
    L = control.tf(np.polymul(B, R), np.polymul(A, S), TS)  # same coefficient lists read in z
    gm, pm, sm, wg, wp, ws = control.stability_margins(L)
    assert a.stable
    assert a.modulus_margin == pytest.approx(sm, rel=1e-4)
    assert a.phase_margin == pytest.approx(pm, rel=1e-6)
    assert a.phase_margin_frequency == pytest.approx(wp, rel=1e-6)
    assert a.delay_margin == pytest.approx(np.radians(pm) / wp, rel=1e-6)
    assert a.delay_margin_samples == pytest.approx(a.delay_margin / TS)


def test_gain_margin_against_python_control_with_a_delay():
    A, B, R, S = _loop()
    a = analyse_loop(R, S, A, B, 1, TS)
    L = control.tf(np.polymul(poly.shift(B, 1), R), np.pad(np.polymul(A, S), (0, 1)), TS)
    gm, pm, sm, wg, wp, ws = control.stability_margins(L)
    assert a.gain_margin == pytest.approx(gm, rel=1e-6)
    assert a.gain_margin_frequency == pytest.approx(wg, rel=1e-6)
    assert a.phase_margin == pytest.approx(pm, rel=1e-6)


def test_gain_margin_at_nyquist():
    """Here the phase crosses -180 deg at the Nyquist frequency itself, where python-control's
    sweep ends and reports inf. Closed form: GM = 1/|L(z = -1)|; the roots confirm it."""
    A, B, R, S = _loop()
    a = analyse_loop(R, S, A, B, 0, TS)
    at_minus_one = lambda p: np.polyval(np.asarray(p)[::-1], -1.0)  # noqa: E731
    L = at_minus_one(B) * at_minus_one(R) / (at_minus_one(A) * at_minus_one(S))
    assert a.gain_margin == pytest.approx(1 / abs(L), rel=1e-9)
    assert analyse_loop(np.multiply(R, 0.99 * a.gain_margin), S, A, B, 0, TS).stable
    assert not analyse_loop(np.multiply(R, 1.01 * a.gain_margin), S, A, B, 0, TS).stable


def test_delay_margin_is_what_a_delay_destabilises():
    """Adding d whole samples of delay: stable below the delay margin, unstable beyond it."""
    A, B, R, S = _loop()
    a = analyse_loop(R, S, A, B, 0, TS)
    d_ok = int(np.floor(a.delay_margin_samples))
    assert analyse_loop(R, S, A, B, d_ok, TS).stable
    assert not analyse_loop(R, S, A, B, d_ok + 1, TS).stable


def test_unstable_loop_shows_no_margins():
    A, B, R, S = _loop()
    a = analyse_loop(np.multiply(R, 12.0), S, A, B, 0, TS)  # beyond the gain margin of 10.56
    assert not a.stable and a.max_pole_modulus > 1
    assert a.modulus_margin is None and a.delay_margin is None and a.phase_margin is None
    assert a.gain_margin is None and a.modulus_template_ok is None


def test_sensitivity_functions_add_up():
    A, B, R, S = _loop()
    a = analyse_loop(R, S, A, B, 0, TS)
    # Syp + Typ = 1 on every frequency: check through the complex values
    w = a.frequencies
    P = poly.frequency_response(poly.add(poly.mul(A, S), poly.mul(B, R)), w, TS)
    syp = poly.frequency_response(poly.mul(A, S), w, TS) / P
    typ = poly.frequency_response(poly.mul(B, R), w, TS) / P
    np.testing.assert_allclose(syp + typ, 1, atol=1e-12)
    np.testing.assert_allclose(np.abs(syp), a.syp, rtol=1e-12)


@pytest.fixture(scope="module")
def antiroll_models():
    hom = TransferFunction.from_coefficients(EQ5_NUM, EQ5_DEN)
    rom = TransferFunction.from_coefficients([-1.19654754, 19.48564186], [1.0, 1.1823902, 0.33627515])  # a hybrid ROM
    return hom, rom, poly.plant_polynomials(zoh(hom, TS)), poly.plant_polynomials(zoh(rom, TS))


PAPER_SPEC = PolePlacementDesign(
    type="pole_placement",
    closed_loop={"plant_poles": True, "auxiliary": [0.5]},
    tracking={"reference_model": {"poles": [0.8187, 0.5]}},
)


def test_paper_mode_bezout_residual(antiroll_models):
    _, _, _, (A, B) = antiroll_models
    ctl = pole_placement(PAPER_SPEC, A, B, 0, TS, "t")
    achieved = poly.add(poly.mul(A, ctl.S), poly.mul(B, ctl.R))
    np.testing.assert_allclose(achieved[: ctl.P.size], ctl.P, atol=1e-10)
    np.testing.assert_allclose(ctl.P, poly.mul(A, [1, -0.5]), atol=1e-12)
    np.testing.assert_allclose(ctl.Am, [1, -1.3187, 0.40935], atol=1e-12)
    assert ctl.Bm[0] == pytest.approx(1 - 1.3187 + 0.40935)
    np.testing.assert_allclose(ctl.T, ctl.P / poly.at_one(B), rtol=1e-12)


def test_robust_design_guarantee_checked_independently(antiroll_models):
    hom, rom, (Ah, Bh), (A, B) = antiroll_models
    central = pole_placement(PAPER_SPEC, A, B, 0, TS, "t")
    res = robust_design(central, RobustDesign(type="robust", central="c"), A, B, zoh(hom, TS).ss, 0, TS, "t")
    R, S = res.controller.R, res.controller.S
    # the design-model closed loop is unchanged
    achieved = poly.add(poly.mul(A, S), poly.mul(B, R))
    np.testing.assert_allclose(achieved[: central.P.size], central.P, atol=1e-9)
    np.testing.assert_allclose(achieved[central.P.size :], 0, atol=1e-9)
    assert abs(poly.at_one(S)) < 1e-12  # integrator kept
    # independent HOM closed loop: python-control feedback of the discrete transfer functions
    plant = control.tf(*[np.asarray(c) for c in (zoh(hom, TS).num, zoh(hom, TS).den)], TS)
    n = max(R.size, S.size)
    controller = control.tf(np.pad(R, (0, n - R.size)), np.pad(S, (0, n - S.size)), TS)
    poles = control.feedback(plant * controller, 1).poles()
    assert np.max(np.abs(poles)) < 1
    for Am_, Bm_ in ((A, B), (Ah, Bh)):
        a = analyse_loop(R, S, Am_, Bm_, 0, TS)
        assert a.stable and a.modulus_margin >= 0.5 and a.delay_margin >= TS


def test_paper_mode_controller_is_unstable_on_the_hom(antiroll_models):
    """A finding, computed: the section 4.2 design does not stabilise the discretised eq. (5)."""
    _, _, (Ah, Bh), (A, B) = antiroll_models
    ctl = pole_placement(PAPER_SPEC, A, B, 0, TS, "t")
    assert not analyse_loop(ctl.R, ctl.S, Ah, Bh, 0, TS).stable


def test_infeasible_robust_problem_names_the_constraint(antiroll_models):
    """On the design model alone the problem is convex: its infeasibility is a proof and names the constraint; on
    the HOM's own loop the search is local: where it stops it says not found, not infeasible."""
    hom, _, (Ah, Bh), (A, B) = antiroll_models
    central = pole_placement(PAPER_SPEC, A, B, 0, TS, "t")
    with pytest.raises(ProblemError, match=r"t.robust_over: not found \(got \['hom'\]\).*not a proof"):
        robust_design(
            central, RobustDesign(type="robust", central="c", fir_length=1), A, B, zoh(hom, TS).ss, 0, TS, "t"
        )
    with pytest.raises(ProblemError, match="infeasible.*'modulus margin on the design model'"):
        robust_design(
            central, RobustDesign(type="robust", central="c", modulus_margin=0.99), A, B, zoh(hom, TS).ss, 0, TS, "t"
        )


def test_notch_and_nyquist_fixed_parts_open_the_loop():
    from studio.control.design.rst import fixed_parts

    spec = PolePlacementDesign(
        type="pole_placement", closed_loop=ClosedLoopPoles(), open_at_nyquist=True, notch_frequencies=[11.08]
    )
    H_S, H_R = fixed_parts(spec, TS)
    assert abs(poly.frequency_response(H_R, np.array([np.pi / TS]), TS)[0]) < 1e-12
    assert abs(poly.frequency_response(H_R, np.array([11.08]), TS)[0]) < 1e-12
    np.testing.assert_allclose(H_S, [1, -1])


def test_design_model_must_exist():
    text = MINIMAL + "control:\n  sampling_time: 0.1\n  designs:\n    a: {type: pole_placement, closed_loop: {}}\n"
    from studio.workflows.check import prepare_plant

    with pytest.raises(ProblemError, match=r"control.designs.a.model: needs a reduction section \(got 'rom'\)"):
        prepare_plant(parse_problem(text), "p.yaml")


def test_simulated_samples_match_the_closed_loop_transfer_function(antiroll_models):
    """At the samples, y = B T/P y* (scipy.signal.lfilter of the closed loop), with no disturbance."""
    from studio.simulate import simulate

    _, rom, _, (A, B) = antiroll_models
    ctl = pole_placement(PAPER_SPEC, A, B, 0, TS, "t")
    sim = simulate(ctl, rom, TS, 6.0, 1.0, None)
    num, den = poly.mul(B, ctl.T), poly.add(poly.mul(A, ctl.S), poly.mul(B, ctl.R))
    y = scipy.signal.lfilter(num, den, sim.y_star)  # polynomials in q^-1 are lfilter's b, a
    np.testing.assert_allclose(sim.y_samples, y, atol=1e-9)
    # the fine grid passes through the samples
    np.testing.assert_allclose(np.interp(sim.t_samples, sim.t, sim.y), sim.y_samples, atol=1e-12)


def test_output_disturbance_is_size_times_reference(antiroll_models):
    from studio.simulate import simulate

    _, rom, _, (A, B) = antiroll_models
    ctl = pole_placement(PAPER_SPEC, A, B, 0, TS, "t")
    clean = simulate(ctl, rom, TS, 6.0, 2.0, None)
    hit = simulate(ctl, rom, TS, 6.0, 2.0, (3.0, 0.1))
    k = int(round(3.0 / TS))
    assert hit.y_samples[k] - clean.y_samples[k] == pytest.approx(0.2, rel=1e-9)
    np.testing.assert_allclose(hit.y_samples[:k], clean.y_samples[:k], atol=1e-12)


def test_metrics_on_a_first_order_response():
    """y = 1 - exp(-t) sampled at 0.1 s: the tracking step's true settling is the first sample with
    exp(-t_k) <= 0.02 (closed form: ceil(10 ln 50) samples), the overshoot 0 about the final value 1."""
    from studio.control.analysis.settling import StepSystem, settle
    from studio.simulate import Simulation, metrics

    t = np.linspace(0, 10, 100_001)
    y = 1 - np.exp(-t)
    sim = Simulation(
        t=t,
        y=y,
        u=np.ones_like(t),
        reference=np.ones_like(t),
        y_star=np.ones(101),
        t_samples=t[::1000],
        y_samples=y[::1000],
        u_samples=np.ones(101),
        extra={},
    )
    a = np.exp(-0.1)
    tracking = settle(StepSystem(np.array([[a]]), np.array([1 - a]), np.array([1.0]), 0.0), 1.0, 0.1)
    m = metrics(sim, None, 0.1, tracking, None)
    assert m.settling_time == pytest.approx(np.ceil(10 * np.log(50)) * 0.1, abs=1e-12)
    assert m.overshoot == 0.0 and m.final_value == pytest.approx(1.0, abs=1e-12)
    assert m.steady_state_error == pytest.approx(np.exp(-10), rel=1e-3)


def test_conic_solver_failure_is_a_numerical_error(antiroll_models, monkeypatch):
    import cvxpy as cp

    from studio.errors import NumericalError

    hom, _, (Ah, Bh), (A, B) = antiroll_models
    central = pole_placement(PAPER_SPEC, A, B, 0, TS, "t")

    def broken(self, *args, **kwargs):
        raise cp.error.SolverError("Clarabel crashed")

    monkeypatch.setattr(cp.Problem, "solve", broken)
    with pytest.raises(NumericalError, match="the conic solver failed: Clarabel crashed") as info:
        robust_design(central, RobustDesign(type="robust", central="c"), A, B, zoh(hom, TS).ss, 0, TS, "t")
    assert info.value.status == "solver_error"


def test_the_margins_record_takes_every_field_of_the_loop_analysis():
    """model.Margins is built from LoopAnalysis by field name: every field of each is accounted for."""
    from dataclasses import fields

    from studio.control.analysis.margins import LoopAnalysis
    from studio.control.results import JUDGED, LISTS, NOT_STORED, RENAMED
    from studio.model.control import Margins

    analysis = {f.name for f in fields(LoopAnalysis)}
    record = {f.name for f in fields(Margins)}
    assert record - analysis == (set(JUDGED) | set(RENAMED)) - analysis  # the record's own fields
    assert set(JUDGED) | set(RENAMED) <= record
    assert analysis - record == set(RENAMED.values()) | set(NOT_STORED)
    assert set(LISTS) <= analysis & record
