"""The journal-bearing model: forces, equilibrium, coefficients and Lund stability.

:class:`JournalBearing` puts a finite-length Reynolds solver (``model='finite'``), the
closed-form short-bearing theory (``model='short'``) or a dimensionless table of the
finite-length film (``model='table'``, :mod:`uqrotor.physics.bearing.film_table`: the finite
film at closed-form cost) behind one interface:

- ``force(x, y, vx, vy, speed)``: nonlinear film force on the journal (warm-started SOR),
- ``coefficients_at(x, y, speed)``: the 8 stiffness and damping coefficients at a position,
- ``equilibrium(load, speed)``: static equilibrium, film outputs, coefficients and Lund's
  stability criterion as an :class:`OperatingPoint`,
- ``sweep(load, speeds)``: equilibrium over a speed range.

Cavitation: ``cavitation='reynolds'`` (Swift-Stieber, default), ``'none'`` (full Sommerfeld) or
``'jfo'`` (mass-conserving Jakobsson-Floberg-Olsson; the film fraction is on the solution and
the operating point; ``docs/design/jfo.md``). ``film_memory=True`` (with ``'jfo'``) gives the
bearing the film-state protocol of :func:`uqrotor.solvers.transient.simulate_transient`
(``film_start``, ``film_stage_force``, ``film_accept``): in a transient the film content of
the cavitated zone is carried from step to step instead of adjusting instantly.

Thermal models (``thermal='isothermal' | 'effective' | 'thd'``, with a ``lubricant`` and a
``supply_temperature``) and a prescribed journal tilt (``equilibrium(..., tilt=(tx, ty))``)
sit behind the same calls; see ``docs/design/thermal.md``.

Frames and signs: ``docs/design/frames.md``. Units: SI throughout (speed in rad/s,
temperatures in K).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from uqrotor.errors import ContactError, ConvergenceError, EquilibriumError, InvalidInputError
from uqrotor.physics.bearing import ocvirk
from uqrotor.physics.bearing.coefficients import (
    LundStability,
    dimensionless_coefficients,
    load_frame,
    lund_stability,
)
from uqrotor.physics.bearing.geometry import BearingGeometry
from uqrotor.physics.bearing.grid import Grid, build_boundary, default_grid, parse_grid
from uqrotor.physics.bearing.lubricant import KELVIN, Lubricant, get_lubricant
from uqrotor.physics.bearing.thermal import (
    ThermalModel,
    ThermalSolution,
    ThermalSolver,
    make_thermal_model,
)
from uqrotor.validation import check_choice, check_finite, check_positive

if TYPE_CHECKING:
    from uqrotor.physics.bearing.reynolds import ReynoldsProblem, ReynoldsSolution

# The numba kernels (Reynolds, short-bearing squeeze film, energy) are imported where they are
# used: the static short model runs on the closed forms of ``ocvirk`` and a one-speed
# ``uqrotor bearing --model short`` never loads numba (issue 12, docs/design/cli.md).

__all__ = ["MODELS", "OperatingPoint", "JournalBearing", "sommerfeld_number",
           "threshold_crossing"]

MODELS = ("finite", "short", "table")

#: journal positions beyond this eccentricity ratio are not attempted by the equilibrium search
MAX_EQUILIBRIUM_ECCENTRICITY = 0.995
#: with the default grid, equilibria beyond this eccentricity are re-solved on a grid refined
#: 2x in each direction (the default 72x17 keeps Lund's coefficients within 8 % down to
#: S ~ 0.03, eps ~ 0.9; the refined one down to S ~ 0.01, eps ~ 0.96)
REFINE_ECCENTRICITY = 0.85
#: Sommerfeld-number range the equilibrium search is validated on (tests/validation)
VALIDATED_SOMMERFELD = (0.01, 20.0)


def _check_solver_options(tolerance, max_iterations, force_tolerance) -> float:
    """The Reynolds solver options as :class:`ReynoldsProblem` checks them (for the short
    model, which builds its problem only on demand); returns the tolerance."""
    tolerance = check_positive("tolerance", tolerance)
    if not tolerance < 1e-2:
        raise InvalidInputError(f"tolerance must be < 0.01, got {tolerance}")
    check_positive("max_iterations", max_iterations)
    force_tolerance = tolerance if force_tolerance is None else force_tolerance
    if not check_positive("force_tolerance", force_tolerance) < 1e-2:
        raise InvalidInputError(f"force_tolerance must be < 0.01, got {force_tolerance}")
    return tolerance


def sommerfeld_number(viscosity, speed, length, diameter, clearance, load) -> float:
    """``S = mu N L D (R/c)^2 / W`` with ``N`` in rev/s (speed given in rad/s)."""
    n_rev = speed / (2.0 * math.pi)
    return viscosity * n_rev * length * diameter * (0.5 * diameter / clearance) ** 2 / load


@dataclass
class OperatingPoint:
    """Static equilibrium of a journal bearing and its linearised dynamics.

    Attributes
    ----------
    speed : float
        Spin speed Omega [rad/s].
    load : ndarray (2,)
        Static load applied to the journal [N], global frame.
    position : ndarray (2,)
        Journal centre (x, y) relative to the bush centre [m].
    eccentricity_ratio : float
        ``|position| / c``.
    attitude_angle : float
        Angle from the load line to the line of centres, in the rotation sense [rad].
    sommerfeld_number : float
        ``mu N L D (R/c)^2 / W`` (N in rev/s).
    min_film_thickness : float
        [m].
    max_pressure : float
        [Pa] (gauge).
    friction_power : float
        Viscous power loss [W] (striated-film shear in the cavitated zone).
    side_flow : float
        Axial leakage through both bearing ends [m^3/s].
    stiffness, damping : ndarray (2, 2)
        ``K = -dF/dq`` [N/m] and ``C = -dF/dq'`` [N s/m], global frame.
    dimensionless : dict
        Lund's ``Kxx .. Byy`` in the load frame (``K c/W``, ``B c Omega/W``).
    stability : LundStability
        Whirl frequency ratio and threshold speed for a journal mass W/g.
    converged : bool
        Newton met its tolerance (and every Reynolds solve converged).
    iterations : int
        Newton iterations.
    reynolds_iterations : int
        SOR sweeps of the final Reynolds solve.
    residual : float
        Final force imbalance ``|F + W| / |W|``.
    pressure : ndarray or None
        Pressure field of the final solve [Pa] (finite model).
    tilt : ndarray (2,)
        Prescribed journal tilt (dx/dz, dy/dz) [rad] (zeros: aligned).
    moment : ndarray (2,)
        Film moment (Mx, My) on the journal about the mid-plane centre [N m].
    stiffness_tilt, damping_tilt : ndarray (4, 4) or None
        Coefficients over ``q = (x, y, tilt_x, tilt_y)`` (misaligned equilibrium or
        ``moment_coefficients=True``): ``K = -dQ/dq``, ``C = -dQ/dq'`` with the generalised
        film forces ``Q = (Fx, Fy, My, -Mx)`` conjugate to ``q`` (``tilt_x = dx/dz`` is a
        rotation about +y, ``tilt_y = dy/dz`` one about -x); [N/m, N/rad, N m/m, N m/rad] and
        the damping analogues. The upper-left 2x2 blocks equal ``stiffness``/``damping``.
    max_temperature, outlet_temperature : float
        Film maximum and outlet temperatures [K] (NaN when isothermal).
    effective_viscosity : float
        Viscosity at the mean film temperature [Pa s] (NaN when isothermal).
    thermal_iterations : int or None
        Fixed-point iterations of the thermal model (None when isothermal).
    power_loss : float
        Viscous dissipation of the film [W] from the energy equation's fluxes (thermal
        models), else the friction power.
    inlet_flow : float
        Flow entering the film from grooves / holes [m^3/s] (NaN when isothermal).
    thermal : ThermalSolution or None
        Temperature field, heat balance and flows (thermal models).
    grid : str
        Reynolds grid of the final solve, e.g. ``'72x17'``; with the default grid, equilibria
        beyond ``REFINE_ECCENTRICITY`` are solved on the grid refined 2x (``'144x33'``).
    film_fraction : ndarray or None
        Film fraction theta [-] of the mass-conserving model (``cavitation='jfo'``; 1 in the
        full film), else None. With ``'jfo'``, ``inlet_flow`` is the discrete supply inflow
        (equal to the side flow at a steady equilibrium).
    """

    speed: float
    load: np.ndarray
    position: np.ndarray
    eccentricity_ratio: float
    attitude_angle: float
    sommerfeld_number: float
    min_film_thickness: float
    max_pressure: float
    friction_power: float
    side_flow: float
    stiffness: np.ndarray
    damping: np.ndarray
    dimensionless: dict
    stability: LundStability
    converged: bool
    iterations: int
    reynolds_iterations: int
    residual: float
    pressure: np.ndarray | None = field(default=None, repr=False)
    tilt: np.ndarray = field(default_factory=lambda: np.zeros(2))
    moment: np.ndarray = field(default_factory=lambda: np.zeros(2))
    stiffness_tilt: np.ndarray | None = field(default=None, repr=False)
    damping_tilt: np.ndarray | None = field(default=None, repr=False)
    max_temperature: float = math.nan
    outlet_temperature: float = math.nan
    effective_viscosity: float = math.nan
    thermal_iterations: int | None = None
    power_loss: float = math.nan
    inlet_flow: float = math.nan
    thermal: ThermalSolution | None = field(default=None, repr=False)
    grid: str = ""
    film_fraction: np.ndarray | None = field(default=None, repr=False)

    @property
    def temperature(self) -> np.ndarray | None:
        """Film temperature field [K] (thermal models), else None."""
        return None if self.thermal is None else self.thermal.temperature

    @property
    def x(self) -> float:
        """Journal centre x [m]."""
        return float(self.position[0])

    @property
    def y(self) -> float:
        """Journal centre y [m]."""
        return float(self.position[1])

    @property
    def attitude_angle_deg(self) -> float:
        """Attitude angle [deg]."""
        return math.degrees(self.attitude_angle)

    @property
    def speed_rpm(self) -> float:
        """Spin speed [rev/min]."""
        return self.speed * 60.0 / (2.0 * math.pi)

    @property
    def whirl_frequency_ratio(self) -> float:
        """Lund's gamma (NaN when stable at all speeds)."""
        return self.stability.whirl_frequency_ratio

    @property
    def threshold_speed_rpm(self) -> float:
        """Lund's threshold speed for a journal mass W/g [rev/min] (inf: always stable)."""
        return self.stability.threshold_speed * 60.0 / (2.0 * math.pi)

    def to_dict(self) -> dict:
        """JSON-ready summary (SI units, names carry the unit)."""
        def num(v):
            v = float(v)
            return v if math.isfinite(v) else None

        out = {
            "speed_rpm": num(self.speed_rpm),
            "load_N": [num(v) for v in self.load],
            "position_m": [num(v) for v in self.position],
            "eccentricity_ratio": num(self.eccentricity_ratio),
            "attitude_angle_deg": num(self.attitude_angle_deg),
            "sommerfeld_number": num(self.sommerfeld_number),
            "min_film_thickness_m": num(self.min_film_thickness),
            "max_pressure_Pa": num(self.max_pressure),
            "friction_power_W": num(self.friction_power),
            "side_flow_m3_s": num(self.side_flow),
            "stiffness_N_per_m": [[num(v) for v in row] for row in self.stiffness],
            "damping_N_s_per_m": [[num(v) for v in row] for row in self.damping],
            "dimensionless": {k: num(v) for k, v in self.dimensionless.items()},
            "whirl_frequency_ratio": num(self.whirl_frequency_ratio),
            "threshold_speed_rpm": num(self.threshold_speed_rpm),
            "stable_at_all_speeds": self.stability.stable_at_all_speeds,
            "converged": bool(self.converged),
            "iterations": int(self.iterations),
            "reynolds_iterations": int(self.reynolds_iterations),
            "residual": num(self.residual),
            "grid": self.grid,
        }
        out.update({
            "max_temperature_C": num(self.max_temperature - KELVIN),
            "outlet_temperature_C": num(self.outlet_temperature - KELVIN),
            "power_loss_W": num(self.power_loss if self.thermal_iterations is not None
                                else self.friction_power),
            "effective_viscosity_Pa_s": num(self.effective_viscosity),
            "thermal_iterations": (None if self.thermal_iterations is None
                                   else int(self.thermal_iterations)),
        })
        if self.film_fraction is not None:
            # mass-conserving film (cavitation='jfo'): how full the gap gets, and the supply
            out["min_film_fraction"] = num(np.min(self.film_fraction))
            out["inlet_flow_m3_s"] = num(self.inlet_flow)
        if np.any(self.tilt != 0.0) or self.stiffness_tilt is not None:
            out["tilt_rad"] = [num(v) for v in self.tilt]
            out["moment_N_m"] = [num(v) for v in self.moment]
        return out


