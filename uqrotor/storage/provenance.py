"""Provenance attributes written into every dataset (docs/design/schema.md).

:func:`provenance_attrs` returns the uqrotor and dependency versions, the UTC creation time,
the git commit of the working tree (``"unknown"`` outside a repository), the config text as
given and the seed entropy, all as strings (netCDF attributes must be str or numbers).
"""

from __future__ import annotations

import datetime
import platform
import subprocess
from importlib import metadata
from pathlib import Path

__all__ = ["PROVENANCE_KEYS", "provenance_attrs", "git_commit"]

#: distribution name of each ``<name>_version`` attribute
_PACKAGES = {"numpy": "numpy", "scipy": "scipy", "numba": "numba", "xarray": "xarray",
             "chaospy": "chaospy", "salib": "SALib"}

PROVENANCE_KEYS = ("uqrotor_version", "created_utc", "python_version",
                   *(f"{k}_version" for k in _PACKAGES), "git_commit", "config_text",
                   "seed_entropy")


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def git_commit(directory: str | Path | None = None) -> str:
    """Commit hash of the repository holding ``directory`` (default: the uqrotor package).

    Returns ``"<hash>"``, ``"<hash>+dirty"`` when tracked files are modified, or
    ``"unknown"`` when git or the repository is unavailable.
    """
    where = Path(directory) if directory is not None else Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True,
                              text=True, timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=where, capture_output=True, text=True, timeout=5,
                               check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head + ("+dirty" if dirty else "") if head else "unknown"


def provenance_attrs(config_text: str = "", seed_entropy: int | None = None) -> dict[str, str]:
    """Provenance attributes of a dataset.

    Parameters
    ----------
    config_text : str
        The TOML/JSON config exactly as given by the user ("" if none).
    seed_entropy : int, optional
        Entropy of the root ``SeedSequence`` (stored as a decimal string, "none" if absent).

    Returns
    -------
    dict of str to str
        Keys :data:`PROVENANCE_KEYS`.

    Examples
    --------
    >>> sorted(provenance_attrs("", 5))[:2]
    ['chaospy_version', 'config_text']
    """
    import uqrotor

    attrs = {
        "uqrotor_version": getattr(uqrotor, "__version__", _version("uqrotor")),
        "created_utc": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "python_version": platform.python_version(),
    }
    attrs.update({f"{k}_version": _version(dist) for k, dist in _PACKAGES.items()})
    attrs["git_commit"] = git_commit()
    attrs["config_text"] = str(config_text)
    attrs["seed_entropy"] = "none" if seed_entropy is None else str(int(seed_entropy))
    return attrs
