"""Lubricants: viscosity-temperature laws, thermal properties and a small oil catalogue.

Temperatures are absolute, in kelvin, as everywhere inside uqrotor (``docs/design/frames.md``;
degrees Celsius only at the CLI and in JSON fields ending ``_C``): 40 C is 313.15 K. Data-sheet
values quoted below in C are converted where they are used. Everything else is SI: dynamic
viscosity [Pa s], kinematic viscosity [m^2/s] (data sheets give mm^2/s = cSt), density
[kg/m^3], specific heat [J/(kg K)], conductivity [W/(m K)].

=======================  =================================================================
law                      formula
=======================  =================================================================
:class:`ExponentialLaw`  ``mu = mu_ref exp(-beta (T - T_ref))`` (Reynolds' law)
:class:`VogelLaw`        ``mu = a exp(b / (T - c))`` (Vogel-Fulcher-Tammann), ``c`` in K
:class:`WaltherLaw`      ``log10 log10(nu_cSt + 0.7) = A - B log10(T)`` (ASTM D341),
                         fitted through two kinematic viscosities
=======================  =================================================================

The catalogue (:func:`get_lubricant`, names in :data:`CATALOGUE`) holds ISO VG 32, 46 and 68
mineral hydraulic/turbine oils: the kinematic viscosity at 40 C is the ISO 3448 mid-point of
the grade (32, 46, 68 mm^2/s); the 100 C value, density at 15 C and pour point are the typical
values of Shell Tellus S2 M 32/46/68 (Shell technical data sheet, 2019 edition:
5.4 / 6.7 / 8.6 mm^2/s at 100 C, 872 / 877 / 883 kg/m^3, pour point -30 / -30 / -24 C).
Specific heat and conductivity follow Cragoe's correlations for petroleum oils (US Bureau of
Standards Misc. Publ. 97, 1929): ``cp = (1684 + 3.39 T_C) / sqrt(s15)`` J/(kg K) and
``k = 0.1167 (1 - 5.4e-4 T_C) / s15`` W/(m K), ``T_C`` in C, ``s15`` the specific gravity at
15 C.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.validation import check_finite, check_nonnegative, check_positive

__all__ = [
    "CATALOGUE",
    "ViscosityLaw",
    "ExponentialLaw",
    "VogelLaw",
    "WaltherLaw",
    "Lubricant",
    "get_lubricant",
    "user_oil",
]

#: 0 C in kelvin
KELVIN = 273.15


def _check_temperatures(t, low: float, high: float, what: str) -> None:
    """Raise unless every temperature [K] lies in ``[low, high]``."""
    arr = np.asarray(t, dtype=float)
    if arr.size == 0:
        return
    tmin = float(np.min(arr))
    tmax = float(np.max(arr))
    if not (math.isfinite(tmin) and math.isfinite(tmax)):
        raise InvalidInputError(f"temperature must be finite [K], got min {tmin}, max {tmax}")
    if tmin < low or tmax > high:
        bad = tmin if tmin < low else tmax
        raise InvalidInputError(
            f"temperature must lie in [{low:.6g}, {high:.6g}] K ({low - KELVIN:.4g} ... "
            f"{high - KELVIN:.4g} C) for {what}, got {bad:.6g} K ({bad - KELVIN:.4g} C)")


class ViscosityLaw(ABC):
    """Base class: dynamic viscosity [Pa s] as a function of temperature [K].

    Subclasses implement :meth:`_mu` (vectorised, no checks) and set ``t_min``/``t_max``, the
    temperature range [K] where the law is valid; :meth:`viscosity` checks it.
    """

    t_min: float = 0.0
    t_max: float = math.inf

    @abstractmethod
    def _mu(self, t):
        """Viscosity [Pa s] at temperature ``t`` [K], vectorised, no range checks."""

    def viscosity(self, temperature):
        """Dynamic viscosity [Pa s] at ``temperature`` [K] (scalar or array).

        Raises InvalidInputError outside ``[t_min, t_max]``.
        """
        _check_temperatures(temperature, self.t_min, self.t_max, type(self).__name__)
        out = self._mu(np.asarray(temperature, dtype=float))
        return float(out) if np.ndim(out) == 0 else out

    def temperature_coefficient(self, temperature) -> float:
        """Local ``beta = -d ln(mu)/dT`` [1/K] at ``temperature`` [K] (central difference)."""
        t = check_finite("temperature", temperature, "K")
        d = 1e-3
        lo, hi = max(t - d, self.t_min), min(t + d, self.t_max)
        return float(-(math.log(self.viscosity(hi)) - math.log(self.viscosity(lo))) / (hi - lo))


@dataclass(frozen=True)
class ExponentialLaw(ViscosityLaw):
    """``mu = mu_ref exp(-beta (T - T_ref))``.

    Parameters
    ----------
    mu_ref : float
        Dynamic viscosity at ``t_ref`` [Pa s].
    t_ref : float
        Reference temperature [K].
    beta : float
        Temperature-viscosity coefficient [1/K], >= 0 (0: isoviscous).
    t_min, t_max : float
        Validity range [K] (default 223.15 ... 523.15, i.e. -50 ... 250 C).
    """

    mu_ref: float
    t_ref: float
    beta: float
    t_min: float = 223.15
    t_max: float = 523.15

    def __post_init__(self):
        object.__setattr__(self, "mu_ref", check_positive("mu_ref", self.mu_ref, "Pa s"))
        object.__setattr__(self, "t_ref", check_positive("t_ref", self.t_ref, "K"))
        object.__setattr__(self, "beta", check_nonnegative("beta", self.beta, "1/K"))
        _check_range_pair(self)

    def _mu(self, t):
        return self.mu_ref * np.exp(-self.beta * (t - self.t_ref))


@dataclass(frozen=True)
class VogelLaw(ViscosityLaw):
    """Vogel's law ``mu = a exp(b / (T - c))`` (``T`` in K).

    Parameters
    ----------
    a : float
        [Pa s], > 0.
    b : float
        [K], > 0.
    c : float
        [K], below the lowest valid temperature.
    t_min, t_max : float
        Validity range [K] (default 243.15 ... 473.15, i.e. -30 ... 200 C); must exceed ``c``.
    """

    a: float
    b: float
    c: float
    t_min: float = 243.15
    t_max: float = 473.15

    def __post_init__(self):
        object.__setattr__(self, "a", check_positive("a", self.a, "Pa s"))
        object.__setattr__(self, "b", check_positive("b", self.b, "K"))
        object.__setattr__(self, "c", check_finite("c", self.c, "K"))
        _check_range_pair(self)
        if not self.t_min > self.c:
            raise InvalidInputError(
                f"c must be < t_min = {self.t_min:g} K (Vogel law), got {self.c:g} K")

    @classmethod
    def from_points(cls, points, **kwargs) -> VogelLaw:
        """Fit through three ``(T [K], mu [Pa s])`` points (exact interpolation)."""
        pts = [(check_positive("temperature", t, "K"), check_positive("viscosity", m, "Pa s"))
               for t, m in points]
        if len(pts) != 3:
            raise InvalidInputError(f"points must hold 3 (T, mu) pairs, got {len(pts)}")
        (t1, m1), (t2, m2), (t3, m3) = sorted(pts)
        k1, k2, k3 = t1, t2, t3
        l1, l2, l3 = math.log(m1), math.log(m2), math.log(m3)
        # ln mu = ln a + b / (T - c): eliminate ln a and b, solve for c
        r = (l1 - l2) / (l2 - l3)

        def g(c):
            return (1 / (k1 - c) - 1 / (k2 - c)) / (1 / (k2 - c) - 1 / (k3 - c)) - r

        lo, hi = -1e4, k1 - 1e-6
        if g(lo) * g(hi) > 0:
            raise InvalidInputError(f"points must be fitted by a Vogel law, got {points!r}")
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if g(lo) * g(mid) <= 0:
                hi = mid
            else:
                lo = mid
        c = 0.5 * (lo + hi)
        b = (l1 - l2) / (1 / (k1 - c) - 1 / (k2 - c))
        a = math.exp(l1 - b / (k1 - c))
        return cls(a=a, b=b, c=c, **kwargs)

    def _mu(self, t):
        return self.a * np.exp(self.b / (t - self.c))


@dataclass(frozen=True)
class WaltherLaw(ViscosityLaw):
    """Walther's equation (ASTM D341) through two kinematic viscosities.

    ``log10(log10(nu + 0.7)) = A - B log10(T + 273.15)`` with ``nu`` in mm^2/s (cSt), and
    ``mu = nu rho(T)``. ASTM D341's form with the constant 0.7 holds for ``nu >= 2 mm^2/s``;
    ``t_max`` defaults to the temperature where ``nu`` falls to 2 mm^2/s (capped at 250 C).

    Parameters
    ----------
    t1, nu1, t2, nu2 : float
        Two temperatures [K] and kinematic viscosities [mm^2/s] (e.g. 313.15 and 373.15 K).
    density : callable
        ``rho(T)`` [kg/m^3], ``T`` in K, for the dynamic viscosity.
    t_min : float
        Lowest valid temperature [K] (the pour point).
    """

    t1: float
    nu1: float
    t2: float
    nu2: float
    density: object
    t_min: float = 243.15
    t_max: float = 523.15

    def __post_init__(self):
        for name in ("t1", "t2"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name), "K"))
        for name in ("nu1", "nu2"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name), "mm^2/s"))
        if not self.t2 > self.t1:
            raise InvalidInputError(f"t2 must be > t1 = {self.t1:g} K, got {self.t2:g} K")
        if not self.nu2 < self.nu1:
            raise InvalidInputError(
                f"nu2 must be < nu1 = {self.nu1:g} mm^2/s (viscosity falls with temperature), "
                f"got {self.nu2:g} mm^2/s")
        if not self.nu2 >= 2.0:
            raise InvalidInputError(
                f"nu2 must be >= 2 mm^2/s (range of ASTM D341 with the 0.7 constant), got "
                f"{self.nu2:g}")
        y1 = math.log10(math.log10(self.nu1 + 0.7))
        y2 = math.log10(math.log10(self.nu2 + 0.7))
        x1 = math.log10(self.t1)
        x2 = math.log10(self.t2)
        b = (y1 - y2) / (x2 - x1)
        object.__setattr__(self, "_a", y1 + b * x1)
        object.__setattr__(self, "_b", b)
        # temperature where nu = 2 mm^2/s: the end of the law's range
        t2cst = 10.0 ** ((self._a - math.log10(math.log10(2.7))) / b)
        object.__setattr__(self, "t_max", float(min(self.t_max, t2cst)))
        _check_range_pair(self)

    def kinematic_viscosity(self, temperature):
        """Kinematic viscosity [m^2/s] at ``temperature`` [K]."""
        _check_temperatures(temperature, self.t_min, self.t_max, "WaltherLaw")
        out = self._nu(np.asarray(temperature, dtype=float))
        return float(out) if np.ndim(out) == 0 else out

    def _nu(self, t):
        y = self._a - self._b * np.log10(t)
        return (10.0 ** (10.0**y) - 0.7) * 1e-6

    def _mu(self, t):
        return self._nu(t) * self.density(t)


def _check_range_pair(law) -> None:
    t_min = check_finite("t_min", law.t_min, "K")
    t_max = float(law.t_max)
    if not t_max > t_min:
        raise InvalidInputError(f"t_max must be > t_min = {t_min:g} K, got {t_max:g} K")


@dataclass(frozen=True)
class Lubricant:
    """An oil: viscosity law and thermal properties.

    Parameters
    ----------
    name : str
    viscosity_law : ViscosityLaw
        Dynamic viscosity against temperature [K].
    density : float
        Density at ``density_temperature`` [kg/m^3].
    specific_heat : float
        [J/(kg K)] at ``density_temperature``.
    conductivity : float
        [W/(m K)] at ``density_temperature``.
    pour_point : float
        [K]: temperatures below it are rejected.
    density_temperature : float
        Reference temperature of the three properties [K] (default 288.15 = 15 C).
    expansion : float
        Volumetric expansion coefficient [1/K]: ``rho = rho_ref (1 - expansion (T - T_ref))``
        (default 0: constant).
    specific_heat_slope : float
        ``d cp / dT`` [J/(kg K^2)] (default 0).
    conductivity_slope : float
        ``d k / dT`` [W/(m K^2)] (default 0).
    """

    name: str
    viscosity_law: ViscosityLaw
    density: float
    specific_heat: float
    conductivity: float
    pour_point: float = 0.0
    density_temperature: float = 288.15
    expansion: float = 0.0
    specific_heat_slope: float = 0.0
    conductivity_slope: float = 0.0

    def __post_init__(self):
        if not isinstance(self.viscosity_law, ViscosityLaw):
            raise InvalidInputError(
                f"viscosity_law must be a ViscosityLaw, got {type(self.viscosity_law).__name__}")
        set_ = object.__setattr__
        set_(self, "density", check_positive("density", self.density, "kg/m^3"))
        set_(self, "specific_heat", check_positive("specific_heat", self.specific_heat,
                                                   "J/(kg K)"))
        set_(self, "conductivity", check_positive("conductivity", self.conductivity, "W/(m K)"))
        set_(self, "pour_point", check_nonnegative("pour_point", self.pour_point, "K"))
        set_(self, "density_temperature",
             check_positive("density_temperature", self.density_temperature, "K"))
        set_(self, "expansion", check_nonnegative("expansion", self.expansion, "1/K"))
        set_(self, "specific_heat_slope",
             check_finite("specific_heat_slope", self.specific_heat_slope, "J/(kg K^2)"))
        set_(self, "conductivity_slope",
             check_finite("conductivity_slope", self.conductivity_slope, "W/(m K^2)"))

    @property
    def t_min(self) -> float:
        """Lowest valid temperature [K]: the pour point or the law's lower limit."""
        return max(self.pour_point, self.viscosity_law.t_min)

    @property
    def t_max(self) -> float:
        """Highest valid temperature [K] (the viscosity law's upper limit)."""
        return self.viscosity_law.t_max

    def check_temperature(self, temperature, what: str = "temperature"):
        """Raise InvalidInputError if any temperature [K] is outside ``[t_min, t_max]``."""
        arr = np.asarray(temperature, dtype=float)
        if arr.size and float(np.min(arr)) < self.pour_point:
            raise InvalidInputError(
                f"{what} must be >= the pour point {self.pour_point:.6g} K "
                f"({self.pour_point - KELVIN:.4g} C) of {self.name}, got "
                f"{float(np.min(arr)):.6g} K ({float(np.min(arr)) - KELVIN:.4g} C)")
        _check_temperatures(arr, self.t_min, self.t_max,
                            f"{self.name} ({type(self.viscosity_law).__name__})")

    def viscosity(self, temperature):
        """Dynamic viscosity [Pa s] at ``temperature`` [K] (scalar or array), range-checked."""
        self.check_temperature(temperature)
        out = self.viscosity_law._mu(np.asarray(temperature, dtype=float))
        return float(out) if np.ndim(out) == 0 else out

    def density_at(self, temperature) -> float:
        """Density [kg/m^3] at ``temperature`` [K]."""
        return self.density * (1.0 - self.expansion * (temperature - self.density_temperature))

    def specific_heat_at(self, temperature) -> float:
        """Specific heat [J/(kg K)] at ``temperature`` [K]."""
        return self.specific_heat + self.specific_heat_slope * (
            temperature - self.density_temperature)

    def conductivity_at(self, temperature) -> float:
        """Thermal conductivity [W/(m K)] at ``temperature`` [K]."""
        return self.conductivity + self.conductivity_slope * (
            temperature - self.density_temperature)

    def with_beta(self, beta: float, reference_temperature: float) -> Lubricant:
        """The same oil with an exponential law of slope ``beta`` [1/K] through this oil's
        viscosity at ``reference_temperature`` [K] (for ``--viscosity-beta``)."""
        mu_ref = self.viscosity(reference_temperature)
        law = ExponentialLaw(mu_ref, reference_temperature,
                             _beta_checked(beta), t_min=self.t_min, t_max=523.15)
        return Lubricant(f"{self.name} (beta {beta:g} 1/K)", law, self.density,
                         self.specific_heat, self.conductivity, self.pour_point,
                         self.density_temperature, self.expansion, self.specific_heat_slope,
                         self.conductivity_slope)


