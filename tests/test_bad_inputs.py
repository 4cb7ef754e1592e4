"""Bad input at every entry point: parameter files, command-line options, the Python API.

Each case asserts the exit status 2 (or the UserError of the API), a message that names
the field or option, no traceback, and no file written. Part of the cases are generated
(hypothesis): random TOML values and random --vary specs give exit 0, 1 or 2 with a
message, never a traceback or a hang. The last tests are inputs people really produce,
which must be accepted: a byte-order mark, numpy scalars, an atol per state.
"""

import contextlib
import io
import json
import math
import os
import re
import signal
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from derivation.cli import main
from derivation.errors import UserError
from derivation.models.params import SCALARS, Params, load_params
from derivation.models.validation import ImplausibleWarning, allow_implausible
from derivation.simulation import simulate, sweep

PAPER = load_params("paper")
TOML = PAPER.to_toml()
DIGITS_400 = "9" * 400
DIGITS_5000 = "9" * 5000


def run(argv) -> tuple:
    """``(exit status, stdout, stderr)`` of ``dhmu ARGV`` in this process."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse: an unknown option, a value not of its type
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def toml_with(name: str, value: str | None) -> str:
    """The paper set's TOML with the line of ``name`` set to ``value`` (None: removed)."""
    line = re.compile(rf"^{re.escape(name)} = .*$", re.M)
    assert line.search(TOML), name
    return line.sub("" if value is None else f"{name} = {value}", TOML)


def converter_with(**changes) -> str:
    """The paper set's TOML with the ``[converter]`` keys ``changes`` (values as TOML
    text, or lists and numbers)."""
    table = {**PAPER.converter.as_dict(), **changes}
    for key in ("law", "source"):
        table[key] = table[key] if key in changes else json.dumps(table[key])
    lines = [f"{k} = {v}" for k, v in table.items()]
    return TOML.split("[converter]")[0] + "[converter]\n" + "\n".join(lines) + "\n"


