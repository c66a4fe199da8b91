"""Compiled RK4 kernel of the point-mass model for the paper's wind field (numba).

Same equations, tracking laws and saturation priority as
:meth:`harness.pointmass.PointMassPlant._controls_and_rates` (the numpy reference, which a test
compares this kernel against); specialized to a steady wind W = m(x, y)·(s_x, s_y, 0) with
m = m_0 [1 + a_x sin(ω x) + a_y sin(ω y)], which covers the sinusoidal and the constant field.
Each flight is integrated for all its steps in registers, flights one after another.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi


@njit(cache=True, error_model="numpy", fastmath=True)
def _rates(v, psi, gam, xb, yb, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam,
           tan_mu, clmax, clmin, pmin, pmax):  # fmt: skip
    sp, cp = math.sin(psi), math.cos(psi)
    if gam == 0.0:  # level flight, the common case: γ stays exactly 0 unless the lift saturates
        sg, cg = 0.0, 1.0
    else:
        sg, cg = math.sin(gam), math.cos(gam)
    ox, oy = om * xb, om * yb
    m = m0 * (1.0 + ax * math.sin(ox) + ay * math.sin(oy))
    mx = m0 * ax * om * math.cos(ox)
    my = m0 * ay * om * math.cos(oy)
    wx, wy = m * sx, m * sy
    xd = v * cg * sp + wx
    yd = v * cg * cp + wy
    hd = v * sg
    mdot = mx * xd + my * yd
    wdx, wdy = mdot * sx, mdot * sy
    wv = wdx * cg * sp + wdy * cg * cp
    wpsi = wdx * cp - wdy * sp
    wgam = wdx * sg * sp + wdy * sg * cp
    q = rho * v * v
    epsi = psi - psic
    epsi -= TWO_PI * math.floor((epsi + math.pi) / TWO_PI)
    n_h = wpsi - v * cg * kpsi * epsi
    n_v = cg - wgam - v * kgam * (gam - gamc)
    if n_v < 0.0:
        n_v = 0.0
    lim = n_v * tan_mu
    n_h = min(max(n_h, -lim), lim)
    lmax = clmax * q
    if n_v > lmax:
        n_v = lmax
    hmax = math.sqrt(max(lmax * lmax - n_v * n_v, 0.0))
    n_h = min(max(n_h, -hmax), hmax)
    lift = math.sqrt(n_h * n_h + n_v * n_v)
    if clmin > 0.0:
        lmin = clmin * q
        if lift < lmin:
            if lift > 0.0:
                n_v *= lmin / lift
                n_h *= lmin / lift
            else:
                n_v = lmin
            lift = math.sqrt(n_h * n_h + n_v * n_v)
    cl = lift / q
    drag = q * (cd0 + k * cl * cl)
    thrust = -kv * (v - vc) + drag + sg + wv
    p = min(max(thrust * v, pmin), pmax)
    return (p / v - drag - sg - wv, (n_h - wpsi) / (v * cg), (n_v - cg + wgam) / v, xd, yd, hd, p)


@njit(cache=True, error_model="numpy", fastmath=True)
def advance_wind_field(y, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam, tan_mu,
                       clmax, clmin, pmin, pmax, h, steps):  # fmt: skip
    """Advance state y (7, n) in place by ``steps`` RK4 steps of normalized size h."""
    n = y.shape[1]
    for i in range(n):
        s0, s1, s2, s3, s4, s5, s6 = y[0, i], y[1, i], y[2, i], y[3, i], y[4, i], y[5, i], y[6, i]
        vci, pci, gci, m0i, axi, ayi, omi, sxi, syi = (
            vc[i],
            psic[i],
            gamc[i],
            m0[i],
            ax[i],
            ay[i],
            om[i],
            sx[i],
            sy[i],
        )
        for _ in range(steps):
            k1 = _rates(
                s0,
                s1,
                s2,
                s3,
                s4,
                vci,
                pci,
                gci,
                m0i,
                axi,
                ayi,
                omi,
                sxi,
                syi,
                rho,
                cd0,
                k,
                kv,
                kpsi,
                kgam,
                tan_mu,
                clmax,
                clmin,
                pmin,
                pmax,
            )
            k2 = _rates(
                s0 + 0.5 * h * k1[0],
                s1 + 0.5 * h * k1[1],
                s2 + 0.5 * h * k1[2],
                s3 + 0.5 * h * k1[3],
                s4 + 0.5 * h * k1[4],
                vci,
                pci,
                gci,
                m0i,
                axi,
                ayi,
                omi,
                sxi,
                syi,
                rho,
                cd0,
                k,
                kv,
                kpsi,
                kgam,
                tan_mu,
                clmax,
                clmin,
                pmin,
                pmax,
            )
            k3 = _rates(
                s0 + 0.5 * h * k2[0],
                s1 + 0.5 * h * k2[1],
                s2 + 0.5 * h * k2[2],
                s3 + 0.5 * h * k2[3],
                s4 + 0.5 * h * k2[4],
                vci,
                pci,
                gci,
                m0i,
                axi,
                ayi,
                omi,
                sxi,
                syi,
                rho,
                cd0,
                k,
                kv,
                kpsi,
                kgam,
                tan_mu,
                clmax,
                clmin,
                pmin,
                pmax,
            )
            k4 = _rates(
                s0 + h * k3[0],
                s1 + h * k3[1],
                s2 + h * k3[2],
                s3 + h * k3[3],
                s4 + h * k3[4],
                vci,
                pci,
                gci,
                m0i,
                axi,
                ayi,
                omi,
                sxi,
                syi,
                rho,
                cd0,
                k,
                kv,
                kpsi,
                kgam,
                tan_mu,
                clmax,
                clmin,
                pmin,
                pmax,
            )
            c = h / 6.0
            s0 += c * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0])
            s1 += c * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1])
            s2 += c * (k1[2] + 2.0 * (k2[2] + k3[2]) + k4[2])
            s3 += c * (k1[3] + 2.0 * (k2[3] + k3[3]) + k4[3])
            s4 += c * (k1[4] + 2.0 * (k2[4] + k3[4]) + k4[4])
            s5 += c * (k1[5] + 2.0 * (k2[5] + k3[5]) + k4[5])
            s6 += c * (k1[6] + 2.0 * (k2[6] + k3[6]) + k4[6])
        y[0, i], y[1, i], y[2, i], y[3, i], y[4, i], y[5, i], y[6, i] = s0, s1, s2, s3, s4, s5, s6


def full(x, n: int) -> np.ndarray:
    return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=np.float64), (n,)))