def _beta_checked(beta) -> float:
    try:
        b = float(beta)
    except (TypeError, ValueError):
        b = float("nan")
    if not (math.isfinite(b) and b >= 0.0):
        raise InvalidInputError(
            f"beta must be a finite number >= 0 1/K (viscosity falls with temperature), got "
            f"{beta}")
    return b


def user_oil(viscosity: float, *, reference_temperature: float = 313.15, beta: float = 0.0,
             density: float = 860.0, specific_heat: float = 2000.0, conductivity: float = 0.13,
             pour_point: float = 243.15, name: str = "user") -> Lubricant:
    """A user-defined oil with an exponential viscosity law and constant properties.

    Parameters
    ----------
    viscosity : float
        Dynamic viscosity at ``reference_temperature`` [Pa s].
    reference_temperature : float
        [K] (default 313.15 = 40 C).
    beta : float
        Temperature-viscosity coefficient [1/K], >= 0 (default 0: isoviscous).
    density, specific_heat, conductivity : float
        [kg/m^3], [J/(kg K)], [W/(m K)] (defaults: the paper-004 oil).
    pour_point : float
        [K] (default 243.15 = -30 C).

    Examples
    --------
    >>> oil = user_oil(0.02, beta=0.03)
    >>> round(oil.viscosity(323.15) / oil.viscosity(313.15), 4)
    0.7408
    """
    law = ExponentialLaw(check_positive("viscosity", viscosity, "Pa s"),
                         check_positive("reference_temperature", reference_temperature, "K"),
                         _beta_checked(beta), t_min=pour_point)
    return Lubricant(name, law, density, specific_heat, conductivity, pour_point,
                     density_temperature=reference_temperature)


