"""Every exception and warning uqrotor raises, in one place.

Bad *input* raises at the Python boundary with a message that names the argument, shows
the value received and says what is allowed, e.g.
``radial_clearance must be a finite number > 0 m, got -1e-05``.
A solve that does not converge raises :class:`ConvergenceError` (or, inside a campaign,
is recorded as a per-sample failure status); it never returns silent garbage.

=========================  ==========================================================
class                      raised when
=========================  ==========================================================
``UqrotorError``           base class of everything below
``InvalidInputError``      an argument is out of range, NaN, of the wrong kind
``ConfigError``            a TOML/JSON config file is malformed (names file and key)
``DataFileError``          a measured-data or results file is malformed
``MeasurementFileError``   a measurement CSV or its sidecar is malformed (both of the above:
                           names the file and the column or key)
``SchemaError``            a dataset does not follow :mod:`uqrotor.storage.schema`
``ConvergenceError``       an iterative solve (SOR, Newton, THD, ...) did not converge
``EquilibriumError``       no static equilibrium could be found
``ContactError``           the journal touches the bush (eccentricity >= 1)
``UqrotorWarning``         base class of uqrotor's warnings
=========================  ==========================================================
"""

from __future__ import annotations

__all__ = [
    "UqrotorError",
    "InvalidInputError",
    "ConfigError",
    "DataFileError",
    "MeasurementFileError",
    "SchemaError",
    "ConvergenceError",
    "EquilibriumError",
    "ContactError",
    "UqrotorWarning",
]


class UqrotorError(Exception):
    """Base class of all uqrotor exceptions."""


class InvalidInputError(UqrotorError, ValueError):
    """An argument is invalid: wrong value, NaN, out of range or unknown option."""


class ConfigError(InvalidInputError):
    """A configuration file is malformed; the message names the file and the key."""

    def __init__(self, message: str, *, file: str | None = None, key: str | None = None):
        prefix = ""
        if file is not None:
            prefix += f"{file}: "
        if key is not None:
            prefix += f"[{key}] "
        super().__init__(prefix + message)
        self.file = file
        self.key = key
        self.detail = message

    def with_file(self, file: str | None) -> ConfigError:
        """The same error (same class, key and message) naming ``file`` if it names none."""
        if self.file is not None or file is None:
            return self
        return type(self)(self.detail, file=file, key=self.key)


class DataFileError(InvalidInputError):
    """A data file (measurements, results) is malformed or does not follow the schema."""


class MeasurementFileError(ConfigError, DataFileError):
    """A measurement CSV or its sidecar is malformed (names the file and column/key)."""


class SchemaError(UqrotorError, ValueError):
    """A dataset does not conform to the uqrotor storage schema."""


class ConvergenceError(UqrotorError, RuntimeError):
    """An iterative solver did not converge.

    Attributes
    ----------
    iterations : int or None
        Iterations performed.
    residual : float or None
        Final (relative) residual.
    """

    def __init__(self, message: str, *, iterations: int | None = None,
                 residual: float | None = None):
        super().__init__(message)
        self.iterations = iterations
        self.residual = residual


class EquilibriumError(ConvergenceError):
    """No static equilibrium position could be found."""


class ContactError(UqrotorError, RuntimeError):
    """The journal reached the bush (eccentricity ratio >= 1): the film model is invalid."""


class UqrotorWarning(UserWarning):
    """Base class of uqrotor warnings (turned into errors in the test suite)."""
