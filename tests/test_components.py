"""Component models against hand computations from their formulas (eq. 7-8, full-load curve,
governor, resistance, Curtius-Kniffler)."""

import math
import warnings

import numpy as np
import pytest
import sympy as sp

from derivation.models.components import (
    DEFAULT_CONVERTER,
    ConverterCharacteristic,
    Engine,
    ParameterError,
    adhesion_coefficient,
    converter_torques,
    engine_torque,
    resistance_force,
    resistance_moment_on_turbine,
)
from derivation.models.components.resistance import V_EPS
from derivation.models.dhmu import omega_1, omega_2, t
from derivation.models.params import load_params

K = 18.4
#: the default table with the dissipation-only overrun law (law = "table")
TABLE = ConverterCharacteristic(lam=DEFAULT_CONVERTER.lam, mu=DEFAULT_CONVERTER.mu,
                                m_p=DEFAULT_CONVERTER.m_p)


def torques(char, w_p, w_t):
    M_p, M_t = converter_torques(char, K, omega_1, omega_2)
    subs = {omega_1: w_p, omega_2: w_t}
    return float(M_p.subs(subs)), float(M_t.subs(subs))


def torque_arrays(char, w_p, w_t):
    """(M_p, M_t) as numpy arrays over the arrays of speeds (lambdified once)."""
    fn = sp.lambdify((omega_1, omega_2), converter_torques(char, K, omega_1, omega_2))
    w_p, w_t = np.broadcast_arrays(np.asarray(w_p, dtype=float), np.asarray(w_t, dtype=float))
    return tuple(np.broadcast_to(x, w_p.shape) for x in fn(w_p, w_t))


def pump_torque_at_stall(w_p, m_p=1.0):
    """Eq. (7) by hand: n_p in rpm."""
    n_p = 30 * w_p / math.pi
    return m_p * K * (n_p / 100) ** 2


# -- converter ------------------------------------------------------------------------------

def test_stall_gives_mu0_times_pump_torque():
    M_p, M_t = torques(DEFAULT_CONVERTER, 150.0, 0.0)
    expected = 18.4 * (30 * 150 / math.pi / 100) ** 2  # m_p(0) = 1
    assert M_p == pytest.approx(expected, rel=1e-12)
    assert M_t == pytest.approx(2.60 * expected, rel=1e-12)


def test_interpolation_between_table_points():
    # lambda = 0.99 lies between (0.95, mu 0.40, m_p 0.62) and (1.0, 0, 0.50)
    M_p, M_t = torques(DEFAULT_CONVERTER, 100.0, 99.0)
    m_p = 0.62 + (0.50 - 0.62) * 0.8
    mu = 0.40 * 0.2
    assert M_p == pytest.approx(pump_torque_at_stall(100.0, m_p), rel=1e-9)
    assert M_t == pytest.approx(mu * M_p, rel=1e-9)


def test_table_law_continuous_and_braking_above_one():
    w_p = 120.0
    below = torques(TABLE, w_p, w_p * (1 - 1e-9))
    above = torques(TABLE, w_p, w_p * (1 + 1e-9))
    scale = pump_torque_at_stall(w_p)
    assert abs(below[0] - above[0]) < 1e-6 * scale
    assert abs(below[1] - above[1]) < 1e-6 * scale
    # lambda = 1.05: the pump coefficient falls as m_p(1)/lambda^2; the turbine reads the
    # table at 2 - lambda = 0.95 with its torque reversed (mu(1) = 0)
    M_p, M_t = torques(TABLE, w_p, 1.05 * w_p)
    assert M_p == pytest.approx(pump_torque_at_stall(w_p, 0.50 / 1.05**2), rel=1e-9)
    assert M_t == pytest.approx(-0.40 * pump_torque_at_stall(w_p, 0.62), rel=1e-9)
    # braking grows with the overrun and is held beyond lambda = 2, the pump load falls
    M_p, M_t = torques(TABLE, w_p, 1.5 * w_p)
    assert M_p == pytest.approx(pump_torque_at_stall(w_p, 0.50 / 1.5**2), rel=1e-9)
    assert M_t == pytest.approx(-1.68 * pump_torque_at_stall(w_p, 0.94), rel=1e-9)
    M_p, M_t = torques(TABLE, w_p, 3 * w_p)
    assert M_p == pytest.approx(pump_torque_at_stall(w_p, 0.50 / 9), rel=1e-9)
    assert M_t == pytest.approx(-2.60 * pump_torque_at_stall(w_p), rel=1e-9)


