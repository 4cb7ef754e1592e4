"""The hydrodynamic converter of eq. (7)-(8) as a tabulated characteristic.

The paper writes the pump torque ``M_p = m_p K (n_p/100)^2`` (eq. 7) and the
turbine torque ``M_t = M_p eta/lambda`` (eq. 8). Here the table stores the
torque ratio ``mu = eta/lambda`` directly, so nothing is ever divided by
``lambda`` (``eta/lambda`` is 0/0 at stall); ``eta = mu lambda`` is derived for
display only.

Interpolation is piecewise linear: it is exact at the table points, monotone
between them (no overshoot, so ``mu >= 0`` and ``m_p > 0`` hold everywhere),
needs no derivative data the producers do not publish, and C0 continuity is
enough for an adaptive ODE solver. Every characteristic is one sympy
expression (Piecewise of linear pieces); numpy evaluation is lambdified from it.

Outside the table (``lambda`` in [0, 1]):

* ``lambda < 0`` (turbine turning backwards, e.g. rolling back): the stall
  values ``mu(0)``, ``m_p(0)`` are held (Project Chrono's
  ``ChShaftsTorqueConverter`` also clamps a negative ratio to 0).
* ``lambda > 1`` (turbine overruns the pump: coasting, downhill). The table ends at
  the runaway point (mu = 0), so the overrun is a modelling choice (ASSUMED; producers
  publish it as separate coast curves, which Simscape Driveline's torque converter, for
  one, takes as a table of its own). Two laws are offered; both keep the torques
  continuous at ``lambda = 1``, and with the default table (tests/test_components.py)
  the converter loss ``M_p omega_p - M_t omega_t`` positive and a pump load that grows
  with the pump speed at a fixed turbine speed (the droop governor sees a stabilising
  load):

  - ``law = "engine_braking"`` (:class:`EngineBrakingConverter`, the default): the
    turbine drives the pump, as in a real converter in overrun. Written in the
    turbine's speed, with ``nu = 1/lambda = omega_p/omega_t``, each torque is
    ``c(nu) K (n_t/100)^2`` with ``c`` linear in ``nu``, fitted to the value and the
    slope of the table at ``lambda = 1`` (so the torques are C1 there); in the pump's
    speed that is ``m(lambda) = m(1) lambda^2 + (2 m(1) - m'(1)) (lambda - lambda^2)``.
    The turbine is braked from ``lambda = 1`` on; the pump coefficient falls through 0
    (at 1.17 for the default table) and the pump then drives the engine: power flows
    from the wheels back to the engine (engine braking), less than the turbine takes.
  - ``law = "table"`` (:class:`ConverterCharacteristic`): dissipation only. The pump
    load falls as ``m_p(1)/lambda^2`` (never negative) and the turbine is braked by the
    table read at the mirrored ratio ``lambda' = 2 - lambda`` (Project Chrono's
    ``ChShaftsTorqueConverter``), with the torque ratio reflected through
    ``(1, mu(1))``: ``M_t = (2 mu(1) - mu(lambda')) m_p(lambda') K (n_p/100)^2``,
    held beyond ``lambda = 2``. The engine keeps driving the pump while the turbine
    brakes the vehicle; no power reaches the engine.

* ``omega_p -> 0``: ``lambda`` is computed as
  ``omega_t omega_p / (omega_p^2 + OMEGA_EPS^2)`` (never a division by zero; its
  relative error against ``omega_t/omega_p`` is ``OMEGA_EPS^2/(omega_p^2 + OMEGA_EPS^2)``:
  1e-6 at omega_p = 1 mrad/s, 1e-12 at 1 rad/s) and
  ``M_p`` carries ``omega_p |omega_p|``, so both torques vanish continuously
  as the pump stops, whatever the turbine does (with ``engine_braking`` they fall from
  their coast values, which go with ``omega_t^2``, to 0 within a few ``OMEGA_EPS`` of
  the standing pump). A backwards pump gets a
  backwards torque (Chrono's "wrong impeller direction" flip).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..._lazy import sp
from ..validation import ParameterError, real_number

__all__ = ["ConverterCharacteristic", "DEFAULT_CONVERTER", "DEFAULT_LAW",
           "EngineBrakingConverter", "LAWS", "OMEGA_EPS", "converter_from",
           "converter_torques", "speed_ratio"]

#: rad/s: the regularisation of lambda at a standing pump (Chrono guards |w| < 1e-8)
OMEGA_EPS = 1e-6


def _linear(xs, ys, x):
    """Piecewise-linear interpolant through (xs, ys), constant outside [xs[0], xs[-1]]."""
    pieces = [(sp.Float(ys[0]), x < xs[0])]
    for x0, x1, y0, y1 in zip(xs[:-1], xs[1:], ys[:-1], ys[1:], strict=True):
        slope = (y1 - y0) / (x1 - x0)
        pieces.append((sp.Float(y0) + sp.Float(slope) * (x - sp.Float(x0)), x < x1))
    pieces.append((sp.Float(ys[-1]), True))
    return sp.Piecewise(*pieces)


@dataclass(frozen=True)
class ConverterCharacteristic:
    """Torque ratio ``mu`` and pump coefficient ``m_p`` tabulated over ``lambda``.

    Parameters
    ----------
    lam : tuple of float
        Speed ratio ``lambda = omega_t/omega_p``, strictly increasing from exactly 0 to 1.
    mu : tuple of float
        Torque ratio ``M_t/M_p = eta/lambda`` (eq. 8), ``>= 0``.
    m_p : tuple of float
        Pump torque coefficient of eq. (7), ``> 0`` (relative: 1 at stall for the default).
    source : str
        Where the numbers come from (or ``ASSUMED``).

    Examples
    --------
    >>> c = ConverterCharacteristic(lam=(0, 1), mu=(2, 0), m_p=(1, 0.5))
    >>> c.torque_ratio(sp.Rational(1, 4))
    1.50000000000000
    """

    lam: tuple
    mu: tuple
    m_p: tuple
    source: str = ""

    #: the name of this law in a parameter file (``law = "table"``)
    law = "table"

    def __post_init__(self):
        cols = {}
        for name, low, low_open in (("lam", None, True), ("mu", 0, False), ("m_p", 0, True)):
            raw = getattr(self, name)
            if isinstance(raw, (str, bytes)) or not hasattr(raw, "__len__"):
                raise ParameterError(f"converter.{name} must be a list of numbers; "
                                     f"got {type(raw).__name__}")
            cols[name] = tuple(real_number(f"converter.{name}[{i}]", x, low=low,
                                           low_open=low_open) for i, x in enumerate(raw))
        lam = cols["lam"]
        if len(lam) < 2:
            raise ParameterError(f"converter.lam must have at least 2 points; got {len(lam)}")
        for name in ("mu", "m_p"):
            if len(cols[name]) != len(lam):
                raise ParameterError(f"converter.{name} must have as many points as "
                                     f"converter.lam ({len(lam)}); got {len(cols[name])}")
        if lam[0] != 0.0 or lam[-1] != 1.0:
            raise ParameterError("converter.lam must start at exactly 0 and end at 1.0; "
                                 f"got {lam[0]!r} ... {lam[-1]!r}")
        for i in range(1, len(lam)):
            if not lam[i] > lam[i - 1]:
                raise ParameterError("converter.lam must be strictly increasing; "
                                     f"lam[{i}] = {lam[i]!r} <= lam[{i - 1}] = {lam[i - 1]!r}")
        for name, value in cols.items():
            object.__setattr__(self, name, value)

    @classmethod
    def from_dict(cls, value: dict) -> ConverterCharacteristic:
        """From a parameter file's ``[converter]`` table: ``lam``, ``mu``, ``m_p`` and
        optionally ``source``."""
        value = {k: v for k, v in value.items() if not (k == "law" and v == cls.law)}
        unknown = sorted(set(value) - {"lam", "mu", "m_p", "source"})
        missing = sorted({"lam", "mu", "m_p"} - set(value))
        if unknown or missing:
            raise ParameterError(f"converter: unknown key(s) {unknown}, missing key(s) "
                                 f"{missing}; expected lam, mu, m_p and optionally source")
        source = value.get("source", "")
        if not isinstance(source, str):
            raise ParameterError(f"converter.source must be a string; got "
                                 f"{type(source).__name__}")
        return cls(lam=value["lam"], mu=value["mu"], m_p=value["m_p"], source=source)

    @cached_property
    def key(self) -> str:
        """The characteristic as text: names its generated code in the code cache."""
        return repr(self)

    def as_dict(self) -> dict:
        """The ``[converter]`` table of a parameter file (:meth:`from_dict` reads it back)."""
        return {"law": self.law, "lam": list(self.lam), "mu": list(self.mu),
                "m_p": list(self.m_p), "source": self.source}

    def pump_coefficient(self, lam_expr):
        """``m_p(lambda)`` of eq. (7): linear in the table, ``m_p(1)/lambda^2`` above 1."""
        lam_expr = sp.sympify(lam_expr)
        overrun = sp.Float(self.m_p[-1]) / sp.Max(lam_expr, 1) ** 2  # no 1/0 in numpy's select
        return sp.Piecewise((_linear(self.lam, self.m_p, lam_expr), lam_expr <= 1),
                            (overrun, True))

    def torque_ratio(self, lam_expr):
        """``mu(lambda) = eta/lambda`` of eq. (8); above 1 ``M_t/M_p`` of the overrun law."""
        lam_expr = sp.sympify(lam_expr)
        lam_m = sp.Min(lam_expr, 2 - lam_expr)
        mu_m = _linear(self.lam, self.mu, lam_m)
        braking = ((2 * sp.Float(self.mu[-1]) - mu_m) * _linear(self.lam, self.m_p, lam_m)
                   * lam_expr**2 / sp.Float(self.m_p[-1]))
        return sp.Piecewise((mu_m, lam_expr <= 1), (braking, True))

    def turbine_coefficient(self, lam_expr):
        """``M_t / (K (n_p/100)^2) = mu m_p``."""
        return self.torque_ratio(lam_expr) * self.pump_coefficient(lam_expr)

    def efficiency(self, lam_expr):
        """``eta = mu lambda`` (for display; negative above 1 where the turbine is braked)."""
        return self.torque_ratio(lam_expr) * lam_expr

    @cached_property
    def _numeric(self):
        lam = sp.Symbol("lambda", real=True)
        return {name: sp.lambdify(lam, expr(lam), modules="numpy")
                for name, expr in (("mu", self.torque_ratio), ("m_p", self.pump_coefficient),
                                   ("m_t", self.turbine_coefficient),
                                   ("eta", self.efficiency))}

    def evaluate(self, lam_array) -> dict:
        """``{'mu', 'm_p', 'm_t', 'eta'}`` as numpy arrays at the speed ratios
        ``lam_array`` (``m_t = M_t/(K (n_p/100)^2)``)."""
        lam_array = np.asarray(lam_array, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):  # mu where m_p = 0: inf
            return {name: np.broadcast_to(fn(lam_array), lam_array.shape).astype(float)
                    for name, fn in self._numeric.items()}


class EngineBrakingConverter(ConverterCharacteristic):
    """The table, and in overrun a turbine that drives the pump (see the module notes).

    Examples
    --------
    >>> c = EngineBrakingConverter(lam=(0, 1), mu=(2, 0), m_p=(1, 0.5))
    >>> [float(c.pump_coefficient(x)) for x in (1, 2)]  # m_p(1) = 0.5, m_p'(1) = -0.5
    [0.5, -1.0]
    """

    law = "engine_braking"

    def _ends(self):
        """m_p(1), m_p'(1), (mu m_p)(1), (mu m_p)'(1) from the last interval of the table."""
        dlam = self.lam[-1] - self.lam[-2]
        dm_p, dmu = (self.m_p[-1] - self.m_p[-2]) / dlam, (self.mu[-1] - self.mu[-2]) / dlam
        m_p1, mu1 = self.m_p[-1], self.mu[-1]
        ends = (m_p1, dm_p, mu1 * m_p1, dmu * m_p1 + mu1 * dm_p)
        return tuple(float(f"{x:.12g}") for x in ends)  # -2.4, not -2.3999999999999977

    def _coast(self, lam_expr, which):
        """``m(1) lambda^2 + (2 m(1) - m'(1))(lambda - lambda^2)`` of the pump (0) or the
        turbine (1): C1 at lambda = 1."""
        value, slope = self._ends()[2 * which:2 * which + 2]
        return (sp.Float(value) * lam_expr**2
                + sp.Float(2 * value - slope) * (lam_expr - lam_expr**2))

    def pump_coefficient(self, lam_expr):
        """``m_p``: the table up to 1, the coast branch above (negative beyond
        :attr:`pump_zero`: the pump drives the engine)."""
        lam_expr = sp.sympify(lam_expr)
        return sp.Piecewise((_linear(self.lam, self.m_p, lam_expr), lam_expr <= 1),
                            (self._coast(lam_expr, 0), True))

    def turbine_coefficient(self, lam_expr):
        """``M_t/(K (n_p/100)^2)``: ``mu m_p`` of the table up to 1, the coast branch above."""
        lam_expr = sp.sympify(lam_expr)
        table = _linear(self.lam, self.mu, lam_expr) * _linear(self.lam, self.m_p, lam_expr)
        return sp.Piecewise((table, lam_expr <= 1), (self._coast(lam_expr, 1), True))

    @cached_property
    def pump_zero(self) -> float:
        """The speed ratio above 1 where the pump torque changes sign."""
        m_p1, dm_p = self._ends()[:2]
        c = 2 * m_p1 - dm_p
        return c / (c - m_p1)

    def torque_ratio(self, lam_expr):
        """``mu = M_t/M_p`` (infinite where the pump torque changes sign in overrun)."""
        lam_expr = sp.sympify(lam_expr)
        return sp.Piecewise((_linear(self.lam, self.mu, lam_expr), lam_expr <= 1),
                            (self._coast(lam_expr, 1) / self._coast(lam_expr, 0), True))

    def efficiency(self, lam_expr):
        """Output over input power in the direction the power flows: ``mu lambda`` up to 1;
        0 while both shafts give power to the oil; ``M_p omega_p/(M_t omega_t)`` once the
        pump drives the engine (beyond :attr:`pump_zero`)."""
        lam_expr = sp.sympify(lam_expr)
        coast = sp.Max(lam_expr, sp.Float(self.pump_zero))  # no 0/0 in numpy's select
        return sp.Piecewise(
            (_linear(self.lam, self.mu, lam_expr) * lam_expr, lam_expr <= 1),
            (0, lam_expr <= self.pump_zero),
            (self._coast(coast, 0) / (self._coast(coast, 1) * coast), True))


#: the characteristic laws a parameter file can choose with ``law = "..."`` in its
#: ``[converter]`` table; each has ``from_dict``, ``as_dict``, ``pump_coefficient``,
#: ``torque_ratio``, ``efficiency`` and ``evaluate``
LAWS = {ConverterCharacteristic.law: ConverterCharacteristic,
        EngineBrakingConverter.law: EngineBrakingConverter}
#: the law of a ``[converter]`` table that names none
DEFAULT_LAW = EngineBrakingConverter.law


def converter_from(value):
    """The converter of a parameter file's ``[converter]`` table (its ``law``, default
    :data:`DEFAULT_LAW`, picks one of :data:`LAWS`), or a characteristic as it is."""
    if isinstance(value, tuple(LAWS.values())):
        return value
    if not isinstance(value, dict):
        raise ParameterError("converter must be a table with keys lam, mu, m_p (and source); "
                             f"got {type(value).__name__}")
    table = dict(value)
    law = table.pop("law", DEFAULT_LAW)
    if law not in LAWS:
        raise ParameterError(f"converter.law must be one of {', '.join(LAWS)}; got {law!r}")
    return LAWS[law].from_dict(table)


def speed_ratio(omega_p, omega_t):
    """``lambda = omega_t/omega_p``, regularised at ``omega_p = 0`` (see the module notes)."""
    return omega_t * omega_p / (omega_p**2 + OMEGA_EPS**2)


def converter_torques(char: ConverterCharacteristic, K, omega_p, omega_t, lam=None):
    """Pump and turbine torques (N m) of eq. (7)-(8) as sympy expressions.

    Parameters
    ----------
    char : ConverterCharacteristic
        The table.
    K : float or sympy.Expr
        Converter factor (N m): pump torque at ``n_p = 100 rpm`` for ``m_p = 1``.
    omega_p, omega_t : sympy.Expr
        Pump and turbine speeds (rad/s); in the DHMU ``omega_1`` and ``omega_2``.
    lam : sympy.Expr, optional
        The speed ratio to use, e.g. a symbol that generated code assigns from
        :func:`speed_ratio` once; default ``speed_ratio(omega_p, omega_t)``.

    Returns
    -------
    (M_p, M_t) : tuple of sympy.Expr
        ``M_p = m_p(lambda) K (n_p/100)^2`` with ``n_p = 30 omega_p/pi`` (sign of
        ``omega_p``), ``M_t = mu(lambda) M_p`` (:meth:`turbine_coefficient` times
        ``K (n_p/100)^2``).
    """
    if lam is None:
        lam = speed_ratio(omega_p, omega_t)
    n_p_sq = (30 / (100 * sp.pi)) ** 2 * omega_p * sp.Abs(omega_p)  # (n_p/100)^2, signed
    M_p = char.pump_coefficient(lam) * K * n_p_sq
    M_t = char.turbine_coefficient(lam) * K * n_p_sq
    return M_p, M_t


#: ASSUMED shape of a fixed-stator rail converter (docs/assumptions.md): stall torque
#: ratio 2.6, best efficiency 0.882 at lambda = 0.6; relative pump coefficient; engine
#: braking in overrun.
DEFAULT_CONVERTER = EngineBrakingConverter(
    lam=(0, .1, .2, .3, .4, .5, .6, .7, .8, .85, .9, .95, 1.0),
    mu=(2.60, 2.43, 2.25, 2.07, 1.88, 1.68, 1.47, 1.23, 1.00, 0.86, 0.68, 0.40, 0.0),
    m_p=(1.00, 1.00, .99, .98, .96, .94, .91, .87, .82, .78, .72, .62, .50),
    source="ASSUMED: plausible fixed-stator rail converter (docs/assumptions.md)",
)
