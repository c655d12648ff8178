"""Result objects of the rotor analyses (status / message / success, to ``xr.Dataset``).

Each result carries ``status`` (0 ok, 1 not converged, 4 other error: the campaign codes of
docs/design/schema.md), ``message`` and ``success``; ``to_dataset()`` returns an
``xarray.Dataset`` with the dimension names of the schema and ``units``/``long_name`` on
every variable.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from uqrotor.storage.provenance import provenance_attrs

__all__ = [
    "EquilibriumResult",
    "ModalResult",
    "CampbellResult",
    "StabilityResult",
    "UnbalanceResult",
]

RPM_PER_RAD_S = 60.0 / (2.0 * np.pi)


def _var(dims, data, units: str, long_name: str):
    return (dims, np.asarray(data), {"units": units, "long_name": long_name})


class _Outcome:
    """``success``: ``status == 0`` (mixed into every result; ``status`` and ``message`` are
    dataclass fields of each result, with its own default message)."""

    status: int

    @property
    def success(self) -> bool:
        """True when the analysis finished with status 0."""
        return self.status == 0


@dataclass
class EquilibriumResult(_Outcome):
    """Kinetostatic equilibrium of a rotor system.

    Attributes
    ----------
    speed : float
        rad/s.
    displacement : ndarray (n_dof,)
        Static DOF vector q (m, rad).
    journal_position : ndarray (n_bearings, 2)
        Journal centre relative to the bush centre, m.
    eccentricity_ratio : ndarray (n_bearings,)
    bearing_force : ndarray (n_bearings, 2)
        Film force on the journal, N.
    stiffness, damping : ndarray (n_bearings, 2, 2)
        Bearing coefficients at the equilibrium, N/m and N s/m.
    iterations : int
    residual : float
        Final ``||R|| / ||f_static||``.
    status, message, success
    journal_tilt : ndarray (n_bearings, 2) or None
        Film tilt (journal slope minus bush tilt, dx/dz and dy/dz), rad; zero for force-only
        bearings.
    bearing_moment : ndarray (n_bearings, 2) or None
        Film moment on the journal (Mx, My) about the mid-plane centre, N m; zero for
        force-only bearings.
    edge_eccentricity_ratio : ndarray (n_bearings,) or None
        Largest eccentricity ratio along each bearing (at an end of a tilted film).
    moment_coupled : list of bool or None
        Per bearing: film moment coupled (docs/design/rotor_model.md, "Journal tilt").
    stiffness_tilt, damping_tilt : ndarray (n_bearings, 4, 4) or None
        Film coefficients over (x, y, tilt_x, tilt_y) (generalised forces (Fx, Fy, My,
        -Mx)) when any bearing couples the moment (force-only bearings: the 2x2 block,
        zeros elsewhere); None otherwise.
    """

    speed: float
    displacement: np.ndarray
    journal_position: np.ndarray
    eccentricity_ratio: np.ndarray
    bearing_force: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    bearing_names: list[str]
    n_nodes: int
    iterations: int
    residual: float
    status: int = 0
    message: str = "converged"
    config_text: str = ""
    journal_tilt: np.ndarray | None = None
    bearing_moment: np.ndarray | None = None
    edge_eccentricity_ratio: np.ndarray | None = None
    moment_coupled: list | None = None
    stiffness_tilt: np.ndarray | None = None
    damping_tilt: np.ndarray | None = None

    def bearing_blocks(self) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Per-bearing (K, C) film blocks for the linear analyses: 4x4 over (x, y, tilt_x,
        tilt_y) for moment-coupled bearings, 2x2 otherwise
        (:meth:`uqrotor.physics.system.RotorSystem.scatter_bearing_matrices`)."""
        if self.stiffness_tilt is None or not self.moment_coupled:
            return list(self.stiffness), list(self.damping)
        ks = [self.stiffness_tilt[i] if m else self.stiffness[i]
              for i, m in enumerate(self.moment_coupled)]
        cs = [self.damping_tilt[i] if m else self.damping[i]
              for i, m in enumerate(self.moment_coupled)]
        return ks, cs


    @property
    def attitude_angle(self) -> np.ndarray:
        """Angle of the line of centres from the film-force direction reversed (load line),
        rad, positive in the rotation sense (docs/design/frames.md)."""
        f = self.bearing_force
        r = self.journal_position
        load_angle = np.arctan2(-f[:, 1], -f[:, 0])  # load on the journal W = -F
        return np.mod(np.arctan2(r[:, 1], r[:, 0]) - load_angle + np.pi, 2 * np.pi) - np.pi

    def node_displacement(self) -> np.ndarray:
        """Static displacement (x, y) per rotor node, (n_nodes, 2), m."""
        q = self.displacement[: 4 * self.n_nodes].reshape(self.n_nodes, 4)
        return q[:, :2]

    def to_dataset(self) -> xr.Dataset:
        """``static/1`` dataset: node deflection and per-bearing quantities."""
        dirs = ["x", "y"]
        ds = xr.Dataset(
            {
                "displacement": _var(("node", "direction"), self.node_displacement(), "m",
                                     "static rotor deflection"),
                "journal_position": _var(("bearing", "direction"), self.journal_position,
                                         "m", "journal centre relative to the bush centre"),
                "eccentricity_ratio": _var(("bearing",), self.eccentricity_ratio, "1",
                                           "eccentricity ratio"),
                "bearing_force": _var(("bearing", "direction"), self.bearing_force, "N",
                                      "film force on the journal"),
                "stiffness": _var(("bearing", "direction", "direction2"), self.stiffness,
                                  "N/m", "bearing stiffness K = -dF/dq"),
                "damping": _var(("bearing", "direction", "direction2"), self.damping,
                                "N s/m", "bearing damping C = -dF/dq'"),
            },
            coords={"node": np.arange(self.n_nodes), "bearing": list(self.bearing_names),
                    "direction": dirs, "direction2": dirs},
            attrs={**provenance_attrs(self.config_text), "uqrotor_schema": "static/1",
                   "speed": self.speed, "speed_rpm": self.speed * RPM_PER_RAD_S,
                   "iterations": self.iterations, "residual": self.residual,
                   "status": self.status, "message": self.message},
        )
        if self.moment_coupled and any(self.moment_coupled):
            ds["journal_tilt"] = _var(("bearing", "direction"), self.journal_tilt, "rad",
                                      "film tilt: journal slope minus bush tilt (d/dz)")
            ds["bearing_moment"] = _var(("bearing", "direction"), self.bearing_moment, "N m",
                                        "film moment on the journal about the mid-plane "
                                        "centre (about +x, +y)")
            ds["edge_eccentricity_ratio"] = _var(("bearing",), self.edge_eccentricity_ratio,
                                                 "1", "largest eccentricity ratio along the "
                                                 "bearing")
            ds["film_moment"] = _var(("bearing",), np.array(self.moment_coupled, dtype=int),
                                     "1", "film moment coupled (1) or force-only (0)")
        return ds


