"""A class's worth of submissions, over five models loaded from model files.

The DHMU of the paper, its climb (E_P = m_t g h(s)), a gear pair, two masses on springs
and a pendulum on a cart. Every relation below is written out by hand from the
model's energies (the derivations are in the comments), independently of the package:
correct forms in every notation a student uses, typical mistakes with the diagnosis
they must get, and hostile or pathological input that must be refused or answered
within the time bound.
"""

import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from derivation.check import check
from derivation.check.verdict import STATUSES
from derivation.models.modelfile import load_model

MODELS = {name: load_model(name) for name in ("dhmu", "climb", "gear_pair", "two_masses",
                                              "cart_pendulum")}
TIME_BOUND = 5.0  #: seconds any single submission may take (the issue's bound)


def verdicts(model, answer, **kw):
    t0 = time.perf_counter()
    report = check(answer, model=MODELS[model], **kw)
    elapsed = time.perf_counter() - t0
    assert elapsed < TIME_BOUND, (answer, elapsed)
    return report.verdicts


# -- correct forms, in every notation ----------------------------------------------------------
# (model, answer, the relation it is)
CORRECT = [
    # DHMU: E_K (eq. 2, 4, 5), E_D (6), kinematics (3), loads (7-12), steps of eq. (1)
    ("dhmu", "E_K = 1/2 I_e omega_1^2 + 1/2 I_p omega_1^2 + 1/2 I_t omega_2^2 "
             "+ 1/2 I_4 omega_3^2 + 1/2 I_5 omega_4^2 + 1/2 m_t v^2", "E_K"),
    ("dhmu", r"E_K = \frac{1}{2} I_{1red} \omega_1^2 + \frac{1}{2} I_{2red} \omega_2^2", "E_K"),
    ("dhmu", "E_K = ½ I_1red ω1² + ½ I_2red ω2²", "E_K"),
    ("dhmu", r"E_K = {1 \over 2} I_{1red} \omega^2_1 + {1 \over 2} I_{2red} \omega^2_2", "E_K"),
    ("dhmu", r"E_K = \frac12 I_{1red}\dot{\varphi}_1^2 + \frac12 I_{2red}\dot{\varphi}_2^2",
     "E_K"),
    ("dhmu", "E_K = ½·I_1red·φ̇₁² + ½·I_2red·φ̇₂²", "E_K"),
    ("dhmu", "\ufeffE_D = (b_1 omega_1^2 + b_2 omega_2^2)/2", "E_D"),
    ("dhmu", "E_D = 1/2 b_1 phi_1_dot^2 + 1/2 b_2 phi_2_dot^2   (6)", "E_D"),
    ("dhmu", r"E_D = \frac{1}{2} b_1 \omega_1^2 + \frac{1}{2} b_2 \omega_2^2 \tag{6}", "E_D"),
    ("dhmu", "E_P = 0", "E_P"),
    ("dhmu", "omega_4 = omega_2/(i_g i_d)", "omega_4"),
    ("dhmu", r"v = \frac{R \omega_2}{i_g i_d}", "v"),
    ("dhmu", "v = R*omega_3/i_d  % the rolling condition", "v"),
    ("dhmu", "P = M_e omega_1 - M_p omega_p + M_t omega_2 - f m_t g v", "P"),
    ("dhmu", "P = (M_e - M_p) phi_1' + (M_t - f m_t g R/(i_g i_d)) phi_2'", "P"),
    ("dhmu", "M_p = m_p K (n_p/100)^2", "M_p"),
    ("dhmu", "M_p = m_p*K*(30*omega_1/(100*pi))^2", "M_p"),
    ("dhmu", r"M_t = M_p \cdot \frac{\eta}{\lambda}", "M_t"),
    ("dhmu", "M_t = mu*M_p", "M_t"),
    ("dhmu", "lambda = omega_2/omega_1", "lambda"),
    ("dhmu", "mu = eta/lambda", "mu"),
    ("dhmu", "M_r = f m_t g R/(i_g i_d)", "M_r"),
    ("dhmu", "M_2red = M_t - M_r", "M_2red"),
    ("dhmu", "Q_1 = M_e - M_p", "M_1red"),
    ("dhmu", "Q_2 = M_t - f*m_t*g*R/(i_g*i_d)", "M_2red"),
    ("dhmu", "M_2red omega_2 = M_t omega_2 - f m_t g omega_4 R", "P_2"),
    ("dhmu", r"\frac{\partial E_K}{\partial \dot{\varphi}_1} = (I_e + I_p) \dot{\varphi}_1",
     "dE_K/dphi_1'"),
    ("dhmu", "dE_K/dphi_1' = (I_e + I_p)*phi_1'", "dE_K/dphi_1'"),
    ("dhmu", "∂E_K/∂phi_2' = I_2red phi_2'", "dE_K/dphi_2'"),
    ("dhmu", "dE_K/domega_2 = I_2red*omega_2", "dE_K/dphi_2'"),
    ("dhmu", r"\frac{\mathrm{d}}{\mathrm{d}t}\left(\frac{\partial E_K}{\partial "
             r"\dot{\varphi}_1}\right) = (I_e + I_p) \ddot{\varphi}_1", "d/dt(dE_K/dphi_1')"),
    ("dhmu", "d/dt(dE_K/dphi_2') = I_2red phi_2''", "d/dt(dE_K/dphi_2')"),
    ("dhmu", "d/dt((I_e + I_p) phi_1') = (I_e + I_p) phi_1''", None),  # identity
    ("dhmu", "dE_K/dphi_1 = 0", "dE_K/dphi_1"),
    ("dhmu", r"\frac{\partial E_D}{\partial \dot\varphi_2} = b_2 \dot\varphi_2",
     "dE_D/dphi_2'"),
    ("dhmu", "dE_P/dphi_2 = 0", "dE_P/dphi_2"),
    ("dhmu", "(I_e + I_p)*phi_1'' + b_1*phi_1' = M_e - M_p", "eom_1"),
    ("dhmu", "(I_e + I_p) d(omega_1)/dt + b_1 omega_1 = M_e - M_p", "eom_1"),
    ("dhmu", "(I_e + I_p) d^2phi_1/dt^2 + b_1 dphi_1/dt = M_e - M_p", "eom_1"),
    ("dhmu", r"(I_e + I_p) \cdot \ddot{\varphi}_1 + b_1 \cdot \dot{\varphi}_1 = M_e - M_p",
     "eom_1"),
    ("dhmu", "I_1red*phi_1'' + b_1*phi_1' = M_1red   (14)", "eom_1"),
    ("dhmu", "I_2red omega_2' + b_2 omega_2 = M_t - M_r", "eom_2"),
    ("dhmu", "phi_2'' = (M_2red - b_2 phi_2')/I_2red", "eom_2"),
    ("dhmu", "theta_3' = (M_t - M_r - b_2 theta_3)/I_2red", "eom_2"),
    ("dhmu", "theta_2' = theta_1", "theta_2'"),
    ("dhmu", "theta_3 = phi_2'", "theta_3"),
    ("dhmu", "I_1red = I_e + I_p", "I_1red"),
    ("dhmu", "M_11 = I_e + I_p", "I_1red"),
    ("dhmu", "I_2red = I_t + I_4/i_g^2 + (I_5 + m_t R^2)/(i_g i_d)^2", "I_2red"),
    ("dhmu", "B_22 = b_2", "B_22"),
    ("dhmu", "M_12 = 0", "M_12"),
    ("dhmu", "F_2 = M_t - M_r", "F_2"),
    ("dhmu", "$$\\theta_4' = \\theta_3$$", "theta_4'"),
    # climb: E_P = m_t g h(s), h = s sin(alpha), s = R phi_2/(i_g i_d)
    ("climb", "E_P = m_t g h", "E_P"),
    ("climb", "E_P = m_t*g*R*phi_2*sin(alpha)/(i_g*i_d)", "E_P"),
    ("climb", "s = R phi_2/(i_g i_d)", "s"),
    ("climb", "h = s sin(alpha)", "h"),
    ("climb", "dE_P/dphi_2 = m_t g R sin(alpha)/(i_g i_d)", "M_g"),
    ("climb", r"\frac{\partial E_P}{\partial \varphi_2} = \frac{m_t g R \sin(\alpha)}"
              r"{i_g i_d}", "M_g"),
    ("climb", "dE_P/dphi_1 = 0", "dE_P/dphi_1"),
    ("climb", "I_2red phi_2'' + b_2 phi_2' + m_t g R sin(alpha)/(i_g i_d) "
              "= M_t - f m_t g R/(i_g i_d)", "eom_2"),
    ("climb", "I_2red phi_2'' + b_2 phi_2' + dE_P/dphi_2 = M_t - F_r R/(i_g i_d)", "eom_2"),
    ("climb", "(I_e + I_p) phi_1'' + b_1 phi_1' = M_e - M_p", "eom_1"),
    ("climb", "Q_2 = M_t - f m_t g R/(i_g i_d)", "Q_2"),
    ("climb", "K_22 = 0", "K_22"),
    # gear pair: E_K = (I_1 + I_2/i^2) phi_1'^2/2, Q_1 = M_1 - M_2/i
    ("gear_pair", "E_K = I_1 omega_1^2/2 + I_2 omega_2^2/2", "E_K"),
    ("gear_pair", "E_K = (I_1 + I_2/i^2) omega_1^2/2", "E_K"),
    ("gear_pair", r"E_K = \frac{1}{2}\left(I_1 + \frac{I_2}{i^2}\right)\dot{\varphi}_1^2",
     "E_K"),
    ("gear_pair", "omega_2 = omega_1/i", "omega_2"),
    ("gear_pair", "i omega_2 = omega_1", "omega_2"),
    ("gear_pair", "I_red = I_1 + I_2/i^2", "I_red"),
    ("gear_pair", "I_red = (I_1 i^2 + I_2)/i^2", "I_red"),
    ("gear_pair", "M_red = M_1 - M_2/i", "M_red"),
    ("gear_pair", "P = M_1 omega_1 - M_2 omega_2", "P"),
    ("gear_pair", "P = (M_1 - M_2/i) phi_1'", "P"),
    ("gear_pair", "dE_K/dphi_1' = (I_1 + I_2/i^2) phi_1'", "dE_K/dphi_1'"),
    ("gear_pair", "dE_D/dphi_1' = (b_1 + b_2/i^2) phi_1'", "dE_D/dphi_1'"),
    ("gear_pair", "Q_1 = M_1 - M_2/i", "M_red"),
    ("gear_pair", "(I_1 + I_2/i^2) phi_1'' + (b_1 + b_2/i^2) phi_1' = M_1 - M_2/i", "eom_1"),
    ("gear_pair", "I_red phi_1'' + (b_1 + b_2/i^2) phi_1' = M_red", "eom_1"),
    ("gear_pair", "(I_1 i^2 + I_2) phi_1'' + (b_1 i^2 + b_2) phi_1' = M_1 i^2 - M_2 i", "eom_1"),
    ("gear_pair", "theta_1 = phi_1'", "theta_1"),
    ("gear_pair", "theta_1' = (M_red - (b_1 + b_2/i^2) theta_1)/I_red", "eom_1"),
    # two masses: E_P = k_1 x_1^2/2 + k_2 (x_2 - x_1)^2/2, E_D = c (x_2' - x_1')^2/2
    ("two_masses", "E_K = m_1 v_1^2/2 + m_2 v_2^2/2", "E_K"),
    ("two_masses", "E_K = ½ m_1 ẋ_1² + ½ m_2 ẋ_2²", "E_K"),
    ("two_masses", "E_P = k_1 x_1^2/2 + k_2 (x_2 - x_1)^2/2", "E_P"),
    ("two_masses", "E_P = k_1 x_1^2/2 + k_2 s^2/2", "E_P"),
    ("two_masses", "E_D = c (x_2' - x_1')^2/2", "E_D"),
    ("two_masses", "P = F x_2'", "P"),
    ("two_masses", "dE_P/dx_1 = k_1 x_1 - k_2 (x_2 - x_1)", "dE_P/dx_1"),
    ("two_masses", r"\frac{\partial E_P}{\partial x_1} = k_1 x_1 + k_2 (x_1 - x_2)",
     "dE_P/dx_1"),
    ("two_masses", "dE_P/dx_2 = k_2 (x_2 - x_1)", "dE_P/dx_2"),
    ("two_masses", "dE_D/dx_1' = c (x_1' - x_2')", "dE_D/dx_1'"),
    ("two_masses", "d/dt(dE_K/dx_2') = m_2 x_2''", "d/dt(dE_K/dx_2')"),
    ("two_masses", "Q_2 = F", "Q_2"),
    ("two_masses", "Q_1 = 0", "Q_1"),
    ("two_masses", "m_1 x_1'' + c (x_1' - x_2') + (k_1 + k_2) x_1 - k_2 x_2 = 0", "eom_1"),
    ("two_masses", "m_2 x_2'' + c (x_2' - x_1') + k_2 (x_2 - x_1) = F", "eom_2"),
    ("two_masses", r"m_2 \ddot{x}_2 + c(\dot{x}_2 - \dot{x}_1) + k_2 (x_2 - x_1) = F", "eom_2"),
    ("two_masses", r"\begin{bmatrix} m_1 & 0 \\ 0 & m_2 \end{bmatrix} \begin{bmatrix} "
                   r"\ddot{x}_1 \\ \ddot{x}_2 \end{bmatrix} + \begin{bmatrix} c & -c \\ -c & c "
                   r"\end{bmatrix} \begin{bmatrix} \dot{x}_1 \\ \dot{x}_2 \end{bmatrix} + "
                   r"\begin{bmatrix} k_1 + k_2 & -k_2 \\ -k_2 & k_2 \end{bmatrix} "
                   r"\begin{bmatrix} x_1 \\ x_2 \end{bmatrix} = \begin{bmatrix} 0 \\ F "
                   r"\end{bmatrix}", "eom_1"),
    ("two_masses", "K_11 = k_1 + k_2", "K_11"),
    ("two_masses", "K_12 = -k_2", "K_12"),
    ("two_masses", "B_11 = c", "B_11"),
    ("two_masses", "M_22 = m_2", "M_22"),
    ("two_masses", "F_2 = F", "F_2"),
    ("two_masses", "z_3' = (F - c (z_3 - z_1) - k_2 (z_4 - z_2))/m_2", "eom_2"),
    ("two_masses", "z_4' = z_3", "z_4'"),
    ("two_masses", "s = x_2 - x_1", "s"),
    # pendulum on a cart: E_K = (M+m) x'^2/2 + m l x' theta' cos(theta) + m l^2 theta'^2/2
    ("cart_pendulum", "E_K = (M + m) x'^2/2 + m l x' theta' cos(theta) + m l^2 theta'^2/2",
     "E_K"),
    ("cart_pendulum", "E_K = M v^2/2 + m (u_b^2 + w_b^2)/2", "E_K"),
    ("cart_pendulum", "E_P = -m g l cos(theta)", "E_P"),
    ("cart_pendulum", "E_P = m g h", "E_P"),
    ("cart_pendulum", "dE_K/dtheta' = m l x' cos(theta) + m l^2 theta'", "dE_K/dtheta'"),
    ("cart_pendulum", "dE_K/dtheta = -m l x' theta' sin(theta)", "dE_K/dtheta"),
    ("cart_pendulum", "dE_P/dtheta = m g l sin(theta)", "dE_P/dtheta"),
    ("cart_pendulum", r"\frac{\partial E_K}{\partial \dot{x}} = (M + m)\dot{x} + m l "
                      r"\dot{\theta}\cos\theta", "dE_K/dx'"),
    ("cart_pendulum", "d/dt(dE_K/dx') = (M + m) x'' + m l theta'' cos(theta) "
                      "- m l theta'^2 sin(theta)", "d/dt(dE_K/dx')"),
    ("cart_pendulum", "(M + m) x'' + m l (theta'' cos(theta) - theta'^2 sin(theta)) + c x' = F",
     "eom_1"),
    ("cart_pendulum", r"\ddot{x} (M + m) + m l \ddot{\theta} \cos\theta - m l \dot{\theta}^2 "
                      r"\sin\theta + c \dot{x} = F", "eom_1"),
    ("cart_pendulum", "m l^2 theta'' + m l x'' cos(theta) + m g l sin(theta) = 0", "eom_2"),
    ("cart_pendulum", "l theta'' + x'' cos(theta) + g sin(theta) = 0", "eom_2"),
    ("cart_pendulum", "M_11 = M + m", "M_11"),
    ("cart_pendulum", "M_12 = m l cos(theta)", "M_12"),
    ("cart_pendulum", "M_22 = m l^2", "M_22"),
    ("cart_pendulum", "Q_1 = F", "Q_1"),
    ("cart_pendulum", "z_2 = x", "z_2"),
]