def refused(tmp_path, argv, *names, inputs=()) -> str:
    """Assert that ``dhmu ARGV`` exits 2 with one message line naming ``names``, no
    traceback, and that the folder holds only ``inputs`` afterwards."""
    code, out, err = run(argv)
    assert code == 2, (code, out, err)
    assert "Traceback" not in err + out and "internal error" not in err
    assert err.startswith(("dhmu ", "usage: dhmu")) and err.strip(), err
    for name in names:
        assert name in err, (name, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(inputs)
    return err


# -- parameter files ------------------------------------------------------------------------
PARAM_FILES = [
    *[(f"m_t = {text}", toml_with("m_t", text), "m_t") for text in (
        '"heavy"', "-1.0", "0.0", "nan", "inf", "-inf", "true", "[1, 2]", "{a = 1}",
        DIGITS_400, "1e-300", "1e308", "1979-05-27")],
    ("huge integer beyond Python's limit", toml_with("m_t", DIGITS_5000), "TOML"),
    ("n_e0_rpm = 1e9", toml_with("n_e0_rpm", "1e9"), "n_e0_rpm"),
    ("v_0 = 1e5", toml_with("v_0", "1e5"), "v_0"),
    ("v_0 = -1", toml_with("v_0", "-1.0"), "v_0"),
    ("g = 1e6", toml_with("g", "1e6"), "g ="),
    ("g = 0", toml_with("g", "0.0"), "g must"),
    ("driven_axles = 1000000", toml_with("driven_axles", "1000000"), "driven_axles"),
    ("driven_axles = 2.5", toml_with("driven_axles", "2.5"), "driven_axles"),
    ("driven_axles = 0", toml_with("driven_axles", "0"), "driven_axles"),
    ("driven_axles = true", toml_with("driven_axles", "true"), "driven_axles"),
    ("driven_axles = 400 digits", toml_with("driven_axles", DIGITS_400), "driven_axles"),
    ("I_e = 1e6", toml_with("I_e", "1e6"), "I_e"),
    ("I_5 = 0", toml_with("I_5", "0.0"), "I_5"),
    ("R = 100", toml_with("R", "100.0"), "R ="),
    ("i_g = 1000", toml_with("i_g", "1000.0"), "i_g"),
    ("i_d = -3", toml_with("i_d", "-3.0"), "i_d"),
    ("b_1 = -0.1", toml_with("b_1", "-0.1"), "b_1"),
    ("b_2 = 1e9", toml_with("b_2", "1e9"), "b_2"),
    ("f = 0.9", toml_with("f", "0.9"), "f ="),
    ("f = 2", toml_with("f", "2.0"), "f must"),
    ("K = 1e5", toml_with("K", "1e5"), "K ="),
    ("K = 0", toml_with("K", "0.0"), "K must"),
    ("M_max = 1e9", toml_with("M_max", "1e9"), "M_max"),
    ("P_max = 1e12", toml_with("P_max", "1e12"), "P_max"),
    ("n_idle_rpm below n_min_rpm", toml_with("n_idle_rpm", "300.0"), "n_idle_rpm"),
    ("n_cutoff_rpm below n_rated_rpm", toml_with("n_cutoff_rpm", "1700.0"), "n_cutoff_rpm"),
    ("n_e0_rpm below n_min_rpm", toml_with("n_e0_rpm", "300.0"), "n_e0_rpm"),
    ("t_ramp = 1e5", toml_with("t_ramp", "1e5"), "t_ramp"),
    ("gradient_permille = 700", toml_with("gradient_permille", "700.0"), "gradient_permille"),
    ("gradient_permille = -2000", toml_with("gradient_permille", "-2000.0"),
     "gradient_permille"),
    ("davis_C = 1e6", toml_with("davis_C", "1e6"), "davis_C"),
    ("davis_A = -5", toml_with("davis_A", "-5.0"), "davis_A"),
    ("adhesion_mass_fraction = 1.5", toml_with("adhesion_mass_fraction", "1.5"),
     "adhesion_mass_fraction"),
    ("m_t missing", toml_with("m_t", None), "missing parameter(s): m_t"),
    ("an unknown key", TOML.replace("[converter]", "mass = 1.0\n\n[converter]"),
     "unknown parameter(s): mass"),
    ("a syntax error", toml_with("m_t", "= 3"), "cannot be read as TOML"),
    ("a key twice", TOML.replace("[converter]", "m_t = 1.0\n\n[converter]"), "TOML"),
    ("an empty file", "", "missing parameter(s)"),
    ("converter.lam not from 0", converter_with(lam=[0.1, 0.5, 1.0], mu=[2, 1, 0],
                                                m_p=[1, 1, 1]), "converter.lam"),
    ("converter.lam decreasing", converter_with(lam=[0, 0.6, 0.5, 1.0], mu=[2, 1, 1, 0],
                                                m_p=[1, 1, 1, 1]), "converter.lam"),
    ("converter.lam one point", converter_with(lam=[0.0], mu=[2.0], m_p=[1.0]),
     "converter.lam"),
    ("converter.mu negative", converter_with(lam=[0, 1], mu=[2, -1], m_p=[1, 1]),
     "converter.mu[1]"),
    ("converter.m_p zero", converter_with(lam=[0, 1], mu=[2, 0], m_p=[1, 0]),
     "converter.m_p[1]"),
    ("converter.mu of another length", converter_with(lam=[0, 1], mu=[2, 1, 0], m_p=[1, 1]),
     "converter.mu"),
    ("converter.mu implausible", converter_with(lam=[0, 1], mu=[50, 0], m_p=[1, 1]),
     "converter.mu[0]"),
    ("converter.lam of 100 points", converter_with(
        lam=np.linspace(0, 1, 100).tolist(), mu=[1.0] * 100, m_p=[1.0] * 100),
     "converter.lam", "DHMU_MAX_TABLE_POINTS"),
    ("converter.lam of text", converter_with(lam='"0 to 1"'), "converter.lam"),
    ("converter.source a number", converter_with(source=3), "converter.source"),
    ("converter.source 600 characters", converter_with(source='"' + "x" * 600 + '"'),
     "converter.source", "DHMU_MAX_TEXT_CHARS"),
    ("converter with an unknown key", converter_with(eta=[1, 2]), "converter"),
    ("converter.law unknown", converter_with(law='"polynomial"'), "converter.law"),
    ("converter a number", TOML.split("[converter]")[0] + "converter = 3\n", "converter"),
]


@pytest.mark.parametrize(("text", "names"), [(c[1], c[2:]) for c in PARAM_FILES],
                         ids=[c[0][:40] for c in PARAM_FILES])
def test_a_bad_parameter_file_is_refused_naming_the_field(tmp_path, text, names):
    path = tmp_path / "set.toml"
    path.write_text(text, encoding="utf-8")
    refused(tmp_path, ["simulate", "--params", path, "--csv", tmp_path / "run.csv",
                       "--plot", tmp_path / "run.png"], *names, inputs=["set.toml"])


@pytest.mark.parametrize("command", [["simulate"], ["sweep", "--vary", "i_g=2:5:3"],
                                     ["export", "--to", "c", "OUT"]])
def test_every_command_refuses_a_bad_file_before_writing(tmp_path, command):
    path = tmp_path / "set.toml"
    path.write_text(toml_with("g", "1e6"), encoding="utf-8")
    argv = [tmp_path / "OUT" if a == "OUT" else a for a in command]
    refused(tmp_path, [*argv, "--params", path], "g = 1e+06", "--allow-implausible",
            inputs=["set.toml"])


def test_files_that_are_no_parameter_files(tmp_path):
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"m_t = \xff\xfe\x00")
    big = tmp_path / "big.toml"
    big.write_text(TOML + "\n" + "# padding\n" * 120_000, encoding="utf-8")
    inputs = ["big.toml", "binary.toml"]
    refused(tmp_path, ["simulate", "--params", binary], "binary.toml", "cannot be read",
            inputs=inputs)
    refused(tmp_path, ["simulate", "--params", big], "DHMU_MAX_PARAMS_FILE_KB", inputs=inputs)
    refused(tmp_path, ["simulate", "--params", tmp_path], "is a folder", inputs=inputs)
    refused(tmp_path, ["simulate", "--params", tmp_path / "none.toml"], "no such file",
            inputs=inputs)


