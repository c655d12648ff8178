"""Every name in uqrotor.__all__ resolves, and importing uqrotor stays light."""

from __future__ import annotations

import subprocess
import sys

import uqrotor


def test_every_public_name_resolves():
    for name in uqrotor.__all__:
        assert getattr(uqrotor, name) is not None, name


def test_import_does_not_pull_heavy_dependencies():
    code = ("import sys, uqrotor; heavy = [m for m in ('xarray', 'chaospy', 'matplotlib') "
            "if m in sys.modules]; print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == ""