@pytest.mark.parametrize("model, answer, key", CORRECT,
                         ids=[f"{m}: {a[:50]}" for m, a, _ in CORRECT])
def test_correct_forms_are_accepted(model, answer, key):
    vs = verdicts(model, answer)
    assert all(v.correct for v in vs), "\n".join(v.text() for v in vs)
    if key is not None:
        assert vs[0].reference == key, vs[0].text()
    else:
        assert vs[0].status == "identity", vs[0].text()


# -- typical mistakes and their diagnosis ------------------------------------------------------
# (model, answer, the relation meant, the kind of the first finding, words one finding has)
MISTAKES = [
    ("dhmu", "I_2red = I_t + I_4/i_g^2 + I_5/i_g^2 + m_t R^2/(i_g i_d)^2", "I_2red", "divisor",
     "should be divided by (i_g*i_d)^2; you divided by i_g^2"),
    ("dhmu", "I_2red = I_t + I_4/i_g + I_5/(i_g i_d)^2 + m_t R^2/(i_g i_d)^2", "I_2red",
     "divisor", "I_4 should be divided by i_g^2; you divided by i_g"),
    ("dhmu", "I_2red = I_t + I_4/i_g^2 + I_5/(i_g i_d)^2 + m_t R/(i_g i_d)^2", "I_2red", "unit",
     "is in kg m, the equation is in kg m^2"),
    ("dhmu", "I_2red = I_t + I_4/i_g^2 + I_5/(i_g i_d)^2 + m_t R^2/i_g^2", "I_2red", "divisor",
     "(i_g*i_d)^2"),
    ("dhmu", "M_r = m_t g R/(i_g i_d)", "M_r", "factor", "misses the factor f"),
    ("dhmu", "M_r = f m_t g/(i_g i_d)", "M_r", "unit", "is in N, the equation is in N m"),
    ("dhmu", "M_r = f m_t g R/i_g", "M_r", "divisor", "you divided by i_g"),
    ("dhmu", "M_r = f m_t R/(i_g i_d)", "M_r", "unit", "the equation is in N m"),
    ("dhmu", "M_2red = M_t - m_t*g*R/(i_g*i_d)", "M_2red", "factor", "misses the factor f"),
    ("dhmu", "E_D = b_1*omega_1^2 + b_2*omega_2^2", "E_D", "factor", "an extra factor 2"),
    ("dhmu", "E_K = I_1red omega_1^2 + I_2red omega_2^2", "E_K", "factor", "extra factor 2"),
    ("dhmu", "E_K = 1/2 (I_e + I_p) omega_2^2 + 1/2 I_2red omega_2^2", "E_K", "swap",
     "where omega_1^2*(I_e + I_p)/2 belongs"),
    ("dhmu", "E_D = b_1 omega_2^2/2 + b_2 omega_2^2/2", "E_D", "swap", "omega_1"),
    ("dhmu", "I_1red*phi_1'' + b_1*phi_1'/2 = M_1red", "eom_1", "factor",
     "a factor 2 is missing"),
    ("dhmu", "(I_e + I_p) phi_1' + b_1 phi_1' = M_e - M_p", "eom_1", "unit",
     "is in N m s, the equation is in N m"),
    ("dhmu", "(I_e + I_p) phi_1'' - b_1 phi_1' = M_e - M_p", "eom_1", "sign",
     "b_1*phi_1' has the wrong sign"),
    ("dhmu", "(I_e + I_p) phi_1'' + b_1 phi_1' = M_e + M_p", "eom_1", "sign",
     "M_p has the wrong sign"),
    ("dhmu", "(I_e + I_p) phi_1'' + b_1 phi_1' = M_e", "eom_1", "missing_term",
     "the term M_p is missing"),
    ("dhmu", "(I_e + I_p) phi_1'' + b_1 phi_1' + b_2 phi_2' = M_e - M_p", "eom_1",
     "extra_term", "b_2*phi_2' does not belong here"),
    ("dhmu", "(I_e + I_p) phi_2'' + b_1 phi_1' = M_e - M_p", "eom_1", "swap",
     "where phi_1''*(I_e + I_p) belongs"),
    ("dhmu", "theta_3' = (M_t - M_r + b_2 theta_3)/I_2red", "eom_2", "sign",
     "b_2*theta_3 has the wrong sign"),
    ("dhmu", "theta_4' = theta_1", "theta_4'", "swap", "you wrote theta_1 where theta_3"),
    ("dhmu", "theta_2' = theta_3", "theta_2'", "swap", "you wrote theta_3 where theta_1"),
    ("dhmu", "M_p = m_p K (n_p/100)", "M_p", "unit", "is in N m s, the equation is in N m"),
    ("dhmu", "M_p = m_p*K*(omega_1/100)^2", "M_p", "factor", "(30/pi)^2"),
    ("dhmu", "M_t = M_p*eta*lambda", "M_t", "power", "has the wrong power of lambda"),
    ("dhmu", "dE_K/dphi_1' = (I_e + I_p) phi_1'/2", "dE_K/dphi_1'", "factor",
     "a factor 2 is missing"),
    ("dhmu", "dE_K/dphi_2' = I_2red phi_2'^2", "dE_K/dphi_2'", "unit", "the equation is in"),
    ("dhmu", "dE_D/dphi_1' = b_1 phi_1'^2/2", "dE_D/dphi_1'", "unit",
     "is in N m/s, the equation is in N m"),
    ("dhmu", "Q_1 = M_e + M_p", "M_1red", "sign", "M_p has the wrong sign"),
    ("dhmu", "omega_4 = omega_3/i_t", "omega_4", "divisor", "i_t is not a quantity"),
    ("dhmu", "v = R omega_3", "v", "divisor", "should be divided by i_d"),
    ("dhmu", "P = M_e omega_1 - M_p omega_1 + M_t omega_2", "P", "missing_term",
     "is missing"),
    # climb
    ("climb", "dE_P/dphi_2 = m_t g R sin(alpha)/i_g", "M_g", "divisor",
     "should be divided by i_g*i_d; you divided by i_g"),
    ("climb", "dE_P/dphi_2 = m_t g sin(alpha)", "M_g", "unit", "the equation is in N m"),
    ("climb", "dE_P/dphi_2 = m_t g R cos(alpha)/(i_g i_d)", "M_g", "factor", "sin(alpha)"),
    ("climb", "E_P = m_t g s", "E_P", "factor", "sin(alpha)"),
    ("climb", "I_2red phi_2'' + b_2 phi_2' = M_t - f m_t g R/(i_g i_d)", "eom_2",
     "missing_term", "sin(alpha)"),
    ("climb", "I_2red phi_2'' + b_2 phi_2' - m_t g R sin(alpha)/(i_g i_d) "
              "= M_t - f m_t g R/(i_g i_d)", "eom_2", "sign", "wrong sign"),
    # gear pair
    ("gear_pair", "I_red = I_1 + I_2/i", "I_red", "divisor", "should be divided by i^2"),
    ("gear_pair", "I_red = I_1 + I_2 i^2", "I_red", "factor", "extra factor i^4"),
    ("gear_pair", "M_red = M_1 - M_2/i^2", "M_red", "divisor", "should be divided by i;"),
    ("gear_pair", "M_red = M_1 - M_2 i", "M_red", "factor", "extra factor i^2"),
    ("gear_pair", "Q_1 = M_1 - M_2", "M_red", "divisor", "should be divided by i"),
    ("gear_pair", "omega_2 = omega_1 i", "omega_2", "factor", "i^2"),
    ("gear_pair", "E_K = (I_1 + I_2/i^2) omega_1^2", "E_K", "factor", "extra factor 2"),
    ("gear_pair", "(I_1 + I_2/i^2) phi_1'' + (b_1 + b_2) phi_1' = M_1 - M_2/i", "eom_1",
     "divisor", "b_2*phi_1' should be divided by i^2"),
    ("gear_pair", "(I_1 + I_2/i^2) phi_1' + (b_1 + b_2/i^2) phi_1' = M_1 - M_2/i", "eom_1",
     "unit", "the equation is in N m"),
    ("gear_pair", "(I_1 + I_2/i^2) phi_1'' + (b_1 + b_2/i^2) phi_1' = M_1 + M_2/i", "eom_1",
     "sign", "wrong sign"),
    # two masses
    ("two_masses", "m_2 x_2'' + c x_2' + k_2 (x_2 - x_1) = F", "eom_2", "missing_term",
     "c*x_1' is missing"),
    ("two_masses", "m_1 x_1'' + (k_1 + k_2) x_1 - k_2 x_2 = 0", "eom_1", "missing_term",
     "is missing"),
    ("two_masses", "m_1 x_1'' + c (x_1' - x_2') + k_1 x_1 = 0", "eom_1", "missing_term",
     "k_2"),
    ("two_masses", "m_1 x_2'' + c (x_1' - x_2') + (k_1 + k_2) x_1 - k_2 x_2 = 0", "eom_1",
     "swap", "you wrote m_1*x_2'' where m_1*x_1'' belongs"),
    ("two_masses", "m_2 x_2' + c (x_2' - x_1') + k_2 (x_2 - x_1) = F", "eom_2", "unit",
     "is in N s, the equation is in N"),
    ("two_masses", "dE_P/dx_1 = k_1 x_1 + k_2 x_2", "dE_P/dx_1", "missing_term", "k_2"),
    ("two_masses", "K_11 = k_1", "K_11", "missing_term", "the term k_2 is missing"),
    ("two_masses", "K_12 = k_2", "K_12", "sign", "wrong sign"),
    ("two_masses", "E_K = m_1 v_1^2 + m_2 v_2^2", "E_K", "factor", "extra factor 2"),
    ("two_masses", "E_P = k_1 x_1^2/2 + k_2 (x_2 - x_1)/2", "E_P", "unit",
     "is in N, the equation is in N m"),
    ("two_masses", "E_D = c (x_2'^2 - x_1'^2)/2", "E_D", "sign", "c*x_1'*x_2' is missing"),
    ("two_masses", "m_2 x_2'' + c (x_2' - x_1') - k_2 (x_2 - x_1) = F", "eom_2", "sign",
     "wrong sign"),
    # pendulum on a cart
    ("cart_pendulum", "(M + m) x'' + m l theta'' cos(theta) + c x' = F", "eom_1",
     "missing_term", "sin(theta)"),
    ("cart_pendulum", "m l^2 theta'' + m l x'' cos(theta) - m g l sin(theta) = 0", "eom_2",
     "sign", "g*l*m*sin(theta) has the wrong sign"),
    ("cart_pendulum", "m l^2 theta'' + m l x'' cos(theta) + m g sin(theta) = 0", "eom_2",
     "unit", "is in N, the equation is in N m"),
    ("cart_pendulum", "E_P = m g l cos(theta)", "E_P", "sign", "wrong sign"),
    ("cart_pendulum", "dE_K/dtheta' = m l x' cos(theta) + m l theta'", "dE_K/dtheta'", "unit",
     "is in N s, the equation is in N m s"),
    ("cart_pendulum", "dE_P/dtheta = m g l cos(theta)", "dE_P/dtheta", "factor", "cos(theta)"),
    ("cart_pendulum", "M_12 = m l", "M_12", "factor", "cos(theta)"),
    ("cart_pendulum", "E_K = (M + m) x'^2/2 + m l^2 theta'^2/2", "E_K", "missing_term",
     "cos(theta)"),
]