# -- options ---------------------------------------------------------------------------------
def test_simulate_options(tmp_path):
    params = tmp_path / "set.toml"
    params.write_text(TOML, encoding="utf-8")
    inputs = ["set.toml"]
    for t_end, message in (("0", "--t-end must be"), ("-1", "--t-end must be"),
                           ("nan", "--t-end must be"), ("inf", "--t-end must be"),
                           ("1e9", "DHMU_MAX_T_END_S"), ("x", "--t-end")):
        refused(tmp_path, ["simulate", "--t-end", t_end, "--csv", tmp_path / "a.csv"],
                message, inputs=inputs)
    refused(tmp_path, ["simulate", "--csv", tmp_path], "--csv", "is a folder", inputs=inputs)
    refused(tmp_path, ["simulate", "--csv", tmp_path / "no" / "a.csv"], "--csv",
            "does not exist", inputs=inputs)
    refused(tmp_path, ["simulate", "--params", params, "--csv", params], "--csv",
            "set.toml", inputs=inputs)
    refused(tmp_path, ["simulate", "--plot", tmp_path / "fig.xyz"], "--plot", "png",
            inputs=inputs)
    refused(tmp_path, ["simulate", "--csv", tmp_path / "a.png", "--plot", tmp_path / "a.png"],
            "--plot", inputs=inputs)
    refused(tmp_path, ["simulate", "--csv", "/dev/null"], "not a regular file", inputs=inputs)
    refused(tmp_path, ["simulate", "--scenario", "nope"], "scenario must be one of",
            inputs=inputs)
    refused(tmp_path, ["simulate", "--bogus"], "--bogus", inputs=inputs)