def test_table_law_pump_load_does_not_feed_the_governor_back():
    """Above lambda = 1 M_p falls with lambda at a fixed pump speed, and grows with the pump
    speed at a fixed turbine speed (M_p ~ omega_p^4/omega_t^2: doubling omega_p from an
    overrun of 2 to 1 multiplies it by 16, with m_p(1) = 0.5 at both ends of the check)."""
    w_p = 100.0
    M_p = [torques(TABLE, w_p, lam * w_p)[0] for lam in np.linspace(1, 3, 81)]
    assert np.all(np.diff(M_p) < 0)
    w_t = 200.0
    low, high = (torques(TABLE, w, w_t)[0] for w in (100.0, 200.0))
    assert low == pytest.approx(pump_torque_at_stall(100.0, 0.5 / 4), rel=1e-9)
    assert high == pytest.approx(16 * low, rel=1e-9)


def test_table_law_overrun_only_dissipates():
    """Converter loss M_p w_p - M_t w_t > 0 over the whole overrun range: the pump takes
    power (m_p > 0) and the turbine is braked (mu <= 0)."""
    lam = np.linspace(1.0, 3.0, 401)
    ev = TABLE.evaluate(lam)
    assert np.all(ev["m_p"] > 0) and np.all(ev["mu"] <= 0)
    assert np.all(ev["m_p"] * (1 - ev["mu"] * lam) > 0)


def test_engine_braking_law_by_hand():
    """law = "engine_braking" (the default): each torque above lambda = 1 is
    m(1) lambda^2 + (2 m(1) - m'(1)) (lambda - lambda^2), with the table's values and
    left slopes at 1: m_p(1) = 0.5, m_p'(1) = (0.50 - 0.62)/0.05 = -2.4; the turbine's
    mu m_p has (mu m_p)(1) = 0 and slope mu'(1) m_p(1) = (0 - 0.40)/0.05 * 0.5 = -4."""
    w_p = 120.0
    for lam in (1.05, 1.5, 3.0):
        M_p, M_t = torques(DEFAULT_CONVERTER, w_p, lam * w_p)
        m_p = 0.5 * lam**2 + (1.0 + 2.4) * (lam - lam**2)
        m_t = 4.0 * (lam - lam**2)
        assert M_p == pytest.approx(pump_torque_at_stall(w_p, m_p), rel=1e-9)
        assert M_t == pytest.approx(pump_torque_at_stall(w_p, m_t), rel=1e-9)
    # C1 at lambda = 1: values and slopes from both sides (central differences)
    h, scale = 1e-6, pump_torque_at_stall(w_p)
    left = [torques(DEFAULT_CONVERTER, w_p, w_p * (1 - k * h)) for k in (0, 1)]
    right = [torques(DEFAULT_CONVERTER, w_p, w_p * (1 + k * h)) for k in (0, 1)]
    for i in (0, 1):
        assert abs(left[0][i] - right[0][i]) < 1e-9 * scale
        slope_left = (left[0][i] - left[1][i]) / h
        slope_right = (right[1][i] - right[0][i]) / h
        assert slope_left == pytest.approx(slope_right, rel=1e-4)
    assert DEFAULT_CONVERTER.pump_zero == pytest.approx(3.4 / 2.9, rel=1e-12)


