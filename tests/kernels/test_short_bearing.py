"""Short-bearing force kernel against quadrature, Ocvirk closed forms and Friswell Ex. 5.5.1."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from uqrotor.kernels.short_bearing import short_bearing_equilibrium, short_bearing_force

REFERENCE = Path("/work/shared/reference/friswell_2010_example_5_5_1.json")

RADIUS, LENGTH, CLEARANCE, VISCOSITY = 0.05, 0.03, 1e-4, 0.1


def _force_by_quadrature(x, y, vx, vy, omega, radius, length, clearance, viscosity):
    """Slow NumPy twin: integrate the positive part of the axially integrated pressure.

    int p dz = -mu L^3 s / h^3 with s = (omega/2) dh/dtheta + dh/dt; the sign changes of s
    are located numerically (brentq), independently of the kernel's closed-form alpha.
    """

    def h(t):
        return clearance - x * math.cos(t) - y * math.sin(t)

    def s(t):
        dh_dtheta = x * math.sin(t) - y * math.cos(t)
        dh_dt = -vx * math.cos(t) - vy * math.sin(t)
        return 0.5 * omega * dh_dtheta + dh_dt

    def pbar(t):
        return max(0.0, -viscosity * length**3 * s(t) / h(t) ** 3)

    grid = np.linspace(0.0, 2.0 * math.pi, 73)
    roots = [brentq(s, a, b, xtol=1e-15) for a, b in zip(grid[:-1], grid[1:])
             if s(a) * s(b) < 0.0]
    edges = np.unique(np.concatenate([[0.0], roots, [2.0 * math.pi]]))
    fx = fy = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        fx -= radius * quad(lambda t: pbar(t) * math.cos(t), a, b, epsabs=0.0, epsrel=1e-11,
                            limit=400)[0]
        fy -= radius * quad(lambda t: pbar(t) * math.sin(t), a, b, epsabs=0.0, epsrel=1e-11,
                            limit=400)[0]
    return fx, fy


def _random_states(n, seed):
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    eps = rng.uniform(0.0, 0.9, n)
    ang = rng.uniform(0.0, 2 * math.pi, n)
    vel = rng.normal(0.0, 1.0, (n, 2)) * CLEARANCE * 100.0  # squeeze of order c * omega
    return eps * np.cos(ang) * CLEARANCE, eps * np.sin(ang) * CLEARANCE, vel


@pytest.mark.parametrize("omega", [157.08, 0.0, -80.0])
def test_force_matches_quadrature(omega):
    # 1e-8 relative: quadrature at epsrel 1e-11 on smooth pieces split at the pressure-sign
    # changes; the closed form is exact, so only rounding in both remains.
    xs, ys, vel = _random_states(12, 2024 + int(abs(omega)))
    for x, y, (vx, vy) in zip(xs, ys, vel):
        got = np.array(short_bearing_force(x, y, vx, vy, omega, RADIUS, LENGTH, CLEARANCE,
                                           VISCOSITY))
        ref = np.array(_force_by_quadrature(x, y, vx, vy, omega, RADIUS, LENGTH, CLEARANCE,
                                            VISCOSITY))
        assert np.linalg.norm(got - ref) <= 1e-8 * np.linalg.norm(ref)


def test_force_centred_and_at_rest():
    # centred journal spinning: no wedge, no squeeze -> zero force (exact)
    assert short_bearing_force(0.0, 0.0, 0.0, 0.0, 100.0, RADIUS, LENGTH, CLEARANCE,
                               VISCOSITY) == (0.0, 0.0)
    # centred journal squeezing along +x: restoring, along -x, pure damping
    # closed form (pi-film, eps = 0): F = -mu R L^3 vx / c^3 * pi/2
    fx, fy = short_bearing_force(0.0, 0.0, 1e-3, 0.0, 0.0, RADIUS, LENGTH, CLEARANCE,
                                 VISCOSITY)
    expected = -VISCOSITY * RADIUS * LENGTH**3 * 1e-3 / CLEARANCE**3 * math.pi / 2
    assert fx == pytest.approx(expected, rel=1e-13)
    assert abs(fy) <= 1e-13 * abs(fx)


def test_contact_returns_nan():
    fx, fy = short_bearing_force(CLEARANCE, 0.0, 0.0, 0.0, 100.0, RADIUS, LENGTH, CLEARANCE,
                                 VISCOSITY)
    assert math.isnan(fx) and math.isnan(fy)


@pytest.mark.parametrize("eps", [0.05, 0.3, 0.6, 0.9])
def test_static_ocvirk_forces_and_attitude(eps):
    # closed_forms.md: F_r, F_t (pi-film) and tan(phi) = pi sqrt(1-eps^2)/(4 eps); exact
    # formulas, so the tolerance is rounding (1e-12)
    omega = 300.0
    u = omega * RADIUS
    for direction in (0.3, 2.5, -1.9):
        x, y = eps * CLEARANCE * math.cos(direction), eps * CLEARANCE * math.sin(direction)
        fx, fy = short_bearing_force(x, y, 0.0, 0.0, omega, RADIUS, LENGTH, CLEARANCE,
                                     VISCOSITY)
        er = np.array([math.cos(direction), math.sin(direction)])
        et = np.array([-math.sin(direction), math.cos(direction)])
        f_r = fx * er[0] + fy * er[1]
        f_t = fx * et[0] + fy * et[1]
        fr_ref = VISCOSITY * u * LENGTH**3 * eps**2 / (CLEARANCE**2 * (1 - eps**2) ** 2)
        ft_ref = math.pi * VISCOSITY * u * LENGTH**3 * eps / (
            4 * CLEARANCE**2 * (1 - eps**2) ** 1.5)
        assert f_r == pytest.approx(-fr_ref, rel=1e-12)  # towards the bush centre
        assert f_t == pytest.approx(ft_ref, rel=1e-12)  # in the rotation sense
        # attitude: load = -F; angle from the load line to the line of centres
        load = -np.array([fx, fy])
        phi = math.atan2(load[0] * er[1] - load[1] * er[0], load @ er)
        assert math.tan(phi) == pytest.approx(math.pi * math.sqrt(1 - eps**2) / (4 * eps),
                                              rel=1e-12)


@pytest.mark.parametrize("eps_target", [0.1, 0.4, 0.8, 0.95])
def test_equilibrium_quartic(eps_target):
    # invert the closed-form load of closed_forms.md; the equilibrium must return eps and the
    # force there must balance the load (bisection to 1e-15 in eps^2 -> 1e-10 relative)
    omega = 200.0
    u = omega * RADIUS
    load = (VISCOSITY * u * LENGTH**3 * eps_target / (4 * CLEARANCE**2 * (1 - eps_target**2)
            ** 2) * math.sqrt(math.pi**2 * (1 - eps_target**2) + 16 * eps_target**2))
    eps, phi, x, y, iterations, residual = short_bearing_equilibrium(
        load, omega, RADIUS, LENGTH, CLEARANCE, VISCOSITY)
    assert eps == pytest.approx(eps_target, rel=1e-10)
    assert residual <= 1e-15 and iterations < 200
    fx, fy = short_bearing_force(x, y, 0.0, 0.0, omega, RADIUS, LENGTH, CLEARANCE, VISCOSITY)
    assert fx == pytest.approx(0.0, abs=1e-9 * load)
    assert fy == pytest.approx(load, rel=1e-9)
    assert 0.0 < phi < math.pi / 2 and x > 0.0 > y  # downstream of the downward load


def _coefficients(x, y, omega, radius, length, clearance, viscosity):
    """K = -dF/dq, C = -dF/dq' by central differences (step 1e-7 c, 1e-7 c omega)."""
    k = np.zeros((2, 2))
    c = np.zeros((2, 2))
    dq = 1e-7 * clearance
    dv = dq * abs(omega)
    for j in range(2):
        e = np.zeros(2)
        e[j] = 1.0
        fp = np.array(short_bearing_force(x + dq * e[0], y + dq * e[1], 0, 0, omega, radius,
                                          length, clearance, viscosity))
        fm = np.array(short_bearing_force(x - dq * e[0], y - dq * e[1], 0, 0, omega, radius,
                                          length, clearance, viscosity))
        k[:, j] = -(fp - fm) / (2 * dq)
        fp = np.array(short_bearing_force(x, y, dv * e[0], dv * e[1], omega, radius, length,
                                          clearance, viscosity))
        fm = np.array(short_bearing_force(x, y, -dv * e[0], -dv * e[1], omega, radius, length,
                                          clearance, viscosity))
        c[:, j] = -(fp - fm) / (2 * dv)
    return k, c


