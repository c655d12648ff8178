"""uqrotor: rotor dynamics on hydrodynamic journal bearings under uncertainty.

The public API is collected here; each name is imported from its home module.
"""

from uqrotor import errors

__version__ = "0.1.0"

__all__ = ["errors", "__version__"]