def test_engine_braking_power_flows_from_the_wheels_to_the_engine():
    """Beyond lambda = 3.4/2.9 the pump torque is negative: the power M_p omega_p flows
    into the engine shaft; the turbine takes more from the wheels (loss > 0)."""
    lam = np.linspace(1.0, 20.0, 3801)
    w_p = 100.0
    M_p, M_t = torque_arrays(DEFAULT_CONVERTER, w_p, lam * w_p)
    P_pump, P_turbine = M_p * w_p, M_t * lam * w_p  # power into the converter
    assert np.all(P_turbine[1:] < 0)  # the turbine is braked from lambda = 1 on
    beyond = lam > DEFAULT_CONVERTER.pump_zero + 1e-9
    assert np.all(P_pump[beyond] < 0) and np.all(P_pump[~beyond] >= 0)
    assert np.all(P_pump - P_turbine > 0)  # the loss: heat in the oil
    share = DEFAULT_CONVERTER.evaluate(lam)["eta"]  # returned / taken, once it returns
    assert np.allclose(share[beyond], P_pump[beyond] / P_turbine[beyond], rtol=1e-9)
    assert np.all(share[~beyond] == 0)


def test_engine_braking_pump_load_grows_with_the_pump_speed():
    """At a fixed turbine speed the pump torque grows with the pump speed over the whole
    overrun (the governor is not fed back): M_p = (3.4 nu - 2.9) K (n_t/100)^2 with
    nu = omega_p/omega_t."""
    w_t = 200.0
    w_p = np.linspace(10.0, 200.0, 191)
    M_p = torque_arrays(DEFAULT_CONVERTER, w_p, w_t)[0]
    assert np.all(np.diff(M_p) > 0)
    assert M_p == pytest.approx(pump_torque_at_stall(w_t, 3.4 * w_p / w_t - 2.9), rel=1e-9)


def test_given_speed_ratio_symbol_is_used():
    lam = sp.Symbol("lambda", real=True)
    M_p, M_t = converter_torques(DEFAULT_CONVERTER, K, omega_1, omega_2, lam=lam)
    M_p0, M_t0 = (e.subs({lam: 0.5, omega_1: 100.0}) for e in (M_p, M_t))
    assert float(M_p0) == pytest.approx(pump_torque_at_stall(100.0, 0.94), rel=1e-12)
    assert float(M_t0) == pytest.approx(1.68 * float(M_p0), rel=1e-12)


def test_reversed_turbine_holds_stall_values():
    M_p, M_t = torques(DEFAULT_CONVERTER, 100.0, -30.0)
    assert M_p == pytest.approx(pump_torque_at_stall(100.0), rel=1e-9)
    assert M_t == pytest.approx(2.60 * M_p, rel=1e-9)


def test_standing_pump_gives_zero_torques_without_nan():
    M_p, M_t = converter_torques(DEFAULT_CONVERTER, K, omega_1, omega_2)
    f = sp.lambdify((omega_1, omega_2), (M_p, M_t), modules="numpy")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = np.array(f(np.array([0.0, 0.0, 1e-12]), np.array([0.0, 50.0, -50.0])))
    assert np.all(np.isfinite(out))
    assert np.all(np.abs(out) < 1e-15)
    assert torques(DEFAULT_CONVERTER, 0.0, 80.0) == (0.0, 0.0)


def test_reversed_pump_gives_reversed_torque():
    M_p, _ = torques(DEFAULT_CONVERTER, -100.0, 0.0)
    assert M_p == pytest.approx(-pump_torque_at_stall(100.0), rel=1e-12)


def test_efficiency_maximum():
    """On [0.6, 0.7] eta = lam (2.91 - 2.4 lam): vertex at 2.91/4.8, value 2.91^2/9.6."""
    lam = np.linspace(0, 1, 160001)
    eta = DEFAULT_CONVERTER.evaluate(lam)["eta"]
    assert lam[np.argmax(eta)] == pytest.approx(2.91 / 4.8, abs=1e-5)
    assert eta.max() == pytest.approx(2.91**2 / 9.6, rel=1e-9)
    assert DEFAULT_CONVERTER.evaluate([0.6])["eta"][0] == pytest.approx(1.47 * 0.6)