class JournalBearing:
    """A plain journal bearing with a finite-length or short-bearing film model.

    Parameters
    ----------
    geometry : BearingGeometry
        Dimensions, layout and boundary pressures.
    viscosity : float or ndarray or None
        Dynamic viscosity [Pa s] (constant, or a nodal field on the grid for ``finite``);
        None: the lubricant's viscosity at the supply temperature.
    model : {'finite', 'short', 'table'}
        ``finite``: Reynolds equation by projected SOR on ``grid``; ``short``: Ocvirk's
        closed form (pi-film, squeeze terms), ignores grooves and holes (cavitation
        'reynolds' and zero supply and cavitation pressures only); ``table``: the
        ``finite`` film on ``grid`` from a cached dimensionless force table
        (:mod:`uqrotor.physics.bearing.film_table`; aligned journal, constant or
        ``effective`` viscosity, cavitation 'reynolds', 'none' or 'jfo' (quasi-steady: a
        four-variable table), zero supply and cavitation pressures; states beyond the
        table's range and tilted journals use the direct solve, counted in
        :attr:`table_film` ``.fallbacks``).
    grid : Grid or str, optional
        Reynolds grid, e.g. ``'64x16'``; default :func:`default_grid` (layout-aware).
    cavitation : {'reynolds', 'none', 'jfo'}
        Swift-Stieber projection, full Sommerfeld, or mass-conserving JFO cavitation (finite
        model; needs grooves or supply holes; isothermal only; coefficients by central
        differences of the nonlinear force, see ``docs/design/jfo.md``).
    tolerance : float
        Relative tolerance of each Reynolds solve (default 1e-5); Newton stops at 10x this.
    max_iterations : int
        SOR sweep limit per solve.
    force_tolerance : float, optional
        Tolerance of the fast nonlinear force :meth:`force` used in time stepping (default
        ``tolerance``; 1e-4 suits explicit RK4 stepping, see :class:`ReynoldsProblem`).
    thermal : {'isothermal', 'effective', 'thd'} or ThermalModel
        Thermal model (:mod:`uqrotor.physics.bearing.thermal`); default isothermal (the
        viscosity above everywhere). The others need ``model='finite'`` and a lubricant.
    lubricant : Lubricant or str, optional
        The oil (or a catalogue name, e.g. ``'ISO-VG-32'``); with ``viscosity=None`` it also
        sets the isothermal viscosity.
    supply_temperature : float, optional
        Oil supply temperature [K] (default 313.15 K = 40 C when a lubricant is given).
    film_memory : bool
        ``cavitation='jfo'``, ``model='finite'`` only: in :func:`simulate_transient` the film
        content is a state carried between time steps (transient JFO, backward Euler in the
        content; :meth:`film_start`, :meth:`film_stage_force`, :meth:`film_accept`) instead
        of the quasi-steady squeeze approximation. :meth:`force`, the equilibrium and the
        coefficients are unchanged (quasi-steady). Default False. Docs: jfo.md, "Transient
        film".
    film_table : FilmTable, optional
        ``model='table'``: a ready table for this bearing (default: the cached one, built
        on first use, ``docs/design/film_table.md``).
    table_settings : TableSettings, optional
        ``model='table'``: what the table is built to (range, tolerance, node budget).
    table_cache : path or False, optional
        ``model='table'``: cache folder (default ``$UQROTOR_CACHE`` or
        ``~/.cache/uqrotor/film_tables``); False: no disk cache.

    With a thermal model, :meth:`equilibrium` iterates Reynolds and the energy balance to a
    fixed point; the coefficients are those at the converged viscosity field, frozen (the
    thermal transient is much slower than the vibration), and :meth:`force` and
    :meth:`coefficients_at` use the viscosity field of the last equilibrium.

    Examples
    --------
    >>> from uqrotor import BearingGeometry, JournalBearing
    >>> g = BearingGeometry(diameter=0.1, length=0.05, radial_clearance=90e-6)
    >>> b = JournalBearing(g, viscosity=0.02)
    >>> op = b.equilibrium(1373.0, speed=314.16)
    >>> round(op.eccentricity_ratio, 2)
    0.32
    >>> hot = JournalBearing(g, lubricant="ISO-VG-32", thermal="thd")  # 40 C supply
    >>> op = hot.equilibrium(1373.0, speed=314.16)
    >>> round(op.max_temperature - 273.15), round(op.eccentricity_ratio, 2)
    (64, 0.38)
    """

    def __init__(self, geometry: BearingGeometry, viscosity=None, *, model: str = "finite",
                 grid: Grid | str | None = None, cavitation: str = "reynolds",
                 tolerance: float = 1e-5, max_iterations: int = 20000,
                 force_tolerance: float | None = None,
                 thermal: str | ThermalModel | None = None,
                 lubricant: Lubricant | str | None = None,
                 supply_temperature: float | None = None, film_memory: bool = False,
                 film_table=None, table_settings=None, table_cache=None):
        if not isinstance(geometry, BearingGeometry):
            raise InvalidInputError(
                f"geometry must be a BearingGeometry, got {type(geometry).__name__}")
        self.geometry = geometry
        self.model = check_choice("model", model, MODELS)
        self.thermal_model = make_thermal_model(thermal)
        if isinstance(lubricant, str):
            lubricant = get_lubricant(lubricant)
        if lubricant is not None and not isinstance(lubricant, Lubricant):
            raise InvalidInputError(
                f"lubricant must be a Lubricant or a catalogue name, got {lubricant!r}")
        self.lubricant = lubricant
        if supply_temperature is not None and lubricant is None:
            raise InvalidInputError(
                f"supply_temperature needs a lubricant, got supply_temperature "
                f"{supply_temperature} K and no lubricant")
        if self.thermal_model.active:
            if lubricant is None:
                raise InvalidInputError(
                    f"lubricant must be given for thermal model "
                    f"{self.thermal_model.name!r}, got None")
            if self.model == "short" or (self.model == "table"
                                         and self.thermal_model.name != "effective"):
                raise InvalidInputError(
                    f"model must be 'finite' for thermal model {self.thermal_model.name!r} "
                    f"('table' serves 'isothermal' and 'effective': a uniform viscosity), got "
                    f"{self.model!r}")
        if lubricant is not None:
            t_s = 313.15 if supply_temperature is None else supply_temperature
            self.supply_temperature = check_positive("supply_temperature", t_s, "K")
            lubricant.check_temperature(self.supply_temperature, "supply_temperature")
            if viscosity is not None:
                raise InvalidInputError(
                    f"viscosity must be None when a lubricant is given (the lubricant sets it), "
                    f"got {viscosity!r} and lubricant {lubricant.name!r}")
            viscosity = lubricant.viscosity(self.supply_temperature)
        else:
            self.supply_temperature = math.nan
        if viscosity is None:
            raise InvalidInputError("viscosity must be given (Pa s) or a lubricant, got None")
        if cavitation == "jfo" and self.thermal_model.active:
            raise InvalidInputError(
                f"cavitation must be 'reynolds' or 'none' with thermal model "
                f"{self.thermal_model.name!r} (the energy equation uses the Reynolds film), got "
                "'jfo'")
        if self.model == "short":  # what the closed form cannot represent is refused
            if cavitation != "reynolds":
                raise InvalidInputError(
                    f"cavitation must be 'reynolds' for model 'short' (Ocvirk's closed form "
                    f"is the pi film: the negative pressures dropped), got {cavitation!r}")
            if geometry.supply_pressure != 0.0 or geometry.cavitation_pressure != 0.0:
                raise InvalidInputError(
                    f"supply_pressure and cavitation_pressure must be 0 for model 'short' (the "
                    f"closed form has no pressure boundary condition to carry them), got "
                    f"{geometry.supply_pressure:g} and {geometry.cavitation_pressure:g} Pa")
        if isinstance(grid, str):
            grid = parse_grid(grid)
        self.grid = grid if grid is not None else default_grid(geometry)
        if not isinstance(self.grid, Grid):
            raise InvalidInputError(f"grid must be a Grid or 'MxN' text, got {grid!r}")
        self._problem = None
        self._problem_args = dict(viscosity=viscosity, cavitation=cavitation,
                                  tolerance=tolerance, max_iterations=max_iterations,
                                  force_tolerance=force_tolerance)
        if self.model == "short":
            # closed forms (ocvirk): the Reynolds problem on the grid is built on first use of
            # `problem` only (the static short model does not need it; issue 12)
            if np.ndim(viscosity) != 0:
                raise InvalidInputError(
                    f"viscosity must be a constant for model {self.model!r}, got a field")
            self._viscosity0 = check_positive("viscosity", viscosity, "Pa s")
            self.tolerance = _check_solver_options(tolerance, max_iterations, force_tolerance)
        else:
            from uqrotor.physics.bearing.reynolds import ReynoldsProblem

            self._problem = ReynoldsProblem(geometry, self.grid, **self._problem_args)
            if self.model != "finite" and np.ndim(viscosity) != 0:
                raise InvalidInputError(
                    f"viscosity must be a constant for model {self.model!r}, got a field")
            self.tolerance = self._problem.tolerance
        # the default grid is refined (2x in both directions) for equilibria beyond
        # REFINE_ECCENTRICITY, where the pressure peak narrows (bearing_numerics.md)
        self._refinable = (grid is None and self.model == "finite" and np.ndim(viscosity) == 0
                           and not self.thermal_model.active)
        self._refine_args = dict(viscosity=viscosity, cavitation=cavitation,
                                 tolerance=tolerance, max_iterations=max_iterations,
                                 force_tolerance=force_tolerance)
        self._refined = None
        self.thermal = None
        if film_memory not in (True, False):
            raise InvalidInputError(f"film_memory must be True or False, got {film_memory!r}")
        if film_memory and (cavitation != "jfo" or self.model != "finite"):
            raise InvalidInputError(
                f"film_memory=True needs cavitation 'jfo' and model 'finite', got cavitation "
                f"{cavitation!r} and model {self.model!r}")
        self.film_memory = bool(film_memory)
        self._film = None
        self.table_film = None
        if self.model == "table":
            from uqrotor.physics.bearing.table_film import TableFilm

            self.table_film = TableFilm(geometry, self.grid, cavitation, self.tolerance,
                                        max_iterations, table=film_table,
                                        settings=table_settings, cache=table_cache)
        elif film_table is not None or table_settings is not None:
            raise InvalidInputError(
                f"film_table and table_settings need model 'table', got model {self.model!r}")
        if lubricant is not None and self.model != "short":
            self.thermal = ThermalSolver(self.problem, lubricant, self.thermal_model,
                                         self.supply_temperature)

    @classmethod
    def from_dimensions(cls, *, diameter, length, radial_clearance, viscosity,
                        layout="full", groove_width_deg=20.0, model="finite", grid=None,
                        **kwargs) -> JournalBearing:
        """Build from plain numbers (SI units; ``groove_width_deg`` in degrees)."""
        geometry = BearingGeometry(diameter=diameter, length=length,
                                   radial_clearance=radial_clearance, layout=layout,
                                   groove_width_deg=groove_width_deg)
        return cls(geometry, viscosity, model=model, grid=grid, **kwargs)

    # -- basic properties ---------------------------------------------------------------
    @property
    def problem(self) -> ReynoldsProblem:
        """The Reynolds problem on ``grid`` (for the short model built on first use: its
        static operating point runs on closed forms)."""
        if self._problem is None:
            from uqrotor.physics.bearing.reynolds import ReynoldsProblem

            self._problem = ReynoldsProblem(self.geometry, self.grid, **self._problem_args)
        return self._problem

    def _short_viscosity(self) -> float:
        """The short model's film viscosity [Pa s] (force, coefficients, closed forms): the
        problem's once it is built (a thermal solver given ``problem`` may change it), else
        the constructor's."""
        if self._problem is None:
            return self._viscosity0
        return float(self._problem.viscosity.flat[0])

    @property
    def radial_clearance(self) -> float:
        """Radial clearance c [m]."""
        return self.geometry.radial_clearance

    @property
    def viscosity(self) -> float:
        """Mean viscosity [Pa s]."""
        if self.model == "short" and self._problem is None:
            # the mean of the nodal field, rounding included, as when the problem was always
            # built: the equilibrium position starts from it (bit-identical answers)
            return float(np.mean(np.full(self.grid.shape, self._viscosity0)))
        return float(np.mean(self.problem.viscosity))

    def __repr__(self) -> str:
        g = self.geometry
        extra = ""
        if self.thermal_model.active:
            extra = (f", thermal={self.thermal_model.name!r}, lubricant="
                     f"{self.lubricant.name!r}, supply {self.supply_temperature - KELVIN:g} C")
        return (f"JournalBearing(D={g.diameter:g} m, L={g.length:g} m, c={g.radial_clearance:g} "
                f"m, layout={g.layout!r}, model={self.model!r}, grid={self.grid}{extra})")

    # -- forces -------------------------------------------------------------------------
    def _check_position(self, x, y):
        c = self.geometry.radial_clearance
        eps = math.hypot(x, y) / c
        if not eps < 1.0:
            raise ContactError(
                f"eccentricity ratio must be < 1, got {eps:.6g} (journal at x = {x:g} m, "
                f"y = {y:g} m, clearance {c:g} m)")
        return eps

    def solve(self, x, y, vx=0.0, vy=0.0, speed=0.0, **kwargs) -> ReynoldsSolution:
        """Full Reynolds solution (pressure field, force, convergence) at one journal state.

        Only for ``model='finite'``; keyword arguments go to :meth:`ReynoldsProblem.solve`.
        """
        if self.model == "short":
            raise InvalidInputError(
                f"solve needs model 'finite' or 'table', this bearing is {self.model!r}")
        return self.problem.solve(x, y, vx, vy, speed, **kwargs)

    def force(self, x, y, vx=0.0, vy=0.0, speed=0.0) -> tuple[float, float]:
        """Film force on the journal (Fx, Fy) [N], global frame; the fast path.

        Parameters
        ----------
        x, y : float
            Journal centre relative to the bush centre [m].
        vx, vy : float
            Journal centre velocity [m/s].
        speed : float
            Spin speed [rad/s].

        The finite model warm-starts from its last converged field and stops at the
        problem's ``force_tolerance`` (see :class:`ReynoldsProblem`); the table model
        interpolates its table (beyond ``eps_max``: the finite path, counted). Raises
        :class:`~uqrotor.errors.ContactError` when ``eps >= 1`` and
        :class:`~uqrotor.errors.ConvergenceError` when the SOR fails.
        """
        vals = (x, y, vx, vy, speed)
        if not all(math.isfinite(v) for v in vals):
            names = ("x", "y", "vx", "vy", "speed")
            bad = next(k for k, v in zip(names, vals) if not math.isfinite(v))
            raise InvalidInputError(f"{bad} must be finite, got {vals[names.index(bad)]}")
        self._check_position(x, y)
        if self.model == "short":
            from uqrotor.kernels.short_bearing import short_bearing_force

            g = self.geometry
            return short_bearing_force(x, y, vx, vy, speed, g.radius, g.length,
                                       g.radial_clearance, self._short_viscosity())
        if self.model == "table":
            from uqrotor.physics.bearing.table_film import table_force

            return table_force(self, x, y, vx, vy, speed)
        return self.direct_force(x, y, vx, vy, speed)

    def direct_force(self, x, y, vx=0.0, vy=0.0, speed=0.0) -> tuple[float, float]:
        """The finite model's fast force path (warm-started SOR at ``force_tolerance``) for
        any model; arguments as :meth:`force` (not validated here)."""
        prob = self.problem
        cold = prob._warm is None
        p = prob.initial_pressure() if cold else prob._warm
        state = np.array([x, y, 0.0, 0.0, vx, vy, 0.0, 0.0, speed])
        fx, fy, _, _, it, res, status, hmin = prob._kernel(p, state, cold, fast=True)
        if status != 0:
            prob.reset_warm_start()
            # the full (validated, error-raising) path reports what went wrong
            sol = prob.solve(x, y, vx, vy, speed, warm_start=False)
            return float(sol.force[0]), float(sol.force[1])
        prob._warm = p
        return fx, fy

    # -- film-state protocol of the transient (film_memory=True) ------------------------
    def film_start(self, x, y, vx=0.0, vy=0.0, speed=0.0) -> tuple[float, float]:
        """Start a transient: the film content becomes that of the quasi-steady solution at
        this state (a steady film at a static equilibrium); returns its force (Fx, Fy) [N].

        Arguments as :meth:`force` [m, m/s, rad/s]. The content of the last accepted step is
        then ``(theta, h)`` of this solution.
        """
        self._check_film_memory()
        prob = self.problem
        sol = prob.solve(x, y, vx, vy, speed, warm_start=prob._warm is not None)
        self._film = {
            "state": (float(x), float(y), float(vx), float(vy), float(speed)),
            "theta": sol.film_fraction.copy(), "h": prob.film_thickness(x, y),
            "p": sol.pressure.copy(), "force": (float(sol.force[0]), float(sol.force[1])),
            "work_p": sol.pressure.copy(), "work_theta": sol.film_fraction.copy(),
            "solves": 1, "sweeps": int(sol.iterations), "max_residual": float(sol.residual)}
        return self._film["force"]

    def film_stage_force(self, x, y, vx, vy, speed, tau) -> tuple[float, float]:
        """Film force (Fx, Fy) [N] at a stage state, the content advanced by backward Euler
        over ``tau`` [s] (time since the last accepted step) from the accepted content.

        ``tau = 0`` at the accepted state (speed to 1e-9 relative) returns the accepted
        force (the first RK4 stage of a step, no solve); ``tau = 0`` at another state
        (a speed jump at a step boundary) solves the frozen-content limit (``tau`` = 1e-6
        of a revolution). Does not change the accepted content. Raises ContactError,
        ConvergenceError as :meth:`force`.
        """
        film = self._film_state()
        if tau <= 0.0:
            # the accepted state; the speed may differ by rounding (a speed profile's
            # pieces evaluated at the step boundary from either side)
            acc = film["state"]
            if (float(x), float(y), float(vx), float(vy)) == acc[:4] and abs(
                    float(speed) - acc[4]) <= 1e-9 * max(abs(acc[4]), 1.0):
                return film["force"]
            # another state at the same instant (e.g. the speed jumps where a step holds
            # the next piece of a speed profile): the content cannot change in zero time,
            # the frozen-content limit tau -> 0 (1e-6 of a revolution: h/tau is 2e6/m times
            # the Couette coefficient on m columns, rounding ~1e-11 of the balance)
            tau = 1e-6 * 2.0 * math.pi / max(abs(float(speed)), 1.0)
        fx, fy, _ = self._film_solve(film, x, y, vx, vy, speed, tau)
        return fx, fy

    def film_accept(self, x, y, vx, vy, speed, tau) -> tuple[float, float]:
        """Accept a time step of ``tau`` [s] ending at this state: solve the backward-Euler
        film from the accepted content and make it the new accepted content (theta, h);
        returns its force (Fx, Fy) [N]."""
        film = self._film_state()
        if not tau > 0.0:
            raise InvalidInputError(f"tau must be > 0 s, got {tau}")
        fx, fy, theta = self._film_solve(film, x, y, vx, vy, speed, tau)
        film["state"] = (float(x), float(y), float(vx), float(vy), float(speed))
        film["theta"] = theta.copy()
        film["h"] = self.problem.film_thickness(x, y)
        film["p"] = film["work_p"].copy()
        film["force"] = (fx, fy)
        return fx, fy

    @property
    def film_state(self) -> dict | None:
        """The accepted transient film: ``state`` (x, y, vx, vy, speed), ``theta`` [-],
        ``h`` [m], ``force`` [N], and the counters ``solves``, ``sweeps``,
        ``max_residual``; None before :meth:`film_start`."""
        return self._film

    def _check_film_memory(self) -> None:
        if not self.film_memory:
            raise InvalidInputError(
                "film_memory must be True for the film-state protocol, got False")

    def _film_state(self) -> dict:
        self._check_film_memory()
        if self._film is None:
            raise InvalidInputError("film_start must be called before the film steps, got no "
                                    "film state")
        return self._film

    def _film_solve(self, film, x, y, vx, vy, speed, tau):
        """Transient JFO solve, warm-started from the last film solve (fast tolerance)."""
        self._check_position(x, y)
        prob = self.problem
        state = np.array([x, y, 0.0, 0.0, vx, vy, 0.0, 0.0, speed], dtype=float)
        p, theta = film["work_p"], film["work_theta"]
        out = prob._kernel_transient(p, theta, state, film["theta"], film["h"], 1.0 / tau,
                                     fast=True)
        fx, fy, _, _, it, res, status, hmin = out
        film["solves"] += 1
        film["sweeps"] += int(it)
        if status != 0:
            # retry from the accepted field; the validated path raises what went wrong
            sol = prob.solve_transient(x, y, vx, vy, speed, film_fraction_old=film["theta"],
                                       film_thickness_old=film["h"], tau=tau,
                                       pressure=film["p"], film_fraction=film["theta"])
            p[...] = sol.pressure
            theta[...] = sol.film_fraction
            fx, fy, res = float(sol.force[0]), float(sol.force[1]), sol.residual
        film["max_residual"] = max(film["max_residual"], float(res))
        return float(fx), float(fy), theta

    def coefficients_at(self, x, y, speed, *, vx=0.0, vy=0.0):
        """Stiffness ``K = -dF/dq`` [N/m] and damping ``C = -dF/dq'`` [N s/m] at a state.

        ``finite``: exact derivatives of the discrete solution (linearised Reynolds on the
        frozen active set); ``short``: central differences of the closed form (step 1e-6 c,
        truncation error ~1e-12 relative); ``table``: the analytic derivative of the table's
        interpolant.
        """
        self._check_position(x, y)
        if self.model == "short":
            return self._short_coefficients(x, y, vx, vy, speed)
        if self.model == "table":
            from uqrotor.physics.bearing.table_film import table_coefficients

            return table_coefficients(self, x, y, speed, vx, vy)
        sol = self.problem.solve(x, y, vx, vy, speed)
        return self._finite_coefficients(sol, x, y, vx, vy, speed)

    # -- tilted journal: film force and moment (the rotor's moment-coupled bearings) ------
    def force_moment(self, x, y, vx=0.0, vy=0.0, speed=0.0, *, tilt=(0.0, 0.0),
                     tilt_rate=(0.0, 0.0)) -> tuple[float, float, float, float]:
        """Film force and moment ``(Fx, Fy, Mx, My)`` [N, N m] on a tilted journal.

        The fast path of :meth:`force` with the journal axis ``(x + tilt_x z, y + tilt_y z)``
        (``z`` from the mid-plane, frames.md); moments about the mid-plane centre, about +x
        and +y. Finite model only (the closed-form short bearing carries no moment).

        Parameters
        ----------
        x, y : float
            Mid-plane journal centre relative to the bush centre [m].
        vx, vy : float
            Its velocity [m/s].
        speed : float
            Spin speed [rad/s].
        tilt, tilt_rate : (float, float)
            Journal axis slopes (dx/dz, dy/dz) relative to the bush axis [rad] and their
            rates [rad/s].

        Raises ContactError when the journal touches the bush anywhere along its length
        (``|tilt| >= c / (L/2)`` or an end eccentricity >= 1), ConvergenceError when the
        SOR fails, InvalidInputError for model 'short' or non-finite input.
        """
        if self.model != "finite":
            raise InvalidInputError(
                f"force_moment needs model 'finite' (the short bearing and the aligned-journal "
                f"film table carry no moment), this bearing is {self.model!r}")
        prob = self.problem
        state = prob.state_vector(x, y, vx, vy, speed, tilt, tilt_rate)
        t = self._check_tilt(tilt)
        eps = self._eps_max((state[0], state[1]), t)
        if not eps < 1.0:
            raise ContactError(
                f"eccentricity ratio at a bearing end must be < 1, got {eps:.6g} (journal at "
                f"x = {x:g} m, y = {y:g} m, tilt = {tuple(t)} rad)")
        cold = prob._warm is None
        p = prob.initial_pressure() if cold else prob._warm
        fx, fy, mx, my, it, res, status, hmin = prob._kernel(p, state, cold, fast=True)
        if status != 0:
            prob.reset_warm_start()
            sol = prob.solve(x, y, vx, vy, speed, tilt=tuple(t), tilt_rate=tuple(tilt_rate),
                             warm_start=False)
            return (float(sol.force[0]), float(sol.force[1]), float(sol.moment[0]),
                    float(sol.moment[1]))
        prob._warm = p
        return fx, fy, mx, my

    def coefficients_tilt_at(self, x, y, speed, *, tilt=(0.0, 0.0), vx=0.0, vy=0.0,
                             tilt_rate=(0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
        """4x4 stiffness and damping over ``q = (x, y, tilt_x, tilt_y)`` at a journal state.

        Generalised film forces ``Q = (Fx, Fy, My, -Mx)`` (conjugate to ``q``: ``tilt_x`` is
        a rotation about +y, ``tilt_y`` one about -x), ``K = -dQ/dq`` [N/m, N/rad, N m/m,
        N m/rad], ``C = -dQ/dq'``; exact derivatives of the discrete solution (as
        :attr:`OperatingPoint.stiffness_tilt`). The upper-left 2x2 blocks are
        :meth:`coefficients_at`. Finite model only; arguments as :meth:`force_moment`.
        """
        if self.model != "finite":
            raise InvalidInputError(
                f"coefficients_tilt_at needs model 'finite' (the short bearing carries no "
                f"moment), this bearing is {self.model!r}")
        t = self._check_tilt(tilt)
        self._check_position(x, y)
        sol = self.problem.solve(x, y, vx, vy, speed, tilt=tuple(t), tilt_rate=tuple(tilt_rate))
        return self._tilt_coefficients(sol, (x, y), speed, t, velocity=(vx, vy),
                                       tilt_rate=tilt_rate)

    def _finite_coefficients(self, sol, x, y, vx, vy, speed, tilt=(0.0, 0.0)):
        derivs, _, _ = self.problem.perturbations(sol, x, y, vx, vy, speed, tilt=tilt,
                                                  n_pert=4)
        k = -np.array([[derivs[0, 0], derivs[1, 0]], [derivs[0, 1], derivs[1, 1]]])
        c = -np.array([[derivs[2, 0], derivs[3, 0]], [derivs[2, 1], derivs[3, 1]]])
        return k, c

    def _short_coefficients(self, x, y, vx, vy, speed):
        from uqrotor.kernels.short_bearing import short_bearing_coefficients

        g = self.geometry
        return short_bearing_coefficients(x, y, vx, vy, speed, g.radius, g.length,
                                          g.radial_clearance, self._short_viscosity())

    # -- equilibrium --------------------------------------------------------------------
    def _load_vector(self, load) -> np.ndarray:
        if np.ndim(load) == 0:
            w = check_positive("load", load, "N")
            return np.array([0.0, -w])
        vec = np.asarray(load, dtype=float)
        if vec.shape != (2,) or not np.all(np.isfinite(vec)) or not np.hypot(*vec) > 0:
            raise InvalidInputError(
                f"load must be a positive magnitude [N] or a finite non-zero (Wx, Wy) vector, "
                f"got {load!r}")
        return vec

    def _short_guess(self, w_vec, speed, viscosity_scale=1.0):
        """Short-bearing equilibrium for the load direction (rotation invariant model)."""
        g = self.geometry
        mu = self.viscosity * viscosity_scale
        wmag = float(np.hypot(*w_vec))
        eps, att, xd, yd, _, _ = ocvirk.equilibrium(wmag, speed, g.radius, g.length,
                                                    g.radial_clearance, mu)
        # rotate the downward-load solution onto the actual load direction
        u = w_vec / wmag
        rot = np.array([[-u[1], -u[0]], [u[0], -u[1]]])  # maps (0,-1) to u
        return rot @ np.array([xd, yd])

    def equilibrium(self, load, speed, *, initial_position=None,
                    max_iterations: int = 60, tilt=(0.0, 0.0),
                    moment_coefficients: bool = False) -> OperatingPoint:
        """Static equilibrium under ``load`` at ``speed``, with coefficients and stability.

        Parameters
        ----------
        load : float or (2,) array_like
            Magnitude [N] of a downward (-y) load, or the load vector applied to the journal.
        speed : float
            Spin speed [rad/s], > 0.
        initial_position : (2,) array_like, optional
            Start of the Newton search [m]; default: short-bearing estimate.
        max_iterations : int
            Newton iterations (per thermal iteration).
        tilt : (float, float)
            Prescribed journal tilt (dx/dz, dy/dz) [rad] (finite model): the mid-plane centre
            is found so that the film force balances the load; the film moment is reported.
        moment_coefficients : bool
            Also compute the 4x4 coefficients over (x, y, tilt_x, tilt_y) (always done when
            the tilt is non-zero).

        Newton on ``F(q) + W = 0`` with the exact Jacobian ``dF/dq`` from the linearised
        Reynolds equation, steps limited to stay inside ``eps < 0.995`` (at both bearing ends
        for a tilted journal) and backtracked when the imbalance grows. With a thermal model,
        Newton runs inside a fixed-point iteration on the viscosity field (under-relaxed)
        until the largest temperature change is below the model's tolerance; the
        coefficients are then those at the converged, frozen viscosity field. Raises
        :class:`~uqrotor.errors.EquilibriumError` (naming the Sommerfeld number and the
        validated range) when Newton does not converge, ConvergenceError when the thermal
        iteration does not.
        """
        w_vec = self._load_vector(load)
        omega = check_positive("speed", speed, "rad/s")
        tilt = self._check_tilt(tilt)
        wmag = float(np.hypot(*w_vec))
        g = self.geometry
        if self.thermal is not None and self.thermal_model.active:
            self.thermal.reset()
            self.problem.set_viscosity(self.thermal.supply_viscosity)
        mu_mean = self.viscosity
        s_num = sommerfeld_number(mu_mean, omega, g.length, g.diameter, g.radial_clearance,
                                  wmag)
        if self.model == "short":
            if np.any(tilt != 0.0) or moment_coefficients:
                raise InvalidInputError(
                    f"tilt and moment coefficients need model 'finite', got model 'short' "
                    f"with tilt {tuple(tilt)} rad")
            return self._short_equilibrium(w_vec, omega, s_num)
        c = g.radial_clearance
        if initial_position is None:
            ld = g.length_to_diameter
            q = self._short_guess(w_vec, omega, 1.0 / (1.0 + 2.0 * ld * ld))
        else:
            q = np.asarray(initial_position, dtype=float).copy()
            if q.shape != (2,) or not np.all(np.isfinite(q)):
                raise InvalidInputError(
                    f"initial_position must be a finite (x, y) pair [m], got {initial_position!r}")
        tilted = bool(np.any(tilt != 0.0))
        if self.model == "table":
            if tilted or moment_coefficients:
                self.table_film.fallback("tilt", "a tilted journal (or moment coefficients)")
            else:
                from uqrotor.physics.bearing.table_film import table_equilibrium

                op = table_equilibrium(self, w_vec, omega, s_num, q, max_iterations)
                if op is not None:
                    return op
                self.table_film.fallback(
                    "eccentricity", f"the equilibrium lies at or above the table's eps_max "
                    f"{self.table_film.table.eps_max:g} (S = {s_num:.4g})")
        if tilted:
            # keep the tilted journal clear of the bush at both ends
            edge = 0.5 * g.length * float(np.hypot(*tilt))
            room = 0.95 * c - edge
            if np.hypot(*q) > room:
                q *= max(room, 0.0) / np.hypot(*q)
        elif np.hypot(*q) / c > 0.95:
            q *= 0.95 * c / np.hypot(*q)
        prob = self.problem
        prob.reset_warm_start()
        tsol = None
        if self.thermal is not None and self.thermal_model.active:
            q, sol, it, rnorm, tsol = self._thermal_equilibrium(w_vec, omega, q, s_num,
                                                                max_iterations, tilt)
        else:
            q, sol, it, rnorm = self._newton(w_vec, omega, q, s_num, max_iterations, tilt)
        if (self._refinable and not tilted
                and float(np.hypot(*q)) / c > REFINE_ECCENTRICITY):
            # re-solve on the refined grid from here (before any coefficient work is wasted)
            return self._refined_bearing().equilibrium(
                load, speed, initial_position=q, max_iterations=max_iterations,
                moment_coefficients=moment_coefficients)
        if tilted or moment_coefficients:
            k4, c4 = self._tilt_coefficients(sol, q, omega, tilt)
            kmat, cmat = k4[:2, :2].copy(), c4[:2, :2].copy()
        else:
            k4 = c4 = None
            kmat, cmat = self._finite_coefficients(sol, q[0], q[1], 0.0, 0.0, omega)
        post = film_outputs(prob, sol.pressure, q, omega, tilt=tilt, fill=sol.film_fraction)
        op = self._operating_point(w_vec, omega, s_num, q, kmat, cmat, post, True, it,
                                   sol.iterations, rnorm, sol.pressure, sol.max_pressure,
                                   sol.min_film_thickness)
        op.grid = str(self.grid)
        op.tilt = tilt.copy()
        op.moment = np.asarray(sol.moment, dtype=float).copy()
        op.stiffness_tilt, op.damping_tilt = k4, c4
        if sol.film_fraction is not None:
            op.film_fraction = sol.film_fraction
            op.inlet_flow = prob.flows(sol, q[0], q[1], 0.0, 0.0, omega,
                                       tilt=(float(tilt[0]), float(tilt[1])))["supply_inflow"]
        if tsol is not None:
            op.thermal = tsol
            op.max_temperature = tsol.max_temperature
            op.outlet_temperature = tsol.outlet_temperature
            op.effective_viscosity = tsol.effective_viscosity
            op.thermal_iterations = tsol.iterations
            op.power_loss = tsol.power_loss
            op.inlet_flow = tsol.inlet_flow
        return op

    def _refined_bearing(self) -> JournalBearing:
        """The same bearing on the default grid refined 2x (cached)."""
        if self._refined is None:
            m, n = self.grid.shape
            self._refined = JournalBearing(self.geometry, model="finite",
                                           grid=Grid(2 * m, 2 * n - 1), **self._refine_args)
        return self._refined

    def _check_tilt(self, tilt) -> np.ndarray:
        t = np.asarray(tilt, dtype=float)
        if t.shape != (2,) or not np.all(np.isfinite(t)):
            raise InvalidInputError(
                f"tilt must be a finite (tilt_x, tilt_y) pair [rad], got {tilt!r}")
        g = self.geometry
        limit = g.radial_clearance / (0.5 * g.length)
        mag = float(np.hypot(*t))
        if not mag < limit:
            raise ContactError(
                f"tilt must be < c / (L/2) = {limit:.6g} rad in magnitude (the journal ends "
                f"would touch the bush even when centred), got |tilt| = {mag:.6g} rad")
        return t

    def _eps_max(self, q, tilt) -> float:
        """Largest eccentricity ratio along the bearing (mid-plane value when aligned)."""
        c = self.geometry.radial_clearance
        if tilt[0] == 0.0 and tilt[1] == 0.0:
            return float(np.hypot(*q)) / c
        half = 0.5 * self.geometry.length
        return max(float(np.hypot(q[0] + tilt[0] * half, q[1] + tilt[1] * half)),
                   float(np.hypot(q[0] - tilt[0] * half, q[1] - tilt[1] * half))) / c

    def _newton(self, w_vec, omega, q, s_num, max_iterations, tilt):
        """Newton on ``F(q) + W = 0`` at the current viscosity field; ``(q, sol, it, rnorm)``."""
        c = self.geometry.radial_clearance
        wmag = float(np.hypot(*w_vec))
        newton_tol = 10.0 * self.tolerance
        prob = self.problem
        tl = (float(tilt[0]), float(tilt[1]))

        def imbalance(qq):
            sol = prob.solve(qq[0], qq[1], 0.0, 0.0, omega, tilt=tl)
            return sol, sol.force + w_vec

        try:
            sol, r = imbalance(q)
            rnorm = float(np.hypot(*r)) / wmag
            it = 0
            while rnorm > newton_tol:
                if it >= max_iterations:
                    raise EquilibriumError(
                        f"equilibrium not found in {max_iterations} Newton iterations (force "
                        f"imbalance {rnorm:.3g} of the load, eps {np.hypot(*q) / c:.4f}) at "
                        f"S = {s_num:.4g}; validated for S in {VALIDATED_SOMMERFELD}")
                it += 1
                if prob.cavitation == "jfo":
                    # position derivatives only (4 solves, not 8)
                    d, _, _ = prob.difference_derivatives(sol, q[0], q[1], 0.0, 0.0, omega,
                                                          tilt=tl, variables=(0, 1))
                    kmat = -d[:, :2].T
                else:
                    kmat, _ = self._finite_coefficients(sol, q[0], q[1], 0.0, 0.0, omega,
                                                        tilt=tl)
                step = np.linalg.solve(kmat, r)  # J = dF/dq = -K, dq = -J^-1 r = K^-1 r
                alpha = 1.0
                for _ in range(30):
                    trial = q + alpha * step
                    if self._eps_max(trial, tl) < MAX_EQUILIBRIUM_ECCENTRICITY:
                        try:
                            sol_t, r_t = imbalance(trial)
                        except ContactError:
                            alpha *= 0.5
                            continue
                        rn_t = float(np.hypot(*r_t)) / wmag
                        if rn_t < rnorm or alpha < 1e-3:
                            break
                    alpha *= 0.5
                else:
                    raise EquilibriumError(
                        f"equilibrium search stalled at eps {np.hypot(*q) / c:.4f} (force "
                        f"imbalance {rnorm:.3g} of the load) at S = {s_num:.4g}; validated for "
                        f"S in {VALIDATED_SOMMERFELD}")
                q, sol, r, rnorm = trial, sol_t, r_t, rn_t
        except EquilibriumError:
            raise
        except ConvergenceError as exc:
            raise EquilibriumError(
                f"equilibrium at S = {s_num:.4g} failed: {exc}") from exc
        return q, sol, it, rnorm

    def _thermal_equilibrium(self, w_vec, omega, q, s_num, max_iterations, tilt):
        """Fixed point: Newton at the current viscosity field, temperature, relaxed update."""
        state = {"q": q, "newton": 0, "rnorm": math.nan}

        def solve():
            q_new, sol, it, rnorm = self._newton(w_vec, omega, state["q"], s_num,
                                                 max_iterations, tilt)
            state.update(q=q_new, newton=state["newton"] + it, rnorm=rnorm)
            return sol, q_new[0], q_new[1]

        sol, tsol = self.thermal.fixed_point(solve, omega, tilt,
                                             where=f" at speed {omega:g} rad/s")
        return state["q"], sol, state["newton"], state["rnorm"], tsol

    def _tilt_coefficients(self, sol, q, omega, tilt, velocity=(0.0, 0.0),
                           tilt_rate=(0.0, 0.0)):
        """4x4 stiffness and damping over (x, y, tilt_x, tilt_y), generalised forces
        (Fx, Fy, My, -Mx)."""
        d, _, _ = self.problem.perturbations(sol, q[0], q[1], velocity[0], velocity[1], omega,
                                             tilt=(float(tilt[0]), float(tilt[1])),
                                             tilt_rate=(float(tilt_rate[0]),
                                                        float(tilt_rate[1])), n_pert=8)
        # d[k, :] = d(Fx, Fy, Mx, My)/dq_k, q = x, y, vx, vy, tx, ty, vtx, vty
        gen = np.stack([d[:, 0], d[:, 1], d[:, 3], -d[:, 2]], axis=1)  # (8, 4): dQ_i/dq_k
        pos = [0, 1, 4, 5]
        vel = [2, 3, 6, 7]
        k4 = -gen[pos, :].T
        c4 = -gen[vel, :].T
        return k4, c4

    def _short_equilibrium(self, w_vec, omega, s_num) -> OperatingPoint:
        """Closed-form (Ocvirk) operating point: no grid solve, no numba (``ocvirk``).

        Equilibrium from the quartic (bisection, ``iterations``), the residual from the
        closed-form static force, analytic coefficients, friction power, side flow and peak
        pressure; the pressure field on the grid nodes is for figures.
        """
        g = self.geometry
        c = g.radial_clearance
        mu = self._short_viscosity()
        wmag = float(np.hypot(*w_vec))
        ss = 2.0 * g.radius * omega * self.viscosity * g.length ** 3 / (8.0 * c * c * wmag)
        if not (math.pi ** 2 + 16.0) * ss * ss > 1e-12:
            # near eps = 1 the quartic is (1 - eps^2)^4 - (pi^2 + 16) ss^2: a load term below
            # ~500x its evaluation's rounding (2e-15) leaves the root unresolved, i.e. past
            # what floats represent (S below ~6e-8 (D/L)^2; an ArithmeticError, as the grid
            # path's division by zero was)
            raise FloatingPointError(
                f"short-bearing equilibrium: the load equation is not resolved in floating "
                f"point at the Sommerfeld number S = {s_num:.3g} ((pi^2 + 16) S_s^2 = "
                f"{(math.pi ** 2 + 16.0) * ss * ss:.3g} <= 1e-12)")
        eps, _, xd, yd, it, bracket = ocvirk.equilibrium(wmag, omega, g.radius, g.length, c,
                                                         self.viscosity)
        u = w_vec / wmag
        rot = np.array([[-u[1], -u[0]], [u[0], -u[1]]])  # maps (0,-1) to u
        q = rot @ np.array([xd, yd])
        x, y = float(q[0]), float(q[1])
        f_r, f_t = ocvirk.static_force(eps, omega, g.radius, g.length, c, mu)
        e_r = q / float(np.hypot(x, y))
        f = f_r * e_r + f_t * np.array([-e_r[1], e_r[0]])
        rnorm = float(np.hypot(*(f + w_vec))) / wmag
        kmat, cmat = ocvirk.coefficients(eps, w_vec, omega, c)
        post = {"friction_torque": ocvirk.friction_torque(eps, omega, g.radius, g.length, c, mu),
                "side_flow": ocvirk.side_flow(eps, omega, g.radius, g.length, c)}
        post["friction_power"] = post["friction_torque"] * omega
        n = self.grid.n_axial
        z = -0.5 * g.length + np.arange(n) * (g.length / (n - 1))
        p = ocvirk.pressure_field(build_boundary(g, self.grid).theta, z, x, y, omega, g.length,
                                  c, mu)
        pmax = ocvirk.max_pressure(eps, omega, g.length, c, mu)
        return self._operating_point(w_vec, omega, s_num, q, kmat, cmat, post,
                                     bracket <= 1e-15 and rnorm < 1e-8, it, 0, rnorm, p, pmax,
                                     c * (1.0 - eps))

    def _operating_point(self, w_vec, omega, s_num, q, kmat, cmat, post, converged, it,
                         sweeps, rnorm, pressure, pmax, hmin) -> OperatingPoint:
        c = self.geometry.radial_clearance
        dim = dimensionless_coefficients(kmat, cmat, w_vec, omega, c)
        stab = lund_stability(dim, c)
        t = load_frame(w_vec)
        ql = t @ q  # components along and across the load
        attitude = math.atan2(ql[1], ql[0])
        return OperatingPoint(
            speed=omega, load=w_vec.copy(), position=np.asarray(q, dtype=float).copy(),
            eccentricity_ratio=float(np.hypot(*q)) / c, attitude_angle=attitude,
            sommerfeld_number=s_num, min_film_thickness=float(hmin), max_pressure=float(pmax),
            friction_power=post["friction_power"], side_flow=post["side_flow"],
            stiffness=kmat, damping=cmat, dimensionless=dim, stability=stab,
            converged=bool(converged), iterations=int(it), reynolds_iterations=int(sweeps),
            residual=float(rnorm), pressure=pressure)

    def sweep(self, load, speeds, *, progress=None) -> list[OperatingPoint]:
        """Equilibrium at each speed [rad/s] (continuation from the previous point)."""
        speeds = [check_finite("speeds", s, "rad/s") for s in np.atleast_1d(speeds)]
        out = []
        guess = None
        for s in speeds:
            op = self.equilibrium(load, s, initial_position=guess)
            out.append(op)
            guess = op.position
            if progress is not None:
                progress(op)
        return out


def threshold_crossing(points: list[OperatingPoint]) -> float:
    """Onset speed [rad/s] where the running speed first exceeds Lund's threshold speed.

    Linear interpolation of ``speed - threshold_speed`` between sweep points; NaN if the
    sweep never crosses (stable throughout, or unstable from the first point).
    """
    prev = None
    for op in points:
        d = op.speed - op.stability.threshold_speed
        if prev is not None and prev[1] < 0.0 <= d and math.isfinite(d):
            s0, d0 = prev
            return s0 + (op.speed - s0) * (-d0) / (d - d0)
        prev = (op.speed, d)
    return math.nan


# -- film post-processing (both models) ---------------------------------------------------
def short_pressure_field(problem: ReynoldsProblem, x, y, speed) -> np.ndarray:
    """Short-bearing (Ocvirk) pi-film pressure on the problem's grid [Pa]."""
    g = problem.geometry
    return ocvirk.pressure_field(problem.theta, problem.z, x, y, speed, g.length,
                                 g.radial_clearance, float(problem.viscosity.flat[0]))


def film_outputs(problem: ReynoldsProblem, pressure, q, speed, *,
                 cavitated_shear: str = "striated", tilt=(0.0, 0.0),
                 fill=None) -> dict[str, float]:
    """Friction power [W] and side leakage [m^3/s] from a pressure field.

    Shear on the journal ``tau = mu Omega R / h * fill + h / (2R) dp/dtheta``. With
    ``cavitated_shear='striated'`` (default, physical) the film in the cavitated zone fills the
    fraction ``h_r / h`` of the gap (Couette flow continuity from the rupture line); with
    ``'full'`` the gap is taken as full everywhere, the assumption behind Raimondi & Boyd's
    friction variable (their table is reproduced that way: tests/validation). Side flow:
    Poiseuille flux through both end rows, ``sum (h^3 / 12 mu) dp/dz R dtheta``. ``tilt``:
    journal slopes (dx/dz, dy/dz) [rad] of a misaligned journal. ``fill``: the film fraction
    of a mass-conserving (JFO) solution (n_theta, n_axial), used as the fill everywhere with
    ``cavitated_shear='striated'``.
    """
    from uqrotor.kernels.reynolds import axial_weights, striated_fill

    check_choice("cavitated_shear", cavitated_shear, ("striated", "full"))
    g = problem.geometry
    m, n = pressure.shape
    r = g.radius
    dth = 2.0 * math.pi / m
    dz = g.length / (n - 1)
    h = problem.film_thickness(q[0], q[1], tilt)
    mu = problem.viscosity
    p = pressure
    cav = (p <= g.cavitation_pressure + 1e-12 * max(float(np.max(np.abs(p))), 1.0))
    cav &= ~problem.boundary.fixed.astype(bool)
    if fill is not None and cavitated_shear == "striated":
        fill = np.asarray(fill, dtype=float)
    elif cavitated_shear == "striated" and problem.cavitation == "reynolds" and cav.any():
        fill = striated_fill(cav, np.ascontiguousarray(h))
    else:
        fill = np.ones_like(p)
    dpdth = (np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)) / (2.0 * dth)
    tau = mu * speed * r / h * fill + h / (2.0 * r) * dpdth
    w = axial_weights(n, dz)
    torque = float(np.sum(tau * w[None, :]) * r * r * dth)
    h_face0 = h[:, 0]
    h_face1 = h[:, -1]
    q0 = np.sum(h_face0**3 / (12.0 * mu[:, 0]) * (p[:, 1] - p[:, 0]) / dz) * r * dth
    q1 = np.sum(h_face1**3 / (12.0 * mu[:, -1]) * (p[:, -2] - p[:, -1]) / dz) * r * dth
    return {"friction_power": torque * speed, "side_flow": float(q0 + q1),
            "friction_torque": torque}
