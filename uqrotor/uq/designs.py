"""Experimental designs: where in the parameter space the model is evaluated.

=================  ==========================================================================
method             points
=================  ==========================================================================
``mc``             plain Monte Carlo, ``n_samples`` iid uniform points in unit space
``lhs``            Latin hypercube (``scipy.stats.qmc.LatinHypercube``, seeded)
``sobol``          scrambled Sobol' sequence (``scipy.stats.qmc.Sobol``); powers of 2 advised
``halton``         scrambled Halton sequence (``scipy.stats.qmc.Halton``)
``saltelli``       Saltelli/Sobol' matrices for SALib's estimators: ``n_samples * (d + 2)``
                   (times ``replicates`` independent scramblings)
``morris``         Morris trajectories (SALib): ``n_samples * (d + 1)`` points
``quadrature``     tensor Gauss quadrature of ``order`` on the germ (chaospy), with weights
``sparse_grid``    Smolyak sparse grid of ``order`` on the germ (chaospy), with weights
=================  ==========================================================================

All random designs are drawn in the unit hypercube and mapped to physical values through the
joint distribution (:meth:`ParameterSpace.from_unit`, which applies the copula). The stream is
``numpy.random.default_rng(SeedSequence(entropy, spawn_key=DESIGN_SPAWN_KEY))``: a key of
length 2, so it never coincides with a sample's stream ``spawn_key=(i,)``. Designs are
therefore deterministic given the seed entropy.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import chaospy
import numpy as np
from scipy.stats import qmc

from uqrotor.errors import InvalidInputError
from uqrotor.uq.parameters import ParameterSpace
from uqrotor.validation import check_choice, check_int

__all__ = ["DESIGN_METHODS", "DESIGN_SPAWN_KEY", "Design", "create_design", "design_rng",
           "salib_problem"]

DESIGN_METHODS = ("mc", "lhs", "sobol", "halton", "saltelli", "morris", "quadrature",
                  "sparse_grid")
#: spawn key of the design's random stream (distinct from every sample's ``(i,)``).
DESIGN_SPAWN_KEY = (2**32 - 1, 0)


@dataclass(frozen=True)
class Design:
    """Points of an experimental design.

    Attributes
    ----------
    method : str
        One of :data:`DESIGN_METHODS`.
    physical : numpy.ndarray
        ``(d, n)`` physical values of the uncertain parameters (declaration order).
    unit : numpy.ndarray or None
        ``(d, n)`` unit-hypercube points (None for quadrature designs).
    weights : numpy.ndarray or None
        ``(n,)`` quadrature weights (quadrature designs only).
    order : int or None
        Quadrature order (quadrature designs only).
    base_samples : int
        The ``n_samples`` asked for (for saltelli/morris the base size N).
    replicates : int
        Independent scramblings of a ``saltelli`` design, one after the other (``R N (d + 2)``
        runs): the spread of the R estimates gives intervals that reflect the quasi-MC error
        (:func:`uqrotor.uq.sensitivity.sobol_indices`).
    """

    method: str
    physical: np.ndarray
    unit: np.ndarray | None
    weights: np.ndarray | None
    order: int | None
    base_samples: int
    replicates: int = 1

    @property
    def size(self) -> int:
        """Number of model runs the design needs."""
        return int(self.physical.shape[1])


def design_rng(entropy: int) -> np.random.Generator:
    """Generator of the design stream for a campaign seed ``entropy`` (int >= 0)."""
    return np.random.default_rng(np.random.SeedSequence(entropy, spawn_key=DESIGN_SPAWN_KEY))


def salib_problem(space: ParameterSpace) -> dict:
    """SALib problem over the unit hypercube of the uncertain parameters."""
    return {"num_vars": space.dimension, "names": list(space.uncertain),
            "bounds": [[0.0, 1.0]] * space.dimension}


def create_design(space: ParameterSpace, method: str, n_samples: int = 0, *, seed: int,
                  order: int | None = None, rule: str = "gaussian",
                  morris_levels: int = 4, replicates: int = 1) -> Design:
    """Create the design points of a campaign.

    Parameters
    ----------
    space : ParameterSpace
        The inputs.
    method : str
        One of :data:`DESIGN_METHODS`.
    n_samples : int
        Number of points (``mc``, ``lhs``, ``sobol``, ``halton``) or base size N
        (``saltelli``: N (d + 2) runs, ``morris``: N trajectories). Unused for quadrature.
    seed : int
        Campaign seed entropy (int >= 0).
    order : int, optional
        Quadrature order per dimension (``quadrature``) or Smolyak level (``sparse_grid``).
    rule : str
        chaospy quadrature rule (``"gaussian"``, ``"clenshaw_curtis"``, ``"genz_keister"``...).
    morris_levels : int
        Number of grid levels of the Morris design.
    replicates : int
        ``saltelli`` only: independent scramblings (seeds drawn from the design stream),
        concatenated; 1 for every other method.

    Returns
    -------
    Design

    Examples
    --------
    >>> from uqrotor.uq.parameters import parse_parameter_space
    >>> sp = parse_parameter_space({"k": {"distribution": "uniform", "low": 1, "high": 2}})
    >>> create_design(sp, "lhs", 8, seed=1).size
    8
    """
    check_choice("design.method", method, DESIGN_METHODS)
    check_int("seed", seed, minimum=0)
    d = space.dimension
    rng = design_rng(seed)
    if method in ("quadrature", "sparse_grid"):
        if order is None:
            raise InvalidInputError(f"design.order must be an integer >= 0 for method "
                                    f"{method!r}, got None")
        check_int("design.order", order, minimum=0)
        nodes, weights = chaospy.generate_quadrature(order, space.germ(), rule=rule,
                                                     sparse=(method == "sparse_grid"))
        nodes = np.asarray(nodes, dtype=float).reshape(d, -1)
        return Design(method=method, physical=space.from_germ(nodes), unit=None,
                      weights=np.asarray(weights, dtype=float), order=order,
                      base_samples=nodes.shape[1])
    check_int("design.samples", n_samples, minimum=2 if method != "morris" else 1)
    check_int("design.replicates", replicates, minimum=1)
    if replicates > 1 and method != "saltelli":
        raise InvalidInputError(f"design.replicates must be 1 for method {method!r} (independent "
                                f"scramblings are for 'saltelli' designs), got {replicates}")
    if method == "mc":
        unit = rng.random((n_samples, d))
    elif method == "lhs":
        unit = qmc.LatinHypercube(d, seed=rng).random(n_samples)
    elif method == "sobol":
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*balance properties.*")
            unit = qmc.Sobol(d, scramble=True, seed=rng).random(n_samples)
    elif method == "halton":
        unit = qmc.Halton(d, scramble=True, seed=rng).random(n_samples)
    elif method == "saltelli":
        from SALib.sample import sobol as salib_sobol

        blocks = []
        for _ in range(replicates):
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message=".*balance properties.*")
                blocks.append(salib_sobol.sample(salib_problem(space), n_samples,
                                                 calc_second_order=False, scramble=True,
                                                 seed=int(rng.integers(2**31))))
        unit = np.concatenate(blocks, axis=0)
    else:  # morris
        from SALib.sample import morris as salib_morris

        unit = salib_morris.sample(salib_problem(space), n_samples, num_levels=morris_levels,
                                   seed=int(rng.integers(2**31)))
        # Morris grid points lie on {0, 1/(p-1), ..., 1}: keep them inside the support.
        unit = 1e-3 + (1 - 2e-3) * unit
    unit = np.asarray(unit, dtype=float).T
    return Design(method=method, physical=space.from_unit(unit), unit=unit, weights=None,
                  order=None, base_samples=n_samples, replicates=replicates)
