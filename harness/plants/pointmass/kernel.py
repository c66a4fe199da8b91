"""Compiled RK4 kernel of the point-mass model for the paper's wind field (numba, SIMD).

Same equations, tracking laws, saturation priority and RK4 as
:meth:`harness.plants.pointmass.model.PointMassPlant._controls_and_rates` / ``_rk4`` (the numpy reference,
which tests compare this kernel against); specialized to a steady wind
W = m(x, y)·(s_x, s_y, 0) with m = m_0 [1 + a_x sin(ω x) + a_y sin(ω y)], which covers the
sinusoidal and the constant field.

How it is fast on one core: the innermost loop runs over flights (structure of arrays in one
scratch buffer with rows a compile-time constant apart, so LLVM needs no alias checks) and its
body, one RK4 step of one flight, has no calls and no branches (saturations are selects), so
LLVM vectorizes it: AVX2 integrates 4 flights per instruction. sin/cos are this module's own
:func:`sincos` (Cody-Waite reduction by π/2 with FMA, fdlibm's kernel polynomials, quadrant by
selects), within 2.3e-16 of libm; libm calls would not vectorize. Level flight, the common
case (γ stays exactly 0 unless the vertical lift saturates), skips sin/cos γ: each step runs a
level pass over all flights, and the flights for which γ was not 0 in every stage input are
gathered and stepped again by the general pass. Both passes give bitwise the same result for a
level flight (sincos(+0) is exactly (0, 1)), so which pass a flight takes changes nothing.

Bitwise determinism per flight: no fast-math flags, so LLVM neither reassociates nor contracts
(the only FMAs are the explicit ones in :func:`sincos` and :func:`_wrap_pi`), and a vector lane
computes exactly what the scalar remainder loop computes. A flight's result therefore does not
depend on which other flights share the batch or where it sits in it. The arithmetic follows
the numpy reference operation by operation (same order of operations, np.mod reproduced
exactly); what differs is sin/cos (≤ 2 ulp each) and hypot (computed as sqrt(a² + b²)).
"""

from __future__ import annotations

import math
import os
import platform

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import config as numba_config
from numba.core.codegen import get_host_cpu_features
from numba.extending import intrinsic

#: the LLVM tuning feature of Intel's AVX-512 CPUs that keeps the vectorizer at 256-bit vectors
PREFER_256 = "prefer-256-bit"


def wide_vectors() -> str | None:
    """Let numba's LLVM vectorize this kernel with 512-bit vectors on an AVX-512 CPU.

    LLVM's tuning for Intel's AVX-512 CPUs (skylake-avx512 and later) keeps the vectorizer at
    256-bit vectors (the ``prefer-256-bit`` tuning feature, against the clock drop of heavy 512-bit
    code). This kernel is bound by arithmetic throughput: with 512-bit vectors a step integrates 8
    flights per instruction instead of 4, in bitwise the same results (a lane computes exactly what
    the scalar loop computes, see the module docstring), 0.80 of the kernel's time on the
    reference Xeon, idle (``benchmarks/bench_pointmass.py --vector-width``). Numba fixes the features of
    its code generator (its config's ``CPU_FEATURES``, from ``NUMBA_CPU_FEATURES``, else the
    host's) when the process first compiles or loads a function, which this module's functions do
    lazily: so at import this sets numba's ``CPU_FEATURES`` to the host's features and
    ``-prefer-256-bit``, in this process only (not in the environment: a worker process imports
    this module and asks its own CPU; host features handed to a job on another machine could name
    instructions that machine lacks). It does nothing on a CPU without AVX-512F, off x86-64, or
    when ``NUMBA_CPU_FEATURES`` is set (the user's choice; set to the host's features it keeps
    256-bit vectors). Returns the features it set, or None.
    """
    if os.environ.get("NUMBA_CPU_FEATURES") is not None or numba_config.CPU_FEATURES is not None:
        return None
    if platform.machine().lower() not in ("x86_64", "amd64"):
        return None
    host = get_host_cpu_features()
    if "+avx512f" not in host.split(","):
        return None
    features = f"{host},-{PREFER_256}"
    numba_config.CPU_FEATURES = features  # kept by numba's config reloads while NUMBA_* stay unchanged
    return features


