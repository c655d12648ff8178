"""Campaign models with film-table bearings (docs/design/film_table.md): the ``"rotor"``
model's ``bearing_model = "table"`` and ``linear_method = "tabulated"`` on a statically
indeterminate rig, against the direct finite film."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from uqrotor.campaign.models.rotor import ROTOR_DEFAULTS, RotorModel


def test_table_bearing_model_matches_the_finite_film(bundled_film_table):
    """Same sample with ``bearing_model`` "table" and "finite": linear threshold within
    0.5 %, critical speed and eccentricity within 0.2 %."""
    o = {"bearings.*.radial_clearance": 87e-6, "bearings.*.viscosity": 0.022}
    rng = np.random.default_rng(0)
    table = RotorModel({"bearing_model": "table"})
    assert table.film_table_digests == [bundled_film_table.digest] * 2
    a = table.evaluate(o, rng)
    b = RotorModel({"bearing_model": "finite"}).evaluate(o, rng)
    assert a["threshold_speed_rpm"] == pytest.approx(b["threshold_speed_rpm"], rel=5e-3)
    assert a["critical_speed_1"] == pytest.approx(b["critical_speed_1"], rel=2e-3)
    assert a["eccentricity_ratio"] == pytest.approx(b["eccentricity_ratio"], rel=2e-3)


def test_tabulated_serves_a_statically_indeterminate_rig(bundled_film_table):
    """Three bearings (a third one at 0.42 m): the Sommerfeld-number tables cannot represent
    the rig (the reactions depend on the films), ``linear_method = "tabulated"`` then runs the
    analysis with the film table of each bearing; threshold within 0.5 % of the full analysis
    with the direct finite film."""
    bearings = copy.deepcopy(ROTOR_DEFAULTS["bearings"])
    mid = {**copy.deepcopy(bearings[0]), "name": "bearing3", "position": 0.42}
    cfg = {"bearing_model": "finite", "bearings": [bearings[0], mid, bearings[1]],
           "speed": {**ROTOR_DEFAULTS["speed"], "n_points": 12}}
    rng = np.random.default_rng(0)
    full = RotorModel(cfg).evaluate({}, rng)
    tab = RotorModel({**cfg, "linear_method": "tabulated"}).evaluate({}, rng)
    assert np.isfinite(full["threshold_speed_rpm"])
    assert tab["threshold_speed_rpm"] == pytest.approx(full["threshold_speed_rpm"], rel=5e-3)
    assert tab["whirl_frequency"] == pytest.approx(full["whirl_frequency"], rel=5e-3)
