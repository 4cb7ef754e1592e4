"""The exercise helpers: verdicts and hints against hand-worked cases."""

import math

import pytest
import sympy as sp

from derivation.check.exercises import Feedback, check_expression, check_value
from derivation.models.dhmu import dhmu_model

V_KMH = 26.64  # the paper's final speed


def test_feedback_is_deterministic_text():
    fb = Feedback(False, "x: not yet.\n- the term I_5*phi_2'' is missing")
    assert repr(fb) == "✗ x: not yet.\n- the term I_5*phi_2'' is missing"
    assert "0x" not in repr(fb) and "0x" not in fb._repr_html_()
    assert fb._repr_markdown_().startswith("**✗** ")
    assert r"I\_5\*phi\_2''" in fb._repr_markdown_()  # markdown does not eat the formula
    assert "&#x27;" in fb._repr_html_() or "'" in fb._repr_html_()
    assert not fb and Feedback(True, "ok")


@pytest.mark.parametrize("answer", [V_KMH, V_KMH * (1 + 5e-4), "26.64", sp.Float(26.64)])
def test_value_right(answer):
    assert check_value(answer, V_KMH, name="v", unit="km/h").correct


@pytest.mark.parametrize("factor, words", [
    (1 / 3.6, "m/s where km/h"), (3.6, "km/h where m/s"), (2, "1/2 missing"),
    (0.5, "1/2 too many"), (math.pi / 30, "rad/s where rpm"), (30 / math.pi, "rpm where rad/s"),
    (9.81, "weight"), (1 / 9.81, "mass (kg) where a weight"), (10, "decimal point"),
    (-1, "wrong sign"), (-2, "sign is wrong too"), (1000, "prefix")])
def test_value_typical_factor(factor, words):
    fb = check_value(V_KMH * factor, V_KMH, name="v", unit="km/h")
    assert not fb.correct
    assert words in fb.message
    assert "10^1 km/h" in fb.message  # the order of magnitude, 26.64 = 2.664e1
    assert "26.6" not in fb.message  # the value is not given away


def test_value_other_wrong_answers():
    assert "too small" in check_value(3.0, 7200.0, name="P").message
    assert "close" in check_value(7.3, 7.2, name="x").message
    assert "no answer yet" in check_value(..., 7.2, name="x").message
    assert "number" in check_value("m_t*g", 7.2, name="x").message
    assert check_value(0.0, 0.0, name="x").correct


@pytest.mark.parametrize("kwargs", [dict(rel_tol=0), dict(rel_tol=2), dict(name="")])
def test_value_bad_arguments(kwargs):
    args = dict(name="x") | kwargs
    with pytest.raises(ValueError, match=list(kwargs)[0]):
        check_value(1.0, 1.0, **args)


def test_value_bad_expected():
    with pytest.raises(ValueError, match="expected"):
        check_value(1.0, float("nan"), name="x")


@pytest.fixture(scope="module")
def model():
    return dhmu_model()


def test_expression_equal_forms(model):
    I2 = model.reduced["I_2red"]
    assert check_expression(r"I_t + \frac{I_4}{i_g^2} + \frac{I_5 + m_t R^2}{(i_g i_d)^2}", I2,
                            name="I_2red").correct
    assert check_expression("(I_t*i_g^2*i_d^2 + I_4*i_d^2 + I_5 + m_t*R^2)/(i_g^2*i_d^2)", I2,
                            name="I_2red").correct
    assert check_expression(sp.Symbol("I_e") + sp.Symbol("I_p"), model.reduced["I_1red"],
                            name="I_1red").correct


def test_expression_wrong_reduction(model):
    fb = check_expression("I_t + I_4/i_g^2 + I_5/i_g^2 + m_t R^2/(i_g i_d)^2",
                          model.reduced["I_2red"], name="I_2red")
    assert not fb.correct
    assert "the term I_5 should be divided by (i_g*i_d)^2; you divided by i_g^2" in fb.message
    assert "1/i^2" in fb.message


