"""The CLI starts in a blink: building the parser imports no heavy dependency (issue 12 sec. 5).

An import-graph test, not a timing test (timings are in ``benchmarks/bench_cli.py``): a fresh
interpreter builds the whole ``uqrotor`` parser and renders every ``--help``, then lists the
heavy packages it loaded. The option choices the CLI lists itself are checked against their
home modules.
"""

from __future__ import annotations

import subprocess
import sys

HEAVY = ("numpy", "numba", "scipy", "xarray", "pandas", "matplotlib", "chaospy", "SALib")


def test_building_the_parser_imports_nothing_heavy():
    code = (
        "import sys, io, contextlib\n"
        "from uqrotor.cli.main import build_parser\n"
        "p = build_parser()\n"
        "for argv in (['--help'], ['bearing', '--help'], ['rotor', '--help'],\n"
        "             ['campaign', '--help'], ['campaign', 'run', '--help'],\n"
        "             ['diagnose', '--help']):\n"
        "    with contextlib.redirect_stdout(io.StringIO()):\n"
        "        try:\n"
        "            p.parse_args(argv)\n"
        "        except SystemExit:\n"
        "            pass\n"
        f"print(','.join(m for m in {HEAVY!r} if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "", f"building the parser imported {out}"


def test_import_uqrotor_is_silent_and_light():
    code = (f"import sys, uqrotor; print(','.join(m for m in {HEAVY!r} if m in sys.modules))")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert res.stdout.strip() == "" and res.stderr == ""


def test_cli_choices_equal_their_home_modules():
    from uqrotor.cli import bearing as cli
    from uqrotor.physics.bearing.geometry import LAYOUTS
    from uqrotor.physics.bearing.journal_bearing import MODELS
    from uqrotor.physics.bearing.lubricant import CATALOGUE, KELVIN
    from uqrotor.physics.bearing.reynolds import CAVITATION_MODELS
    from uqrotor.physics.bearing.thermal import THERMAL_MODELS

    assert cli.LAYOUTS == tuple(LAYOUTS)
    assert cli.MODELS == tuple(MODELS)
    assert set(cli.CAVITATION_MODELS) == set(CAVITATION_MODELS)
    assert cli.THERMAL_MODELS == tuple(THERMAL_MODELS)
    assert cli.LUBRICANTS == tuple(CATALOGUE)
    assert cli.KELVIN == KELVIN


def test_help_gives_the_units_of_physical_options(capsys):
    import pytest

    from uqrotor.cli.main import main

    def help_of(*argv):
        with pytest.raises(SystemExit):
            main([*argv, "--help"])
        return " ".join(capsys.readouterr().out.split())

    text = help_of("bearing")
    for needle in ("journal diameter [m]", "bearing length [m]", "radial clearance [m]",
                   "dynamic viscosity [Pa s]", "[Pa gauge]", "[deg C]", "[1/K]",
                   "downward", "[rev/min]", "[rad]", "[deg]"):
        assert needle in text, needle
    text = help_of("rotor")
    for needle in ("rev/min", "simulated time, s", "rad/s^2", "sample interval, s"):
        assert needle in text, needle
    text = help_of("campaign", "run")
    assert "local:N" in text and "--trust-config-scheduler" in text and "unpickled" in text