def _catalogue_oil(name, nu40, nu100, rho15, pour_c):
    s15 = rho15 / 999.0
    t15 = 15.0 + KELVIN

    def rho(t, rho15=rho15):
        return rho15 * (1.0 - 6.4e-4 * (t - t15))

    law = WaltherLaw(40.0 + KELVIN, nu40, 100.0 + KELVIN, nu100, rho, t_min=pour_c + KELVIN)
    return Lubricant(name, law, density=rho15, specific_heat=1684.0 / math.sqrt(s15)
                     + 3.39 / math.sqrt(s15) * 15.0,
                     conductivity=0.1167 * (1.0 - 5.4e-4 * 15.0) / s15,
                     pour_point=pour_c + KELVIN, density_temperature=t15, expansion=6.4e-4,
                     specific_heat_slope=3.39 / math.sqrt(s15),
                     conductivity_slope=-0.1167 * 5.4e-4 / s15)


#: catalogue: name -> (nu at 40 C [mm^2/s] (ISO 3448 mid-point), nu at 100 C [mm^2/s],
#: density at 15 C [kg/m^3], pour point [C]) - the last three from the Shell Tellus S2 M
#: technical data sheet (typical values)
CATALOGUE = {
    "ISO-VG-32": (32.0, 5.4, 872.0, -30.0),
    "ISO-VG-46": (46.0, 6.7, 877.0, -30.0),
    "ISO-VG-68": (68.0, 8.6, 883.0, -24.0),
}


def get_lubricant(name: str) -> Lubricant:
    """A catalogue oil by name (``'ISO-VG-32'``, ``'ISO-VG-46'``, ``'ISO-VG-68'``).

    Names are case-insensitive; spaces and underscores count as dashes (``'iso vg 46'``).
    Raises InvalidInputError listing the known names.

    Examples
    --------
    >>> oil = get_lubricant("ISO-VG-32")
    >>> round(oil.viscosity(313.15) * 1e3, 1)  # mPa s at 40 C
    27.5
    """
    key = str(name).strip().upper().replace(" ", "-").replace("_", "-")
    if key not in CATALOGUE:
        known = ", ".join(CATALOGUE)
        raise InvalidInputError(f"lubricant must be one of {known}, got {name!r}")
    return _catalogue_oil(key, *CATALOGUE[key])