@pytest.mark.slow
def test_drag_with_a_short_end_time_says_why(tmp_path):
    refused(tmp_path, ["simulate", "--scenario", "drag", "--t-end", "20", "--json"],
            "--t-end", "top gear", "600 s")


VARY = [
    ("i_g", "--vary must look like"), ("i_g=2:5", "--vary must look like"),
    ("i_g=2:5:x", "--vary i_g: COUNT"), ("i_g=2:5:0", "--vary i_g: COUNT"),
    ("i_g=2:5:-3", "--vary i_g: COUNT"), ("i_g=2:5:2.5", "--vary i_g: COUNT"),
    ("i_g=x:5:3", "--vary i_g: START"), ("i_g=2:nan:3", "--vary i_g: STOP"),
    ("i_g=2:1e999:3", "--vary i_g: STOP"), ("nope=1:2:3", "--vary: unknown parameter 'nope'"),
    ("converter=1:2:3", "--vary: unknown parameter 'converter'"),
    ("i_g=2:5:1000000000", "DHMU_MAX_RUNS"), (f"i_g=2:5:{DIGITS_5000}", "--vary i_g"),
    ("driven_axles=1:2:3", "driven_axles needs integers"),
    ("m_t=1e-300:1:3", "m_t = 1e-300"), ("n_idle_rpm=100:200:2", "n_idle_rpm"),
    ("i_g=-1:2:3", "i_g must be > 0"), ("f=0:2:3", "f must be >= 0 and <= 1; got 2.0"),
]


@pytest.mark.parametrize(("spec", "message"), VARY, ids=[v[0][:30] for v in VARY])
def test_a_bad_vary_is_refused_naming_it(tmp_path, spec, message):
    refused(tmp_path, ["sweep", "--vary", spec, "--csv", tmp_path / "s.csv"], message)


def test_sweep_options(tmp_path):
    vary = ["--vary", "i_g=2:5:3"]
    refused(tmp_path, ["sweep", *vary, "--vary", "i_g=1:2:2"], "i_g is given twice")
    refused(tmp_path, ["sweep", "--vary", "i_g=2:5:100000", "--vary", "i_d=2:5:100000"],
            "--vary: 1e+10 runs", "DHMU_MAX_MEMORY_MB")
    # streamed to a file, ten million runs hold no table; drawn, they would
    refused(tmp_path, ["sweep", "--vary", "i_g=2:5:10000000", "--csv", tmp_path / "s.csv",
                       "--plot", tmp_path / "s.png"], "--vary i_g", "DHMU_MAX_MEMORY_MB")
    refused(tmp_path, ["sweep", *vary, "--csv", tmp_path / "a.csv", "--parquet",
                       tmp_path / "a.parquet"], "not allowed with argument")
    refused(tmp_path, ["sweep", *vary, "--jobs", "0"], "--jobs")
    refused(tmp_path, ["sweep", *vary, "--jobs", "100000"], "--jobs", "DHMU_MAX_JOBS")
    refused(tmp_path, ["sweep", *vary, "--jobs", "two"], "--jobs")
    refused(tmp_path, ["sweep", *vary, "--t-end", "1e9"], "--t-end", "DHMU_MAX_T_END_S")
    refused(tmp_path, ["sweep", *vary, "--t-end", "-1"], "--t-end")
    refused(tmp_path, ["sweep", *vary, "--vary", "i_d=2:3:2", "--vary", "K=10:20:2", "--plot",
                       tmp_path / "p.png"], "--plot draws one or two")
    refused(tmp_path, ["sweep", *vary, "--plot", tmp_path / "p.bmpx"], "--plot")
    refused(tmp_path, ["sweep", *vary, "--csv", tmp_path], "--csv", "is a folder")
    refused(tmp_path, ["sweep"], "--vary")


