"""What a campaign sample runs: the model registry and the models.

=====================  ====================================================================
module                 job
=====================  ====================================================================
``registry``           :func:`register_model`, :data:`MODELS`, plugin loading
``closed_form``        ``"ishigami"``, ``"sobol_g"``, ``"short_bearing"`` (registered here)
``rotor``              ``"rotor"``: rig -> linear threshold, whirl frequency, critical
                       speeds, eccentricity (+ run-up onset); :class:`BearingTables`
``onset``              ``"onset"``: k-1 / deterministic run-ups -> onset statistics
``bearing``            ``"bearing"``: one journal bearing (finite/short, THD) -> film QoIs
=====================  ====================================================================

The rig-based models are imported on first use (:data:`PLUGIN_MODULES`), so a closed-form
campaign does not pay for the rotor stack. The rig runs they share with the CLI and the studies
(``simulate_rig``, ``onset_summary``, ...) are in :mod:`uqrotor.solvers.rig_runs`.
"""

from uqrotor.campaign.models.closed_form import ShortBearingModel
from uqrotor.campaign.models.registry import (
    MODELS,
    PLUGIN_MODULES,
    ModelEntry,
    _load_plugins,
    register_model,
)

__all__ = ["MODELS", "PLUGIN_MODULES", "ModelEntry", "register_model", "ShortBearingModel",
           "_load_plugins"]