def test_equation_rearranged_and_notation(model):
    eq2 = model.eom.equations[1]
    solved = ("phi_2'' = (M_t - f m_t g R/(i_g i_d) - b_2 phi_2')/(I_t + I_4/i_g^2 "
              "+ I_5/(i_g i_d)^2 + m_t R^2/(i_g i_d)^2)")
    assert check_expression(solved, eq2, name="eom").correct
    omega = ("omega_2' (I_t i_g^2 i_d^2 + I_4 i_d^2 + I_5 + m_t R^2) + b_2 i_g^2 i_d^2 omega_2 "
             "= i_g^2 i_d^2 M_t - f m_t g R i_g i_d")
    assert check_expression(omega, eq2, name="eom").correct


def test_equation_single_mistakes(model):
    eq1, eq2 = model.eom.equations
    fb = check_expression("(I_e+I_p) phi_1'' - b_1 phi_1' = M_e - M_p", eq1, name="eom1")
    assert not fb.correct and "b_1*phi_1' has the wrong sign" in fb.message
    fb = check_expression("(I_e+I_p) phi_2'' + b_1 phi_1' = M_e - M_p", eq1, name="eom1")
    assert "you wrote phi_2''*(I_e + I_p) where phi_1''*(I_e + I_p) belongs" in fb.message
    fb = check_expression("I_2red*phi_2'' + b_2 phi_2' = M_t - m_t g R/(i_g i_d)",
                          sp.Eq(sp.Symbol("I_2red") * sp.Symbol("phi_2''")
                                + sp.Symbol("b_2") * sp.Symbol("phi_2'"),
                                model.reduced["M_2red"]), name="eom2")
    assert "misses the factor f" in fb.message and "rolling-resistance" in fb.message


def test_expression_read_errors_and_types(model):
    fb = check_expression("I_e + ", model.reduced["I_1red"], name="I_1red")
    assert not fb.correct and "column 7" in fb.message and "^" in fb.message
    assert "write an expression" in check_expression("I_1red = I_e + I_p",
                                                      model.reduced["I_1red"],
                                                      name="I_1red").message
    fb = check_expression("I_e + J", model.reduced["I_1red"], name="I_1red",
                          symbols=["I_e", "I_p"])
    assert "unknown symbol(s) J" in fb.message
    assert "no answer yet" in check_expression(None, model.reduced["I_1red"], name="x").message


def test_equation_with_the_models_abbreviations(model):
    eq2 = model.eom.equations[1]  # written out; the answer uses I_2red and M_r
    assert check_expression("I_2red*phi_2'' + b_2*phi_2' = M_t - M_r", eq2, name="eom").correct
    # an expression is not accepted by naming it: I_2red for the sum it abbreviates
    assert not check_expression("I_2red", model.reduced["I_2red"], name="I_2red").correct


# -- feedback that teaches (issue 12) ----------------------------------------------------------

@pytest.mark.parametrize("factor, words", [
    (3.6 ** 2, "3.6^2 times"), (1 / 3.6 ** 2, "1/3.6^2 times"), (1e6, "10^6 times"),
    (1e-3, "1/10^3 times"), ((30 / math.pi) ** 2, "(30/pi)^2 times")])
def test_value_more_typical_factors(factor, words):
    fb = check_value(V_KMH * factor, V_KMH, name="v", unit="km/h")
    assert not fb.correct and words in fb.message


@pytest.mark.parametrize("factor, words", [
    (1 / 0.425, "1/R times the expected one: a factor R missing?"),
    (3.0, "i_d times the expected one: an extra factor i_d?"),
    (1 / (3.0 * 3.4159) ** 2, "a factor (i_d*i_g)^2 missing?"),
    (1 / 9.81, "1/g times"),
])
def test_value_names_a_missing_factor(factor, words):
    factors = {"R": 0.425, "i_d": 3.0, "i_g": 3.4159, "g": 9.81}
    fb = check_value(415.0 * factor, 415.0, name="M_r", unit="N m", factors=factors)
    assert not fb.correct and words in fb.message, fb.message


