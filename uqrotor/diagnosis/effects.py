"""Candidate model extensions ("effects"): small, named, physically motivated changes.

Each :class:`Effect` frees one or two adjustments of
:class:`~uqrotor.diagnosis.model.MeasurementModel` with prior bounds and units; the bounds
scale with the measurement (the radial clearance ``c``, the static load ``W``, the largest
measured 1X amplitude ``A``):

===================  ===================  ==================================  ==============
effect               parameters           physical cause                      kinds
===================  ===================  ==================================  ==============
``viscosity``        viscosity_factor     oil temperature / grade (paper 000:  both
                     [0.25, 4]            32 Hz measured vs 37 Hz computed)
``clearance``        clearance_change     worn / mis-measured bush            both
                     [-0.5 c, +c] m
``seal_force``       force_x [-W, W] N    lip-seal reaction on the journal,   static_locus
                                          horizontal (paper 000)
``static_force``     force_x, force_y     any extra static force (seal,       static_locus
                     [-W, W] N            misaligned coupling, preload)
``probe_offset``     offset_x, offset_y   probe DC offset / zero error        static_locus
                     [-c, c] m
``support``          support_stiffness    flexible pedestal in series with    unbalance_
                     [1e6, 1e11] N/m      the film (fitted in log10)          response
``unbalance``        unbalance_real,      residual unbalance: amount and      unbalance_
                     unbalance_imag       angle differ from the rig file      response
                     [-5, 5] x nominal
``runout``           runout_real,         residual shaft bow / mechanical     unbalance_
                     runout_imag          runout: a speed-independent         response
                     [-2 A, 2 A] m        synchronous vector
===================  ===================  ==================================  ==============
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from uqrotor.diagnosis.model import BASELINE, MeasurementModel
from uqrotor.validation import check_choice

__all__ = ["Parameter", "Effect", "EFFECTS", "effects_for", "get_effect"]


@dataclass(frozen=True)
class Parameter:
    """One fitted adjustment.

    Attributes
    ----------
    name : str
        Adjustment name (:data:`uqrotor.diagnosis.model.BASELINE`).
    unit : str
    lower, upper : float
        Prior bounds (in ``unit``).
    scale : float
        Typical size of a change (sets the optimiser's step), in ``unit`` (log10 units when
        ``log``).
    log : bool
        Fit ``log10(value)`` (for stiffnesses spanning decades).
    start : float
        Starting value of the fit (the baseline, or a point inside the bounds when the
        baseline is a limit such as a rigid support).
    """

    name: str
    unit: str
    lower: float
    upper: float
    scale: float
    log: bool = False
    start: float | None = None

    @property
    def baseline(self) -> float:
        """Value of the unmodified model."""
        return BASELINE[self.name]


@dataclass(frozen=True)
class Effect:
    """A named candidate extension of the model.

    Attributes
    ----------
    name : str
    description : str
        The physical cause it stands for.
    kinds : tuple of str
        Measurement kinds it applies to.
    """

    name: str
    description: str
    kinds: tuple[str, ...]

    def parameters(self, model: MeasurementModel, amplitude_scale: float = 0.0
                   ) -> list[Parameter]:
        """The fitted parameters with bounds for ``model``'s measurement.

        Parameters
        ----------
        model : MeasurementModel
        amplitude_scale : float
            Largest measured 1X amplitude [m] (bounds of ``runout``).
        """
        c = model.clearance
        w = float(math.hypot(*model.load)) if model.kind == "static_locus" else math.nan
        if self.name == "viscosity":
            return [Parameter("viscosity_factor", "1", 0.25, 4.0, 0.1)]
        if self.name == "clearance":
            return [Parameter("clearance_change", "m", -0.5 * c, c, 0.05 * c)]
        if self.name == "seal_force":
            return [Parameter("force_x", "N", -w, w, 0.05 * w)]
        if self.name == "static_force":
            return [Parameter("force_x", "N", -w, w, 0.05 * w),
                    Parameter("force_y", "N", -w, w, 0.05 * w)]
        if self.name == "probe_offset":
            return [Parameter("offset_x", "m", -c, c, 0.05 * c),
                    Parameter("offset_y", "m", -c, c, 0.05 * c)]
        if self.name == "support":
            return [Parameter("support_stiffness", "N/m", 1e6, 1e11, 0.25, log=True,
                              start=1e10)]
        if self.name == "unbalance":
            return [Parameter("unbalance_real", "1", -5.0, 5.0, 0.1),
                    Parameter("unbalance_imag", "1", -5.0, 5.0, 0.1)]
        if self.name == "runout":
            a = max(amplitude_scale, 1e-6)
            return [Parameter("runout_real", "m", -2 * a, 2 * a, 0.05 * a),
                    Parameter("runout_imag", "m", -2 * a, 2 * a, 0.05 * a)]
        raise AssertionError(self.name)  # pragma: no cover - EFFECTS lists every name


_BOTH = ("static_locus", "unbalance_response")
_STATIC = ("static_locus",)
_RESP = ("unbalance_response",)

#: every candidate effect, by name
EFFECTS: dict[str, Effect] = {e.name: e for e in (
    Effect("viscosity", "film viscosity differs (oil temperature or grade)", _BOTH),
    Effect("clearance", "radial clearance differs (wear, manufacturing)", _BOTH),
    Effect("seal_force", "horizontal static force on the journal (lip-seal reaction)",
           _STATIC),
    Effect("static_force", "extra static force on the journal (seal, coupling, preload)",
           _STATIC),
    Effect("probe_offset", "constant probe DC offset (zero error of the position probes)",
           _STATIC),
    Effect("support", "flexible bearing support (pedestal) in series with the film", _RESP),
    Effect("unbalance", "residual unbalance of another amount / angle than the rig file",
           _RESP),
    Effect("runout", "residual shaft bow or mechanical runout (constant 1X vector)", _RESP),
)}


def get_effect(name: str) -> Effect:
    """The effect called ``name`` (InvalidInputError listing the names otherwise)."""
    check_choice("effect", name, EFFECTS)
    return EFFECTS[name]


def effects_for(kind: str) -> list[Effect]:
    """All effects that apply to measurement ``kind``."""
    return [e for e in EFFECTS.values() if kind in e.kinds]