@dataclass
class ModalResult(_Outcome):
    """Damped modes of the linearised system at one speed (rad/s).

    ``eigenvalues`` (n_modes,) complex, rad/s, ascending damped natural frequency
    (underdamped modes only, Im > 0); ``mode_shapes`` (n_modes, n_dof) complex, normalised to
    a unit largest translational amplitude with that component real; ``whirl`` "forward" or
    "backward" (orbit sense of the translational DOFs vs the rotation sense);
    ``max_real_part`` the largest real part over all eigenvalues (incl. overdamped ones).
    """

    speed: float
    eigenvalues: np.ndarray
    mode_shapes: np.ndarray
    whirl: list[str]
    max_real_part: float
    n_nodes: int
    status: int = 0
    message: str = "ok"


    @property
    def natural_frequency(self) -> np.ndarray:
        """Damped natural frequencies, Hz."""
        return self.eigenvalues.imag / (2 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """zeta = -Re(lambda) / |lambda|."""
        return -self.eigenvalues.real / np.abs(self.eigenvalues)

    @property
    def log_decrement(self) -> np.ndarray:
        """delta = -2 pi Re(lambda) / Im(lambda)."""
        return -2 * np.pi * self.eigenvalues.real / self.eigenvalues.imag

    def node_shapes(self) -> np.ndarray:
        """Complex translational mode shapes (n_modes, n_nodes, 2)."""
        n = self.n_nodes
        return self.mode_shapes[:, : 4 * n].reshape(-1, n, 4)[:, :, :2]

    def to_dataset(self, node_positions: np.ndarray | None = None,
                   config_text: str = "") -> xr.Dataset:
        """``modal/1`` dataset with one speed, plus complex mode shapes (real/imag parts)
        over (speed, mode, node, direction); ``node_positions`` (m) adds coordinate ``z``."""
        shapes = self.node_shapes()[None]
        data = {**_modal_vars(self.eigenvalues[None, :], np.array(self.whirl)[None, :]),
                "max_real_part": _var(("speed",), [self.max_real_part], "rad/s",
                                      "largest eigenvalue real part (all modes)"),
                "mode_shape_real": _var(("speed", "mode", "node", "direction"), shapes.real,
                                        "1", "translational mode shape, real part"),
                "mode_shape_imag": _var(("speed", "mode", "node", "direction"), shapes.imag,
                                        "1", "translational mode shape, imaginary part")}
        coords = {"speed": ("speed", [self.speed], {"units": "rad/s", "long_name": "speed"}),
                  "speed_rpm": ("speed", [self.speed * RPM_PER_RAD_S],
                                {"units": "rpm", "long_name": "speed"}),
                  "mode": np.arange(self.eigenvalues.size), "node": np.arange(self.n_nodes),
                  "direction": ["x", "y"]}
        if node_positions is not None:
            coords["z"] = ("node", np.asarray(node_positions),
                           {"units": "m", "long_name": "axial node position"})
        return xr.Dataset(data, coords=coords,
                          attrs={**provenance_attrs(config_text), "uqrotor_schema": "modal/1",
                                 "status": self.status, "message": self.message})


def _modal_vars(eig: np.ndarray, whirl: np.ndarray) -> dict:
    lam = np.asarray(eig)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = -lam.real / np.abs(lam)
        logdec = -2 * np.pi * lam.real / lam.imag
    dims = ("speed", "mode")
    return {
        "natural_frequency": _var(dims, lam.imag / (2 * np.pi), "Hz",
                                  "damped natural frequency"),
        "damping_ratio": _var(dims, zeta, "1", "modal damping ratio"),
        "log_decrement": _var(dims, logdec, "1", "logarithmic decrement"),
        "eigenvalue_real": _var(dims, lam.real, "rad/s", "eigenvalue real part"),
        "eigenvalue_imag": _var(dims, lam.imag, "rad/s", "eigenvalue imaginary part"),
        "whirl": _var(dims, whirl.astype(str), "-", "whirl direction"),
    }


@dataclass
class CampbellResult(_Outcome):
    """Modes over a speed grid (Campbell diagram data).

    ``eigenvalues`` (n_speed, n_mode) complex rad/s (NaN where fewer modes were found),
    ``whirl`` (n_speed, n_mode) str, ``max_real_part`` (n_speed,) rad/s.
    """

    speeds: np.ndarray
    eigenvalues: np.ndarray
    whirl: np.ndarray
    max_real_part: np.ndarray
    status: int = 0
    message: str = "ok"
    config_text: str = ""


    @property
    def natural_frequency(self) -> np.ndarray:
        """Damped natural frequencies (n_speed, n_mode), Hz."""
        return self.eigenvalues.imag / (2 * np.pi)

    def to_dataset(self) -> xr.Dataset:
        """``modal/1`` dataset over (speed, mode)."""
        ds = xr.Dataset(
            {**_modal_vars(self.eigenvalues, self.whirl),
             "max_real_part": _var(("speed",), self.max_real_part, "rad/s",
                                   "largest eigenvalue real part (all modes)")},
            coords={"speed": ("speed", self.speeds, {"units": "rad/s", "long_name": "speed"}),
                    "speed_rpm": ("speed", self.speeds * RPM_PER_RAD_S,
                                  {"units": "rpm", "long_name": "speed"}),
                    "mode": np.arange(self.eigenvalues.shape[1])},
            attrs={**provenance_attrs(self.config_text), "uqrotor_schema": "modal/1",
                   "status": self.status, "message": self.message},
        )
        return ds


@dataclass
class StabilityResult(_Outcome):
    """Stability threshold and critical speeds.

    ``threshold_speed`` rad/s (NaN if stable over the whole range, ``status`` then 0 and
    ``message`` says so), ``whirl_frequency`` Hz of the mode that goes unstable,
    ``critical_speeds`` rad/s (damped natural frequency of a lightly damped mode = 1X) and
    their ``critical_damping_ratios``, ``campbell`` the data used.
    """

    threshold_speed: float
    whirl_frequency: float
    critical_speeds: np.ndarray
    campbell: CampbellResult
    unstable_mode: int = -1
    status: int = 0
    message: str = "ok"
    iterations: int = 0
    critical_damping_ratios: np.ndarray = field(default_factory=lambda: np.zeros(0))


    @property
    def threshold_speed_rpm(self) -> float:
        """Threshold speed, rpm."""
        return self.threshold_speed * RPM_PER_RAD_S

    @property
    def whirl_frequency_ratio(self) -> float:
        """Whirl frequency / running frequency at the threshold."""
        return self.whirl_frequency * 2 * np.pi / self.threshold_speed

    @property
    def critical_speeds_rpm(self) -> np.ndarray:
        """Critical speeds, rpm."""
        return np.asarray(self.critical_speeds) * RPM_PER_RAD_S

    def summary(self) -> dict:
        """JSON-ready summary (rpm, Hz)."""
        thr = self.threshold_speed_rpm
        return {
            "threshold_speed_rpm": None if not np.isfinite(thr) else float(thr),
            "whirl_frequency_hz": None if not np.isfinite(self.whirl_frequency)
            else float(self.whirl_frequency),
            "critical_speeds_rpm": [float(v) for v in self.critical_speeds_rpm],
            "critical_damping_ratios": [float(v) for v in self.critical_damping_ratios],
            "status": self.status,
            "message": self.message,
            "iterations": self.iterations,
        }

    def to_dataset(self) -> xr.Dataset:
        """The Campbell ``modal/1`` dataset with the threshold and critical speeds in attrs."""
        ds = self.campbell.to_dataset()
        ds.attrs.update({
            "threshold_speed": self.threshold_speed,
            "threshold_speed_rpm": self.threshold_speed_rpm,
            "whirl_frequency_hz": self.whirl_frequency,
            "critical_speeds_rpm": self.critical_speeds_rpm,
            "critical_damping_ratios": np.asarray(self.critical_damping_ratios, dtype=float),
            "stability_status": self.status,
            "stability_message": self.message,
        })
        return ds


@dataclass
class UnbalanceResult(_Outcome):
    """Steady unbalance response over speed.

    ``response`` (n_speed, n_nodes, 2) complex amplitudes, m: ``x(t) = Re(X exp(i Omega t))``
    with the shaft angle ``Omega t`` measured from the once-per-turn reference (+x);
    ``probe_response`` (n_speed, n_probes) complex, m, along each probe axis.
    Amplitudes are zero-to-peak, phases are lags behind the reference (docs/design/frames.md).
    """

    speeds: np.ndarray
    response: np.ndarray
    probe_response: np.ndarray
    probe_names: list[str]
    status: int = 0
    message: str = "ok"
    config_text: str = ""


    @property
    def amplitude(self) -> np.ndarray:
        """Zero-to-peak amplitude (n_speed, n_nodes, 2), m."""
        return np.abs(self.response)

    @property
    def phase_lag(self) -> np.ndarray:
        """Phase lag behind the once-per-turn reference, rad in [0, 2 pi)."""
        return np.mod(-np.angle(self.response), 2 * np.pi)

    def to_dataset(self) -> xr.Dataset:
        """``unbalance/1`` dataset over (speed, node, direction) and (speed, probe)."""
        n_nodes = self.response.shape[1]
        data = {
            "amplitude": _var(("speed", "node", "direction"), self.amplitude, "m",
                              "1X amplitude, zero-to-peak"),
            "phase_lag": _var(("speed", "node", "direction"), self.phase_lag, "rad",
                              "1X phase lag behind the once-per-turn reference"),
            "response_real": _var(("speed", "node", "direction"), self.response.real, "m",
                                  "complex 1X response, real part"),
            "response_imag": _var(("speed", "node", "direction"), self.response.imag, "m",
                                  "complex 1X response, imaginary part"),
        }
        coords = {"speed": ("speed", self.speeds, {"units": "rad/s", "long_name": "speed"}),
                  "speed_rpm": ("speed", self.speeds * RPM_PER_RAD_S,
                                {"units": "rpm", "long_name": "speed"}),
                  "node": np.arange(n_nodes), "direction": ["x", "y"]}
        if self.probe_names:
            coords["probe"] = list(self.probe_names)
            data["probe_amplitude"] = _var(("speed", "probe"), np.abs(self.probe_response),
                                           "m", "1X amplitude along the probe axis")
            data["probe_phase_lag"] = _var(("speed", "probe"),
                                           np.mod(-np.angle(self.probe_response), 2 * np.pi),
                                           "rad", "1X phase lag along the probe axis")
        return xr.Dataset(data, coords=coords,
                          attrs={**provenance_attrs(self.config_text),
                                 "uqrotor_schema": "unbalance/1", "status": self.status,
                                 "message": self.message})


