"""Exact solutions of the viscous and granular flows the rheology cases are verified on
(../shared/DESIGN-materials.md, A1-A3 and A5): the start-up of plane Poiseuille and Couette
flow (Morris, Fox & Zhu 1997, J. Comput. Phys. 136, 214), the Taylor-Green vortex, and the
steady mu(I) flow down a slope (Pouliquen et al. 2006; GDR MiDi 2004).

The series are summed until their terms can no longer change the sum in double precision
(the exponential factor bounds each term's tail), so the answers are exact to round-off at
any t > 0; at t = 0 they converge slowly (their terms decay as 1/n^3 or 1/n), and the
number of terms is capped at `max_terms`."""

from __future__ import annotations

import math

import numpy as np

MAX_TERMS = 20000


def _series(y: np.ndarray, t: float, term, decay: float, max_terms: int) -> np.ndarray:
    """sum over k = 0, 1, ... of term(k, y) until its exponential factor exp(-decay (k+1)^2 t)
    and a 1/(k+1) prefactor can no longer reach round-off of the partial sum."""
    total = np.zeros_like(y, dtype=float)
    for k in range(max_terms):
        add = term(k, y)
        total += add
        if t > 0.0 and math.exp(-decay * (k + 1) ** 2 * t) < 1e-17:
            break
    return total


def poiseuille(y, t: float, L: float, nu: float, F: float, max_terms: int = MAX_TERMS) -> np.ndarray:
    """u(y, t) of the plane Poiseuille start-up between walls y = 0 and y = L, driven from rest
    by the body force F per unit mass (Morris, Fox & Zhu 1997):

        u = F y (L - y) / (2 nu)
            - sum_{n>=0} 4 F L^2 / (nu pi^3 (2n+1)^3) sin((2n+1) pi y / L)
                          exp(-(2n+1)^2 pi^2 nu t / L^2)          [m s^-1]"""
    y = np.asarray(y, dtype=float)
    a = math.pi ** 2 * nu / L ** 2

    def term(n, yy):
        m = 2 * n + 1
        return (4.0 * F * L ** 2 / (nu * math.pi ** 3 * m ** 3) * np.sin(m * math.pi * yy / L)
                * math.exp(-(m ** 2) * a * t))

    return F * y * (L - y) / (2.0 * nu) - _series(y, t, term, 4.0 * a, max_terms)


def poiseuille_peak(L: float, nu: float, F: float) -> float:
    """The steady centreline speed F L^2 / (8 nu) [m s^-1]."""
    return F * L ** 2 / (8.0 * nu)


def couette(y, t: float, L: float, nu: float, V0: float, max_terms: int = MAX_TERMS) -> np.ndarray:
    """u(y, t) of the Couette start-up: the wall y = L moves at V0 from t = 0, the wall y = 0
    stays (Morris, Fox & Zhu 1997):

        u = V0 y / L + sum_{n>=1} (2 V0 / (n pi)) (-1)^n sin(n pi y / L) exp(-nu n^2 pi^2 t / L^2)"""
    y = np.asarray(y, dtype=float)
    a = math.pi ** 2 * nu / L ** 2

    def term(k, yy):
        n = k + 1
        return (2.0 * V0 / (n * math.pi) * (-1) ** n * np.sin(n * math.pi * yy / L)
                * math.exp(-(n ** 2) * a * t))

    return V0 * y / L + _series(y, t, term, a, max_terms)


def taylor_green_rate(Re: float) -> float:
    """b = -8 pi^2 / Re [s^-1]: the decay rate of the Taylor-Green vortex on the periodic unit
    square with U = 1, whose velocity decays as exp(b t) and kinetic energy as exp(2 b t)."""
    return -8.0 * math.pi ** 2 / Re


def taylor_green(x, y, t: float, Re: float, U: float = 1.0):
    """(u, v, p) of the Taylor-Green vortex on the periodic unit square, rho = 1:

        u = -U e^{bt} cos(2 pi x) sin(2 pi y),  v = U e^{bt} sin(2 pi x) cos(2 pi y),
        p = -U^2 e^{2bt} (cos 4 pi x + cos 4 pi y) / 4,   b = -8 pi^2 / Re"""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    e = math.exp(taylor_green_rate(Re) * t)
    tx, ty = 2.0 * math.pi * x, 2.0 * math.pi * y
    u = -U * e * np.cos(tx) * np.sin(ty)
    v = U * e * np.sin(tx) * np.cos(ty)
    p = -(U ** 2) * e ** 2 * (np.cos(2 * tx) + np.cos(2 * ty)) / 4.0
    return u, v, p


def mu_of_I(I, mu_s: float, mu_2: float, I0: float):
    """The friction coefficient mu(I) = mu_s + (mu_2 - mu_s) / (I0 / I + 1) (Jop, Forterre &
    Pouliquen 2006); mu_s at I = 0."""
    I = np.asarray(I, dtype=float)
    with np.errstate(divide="ignore"):
        return mu_s + (mu_2 - mu_s) / (I0 / I + 1.0)


def bagnold_inertial_number(theta: float, mu_s: float, mu_2: float, I0: float) -> float:
    """I_theta = I0 (tan theta - mu_s) / (mu_2 - tan theta): the inertial number of a steady
    uniform flow on the slope theta [rad], where mu(I) = tan(theta) at every depth.  A
    ValueError when tan theta is not within (mu_s, mu_2): no steady flow."""
    tn = math.tan(theta)
    if not mu_s < tn < mu_2:
        raise ValueError(f"tan(theta) = {tn:g} outside ({mu_s:g}, {mu_2:g}): no steady mu(I) flow")
    return I0 * (tn - mu_s) / (mu_2 - tn)


def bagnold(z, h: float, theta: float, d: float, phi_s: float, mu_s: float, mu_2: float, I0: float,
            g: float = 9.81) -> np.ndarray:
    """u(z) of the steady mu(I) flow of depth h down a slope theta [rad] (z from the bed,
    grain diameter d, solid fraction phi_s), with the pressure P = phi_s rho_s g cos(theta)
    (h - z):

        u(z) = (2/3) (I_theta / d) sqrt(phi_s g cos theta) [h^{3/2} - (h - z)^{3/2}]"""
    z = np.asarray(z, dtype=float)
    I = bagnold_inertial_number(theta, mu_s, mu_2, I0)
    return (2.0 / 3.0) * (I / d) * math.sqrt(phi_s * g * math.cos(theta)) * (h ** 1.5 - (h - z) ** 1.5)