@pytest.mark.parametrize("model, answer, key, kind, words", MISTAKES,
                         ids=[f"{m}: {a[:50]}" for m, a, *_ in MISTAKES])
def test_mistakes_get_the_right_diagnosis(model, answer, key, kind, words):
    (v,) = verdicts(model, answer)
    assert v.status == "wrong", v.text()
    assert v.reference == key, v.text()
    assert v.kind == kind, v.text()
    assert any(words in line for line in v.findings), v.text()
    assert v.hints, v.text()
    assert "check rounding" not in v.text()


def test_enough_submissions():
    assert len(CORRECT) + len(MISTAKES) + len(HOSTILE) >= 150
    assert {m for m, *_ in CORRECT} == set(MODELS) == {m for m, *_ in MISTAKES}


# -- a correct relation against the wrong target -----------------------------------------------

@pytest.mark.parametrize("model, answer, asked, it_is", [
    ("dhmu", "I_1red = I_e + I_p", "I_2red", "eq. (15), first row"),
    ("dhmu", "(I_e + I_p) phi_1'' + b_1 phi_1' = M_e - M_p", "eom_2", "eq. (13), first row"),
    ("dhmu", "M_r = f m_t g R/(i_g i_d)", "M_2red", "eq. (11-12)"),
    ("gear_pair", "I_red = I_1 + I_2/i^2", "M_red", "the inertia reduced"),
    ("two_masses", "K_12 = -k_2", "K_11", "the entry K_12 of the stiffness matrix"),
])
def test_a_true_relation_against_the_wrong_target_says_which_it_is(model, answer, asked, it_is):
    (v,) = verdicts(model, answer, against=asked)
    assert v.status == "wrong" and v.kind == "other_relation", v.text()
    assert v.message.startswith(f"true, but that is {it_is}"), v.text()
    assert "not the relation asked" in v.message