wide_vectors()  # before any function below is compiled or loaded from the cache

TWO_PI = 2.0 * math.pi
BLOCK = 256  # flights per scratch block (row pitch of the structure-of-arrays buffer)

# π/2 = _PIO2_1 + _PIO2_2 - 1.497e-33...; _PIO2_1 is the double nearest π/2
_PIO2_1 = 1.5707963267948966
_PIO2_2 = 6.123233995736766e-17
_TWO_OVER_PI = 0.6366197723675814
_INV_TWO_PI = 1.0 / TWO_PI
_ROUND = 6755399441055744.0  # 1.5·2^52: (t + _ROUND) - _ROUND rounds t to an integer, |t| < 2^51
# fdlibm __kernel_sin / __kernel_cos minimax coefficients on [-π/4, π/4]
_S1 = -1.66666666666666324348e-01
_S2 = 8.33333333332248946124e-03
_S3 = -1.98412698298579493134e-04
_S4 = 2.75573137070700676789e-06
_S5 = -2.50507602534068634195e-08
_S6 = 1.58969099521155010221e-10
_C1 = 4.16666666666666019037e-02
_C2 = -1.38888888888741095749e-03
_C3 = 2.48015872894767294178e-05
_C4 = -2.75573143513906633035e-07
_C5 = 2.08757232129817482790e-09
_C6 = -1.13596475577881948265e-11