def test_friswell_example_5_5_1():
    ref = json.loads(REFERENCE.read_text())
    inp, out = ref["inputs"], ref["outputs"]
    radius = inp["diameter_m"] / 2
    omega = inp["speed_rpm"] * 2 * math.pi / 60
    args = (omega, radius, inp["length_m"], inp["radial_clearance_m"], inp["viscosity_Pa_s"])
    eps, phi, x, y, _, _ = short_bearing_equilibrium(inp["load_N"], *args)
    # all printed digits: 4 significant figures -> 0.05 % on eps, 0.01 deg on phi
    assert eps == pytest.approx(out["eccentricity_ratio"], abs=5e-5)
    assert math.degrees(phi) == pytest.approx(out["attitude_angle_deg"], abs=5e-3)
    s_s = (inp["diameter_m"] * omega * inp["viscosity_Pa_s"] * inp["length_m"] ** 3
           / (8 * inp["radial_clearance_m"] ** 2 * inp["load_N"]))
    assert s_s == pytest.approx(out["modified_sommerfeld_Ss"], abs=5e-5)
    k, c = _coefficients(x, y, *args)
    # printed to 4 significant figures: 0.5 % is the stated tolerance (covers FD error ~1e-9)
    np.testing.assert_allclose(k / 1e6, out["stiffness_MN_per_m"], rtol=5e-3)
    np.testing.assert_allclose(c / 1e3, out["damping_kNs_per_m"], rtol=5e-3)
    # the printed digits are met much more tightly than 0.5 %: check half a unit of the
    # last printed digit too (a test of the frame and signs, not only of magnitudes)
    assert np.all(np.abs(k / 1e6 - np.array(out["stiffness_MN_per_m"])) <= 5e-3)
    assert np.all(np.abs(c / 1e3 - np.array(out["damping_kNs_per_m"])) <= 5e-2)