def test_unrelated_relations_get_no_guess():
    (v,) = verdicts("dhmu", "a = b + c")
    assert v.status == "wrong" and "are not quantities of the model" in v.message
    (v,) = verdicts("gear_pair", "I_1 = b_1")  # shares no term with any relation
    assert v.status == "wrong" and "closest" not in v.message


# -- hostile and pathological input ------------------------------------------------------------
# (answer, the statuses it may get)
REFUSED = {"refused", "unreadable"}
HOSTILE = [
    ("((I_e^100)^100)^100 = E_K", REFUSED),
    ("E_K = " + "*".join(["I_e^100"] * 1200), REFUSED),
    ("x = " + "(" * 5000 + "x" + ")" * 5000, REFUSED),
    ("E_K = " + "+".join(["I_e"] * 4000), REFUSED | {"wrong", "correct"}),
    ("E_K = " + "x" * 20_000, REFUSED),
    ("9**9**9**9 = x", REFUSED),
    ("E_K = 2^(10^5)", REFUSED),
    ("E_K = (10^30)^100", REFUSED),
    ("E_K = " + "9" * 31, REFUSED),
    ("E_K = 1e400", REFUSED),
    ("E_K = (10^30 + I_e)^100 * (I_p + 10^29)^100", REFUSED),
    ("E_K = (I_e + I_p + I_t + I_4 + I_5)^60", REFUSED),
    ("E_K = exp(exp(exp(I_e)))", REFUSED),
    ("E_K = sin(10^100) + exp(10^50)", {"wrong"}),
    ("M_p = m_p K (n_p/100)^2 + (10^-30)^30", {"wrong"}),
    ("E_K = 10^999 * 10^999 * 10^999", REFUSED),
    ("E_K = " + "*".join(["10^30"] * 60), REFUSED),
    ("__import__('os').system('rm -rf /')", REFUSED),
    ("E_K = open('/etc/passwd').read()", REFUSED),
    ("eval('1+1') = E_K", REFUSED | {"wrong"}),
    (r"\input{/etc/passwd}", REFUSED),
    (r"\write18{rm -rf /}", REFUSED),
    ("E_K = x\x00y", REFUSED),
    ("E_K = \x1b[31mred", REFUSED),
    ("E_K = " + "\u202e" + "x", REFUSED),
    ("", REFUSED),
    ("   \n\t  ", REFUSED),
    ("=", REFUSED),
    ("E_K = = x", REFUSED),
    ("E_K = " + "^2" * 300, REFUSED),
    ("E_K = x" + "'" * 50, REFUSED),
    ("E_K = " + "-" * 500 + "x", REFUSED),
    ("I_2red = {x}", {"wrong"}),
    (r"\begin{bmatrix}" + " & ".join(["x"] * 13) + r"\end{bmatrix} = 1", REFUSED),
    ("a = b = c = d = e = f = g = h", {"wrong", "unchecked"}),
    # some 2 s of the 3 s budget on an idle 2-core machine: over it under load
    ("E_K = " + " + ".join(f"x_{k}" for k in range(800)), {"wrong", "too_complex"}),
    ("d/dt(M_e) = 0", {"unchecked"}),  # a load's rate is not part of the model
    ("dE_K/dx = 0", {"unchecked", "wrong"}),
]