@intrinsic
def fma(typingctx, a, b, c):
    """a·b + c with one rounding (llvm.fma; the vfmadd instruction on x86-64 with FMA)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        a, b, c = (
            context.cast(builder, v, t, types.float64) for v, t in zip(args, signature.args, strict=True)
        )
        return builder.fma(a, b, c)

    return sig, codegen


@intrinsic
def _bits(typingctx, x):
    """The IEEE-754 bits of a float64 as an int64."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def _from_bits(typingctx, b):
    """The float64 with IEEE-754 bits b (int64)."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@njit(cache=True, error_model="numpy", forceinline=True)
def sincos(x):
    """(sin x, cos x) without libm calls and without branches, so that it vectorizes.

    x = k π/2 + r, |r| ≤ π/4 (Cody-Waite with FMA: k·π/2_1 is subtracted exactly, then k·π/2_2;
    the neglected k·π/2_3 is below 1e-28 for |x| < 1e5); fdlibm's minimax polynomials for sin
    and cos on [-π/4, π/4] (Horner with FMA); the quadrant k mod 4 from the low bits of the
    rounding constant, by selects and a sign-bit xor. Error against libm ≤ 2.3e-16 absolute
    (one or two ulp) up to |x| = 1e5, what the tests check; sincos(±0) = (+0, 1) exactly;
    NaN and ±inf give NaN.
    """
    kr = fma(x, _TWO_OVER_PI, _ROUND)  # low bits of kr: k = round(x·2/π) in two's complement
    k = kr - _ROUND
    r = fma(-k, _PIO2_1, x)  # exact
    r = fma(-k, _PIO2_2, r)
    z = r * r
    ps = fma(z, fma(z, fma(z, fma(z, fma(z, _S6, _S5), _S4), _S3), _S2), _S1)
    sn = fma(r * z, ps, r)
    pc = fma(z, fma(z, fma(z, fma(z, fma(z, _C6, _C5), _C4), _C3), _C2), _C1)
    cs = fma(z * z, pc, 1.0 - 0.5 * z)
    # quadrant k mod 4: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s)
    kb = _bits(kr)
    odd = (kb & 1) != 0
    s, c = (cs, sn) if odd else (sn, cs)
    s = _from_bits(_bits(s) ^ ((kb & 2) << 62))
    c = _from_bits(_bits(c) ^ (((kb + 1) & 2) << 62))
    return s, c


@njit(cache=True, error_model="numpy", forceinline=True)
def _wrap_pi(a):
    """np.mod(a + π, 2π) - π bitwise as numpy computes it (fmod, then + 2π if negative).

    With q = floor((a + π)/2π) corrected by one where the division rounded across an integer,
    fma(-q, 2π, a + π) is the exact remainder rounded once, which is numpy's result.
    """
    b = a + math.pi
    q = np.floor(b * _INV_TWO_PI)
    m = fma(-q, TWO_PI, b)
    q = q - 1.0 if m < 0.0 else (q + 1.0 if m >= TWO_PI else q)
    m = fma(-q, TWO_PI, b)
    return m - math.pi


@njit(cache=True, error_model="numpy", forceinline=True)
def _rates(v, psi, gam, xb, yb, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam,
           tan_mu, clmax, clmin, pmin, pmax, level, with_clmin):  # fmt: skip
    """State rates, power and the energy budget's integrands, branch-free, in the numpy
    reference's order of operations.

    ``level`` (a constant at each call site) takes γ = 0: sin γ = 0 and cos γ = 1, bitwise what
    :func:`sincos` returns at γ = +0, so for a flight with γ = 0 it is the same computation.
    ``with_clmin`` (a constant too) compiles the C_Lmin saturation in, needed only if C_Lmin > 0.
    Then the budget's five integrands (parasitic, induced, V V', V sin γ, V W_V',
    :meth:`PointMassPlant._controls_and_rates`) and the saturated lift per weight (N_h, N_v) of
    the bank angle; where no caller stores them LLVM drops them.
    """
    sp, cp = sincos(psi)
    if level:
        sg, cg = 0.0, 1.0
    else:
        sg, cg = sincos(gam)
    sox, cox = sincos(om * xb)
    soy, coy = sincos(om * yb)
    m = m0 * (1.0 + ax * sox + ay * soy)
    mx = m0 * ax * om * cox
    my = m0 * ay * om * coy
    wx, wy = m * sx, m * sy
    xd = v * cg * sp + wx
    yd = v * cg * cp + wy
    hd = 0.0 if level else v * sg + 0.0  # v·(+0) + 0 is +0
    mdot = mx * xd + my * yd
    wdx, wdy = mdot * sx, mdot * sy
    wv = wdx * cg * sp + wdy * cg * cp
    wpsi = wdx * cp - wdy * sp
    # at γ = +0 wgam is ±0, and every use of it below gives the same value with +0
    wgam = 0.0 if level else wdx * sg * sp + wdy * sg * cp
    q = rho * v * v
    epsi = _wrap_pi(psi - psic)
    n_h = wpsi - v * cg * kpsi * epsi
    n_v = cg - wgam - v * kgam * (gam - gamc)
    # (3) N_v >= 0 (np.maximum keeps NaN)
    n_v = 0.0 if n_v < 0.0 else n_v
    # (1) bank limit
    lim = n_v * tan_mu
    n_h = -lim if n_h < -lim else n_h
    n_h = lim if n_h > lim else n_h
    # (2) C_L <= C_Lmax: the turn gives way first, then the vertical part
    lmax = clmax * q
    n_v = lmax if n_v > lmax else n_v
    d = lmax * lmax - n_v * n_v
    hmax = math.sqrt(0.0 if d < 0.0 else d)
    n_h = -hmax if n_h < -hmax else n_h
    n_h = hmax if n_h > hmax else n_h
    lift = math.sqrt(n_h * n_h + n_v * n_v)
    # (3) C_L >= C_Lmin keeping the bank angle (wings level if there is no lift direction)
    if with_clmin:
        lmin = clmin * q
        pos = lift > 0.0
        scale = lmin / (lift if pos else 1.0) if lift < lmin else 1.0
        n_v = n_v * scale if pos else lmin
        n_h = n_h * scale
        lift = math.sqrt(n_h * n_h + n_v * n_v)
    cl = lift / q
    drag = q * (cd0 + k * cl * cl)
    thrust = -kv * (v - vc) + drag + sg + wv
    # (4) power limits
    p = thrust * v
    p = pmin if p < pmin else p
    p = pmax if p > pmax else p
    vdot = p / v - drag - sg - wv
    qv = q * v
    return (vdot, (n_h - wpsi) / (v * cg), (n_v - cg + wgam) / v, xd, yd, hd, p,
            qv * cd0, qv * (k * cl * cl), v * vdot, v * sg, v * wv, n_h, n_v)  # fmt: skip


# the scratch buffer, rows BLOCK apart: 7 states, 9 per-flight parameters, 5 energy-budget
# integrals (_NROWS in all, what gathering a flight copies), then a flag row
_BUDGET = 16
N_BUDGET = 5
_NROWS = _BUDGET + N_BUDGET
_FLAG = _NROWS
_NBUF = _NROWS + 1


@njit(cache=True, error_model="numpy", forceinline=True)
def _pass(buf, nb, rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax, clmin, pmin, pmax, h, level, with_clmin,
          budget):  # fmt: skip
    """One RK4 step of the nb flights in buf; the i loop vectorizes (one lane a flight).

    With ``budget`` (a constant) the five budget rows are integrated too, by the same RK4 sum
    from the same stages; nothing reads them back.

    With ``level`` (a constant) the rates take γ = 0, exact for a flight whose four stage
    inputs all have γ = 0; the step is kept only for those. The others keep their state, get
    a 1 in row _FLAG, and their count is returned.
    """
    hh = 0.5 * h
    c = h / 6.0
    B = BLOCK
    bad = 0
    for i in range(nb):
        s0, s1, s2, s3, s4 = buf[i], buf[B + i], buf[2 * B + i], buf[3 * B + i], buf[4 * B + i]
        s5, s6 = buf[5 * B + i], buf[6 * B + i]
        vc, psic, gamc = buf[7 * B + i], buf[8 * B + i], buf[9 * B + i]
        m0, ax, ay = buf[10 * B + i], buf[11 * B + i], buf[12 * B + i]
        om, sx, sy = buf[13 * B + i], buf[14 * B + i], buf[15 * B + i]
        a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, _, _ = _rates(
            s0, s1, s2, s3, s4, vc, psic, gamc, m0, ax, ay, om, sx, sy,
            rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax, clmin, pmin, pmax, level, with_clmin,
        )  # fmt: skip
        g2 = s2 + hh * a2
        b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, _, _ = _rates(
            s0 + hh * a0, s1 + hh * a1, g2, s3 + hh * a3, s4 + hh * a4,
            vc, psic, gamc, m0, ax, ay, om, sx, sy,
            rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax, clmin, pmin, pmax, level, with_clmin,
        )  # fmt: skip
        g3 = s2 + hh * b2
        c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, _, _ = _rates(
            s0 + hh * b0, s1 + hh * b1, g3, s3 + hh * b3, s4 + hh * b4,
            vc, psic, gamc, m0, ax, ay, om, sx, sy,
            rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax, clmin, pmin, pmax, level, with_clmin,
        )  # fmt: skip
        g4 = s2 + h * c2
        d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11, _, _ = _rates(
            s0 + h * c0, s1 + h * c1, g4, s3 + h * c3, s4 + h * c4,
            vc, psic, gamc, m0, ax, ay, om, sx, sy,
            rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax, clmin, pmin, pmax, level, with_clmin,
        )  # fmt: skip
        n0 = s0 + c * (a0 + 2.0 * (b0 + c0) + d0)
        n1 = s1 + c * (a1 + 2.0 * (b1 + c1) + d1)
        n2 = s2 + c * (a2 + 2.0 * (b2 + c2) + d2)
        n3 = s3 + c * (a3 + 2.0 * (b3 + c3) + d3)
        n4 = s4 + c * (a4 + 2.0 * (b4 + c4) + d4)
        n5 = s5 + c * (a5 + 2.0 * (b5 + c5) + d5)
        n6 = s6 + c * (a6 + 2.0 * (b6 + c6) + d6)
        # budget rows (without ``budget`` constants, and the sums below are dropped by LLVM)
        e0 = buf[_BUDGET * B + i] if budget else 0.0
        e1 = buf[(_BUDGET + 1) * B + i] if budget else 0.0
        e2 = buf[(_BUDGET + 2) * B + i] if budget else 0.0
        e3 = buf[(_BUDGET + 3) * B + i] if budget else 0.0
        e4 = buf[(_BUDGET + 4) * B + i] if budget else 0.0
        m0_ = e0 + c * (a7 + 2.0 * (b7 + c7) + d7)
        m1_ = e1 + c * (a8 + 2.0 * (b8 + c8) + d8)
        m2_ = e2 + c * (a9 + 2.0 * (b9 + c9) + d9)
        m3_ = e3 + c * (a10 + 2.0 * (b10 + c10) + d10)
        m4_ = e4 + c * (a11 + 2.0 * (b11 + c11) + d11)
        if level:
            ok = (s2 == 0.0) & (g2 == 0.0) & (g3 == 0.0) & (g4 == 0.0)
            buf[i] = n0 if ok else s0
            buf[B + i] = n1 if ok else s1
            buf[2 * B + i] = n2 if ok else s2
            buf[3 * B + i] = n3 if ok else s3
            buf[4 * B + i] = n4 if ok else s4
            buf[5 * B + i] = n5 if ok else s5
            buf[6 * B + i] = n6 if ok else s6
            buf[_FLAG * B + i] = 0.0 if ok else 1.0
            bad += 0 if ok else 1
            if budget:
                buf[_BUDGET * B + i] = m0_ if ok else e0
                buf[(_BUDGET + 1) * B + i] = m1_ if ok else e1
                buf[(_BUDGET + 2) * B + i] = m2_ if ok else e2
                buf[(_BUDGET + 3) * B + i] = m3_ if ok else e3
                buf[(_BUDGET + 4) * B + i] = m4_ if ok else e4
        else:
            buf[i], buf[B + i], buf[2 * B + i], buf[3 * B + i] = n0, n1, n2, n3
            buf[4 * B + i], buf[5 * B + i], buf[6 * B + i] = n4, n5, n6
            if budget:
                buf[_BUDGET * B + i], buf[(_BUDGET + 1) * B + i] = m0_, m1_
                buf[(_BUDGET + 2) * B + i], buf[(_BUDGET + 3) * B + i] = m2_, m3_
                buf[(_BUDGET + 4) * B + i] = m4_
    return bad


@njit(cache=True, error_model="numpy", forceinline=True)
def _advance(y, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax,
             clmin, pmin, pmax, h, steps, bank, with_clmin, budget):  # fmt: skip
    """Blocks of BLOCK flights: copy in, ``steps`` steps (level pass, general pass for the rest
    if any), the bank angle at the final state into ``bank`` (n,), copy out. With ``budget`` y has
    7 + N_BUDGET rows, the last the budget integrals."""
    n = y.shape[1]
    B = BLOCK
    buf = np.empty(_NBUF * B)
    other = np.empty(_NBUF * B)  # flights that are not level, gathered
    idx = np.empty(B, np.int64)
    for start in range(0, n, B):
        nb = min(B, n - start)
        for i in range(nb):
            j = start + i
            for r in range(7):
                buf[r * B + i] = y[r, j]
            if budget:
                for r in range(N_BUDGET):
                    buf[(_BUDGET + r) * B + i] = y[7 + r, j]
            buf[7 * B + i] = vc[j]
            buf[8 * B + i] = psic[j]
            buf[9 * B + i] = gamc[j]
            buf[10 * B + i] = m0[j]
            buf[11 * B + i] = ax[j]
            buf[12 * B + i] = ay[j]
            buf[13 * B + i] = om[j]
            buf[14 * B + i] = sx[j]
            buf[15 * B + i] = sy[j]
        for _ in range(steps):
            bad = _pass(buf, nb, rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax, clmin, pmin, pmax, h, True,
                        with_clmin, budget)  # fmt: skip
            if bad == 0:
                continue
            m = 0
            for i in range(nb):
                if buf[_FLAG * B + i] != 0.0:
                    idx[m] = i
                    for r in range(_NROWS):
                        other[r * B + m] = buf[r * B + i]
                    m += 1
            _pass(other, m, rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax, clmin, pmin, pmax, h, False,
                  with_clmin, budget)  # fmt: skip
            for j in range(m):
                for r in range(7):
                    buf[r * B + idx[j]] = other[r * B + j]
                if budget:
                    for r in range(_BUDGET, _NROWS):
                        buf[r * B + idx[j]] = other[r * B + j]
        for i in range(nb):  # the laws once more at the final state (general pass): its bank angle
            rt = _rates(buf[i], buf[B + i], buf[2 * B + i], buf[3 * B + i], buf[4 * B + i],
                        buf[7 * B + i], buf[8 * B + i], buf[9 * B + i], buf[10 * B + i], buf[11 * B + i],
                        buf[12 * B + i], buf[13 * B + i], buf[14 * B + i], buf[15 * B + i],
                        rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax, clmin, pmin, pmax, False, with_clmin)  # fmt: skip
            bank[start + i] = math.atan2(rt[12], rt[13])
        for i in range(nb):
            for r in range(7):
                y[r, start + i] = buf[r * B + i]
            if budget:
                for r in range(N_BUDGET):
                    y[7 + r, start + i] = buf[(_BUDGET + r) * B + i]


@njit(cache=True, error_model="numpy")
def _advance_clmin0(y, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam, tan_mu,
                    clmax, clmin, pmin, pmax, h, steps, bank):  # fmt: skip
    _advance(y, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax,
             clmin, pmin, pmax, h, steps, bank, False, False)  # fmt: skip


@njit(cache=True, error_model="numpy")
def _advance_clmin(y, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam, tan_mu,
                   clmax, clmin, pmin, pmax, h, steps, bank):  # fmt: skip
    _advance(y, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax,
             clmin, pmin, pmax, h, steps, bank, True, False)  # fmt: skip


@njit(cache=True, error_model="numpy")
def _advance_clmin0_budget(y, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam, tan_mu,
                           clmax, clmin, pmin, pmax, h, steps, bank):  # fmt: skip
    _advance(y, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax,
             clmin, pmin, pmax, h, steps, bank, False, True)  # fmt: skip


@njit(cache=True, error_model="numpy")
def _advance_clmin_budget(y, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam, tan_mu,
                          clmax, clmin, pmin, pmax, h, steps, bank):  # fmt: skip
    _advance(y, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam, tan_mu, clmax,
             clmin, pmin, pmax, h, steps, bank, True, True)  # fmt: skip


def advance_wind_field(y, vc, psic, gamc, m0, ax, ay, om, sx, sy, rho, cd0, k, kv, kpsi, kgam, tan_mu,
                       clmax, clmin, pmin, pmax, h, steps, budget=False, bank=None):  # fmt: skip
    """Advance state y (7, n) in place by ``steps`` RK4 steps of normalized size h.

    Arrays (n,): commands vc, psic, gamc and wind parameters m0, ax, ay, om, sx, sy (see the
    module docstring); the rest scalars. The C_Lmin saturation is compiled only if C_Lmin > 0.
    With ``budget`` y is (7 + N_BUDGET, n): rows 7.. are the energy budget's integrals (normalized
    energies: parasitic drag, induced drag, ∫V V', ∫V sin γ, ∫V W_V'), advanced in place too.
    ``bank`` (n,), if given, receives the bank angle arctan2(N_h, N_v) (rad) of the tracking laws
    at the final state and the same commands.
    """
    if budget:
        if y.shape[0] != 7 + N_BUDGET:
            raise ValueError(f"budget: y must have {7 + N_BUDGET} rows, got {y.shape[0]}")
        fn = _advance_clmin_budget if clmin > 0.0 else _advance_clmin0_budget
    else:
        fn = _advance_clmin if clmin > 0.0 else _advance_clmin0
    fn(y, vc, psic, gamc, m0, ax, ay, om, sx, sy, float(rho), float(cd0), float(k), float(kv), float(kpsi),
       float(kgam), float(tan_mu), float(clmax), float(clmin), float(pmin), float(pmax), float(h), int(steps),
       np.empty(y.shape[1]) if bank is None else bank)  # fmt: skip


@njit(cache=True, error_model="numpy")
def sincos_array(x):
    """:func:`sincos` over an array (for tests and benchmarks)."""
    s = np.empty_like(x)
    c = np.empty_like(x)
    for i in range(x.size):
        s[i], c[i] = sincos(x[i])
    return s, c


def full(x, n: int) -> np.ndarray:
    return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=np.float64), (n,)))
