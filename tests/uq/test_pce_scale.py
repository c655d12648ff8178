"""Issue 12 sec. 4: a sparse PCE fit does not depend on the QoI's units.

Before the fix ``lars_path`` stopped on absolute thresholds: the Sommerfeld number times 1e-6
got 2 terms and S_W = 0, Ishigami times 1e-9 a constant. The QoI is now standardised before
the LARS/OMP path and the coefficients scaled back, so a fit of ``c y`` is ``c`` times the fit
of ``y`` (same terms, same degree, same relative LOO error, same Sobol indices) for any ``c``.
"""

from __future__ import annotations

import warnings

import chaospy
import numpy as np
import pytest

from uqrotor.uq.benchmark_functions import ishigami, uniform_ratio_indices
from uqrotor.uq.polynomial_chaos import fit_pce

SCALES = (1e-9, 1e-6, 1.0)


def _fits(z, y, germ, method, scales=SCALES, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # OMP's "linear dependence" notes
        return {c: fit_pce(z, c * y, germ, method=method, **{"max_order": 6, **kw})
                for c in scales}


@pytest.mark.parametrize("method", ["lars", "omp"])
def test_sommerfeld_number_fit_is_invariant_to_its_scale(method):
    # S = k mu / W, mu ~ U(0.02, 0.04) Pa s, W ~ U(1500, 2500) N: exact indices
    k = 3000 / 60 * 0.03 * 0.1 * (0.05 / 1e-4) ** 2
    germ = chaospy.J(chaospy.Uniform(0.02, 0.04), chaospy.Uniform(1500.0, 2500.0))
    rng = np.random.default_rng(3)
    z = np.stack([rng.uniform(0.02, 0.04, 80), rng.uniform(1500.0, 2500.0, 80)])
    y = k * z[0] / z[1]
    exact = uniform_ratio_indices(k, 0.02, 0.04, 1500.0, 2500.0)
    fits = _fits(z, y, germ, method)
    ref = fits[1.0]
    for c, f in fits.items():
        np.testing.assert_array_equal(f.multi_indices, ref.multi_indices, err_msg=f"scale {c}")
        np.testing.assert_allclose(f.coefficients, c * ref.coefficients, rtol=1e-9,
                                   atol=1e-12 * c * abs(ref.mean))
        assert f.loo_error == pytest.approx(ref.loo_error, rel=1e-6)
        # 80 runs, degree <= 6 of a smooth ratio: indices within 1e-3 of the exact ones
        np.testing.assert_allclose(f.sobol_first(), exact["first"], atol=1e-3)
        np.testing.assert_allclose(f.sobol_total(), exact["total"], atol=1e-3)
        assert f.mean == pytest.approx(c * exact["mean"], rel=1e-5)


def test_ishigami_fit_is_invariant_to_its_scale():
    germ = chaospy.J(*[chaospy.Uniform(-np.pi, np.pi) for _ in range(3)])
    z = np.random.default_rng(1).uniform(-np.pi, np.pi, (3, 100))
    fits = _fits(z, ishigami(*z), germ, "lars", scales=(1e-9, 1.0), order=6)
    ref = fits[1.0]
    assert ref.coefficients.size > 10  # a real expansion, not the collapsed constant
    for c, f in fits.items():
        np.testing.assert_array_equal(f.multi_indices, ref.multi_indices, err_msg=f"scale {c}")
        np.testing.assert_allclose(f.sobol_total(), ref.sobol_total(), atol=1e-9)
        assert f.order == ref.order