def test_export_options(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("mine\n")
    refused(tmp_path, ["export", "--to", "c", afile], "not a folder", inputs=["afile"])
    refused(tmp_path, ["export", "--to", "fortran", tmp_path / "out"], "--to",
            inputs=["afile"])
    refused(tmp_path, ["export", "--to", "octave", tmp_path / "out", "--t-end", "0"],
            "--t-end", inputs=["afile"])
    out = tmp_path / "out"
    out.mkdir()
    (out / "dhmu_rhs.c").write_text("/* my own work */\n")
    refused(out, ["export", "--to", "c", out], "dhmu_rhs.c", "other content", "--force",
            inputs=["dhmu_rhs.c"])
    assert (out / "dhmu_rhs.c").read_text() == "/* my own work */\n"
    (out / "dhmu_rhs.c").unlink()
    (out / "dhmu_rhs.h").symlink_to(afile)
    refused(out, ["export", "--to", "c", out], "dhmu_rhs.h", "symbolic link", "--force",
            inputs=["dhmu_rhs.h"])
    assert run(["export", "--to", "c", out, "--force"])[0] == 0
    assert afile.read_text() == "mine\n" and not (out / "dhmu_rhs.h").is_symlink()
    assert run(["export", "--to", "c", out])[0] == 0  # the same export again: no --force


def test_a_bad_limit_in_the_environment_is_named(tmp_path, monkeypatch):
    monkeypatch.setenv("DHMU_MAX_T_END_S", "lots")
    refused(tmp_path, ["simulate"], "DHMU_MAX_T_END_S must be a finite number")


# -- the Python API --------------------------------------------------------------------------
API = [
    (lambda: simulate(123), "params must be a Params"),
    (lambda: simulate(None), "params must be a Params"),
    (lambda: simulate(b"paper"), "params must be a Params"),
    (lambda: simulate("nonexistent"), "no such file"),
    (lambda: simulate(t_end="60"), "t_end must be"),
    (lambda: simulate(t_end=True), "t_end must be"),
    (lambda: simulate(t_end=1e9), "DHMU_MAX_T_END_S"),
    (lambda: simulate(method="x"), "method must be one of"),
    (lambda: simulate(method=None), "method must be one of"),
    (lambda: simulate(rtol=0.0), "rtol"),
    (lambda: simulate(rtol="1e-6"), "rtol"),
    (lambda: simulate(atol=-1.0), "atol"),
    (lambda: simulate(atol=[1e-8] * 3), "atol must be a number or one per state"),
    (lambda: simulate(atol=[1e-8, -1, 1e-8, 1e-8]), "atol[1]"),
    (lambda: simulate(atol=np.ones((2, 2))), "atol"),
    (lambda: simulate(method="compiled", atol=[1e-8] * 4), "atol: method='compiled'"),
    (lambda: simulate(n_points=1), "n_points"),
    (lambda: simulate(n_points=2.5), "n_points"),
    (lambda: simulate(n_points=10**12), "DHMU_MAX_MEMORY_MB"),
    (lambda: sweep(vary={"i_g": [3.0]}, executor="x"), "executor must be"),
    (lambda: sweep(vary={"i_g": [3.0]}, jobs=0), "jobs"),
    (lambda: sweep(vary={"i_g": [3.0]}, jobs=1.5), "jobs"),
    (lambda: sweep(vary={"i_g": [3.0]}, chunk_size=0), "chunk_size"),
    (lambda: sweep(vary=None), "vary must be a non-empty dict"),
    (lambda: sweep(vary={}), "vary must be a non-empty dict"),
    (lambda: sweep(vary={"x": [1.0]}), "unknown parameter 'x'"),
    (lambda: sweep(vary={"i_g": "abc"}), "i_g needs a list"),
    (lambda: sweep(vary={"i_g": []}), "at least one value"),
    (lambda: sweep(vary={"i_g": [np.nan]}), "finite"),
    (lambda: sweep(vary={"i_g": [True]}), "real numbers"),
    (lambda: sweep(vary={"i_g": [3.0]}, mode="x"), "mode must be"),
    (lambda: sweep(vary={"i_g": [1.0, 2.0], "i_d": [1.0]}, mode="zip"), "equal length"),
    (lambda: sweep(vary={"i_g": range(1, 10**9)}), "DHMU_MAX_MEMORY_MB"),
    (lambda: sweep(vary={"i_g": [3.0]}, t_end=float("nan")), "t_end"),
    (lambda: load_params(3.5), "params must be a Params"),
    (lambda: PAPER.replace(m_t=-1.0), "m_t"),
    (lambda: PAPER.replace(nope=1.0), "unknown parameter(s): nope"),
    (lambda: PAPER.replace(m_t=1e308), "plausible range"),
    (lambda: Params.from_dict([1, 2]), "parameters must be a mapping"),
]


@pytest.mark.parametrize(("call", "message"), API, ids=[f"api{i}" for i in range(len(API))])
def test_the_api_names_the_bad_argument(call, message):
    with pytest.raises(UserError) as caught:
        call()
    assert message in str(caught.value)


def test_at_least_80_distinct_bad_inputs():
    """The tables alone; the option tests above add some forty more."""
    assert len(PARAM_FILES) + len(VARY) + len(API) >= 80


# -- generated: random values and specs -------------------------------------------------------
class Hang(BaseException):
    """A case took longer than it may."""


@contextlib.contextmanager
def bounded(seconds: int):
    def alarm(signum, frame):
        raise Hang(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def _answered(code, out, err, *names):
    """Exit 0, 1 or 2 with a message and no traceback; 2 names one of ``names``."""
    assert code in (0, 1, 2), (code, err)
    assert "Traceback" not in out + err and "internal error" not in err, err
    if code == 2:
        assert err.startswith(("dhmu ", "usage: dhmu")), err
        assert any(name in err for name in names), (names, err)
    if code == 1:
        assert "dhmu " in err, "a failed run says why"


TOML_VALUES = st.one_of(
    st.integers(min_value=-10**30, max_value=10**30).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(
        lambda x: "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")
        if math.isinf(x) else repr(x)),
    st.text(max_size=12).map(lambda s: '"' + s.replace("\\", "").replace('"', "") + '"'),
    st.booleans().map(lambda b: str(b).lower()),
    st.lists(st.integers(-5, 5), max_size=3).map(str),
    st.sampled_from(["", "= 1", "{a = 1}", "1979-05-27", "0x1F", "1_000", DIGITS_400]),
)


@settings(max_examples=60, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(name=st.sampled_from(SCALARS), value=TOML_VALUES)
def test_random_parameter_values_never_give_a_traceback(tmp_path, name, value):
    path = tmp_path / "random.toml"
    path.write_text(toml_with(name, value), encoding="utf-8")
    with bounded(120):
        answer = run(["simulate", "--params", path, "--t-end", "3"])
    _answered(*answer, name, "TOML")


VARY_TEXT = st.one_of(
    st.text(alphabet="i_gdK=:.-+e0123456789xn ", max_size=25),
    st.builds(lambda n, a, b, c: f"{n}={a}:{b}:{c}", st.sampled_from([*SCALARS[:14], "x"]),
              st.floats(allow_nan=True).map(repr), st.floats(-1e3, 1e3).map(repr),
              st.one_of(st.integers(-3, 40).map(str), st.text(max_size=4))),
)


@settings(max_examples=50, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(spec=VARY_TEXT)
def test_random_vary_specs_never_give_a_traceback(monkeypatch, spec):
    monkeypatch.setenv("DHMU_MAX_MEMORY_MB", "8")  # random big sweeps: refused, not run
    with bounded(120):
        answer = run(["sweep", "--vary", spec, "--t-end", "30", "--jobs", "1", "--quiet"])
    _answered(*answer, "--vary", "DHMU_MAX")


# -- inputs people produce: accepted ---------------------------------------------------------
def test_a_byte_order_mark_and_windows_line_ends_are_read(tmp_path):
    path = tmp_path / "notepad.toml"
    path.write_bytes(b"\xef\xbb\xbf" + TOML.replace("\n", "\r\n").encode("utf-8"))
    assert load_params(path) == PAPER


def test_numpy_scalars_and_an_atol_per_state_are_accepted():
    ref = simulate("paper", 10.0, n_points=501)
    res = simulate("paper", np.float32(10.0), n_points=np.int64(501), atol=[1e-8] * 4,
                   rtol=np.float64(1e-7))
    assert res.t.size == 501 and res.status == "ok"
    assert res.metrics["final_speed_kmh"] == pytest.approx(ref.metrics["final_speed_kmh"],
                                                           abs=1e-9)
    p = PAPER.replace(m_t=np.float32(50000.0), driven_axles=np.int64(4), i_g=np.int64(3))
    assert (p.m_t, p.driven_axles, type(p.driven_axles), p.i_g) == (50000.0, 4, int, 3.0)
    table = sweep(PAPER, vary={"i_g": np.array([3, 4], dtype=np.int32)}, jobs=1)
    assert list(table.column("i_g")) == [3.0, 4.0]


def test_implausible_values_are_accepted_only_when_asked_with_one_warning(tmp_path):
    path = tmp_path / "moon.toml"
    path.write_text(toml_with("g", "0.5"), encoding="utf-8")
    refused(tmp_path, ["simulate", "--params", path], "g = 0.5", inputs=["moon.toml"])
    code, out, err = run(["simulate", "--params", path, "--allow-implausible", "--t-end", "5"])
    assert code == 0 and err.startswith("dhmu simulate: warning: g = 0.5 m/s^2 is outside")
    assert "accepted (allow_implausible)" in err.splitlines()[0]
    with allow_implausible(), pytest.warns(ImplausibleWarning, match="g = 0.5"):
        assert load_params(path).g == 0.5


def test_no_traceback_from_the_command_itself():
    """As a user runs it: a process, no --debug."""
    res = subprocess.run([sys.executable, "-m", "derivation.cli", "simulate", "--params",
                          os.sep], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr == f"dhmu simulate: error: params: {os.sep!r} is a folder, not a TOML " \
                         "file\n"


def test_hostile_text_stays_in_the_comments_of_every_export(tmp_path):
    """A converter source that would end the comment and run code in Python, C and
    Octave: the Python export imports, the C compiles (gcc, warnings as errors) and the
    Octave driver runs, and none of them runs the planted code or changes a number."""
    import shutil

    marker = tmp_path / "ran"
    hostile = (f"x\nimport os; os.system('touch {marker}')\r\n*/ int hacked = "
               f"system(\"touch {marker}\"); /*\n%}}\nsystem('touch {marker}');\x0b\u202e"
               "\u2028# -*- coding: latin-1 -*-")
    path = tmp_path / "hostile.toml"
    path.write_text(converter_with(source=json.dumps(hostile)), encoding="utf-8")
    assert load_params(path).converter.source == hostile
    out = tmp_path / "out"
    for target in ("python", "c", "octave"):
        assert run(["export", "--to", target, out, "--params", path])[0] == 0
    for name in ("dhmu_rhs.py", "dhmu_rhs.h", "dhmu_rhs.m"):
        text = (out / name).read_text(encoding="utf-8")
        line = text.split("Converter table: ")[1].split("\n")[0]
        assert "*/" not in line and "/*" not in line and line.isprintable(), (name, line)
        assert line.startswith("x\\x0aimport os") and "coding :" in line
    res = subprocess.run([sys.executable, "-c", "import dhmu_rhs; print(dhmu_rhs.DEFAULT_P[5])"],
                         cwd=out, capture_output=True, text=True, check=True)
    assert float(res.stdout) == PAPER.m_t
    if shutil.which("gcc"):
        subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-c", "dhmu_rhs.c",
                        "-o", str(tmp_path / "dhmu_rhs.o")], cwd=out, check=True)
    if shutil.which("octave-cli"):
        res = subprocess.run(["octave-cli", "-q", "run_dhmu.m"], cwd=out, capture_output=True,
                             text=True, timeout=300)
        assert res.returncode == 0 and "final_speed_kmh = " in res.stdout, res.stderr
    assert not marker.exists()