GOOD = {"lam": (0, 0.5, 1), "mu": (2, 1, 0), "m_p": (1, 0.8, 0.5)}


@pytest.mark.parametrize("change, message", [
    ({"lam": (0.1, 0.5, 1)}, "start at exactly 0"),
    ({"lam": (0, 0.5, 0.9)}, "end at 1.0"),
    ({"lam": (0, 0.5, 0.5, 1), "mu": (2, 1, 1, 0), "m_p": (1, .8, .8, .5)}, "strictly increasing"),
    ({"lam": (0, 0.6, 0.5, 1), "mu": (2, 1, 1, 0), "m_p": (1, .8, .8, .5)}, "strictly increasing"),
    ({"mu": (2, -0.1, 0)}, r"mu\[1\] must be >= 0"),
    ({"m_p": (1, 0.0, 0.5)}, r"m_p\[1\] must be > 0"),
    ({"mu": (2, float("nan"), 0)}, r"mu\[1\] must be a finite number"),
    ({"m_p": (1, float("inf"), 0.5)}, r"m_p\[1\] must be a finite number"),
    ({"mu": (2, 0)}, "converter.mu must have as many points"),
    ({"lam": (0,), "mu": (2,), "m_p": (1,)}, "at least 2 points"),
    ({"mu": (2, True, 0)}, r"mu\[1\] must be a real number"),
    ({"m_p": (1, "0.8", 0.5)}, r"m_p\[1\] must be a real number"),
    ({"lam": "0 0.5 1"}, "converter.lam must be a list"),
])
def test_bad_tables(change, message):
    with pytest.raises(ParameterError, match=message):
        ConverterCharacteristic(**{**GOOD, **change})


# -- engine ---------------------------------------------------------------------------------

def M_e(engine, n_rpm, time=0.0):
    return float(engine_torque(engine, t, omega_1).subs({t: time, omega_1: n_rpm * math.pi / 30}))


def test_engine_corner():
    eng = Engine()  # the paper: 3600 N m, 550 kW
    omega_c = 550e3 / 3600
    assert 30 * omega_c / math.pi == pytest.approx(1459.0, abs=0.5)
    n_c = 30 * omega_c / math.pi
    assert M_e(eng, n_c) == pytest.approx(3600.0, rel=1e-12)
    assert M_e(eng, n_c) * omega_c == pytest.approx(550e3, rel=1e-12)
    assert M_e(eng, 1000.0) == pytest.approx(3600.0, rel=1e-12)
    assert M_e(eng, 1700.0) == pytest.approx(550e3 / (1700 * math.pi / 30), rel=1e-12)
    curve = eng.full_load_curve([1000.0, n_c, 1700.0])
    assert curve == pytest.approx([3600.0, 3600.0, 550e3 / (1700 * math.pi / 30)], rel=1e-12)
    assert eng.power_hyperbola([1700.0])[0] == pytest.approx(550e3 / (1700 * math.pi / 30))


def test_governor_cut_off_at_full_throttle():
    eng = Engine(n_rated_rpm=1800, n_cutoff_rpm=1950, t_ramp=0.0)
    full = 550e3 / (1875 * math.pi / 30)
    assert M_e(eng, 1800.0) == pytest.approx(550e3 / (1800 * math.pi / 30), rel=1e-12)
    assert M_e(eng, 1875.0) == pytest.approx(0.5 * full, rel=1e-9)
    assert M_e(eng, 1950.0) == 0.0
    assert M_e(eng, 2500.0) == 0.0


