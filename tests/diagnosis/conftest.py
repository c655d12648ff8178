"""The diagnosis tests' stand-in forward model, loaded once as ``standin_evidence``.

Its classes go to the loky workers (joblib, reused across tests and started before any
``sys.path`` change a test might make) *by value* (``cloudpickle.register_pickle_by_value``),
so a worker never has to import a module that is not on its path.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import cloudpickle

if "standin_evidence" not in sys.modules:
    _spec = importlib.util.spec_from_file_location(
        "standin_evidence", Path(__file__).with_name("standin_evidence.py"))
    _mod = importlib.util.module_from_spec(_spec)
    sys.modules["standin_evidence"] = _mod
    _spec.loader.exec_module(_mod)
cloudpickle.register_pickle_by_value(sys.modules["standin_evidence"])