@pytest.mark.parametrize("answer, allowed", HOSTILE, ids=[repr(a[:40]) for a, _ in HOSTILE])
def test_hostile_input_is_answered_within_the_bound(answer, allowed):
    vs = verdicts("dhmu", answer)
    assert vs and all(v.status in allowed for v in vs), [v.text() for v in vs]
    for v in vs:
        if v.status in REFUSED:
            assert "^" in v.message and v.column is not None


_PIECES = ["E_K", "I_1red", "omega_1", "phi_1'", "phi_2''", "M_t", "mu", "M_p", "x_1", "=",
           "+", "-", "*", "/", "^2", "(", ")", " ", "1/2", r"\frac{", "}{", "}", r"\dot{",
           r"\varphi}_1", "d/dt(", "dE_K/dphi_1'", "Q_1", "M_11", "theta_3'", "sin(", "9",
           "^100", r"\\", "&", ",", "½", "ω1", "(14)", "%", "i_g", "i_d", "R", "f", "g"]


@given(st.lists(st.sampled_from(_PIECES), max_size=30).map("".join))
@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck),
          derandomize=True, database=None)
def test_fuzz_check_always_answers_with_a_verdict(text):
    t0 = time.perf_counter()
    report = check(text, model=MODELS["dhmu"])
    assert time.perf_counter() - t0 < TIME_BOUND
    assert report.verdicts and all(v.status in STATUSES for v in report.verdicts)


def test_a_term_over_another_denominator_is_no_mistake():
    """2*I_4*c/(2*d) is I_4*c/d: no finding for it, the wrong term alone is named."""
    import sympy as sp

    from derivation.check.exercises import check_expression

    I_4, I_5, c, d, i = sp.symbols("I_4 I_5 c d i", positive=True)
    reference = 2 * I_4 * c / (2 * d + 2 * c**2 * d) + I_5 / i**2
    feedback = check_expression(I_4 * c / (d + c**2 * d) + I_5 / i, reference, name="I")
    assert not feedback.correct
    assert "I_4" not in feedback.message and "I_5" in feedback.message