def test_governor_holds_idle_at_zero_throttle():
    eng = Engine(n_idle_rpm=600, n_rated_rpm=1800, n_cutoff_rpm=1950, t_ramp=10.0)
    # at t = 0 the throttle is 0 (to 1e-10): full torque up to 600, zero at 600 + 150 rpm
    assert M_e(eng, 600.0) == pytest.approx(3600.0, rel=1e-9)
    assert M_e(eng, 675.0) == pytest.approx(1800.0, rel=1e-6)
    assert M_e(eng, 750.0) == pytest.approx(0.0, abs=1e-5)


def test_firing_speed_and_stall():
    eng = Engine(n_min_rpm=400, n_idle_rpm=600)
    assert M_e(eng, 500.0) == pytest.approx(1800.0, rel=1e-12)
    assert M_e(eng, 400.0) == 0.0
    assert M_e(eng, 0.0) == 0.0
    assert M_e(eng, -100.0) == 0.0


def test_throttle_ramp():
    eng = Engine(n_idle_rpm=600, n_rated_rpm=1800, n_cutoff_rpm=1950, t_ramp=4.0)
    # throttle 1/4 at t = 1 s: set speed 600 + 0.25*1200 = 900 rpm; half torque at 975 rpm
    assert M_e(eng, 975.0, time=1.0) == pytest.approx(1800.0, rel=1e-6)
    assert M_e(eng, 1875.0, time=5.0) == pytest.approx(0.5 * 550e3 / (1875 * math.pi / 30))
    # before t = 0 the throttle is 0: idle governor, (750 - 700)/150 of full torque
    assert M_e(eng, 700.0, time=-1.0) == pytest.approx(3600.0 / 3, rel=1e-12)


@pytest.mark.parametrize("change, name", [
    ({"M_max": 0.0}, "M_max"), ({"P_max": -1.0}, "P_max"), ({"t_ramp": -1.0}, "t_ramp"),
    ({"n_idle_rpm": 300.0}, "n_idle_rpm"), ({"n_cutoff_rpm": 1700.0}, "n_cutoff_rpm"),
    ({"n_min_rpm": float("nan")}, "n_min_rpm"), ({"M_max": "3600"}, "M_max"),
])
def test_bad_engine(change, name):
    with pytest.raises(ParameterError, match=name):
        Engine(**change)


# -- resistance and adhesion ----------------------------------------------------------------

PAPER = load_params("paper")


def F_r(params, speed):
    return float(resistance_force(params, sp.Float(speed)))


def test_rolling_resistance_of_the_paper():
    assert F_r(PAPER, 5.0) == pytest.approx(0.015 * 68000 * 9.81, rel=1e-12)
    assert F_r(PAPER, -5.0) == pytest.approx(-0.015 * 68000 * 9.81, rel=1e-12)
    assert F_r(PAPER, 0.0) == 0.0
    assert F_r(PAPER, V_EPS / 2) == pytest.approx(0.5 * 0.015 * 68000 * 9.81, rel=1e-12)


def test_moment_on_turbine_matches_the_derived_M_r():
    """The DHMU derivation's M_r = f m_t g R/(i_g i_d) (power of the rolling force)."""
    from derivation.models.dhmu import dhmu_model
    expected = float(dhmu_model().M_r.subs(PAPER.numeric_subs()))
    got = float(resistance_moment_on_turbine(PAPER, sp.Float(3.0)))
    assert got == pytest.approx(expected, rel=1e-12)
    assert got == pytest.approx(0.015 * 68000 * 9.81 * 0.425 / (PAPER.i_g * 3.0), rel=1e-12)


def test_gradient_and_davis():
    p = PAPER.replace(gradient_permille=10.0, davis_A=500.0, davis_B=40.0, davis_C=5.0, f=0.002)
    grade = 68000 * 9.81 * math.sin(math.atan(0.010))
    assert F_r(p, 0.0) == pytest.approx(grade, rel=1e-12)
    rolling = 0.002 * 68000 * 9.81 + 500
    assert F_r(p, 10.0) == pytest.approx(rolling + 400 + 500 + grade, rel=1e-12)
    assert F_r(p, -10.0) == pytest.approx(-(rolling + 400 + 500) + grade, rel=1e-12)
    down = p.replace(gradient_permille=-10.0)
    assert F_r(down, 0.0) == pytest.approx(-grade, rel=1e-12)


