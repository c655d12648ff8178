"""TransientResult: histories, status fields and the ``transient/1`` dataset."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from uqrotor.errors import InvalidInputError
from uqrotor.physics.loads import ForceSequence, RandomLoadSequence
from uqrotor.storage.provenance import provenance_attrs
from uqrotor.storage.schema import VARIABLES, variable_attrs


# --------------------------------------------------------------------------------------------
# result
# --------------------------------------------------------------------------------------------
@dataclass
class TransientResult:
    """Histories of a transient (scipy ``OdeResult``-style status fields).

    Attributes
    ----------
    time : ndarray (n_t,)
        s.
    displacement, velocity : ndarray (n_t, n_dof)
        m (rad), m/s (rad/s).
    speed, angle : ndarray (n_t,)
        Speed (rad/s) and shaft angle (rad).
    bearing_force : ndarray (n_t, n_b, 2)
        Film force on each journal, N.
    journal_position : ndarray (n_t, n_b, 2)
        Journal centre relative to the bush centre, m.
    eccentricity_ratio : ndarray (n_t, n_b)
    random_load_factor : ndarray (n_t, n_r)
        Factor applied to each rotating load (1 for deterministic ones).
    random_load_sequences : list of RandomLoadSequence, ForceSequence or None
        The drawn k-1 sequences and seeding-perturbation factors (None for deterministic
        rotating loads).
    status : int
        0 finished, 2 contact, 4 non-finite state.
    message : str
    n_steps : int
        Steps taken.
    events : dict
        Event name -> time (s), e.g. ``{"contact": 0.73}``.
    dt : float
        Step, s.
    method : str
        ``"numba"`` or ``"python"``.
    integrator : str
        ``"rk4"`` or ``"hht(alpha=...)"``.
    newton_iterations : dict
        HHT only: ``{"max": per-step maximum, "total": all steps}``.
    """

    time: np.ndarray
    displacement: np.ndarray
    velocity: np.ndarray
    speed: np.ndarray
    angle: np.ndarray
    bearing_force: np.ndarray
    journal_position: np.ndarray
    eccentricity_ratio: np.ndarray
    random_load_factor: np.ndarray
    random_load_sequences: list
    status: int
    message: str
    n_steps: int
    events: dict
    dt: float
    method: str
    integrator: str = "rk4"
    newton_iterations: dict = field(default_factory=dict)
    dof_names: tuple = ()
    nodes: tuple = ()
    bearing_names: tuple = ()
    seed_entropy: int | None = None

    @property
    def success(self) -> bool:
        """True if the end time was reached (status 0)."""
        return self.status == 0

    def node_displacement(self, node: str) -> np.ndarray:
        """``(n_t, 2)`` x/y displacement of a named node, m."""
        for name, dx, dy in self.nodes:
            if name == node:
                return self.displacement[:, [dx, dy]]
        raise InvalidInputError(f"node must be one of {[n for n, _, _ in self.nodes]}, "
                                f"got {node!r}")

    def to_dataset(self, config_text: str = ""):
        """``xr.Dataset`` of kind ``transient/1`` (docs/design/schema.md)."""
        import xarray as xr

        node_names = [n for n, _, _ in self.nodes]
        ndx = [[dx, dy] for _, dx, dy in self.nodes]
        coords = {"time": ("time", self.time, {"units": "s", "long_name": "time"}),
                  "direction": ("direction", ["x", "y"]),
                  "dof": ("dof", list(self.dof_names)),
                  "bearing": ("bearing", list(self.bearing_names))}
        data = {
            "speed": (("time",), self.speed, {"units": "rad/s", "long_name": "rotor speed"}),
            "shaft_angle": (("time",), self.angle, {"units": "rad", "long_name": "shaft angle"}),
            "dof_displacement": (("time", "dof"), self.displacement,
                                 {"units": "m or rad", "long_name": "generalised displacement"}),
            "dof_velocity": (("time", "dof"), self.velocity,
                             {"units": "m/s or rad/s", "long_name": "generalised velocity"}),
            "journal_position": (("time", "bearing", "direction"), self.journal_position,
                                 {"units": "m", "long_name": "journal centre rel. bush centre"}),
            "eccentricity_ratio": (("time", "bearing"), self.eccentricity_ratio,
                                   {"units": "1", "long_name": "journal eccentricity ratio"}),
            "bearing_force": (("time", "bearing", "direction"), self.bearing_force,
                              {"units": "N", "long_name": "film force on the journal"}),
        }
        if node_names:
            coords["node"] = ("node", node_names)
            data["displacement"] = (("time", "node", "direction"), self.displacement[:, ndx],
                                    {"units": "m", "long_name": "node displacement"})
            data["velocity"] = (("time", "node", "direction"), self.velocity[:, ndx],
                                {"units": "m/s", "long_name": "node velocity"})
        n_r = self.random_load_factor.shape[1]
        if n_r:
            coords["rotating_load"] = ("rotating_load", np.arange(n_r))
            data["rotating_load_factor"] = (("time", "rotating_load"), self.random_load_factor,
                                            {"units": "1", "long_name": "P_rand / P applied"})
        k1 = [(i, s) for i, s in enumerate(self.random_load_sequences)
              if isinstance(s, RandomLoadSequence)]
        pert = [(i, s) for i, s in enumerate(self.random_load_sequences)
                if isinstance(s, ForceSequence)]
        if pert:
            n_up = max(s.factor.size for _, s in pert)
            draws = np.full((len(pert), n_up), np.nan)
            for j, (_, s) in enumerate(pert):
                draws[j, :s.factor.size] = s.factor
            coords["perturbation_load"] = ("perturbation_load", [i for i, _ in pert])
            coords["perturbation_update"] = ("perturbation_update", np.arange(n_up))
            data["perturbation_draw"] = (
                ("perturbation_load", "perturbation_update"), draws,
                {"units": "1", "long_name": "seeding perturbation draw g_k ~ N(0, 1) (force "
                                           "= RMS x g_k)"})
            data["perturbation_update_interval"] = (
                ("perturbation_load",), [s.update_interval for _, s in pert],
                {"units": "s", "long_name": "seeding perturbation hold time"})
        if k1:
            # schema's random_load_factor(time): the first k-1 load
            data["random_load_factor"] = (("time",), self.random_load_factor[:, k1[0][0]],
                                          {"units": "1", "long_name": "k-1 factor P_rand/P"})
            n_up = max(s.factor.size for _, s in k1)
            sign = np.zeros((len(k1), n_up), dtype=np.int8)
            delta = np.full((len(k1), n_up), np.nan)
            for j, (_, s) in enumerate(k1):
                sign[j, :s.factor.size] = s.sign
                delta[j, :s.factor.size] = s.delta_percent
            coords["k1_load"] = ("k1_load", [i for i, _ in k1])
            coords["k1_update"] = ("k1_update", np.arange(n_up))
            data["k1_sign"] = (("k1_load", "k1_update"), sign,
                               {"units": "1", "long_name": "k-1 drawn sign"})
            data["k1_delta_percent"] = (("k1_load", "k1_update"), delta,
                                        {"units": "percent", "long_name": "k-1 drawn dP1"})
            data["k1_update_interval"] = (("k1_load",), [s.update_interval for _, s in k1],
                                          {"units": "s", "long_name": "k-1 update interval"})
        ds = xr.Dataset({k: xr.Variable(*v) for k, v in data.items()},
                        coords={k: xr.Variable(*v) for k, v in coords.items()})
        ds["speed_rpm"] = ("time", self.speed * 30.0 / math.pi,
                           {"units": "rpm", "long_name": "rotor speed"})
        for name in ds.variables:
            if name in VARIABLES["transient"]:
                ds[name].attrs.update(variable_attrs("transient", str(name)))
        ds.attrs.update(provenance_attrs(config_text, self.seed_entropy))
        ds.attrs.update({"uqrotor_schema": "transient/1", "status": int(self.status),
                         "message": self.message, "success": int(self.success),
                         "n_steps": int(self.n_steps), "time_step": float(self.dt),
                         "method": self.method, "integrator": self.integrator,
                         "newton_iterations_max": int(self.newton_iterations.get("max", 0)),
                         "newton_iterations_total": int(self.newton_iterations.get(
                             "total", 0)),
                         "event_contact_time": float(self.events.get("contact", np.nan)),
                         "event_nonfinite_time": float(self.events.get("nonfinite", np.nan))})
        return ds

    def to_netcdf(self, path, config_text: str = "") -> None:
        """Write :meth:`to_dataset` to a netCDF file."""
        self.to_dataset(config_text).to_netcdf(path)
