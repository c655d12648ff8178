"""The extended rig: the nominal rig TOML plus a found cause, as ordinary rig keys.

A diagnosis that names a cause extends the model for real: :func:`write_extended_rig`
writes the rig file with the cause's parameters in the rig schema
(``docs/design/rotor_model.md``): a viscosity factor as the bearings' ``viscosity``, the
thermal cause as ``thermal = "effective"`` and ``viscosity_beta``, clearances, pedestal
blocks (``[[pedestals]]`` and the bearings' ``pedestal``), a ``[[seals]]`` element, bush
``offset`` s, a ``[[bows]]`` block, probe ``angle_deg`` s; so that ``uqrotor rotor
extended.toml --analysis ...`` and campaigns run on the extended machine. The file is
written with ``tomli-w`` (a well-kept TOML writer), with a comment header saying what was
added and from which data; ``[rig].assumed`` gets one line per added key group and the
rig ``name`` the suffix ``_extended``.

Probes: a measurement probe with a fitted ``angle_offset`` that the rig lacks is added to
``[[probes]]`` at the rig node nearest to its position (rig probes sit on nodes; the
distance is written into ``assumed``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import tomli_w

from uqrotor.diagnosis.causes import (
    QUANTITY_UNITS,
    RigFacts,
    apply_parameters,
    split_name,
)
from uqrotor.errors import InvalidInputError

__all__ = ["extended_rig_document", "write_extended_rig"]


def _plain(value):
    """numpy scalars and arrays -> TOML-writable Python values."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        raise InvalidInputError(f"extended rig values must be finite, got {value}")
    return value


def extended_rig_document(rig_document: Mapping, params: Mapping[str, float], *,
                          cause: str | None = None, file: str = "<dict>",
                          probes: Sequence[Mapping] | None = None,
                          facts: RigFacts | None = None, note: str = "") -> dict:
    """The nominal rig document with ``params`` written as rig keys (not modified in place).

    Parameters
    ----------
    rig_document : dict
        Nominal rig TOML document.
    params : dict
        Physical parameters of the found cause (:mod:`uqrotor.diagnosis.causes` names).
    cause : str, optional
        Cause name (for ``[rig].assumed``).
    probes : list of dict, optional
        The measurement's probes (:func:`uqrotor.diagnosis.causes.probe_spec`).
    note : str
        Extra provenance text for ``assumed`` (e.g. the run files).
    """
    f = facts if facts is not None else RigFacts.from_document(rig_document, file=file,
                                                               probes=probes)
    doc = apply_parameters(rig_document, params, facts=f)
    z = f.rig.system.rotor.node_positions
    added = []
    for t in doc.get("probes", []):
        pos = float(t.get("position", math.nan)) if "node" not in t else math.nan
        if math.isfinite(pos):
            j = int(np.argmin(np.abs(z - pos)))
            if abs(z[j] - pos) > 1e-9 * max(1.0, float(z[-1])):
                added.append(f"probe {t.get('name')!r} measured at z = {pos:.6g} m placed at "
                             f"the nearest node z = {z[j]:.6g} m")
                t["position"] = float(z[j])
    meta = doc.setdefault("rig", {})
    meta["name"] = f"{meta.get('name', 'rig')}_extended"
    assumed = list(meta.get("assumed", []))
    desc = ", ".join(f"{k} = {v:.6g} {QUANTITY_UNITS[split_name(k)[0]]}"
                     for k, v in params.items())
    assumed.append(f"extended by uqrotor diagnose: cause {cause or '(parameters)'}: {desc}"
                   + (f" ({note})" if note else ""))
    assumed.extend(added)
    meta["assumed"] = assumed
    return _plain(doc)


def write_extended_rig(path: str | Path, rig_document: Mapping, params: Mapping[str, float],
                       *, cause: str | None = None, file: str = "<dict>",
                       probes: Sequence[Mapping] | None = None,
                       facts: RigFacts | None = None, note: str = "") -> Path:
    """Write the extended rig TOML (see :func:`extended_rig_document`) and return its path.

    The document is parsed back with :func:`uqrotor.physics.rotor.rig.parse_rig` before it
    is written (a rig the project cannot run is an error here, not later).
    """
    from uqrotor.physics.rotor.rig import parse_rig

    doc = extended_rig_document(rig_document, params, cause=cause, file=file, probes=probes,
                                facts=facts, note=note)
    out = Path(path)
    parse_rig(doc, file=str(out))
    header = (f"# Extended rig written by uqrotor diagnose from {file}\n"
              f"# cause: {cause or '-'}; parameters: "
              + ", ".join(f"{k} = {v:.6g}" for k, v in params.items()) + "\n"
              "# Schema: docs/design/rotor_model.md (SI units).\n\n")
    tmp = out.with_suffix(out.suffix + ".tmp")
    tmp.write_text(header + tomli_w.dumps(doc), encoding="utf-8")
    tmp.replace(out)
    return out
