"""The campaign report says in words which input matters for which QoI, and prints the
config's description (the physical reasons)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from uqrotor.plotting.uq import _campaign_description, _what_matters


def _dataset():
    config = '''
[campaign]
name = "t"
description = """
First paragraph: why.

- second: a list item.
"""
'''
    st = np.array([[0.9, 0.001], [0.01, 0.0], [0.0, 0.99]])  # parameter x qoi
    return xr.Dataset(
        {"sensitivity_total": (("parameter", "qoi"), st),
         "sensitivity_first": (("parameter", "qoi"), st)},
        coords={"parameter": ["clearance", "misalignment", "unbalance"],
                "qoi": ["threshold_speed", "response_amplitude"]},
        attrs={"config_text": config})


def test_description_paragraphs_and_input_sentences():
    ds = _dataset()
    assert _campaign_description(ds) == ["First paragraph: why.", "- second: a list item."]
    blocks = _what_matters(ds)
    text = [c for kind, c in blocks if kind == "p"]
    assert blocks[0] == ("h2", "Which inputs matter")
    assert "`clearance` matters for threshold_speed (0.9); does not matter for " \
           "response_amplitude" in text[1]
    assert "`misalignment` changes threshold_speed (0.01) a little; does not matter for " \
           "response_amplitude" in text[2]
    assert text[3].startswith("`unbalance` matters for response_amplitude (0.99); does not "
                              "matter for threshold_speed")
    head, rows = blocks[2][1]
    assert head == ["parameter", "threshold_speed", "response_amplitude"] and len(rows) == 3


def test_no_sensitivity_no_section():
    ds = _dataset().drop_vars(["sensitivity_total", "sensitivity_first"])
    assert _what_matters(ds) == []