def test_check_rounding_only_below_the_rounding_level():
    fb = check_value(7.4, 7.4123, name="v", unit="m/s")  # 7.4 is 7.4123 to two digits
    assert "rounded to 2 significant digits" in fb.message
    fb = check_value("7.41", 7.4149, name="v", rel_tol=1e-4)
    assert "rounded to 3 significant digits" in fb.message
    assert "rounded" not in check_value("7.40", 7.4149, name="v", rel_tol=1e-4).message
    fb = check_value(3.39, 3.67, name="t_min", unit="s")  # 8 % off: not rounding
    assert "rounding" not in fb.message.replace("more than rounding", "")
    assert "close (within 10 %)" in fb.message and "a small term" in fb.message
    fb = check_value(7.3, 7.2, name="x")
    assert "close" in fb.message and "check rounding" not in fb.message


def test_value_parse_errors_are_feedback():
    fb = check_value("3 +* 4", 7.0, name="x")
    assert not fb.correct and "column" in fb.message and "^" in fb.message
    fb = check_value("9**9**9**9", 7.0, name="x")
    assert not fb.correct and "refused" in fb.message


def test_expression_on_another_model():
    fb = check_expression("I_1 + I_2/i", sp.Symbol("I_1") + sp.Symbol("I_2") / sp.Symbol("i")**2,
                          name="I_red", model="gear_pair")
    assert not fb.correct and "should be divided by i^2; you divided by i" in fb.message
    assert "1/i^2" in fb.message  # the hint names the square of the ratio
    x1, x2 = sp.Symbol("x_1"), sp.Symbol("x_2")
    k2 = sp.Symbol("k_2")
    fb = check_expression("k_2 (x_2 - x_1)", -k2 * (x2 - x1), name="dE_P/dx_1",
                          model="two_masses")
    assert not fb.correct and "wrong sign" in fb.message
    assert check_expression(r"-k_2 (x_2 - x_1)", -k2 * (x2 - x1), name="dE_P/dx_1",
                            model="two_masses").correct


def test_expression_messages_in_the_students_notation():
    fb = check_expression(r"\frac{1}{2} b_1 \dot{\varphi}_1", sp.Symbol("b_1")
                          * sp.Symbol("phi_1'"), name="dE_D/dphi_1'")
    assert r"b_{1} \dot{\varphi}_1" in fb.message  # LaTeX back in LaTeX, the name as typed
    fb = check_expression("b_1*omega1/2", sp.Symbol("b_1") * sp.Symbol("phi_1'"),
                          name="dE_D/dphi_1'")
    assert "b_1*omega1" in fb.message  # plain, the name as typed


def test_expression_units_term_by_term():
    I2 = sp.sympify("I_t + I_4/i_g**2 + I_5/(i_g*i_d)**2 + m_t*R**2/(i_g*i_d)**2")
    fb = check_expression("I_t + I_4/i_g^2 + I_5/(i_g i_d)^2 + m_t R/(i_g i_d)^2", I2,
                          name="I_2red")
    assert "the term R*m_t/(i_g*i_d)^2 is in kg m, the equation is in kg m^2" in fb.message
    assert "misses the factor R" in fb.message


def test_expression_read_errors_are_feedback_never_exceptions():
    for text in ("I_e + ", "(" * 20000, "9**9**9**9", "x = = y", "\\frac{", "\x00"):
        fb = check_expression(text, sp.Symbol("I_e"), name="x")
        assert not fb.correct and "could not read" in fb.message


def test_a_multiple_choice_explains_the_chosen_option():
    from derivation.check.exercises import check_choice

    why = {"a": "right: the inertias are constant.", "b": "wrong: that needs I(phi).",
           "c": "wrong: E_P is zero."}
    right = check_choice(" A ", "a", name="Q1", explanations=why)
    assert right.correct and right.message == "Q1: correct. right: the inertias are constant."
    wrong = check_choice("b", "a", name="Q1", explanations=why)
    assert not wrong.correct and wrong.message == "Q1: not yet. wrong: that needs I(phi)."
    assert "right" not in wrong.message  # the right option is not given away
    assert "choose one of a, b, c" in check_choice("d", "a", name="Q1", explanations=why).message
    assert not check_choice(..., "a", name="Q1", explanations=why)
    with pytest.raises(ValueError, match="correct"):
        check_choice("a", "z", name="Q1", explanations=why)
