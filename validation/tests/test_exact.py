"""The exact solutions of sphval.exact satisfy their equations, boundary and initial
conditions (checked numerically, not against numbers typed in)."""

import math

import numpy as np
import pytest

from sphval import exact

# Morris, Fox & Zhu (1997)'s channel: L = 1 mm, nu = 1e-6 m^2/s, F = 2e-4 m/s^2
L, NU, F, V0 = 1e-3, 1e-6, 2e-4, 2.5e-5


def test_poiseuille_solves_the_start_up():
    y = np.linspace(0.0, L, 201)
    t, dt, dy = 0.05, 1e-5, y[1] - y[0]
    u = exact.poiseuille(y, t, L, NU, F)
    assert np.all(np.abs(u[[0, -1]]) < 1e-12 * exact.poiseuille_peak(L, NU, F))  # no slip
    # du/dt = nu d2u/dy2 + F at the interior points (central differences, O(dy^2, dt^2))
    du_dt = (exact.poiseuille(y, t + dt, L, NU, F) - exact.poiseuille(y, t - dt, L, NU, F)) / (2 * dt)
    d2u = (u[2:] - 2 * u[1:-1] + u[:-2]) / dy ** 2
    assert np.max(np.abs(du_dt[1:-1] - (NU * d2u + F))) < 1e-4 * F
    # from rest, to the parabola F y (L - y) / (2 nu), whose peak is F L^2 / (8 nu)
    assert np.max(np.abs(exact.poiseuille(y, 1e-4, L, NU, F))) < 1e-3 * exact.poiseuille_peak(L, NU, F)
    steady = exact.poiseuille(y, 100.0, L, NU, F)
    assert np.max(steady) == pytest.approx(exact.poiseuille_peak(L, NU, F), rel=1e-12)
    assert exact.poiseuille_peak(L, NU, F) == pytest.approx(2.5e-5)


def test_couette_solves_the_start_up():
    y = np.linspace(0.0, L, 201)
    t, dt, dy = 0.05, 1e-5, y[1] - y[0]
    u = exact.couette(y, t, L, NU, V0)
    assert abs(u[0]) < 1e-12 * V0 and u[-1] == pytest.approx(V0, abs=1e-12 * V0)
    du_dt = (exact.couette(y, t + dt, L, NU, V0) - exact.couette(y, t - dt, L, NU, V0)) / (2 * dt)
    d2u = (u[2:] - 2 * u[1:-1] + u[:-2]) / dy ** 2
    # central differences: O(dy^2) of the higher modes still alive at nu t / L^2 = 0.05
    assert np.max(np.abs(du_dt[1:-1] - NU * d2u)) < 1e-3 * np.max(np.abs(du_dt))
    assert np.allclose(exact.couette(y, 100.0, L, NU, V0), V0 * y / L, rtol=0, atol=1e-14 * V0)
    # at t = 0 the fluid is at rest below the moving wall (the series converges as 1/n there)
    assert np.max(np.abs(exact.couette(y[:-20], 0.0, L, NU, V0))) < 0.02 * V0


def test_taylor_green_solves_navier_stokes():
    Re = 100.0
    n = 64
    x, y = np.meshgrid(np.arange(n) / n, np.arange(n) / n, indexing="ij")
    t, dt, h = 0.3, 1e-5, 1.0 / n
    u, v, p = exact.taylor_green(x, y, t, Re)

    def ddx(f):
        return (np.roll(f, -1, 0) - np.roll(f, 1, 0)) / (2 * h)

    def ddy(f):
        return (np.roll(f, -1, 1) - np.roll(f, 1, 1)) / (2 * h)

    def lap(f):
        return (np.roll(f, -1, 0) + np.roll(f, 1, 0) + np.roll(f, -1, 1) + np.roll(f, 1, 1) - 4 * f) / h ** 2

    assert np.max(np.abs(ddx(u) + ddy(v))) < 1e-12  # divergence-free
    u1, v1, _ = exact.taylor_green(x, y, t + dt, Re)
    u0, v0, _ = exact.taylor_green(x, y, t - dt, Re)
    nu = 1.0 / Re  # U = 1, L = 1, rho = 1
    res_u = (u1 - u0) / (2 * dt) + u * ddx(u) + v * ddy(u) + ddx(p) - nu * lap(u)
    res_v = (v1 - v0) / (2 * dt) + u * ddx(v) + v * ddy(v) + ddy(p) - nu * lap(v)
    scale = np.max(np.abs(u)) * 2 * math.pi  # |du/dt| and the other terms are of this order
    assert max(np.max(np.abs(res_u)), np.max(np.abs(res_v))) < 5e-3 * scale  # O(h^2) of 2 pi / h
    # the peak speed decays as exp(b t), b = -8 pi^2 / Re
    peak = np.max(np.hypot(u, v))
    assert peak == pytest.approx(math.exp(-8 * math.pi ** 2 / Re * t), rel=1e-3)
    assert exact.taylor_green_rate(100.0) == pytest.approx(-0.78957, abs=1e-5)


def test_bagnold_profile_has_mu_of_I_equal_to_the_slope_at_every_depth():
    # glass beads (Jop, Forterre & Pouliquen 2006)
    mu_s, mu_2, I0, d, phi, rho_s, g = math.tan(math.radians(20.9)), math.tan(math.radians(32.76)), 0.279, 5e-4, 0.6, 2500.0, 9.81
    theta, h = math.radians(25.0), 0.02
    z = np.linspace(0.0, h, 401)
    u = exact.bagnold(z, h, theta, d, phi, mu_s, mu_2, I0, g)
    assert u[0] == 0.0 and np.all(np.diff(u) > 0)
    gamma = np.gradient(u, z)
    P = phi * rho_s * g * math.cos(theta) * (h - z)
    inner = z < 0.9 * h  # P -> 0 at the surface, where differences of (h - z)^1.5 lose accuracy
    I = d * gamma[inner] / np.sqrt(P[inner] / rho_s)
    assert np.allclose(I, exact.bagnold_inertial_number(theta, mu_s, mu_2, I0), rtol=1e-3)
    assert np.allclose(exact.mu_of_I(I, mu_s, mu_2, I0), math.tan(theta), rtol=1e-3)
    for slope in (20.0, 33.0):  # below mu_s and above mu_2: no steady flow
        with pytest.raises(ValueError, match="no steady"):
            exact.bagnold(z, h, math.radians(slope), d, phi, mu_s, mu_2, I0, g)