def test_curtius_kniffler():
    assert adhesion_coefficient(0.0) == pytest.approx(7.5 / 44 + 0.161)
    assert adhesion_coefficient(100 / 3.6) == pytest.approx(7.5 / 144 + 0.161)
    assert adhesion_coefficient(0.0) == pytest.approx(0.3315, abs=1e-4)


def test_a_new_converter_law_is_picked_by_the_parameter_file(tmp_path, monkeypatch):
    """The extension point of README's "Where a change goes": a law registered in LAWS is
    read from a parameter file's [converter] table and drives the simulation."""
    import numpy as np
    import sympy as sp

    from derivation.models.components import converter
    from derivation.models.params import DATA_DIR, load_params
    from derivation.simulation import simulate

    class Weaker(converter.ConverterCharacteristic):
        """The table's torque ratio, 10 % lower."""

        law = "weaker"

        def torque_ratio(self, lam_expr):
            return sp.Float(0.9) * super().torque_ratio(lam_expr)

        def as_dict(self):
            return {"law": self.law, **super().as_dict()}

    monkeypatch.setitem(converter.LAWS, "weaker", Weaker)
    text = (DATA_DIR / "paper.toml").read_text(encoding="utf-8")
    path = tmp_path / "weaker.toml"
    assert 'law = "engine_braking"' in text
    path.write_text(text.replace('law = "engine_braking"', 'law = "weaker"'), encoding="utf-8")
    params = load_params(path)
    assert isinstance(params.converter, Weaker)
    assert load_params(_roundtrip(params, tmp_path)).converter == params.converter
    res, base = simulate(params, 10.0), simulate("paper", 10.0)
    s, b = res.signals, base.signals
    k = 50  # t = 0.2 s: the pump slips, lambda well inside the table
    lam = s["lambda"][k]
    mu_table = float(np.interp(lam, params.converter.lam, params.converter.mu))
    assert s["M_t_Nm"][k] / s["M_p_Nm"][k] == pytest.approx(0.9 * mu_table, rel=1e-9)
    assert s["v_kmh"][-1] < b["v_kmh"][-1]


def _roundtrip(params, folder):
    path = folder / "again.toml"
    path.write_text(params.to_toml(), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def guarded_speed_ratio():
    """lambda(theta_1, theta_3) as the generated code of the DHMU computes it."""
    from derivation.models.assemble import dhmu_spec
    from derivation.models.dhmu import lam

    spec = dhmu_spec(load_params("paper"))
    return sp.lambdify((spec.state[0], spec.state[2]), dict(spec.assignments)[lam])


@pytest.mark.parametrize("omega_p", [1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0])
def test_guarded_speed_ratio_error_bound(guarded_speed_ratio, omega_p):
    """The guarded quotient lambda = w_t w_p/(w_p^2 + eps^2) of the generated code differs
    from w_t/w_p by the relative error eps^2/(w_p^2 + eps^2), about eps^2/w_p^2 (1e-6 at
    1 mrad/s, 1e-12 at 1 rad/s), computed here in exact rational arithmetic."""
    from fractions import Fraction

    from derivation.models.components.converter import OMEGA_EPS

    omega_t = 0.6 * omega_p
    exact = Fraction(omega_t) / Fraction(omega_p)
    error = abs(float((Fraction(guarded_speed_ratio(omega_p, omega_t)) - exact) / exact))
    bound = OMEGA_EPS**2 / (omega_p**2 + OMEGA_EPS**2)
    ulp = 4 * np.finfo(float).eps
    assert bound - ulp <= error <= bound + ulp  # the bound is the error, not a loose limit
