"""Jitted kernels of the cart-pole swing-up task.

Plain ``@njit(cache=True)`` functions on contiguous float64 arrays; all
validation happens in :mod:`infomotiv.tasks.cartpole` before they are called.

Dynamics (Barto, Sutton & Anderson 1983, with friction; theta = 0 upright)::

    temp   = (F + m_p l thd^2 sin th - mu_c sgn(xd)) / M
    th_acc = (g sin th - cos th temp - mu_p thd / (m_p l)) / (l (4/3 - m_p cos^2 th / M))
    x_acc  = temp - m_p l th_acc cos th / M

integrated with classical RK4 (force held over the step, sgn(0) = 0 and the
Coulomb term evaluated at every stage). Track end: an inelastic stop of the
cart (see :func:`track_stop`).

Speed. The population's episodes run in *lockstep*: state and network
activations are arrays over the episodes ("lanes"), every operation is a loop
over lanes with a straight-line body, so LLVM vectorises it (AVX2/AVX-512).
The only transcendental functions, sin/cos and tanh, are therefore written
here as branch-free polynomial kernels that vectorise, instead of libm calls
that do not:

* :func:`sincos` - Cody-Waite reduction by pi/2 (3-part constant, exact for
  |theta| < 1.6e6) and the fdlibm ``__kernel_sin``/``__kernel_cos`` minimax
  polynomials; error within about 1 ulp of libm (tested <= 4e-16 absolute).
* :func:`tanh` - ``1 - 2 / (exp(2|x|) + 1)`` with exp from a degree-13 Taylor
  polynomial after reduction by ln 2 and an exact power of two; absolute
  error <= 4e-16 (tested). Its *relative* error grows for |x| < 1e-3, where
  tanh itself is tiny: harmless here, as activations and forces enter the
  dynamics additively.

Serial and batched evaluation use the same kernel and the same operations per
lane, without fast-math, so they give bit-identical numbers.
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import config, njit, prange, types
from numba.extending import intrinsic

# -- physical constants (Barto et al. 1983) ----------------------------------------
G = 9.8  # gravity, m/s^2
M_CART = 1.0  # kg
M_POLE = 0.1  # kg
L_HALF = 0.5  # half pole length, m
M_TOTAL = M_CART + M_POLE
MPL = M_POLE * L_HALF
# reciprocals: a multiplication has a third of a division's latency
_INV_M = 1.0 / M_TOTAL
_INV_MPL = 1.0 / MPL
_MPL_INV_M = MPL / M_TOTAL
_MP_INV_M = M_POLE / M_TOTAL
FORCE_MAX = 10.0  # N, force = FORCE_MAX * output neuron

# -- math constants -------------------------------------------------------------
PI = math.pi
TWO_PI = 2.0 * math.pi
_TWO_OVER_PI = 2.0 / math.pi
# pi/2 split in three (fdlibm e_rem_pio2.c): k * _PIO2_1 is exact for |k| < 2^20
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_3 = 2.02226624871116645580e-21
# fdlibm k_sin.c / k_cos.c minimax coefficients on [-pi/4, pi/4]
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
_LN2_HI = 6.93147180369123816490e-01  # fdlibm e_exp.c
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.44269504088896338700e00
_INV_TWO_PI = 1.0 / (2.0 * math.pi)
# tanh(x) rounds to 1.0 for x > 19.07; clamping there keeps exp finite
_TANH_CLAMP = 20.0

ANGLE_WRAPPED = 0
ANGLE_UNWRAPPED = 1
ANGLE_SINCOS = 2

# Padded network layout shared by all controllers (see episodes_lockstep).
N_IN = 5
N_HID = 4
_O_BH = N_HID * N_IN
_O_WHO = _O_BH + N_HID
_O_WIO = _O_WHO + N_HID
_O_BO = _O_WIO + N_IN
_O_REC = _O_BO + 1
_O_WOO = _O_REC + N_HID * N_HID
N_DENSE = _O_WOO + 1
# Lane buffer of episodes_lockstep: rows of LMAX lanes, the parameters
# (N_DENSE rows) then the lane state.
LMAX = 64
_X, _XD, _TH, _THD, _S, _C, _W, _O, _R, _H = range(N_DENSE, N_DENSE + 10)
_NROWS = _H + N_HID


@intrinsic
def _bits_to_float(typingctx, i):
    """Reinterpret the bits of an int64 as a float64 (vectorisable bitcast)."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


if config.DISABLE_JIT:  # NUMBA_DISABLE_JIT=1 (readable tracebacks): a pure-Python twin

    def _bits_to_float(i):  # noqa: F811
        return float(np.array(i, dtype=np.int64).view(np.float64))


@njit(cache=True, inline="always", error_model="numpy")
def sincos(x):
    """(sin x, cos x) to about 1 ulp, branch-free (see module docstring)."""
    k = np.floor(x * _TWO_OVER_PI + 0.5)
    r = ((x - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_3
    z = r * r
    w = z * z
    ps = r + z * r * (_S1 + z * (_S2 + z * (_S3 + z * _S4) + z * w * (_S5 + z * _S6)))
    rc = z * (_C1 + z * (_C2 + z * _C3)) + w * w * (_C4 + z * (_C5 + z * _C6))
    hz = 0.5 * z
    wc = 1.0 - hz
    pc = wc + (((1.0 - wc) - hz) + z * rc)
    q = k - 4.0 * np.floor(k * 0.25)  # quadrant 0..3
    odd = q == 1.0 or q == 3.0
    s = pc if odd else ps
    c = ps if odd else pc
    s = -s if q >= 2.0 else s
    c = -c if (q == 1.0 or q == 2.0) else c
    return s, c


@njit(cache=True, inline="always", error_model="numpy")
def expm(y):
    """exp(y) for 0 <= y <= 40: reduction by ln 2, Taylor degree 13, exact 2^k."""
    k = np.floor(y * _INV_LN2 + 0.5)
    r = (y - k * _LN2_HI) - k * _LN2_LO  # |r| <= 0.347
    # Taylor coefficients 1/k!, k = 0..13, summed in Estrin's scheme: a shorter
    # dependency chain than Horner's (latency, not throughput, bounds an episode)
    r2 = r * r
    r4 = r2 * r2
    r8 = r4 * r4
    q0 = 1.0 + r
    q1 = 0.5 + r * (1.0 / 6.0)
    q2 = 1.0 / 24.0 + r * (1.0 / 120.0)
    q3 = 1.0 / 720.0 + r * (1.0 / 5040.0)
    q4 = 1.0 / 40320.0 + r * (1.0 / 362880.0)
    q5 = 1.0 / 3628800.0 + r * (1.0 / 39916800.0)
    q6 = 1.0 / 479001600.0 + r * (1.0 / 6227020800.0)
    p = (q0 + r2 * q1) + r4 * (q2 + r2 * q3) + r8 * ((q4 + r2 * q5) + r4 * q6)
    return p * _bits_to_float((np.int64(k) + 1023) << 52)


@njit(cache=True, inline="always", error_model="numpy")
def tanh(x):
    """tanh x with absolute error <= 4e-16, branch-free (see module docstring)."""
    ax = min(abs(x), _TANH_CLAMP)
    t = 1.0 - 2.0 / (expm(2.0 * ax) + 1.0)
    return -t if x < 0.0 else t


@njit(cache=True, inline="always", error_model="numpy")
def wrap(th):
    """theta wrapped to (-pi, pi]."""
    return th - TWO_PI * np.ceil((th - PI) * _INV_TWO_PI)


@njit(cache=True, inline="always", error_model="numpy")
def derivs(xd, s, c, thd, f, mu_c, mu_p):
    """(x_acc, th_acc) of Barto et al. (1983) for sin/cos of theta ``s``, ``c``."""
    sg = 1.0 if xd > 0.0 else (-1.0 if xd < 0.0 else 0.0)
    temp = (f + MPL * thd * thd * s - mu_c * sg) * _INV_M
    th_acc = (G * s - c * temp - mu_p * thd * _INV_MPL) / (L_HALF * (4.0 / 3.0 - _MP_INV_M * c * c))
    x_acc = temp - _MPL_INV_M * th_acc * c
    return x_acc, th_acc


@njit(cache=True, inline="always", error_model="numpy")
def rk4_step(x, xd, th, thd, s1, c1, f, dt, mu_c, mu_p):
    """One classical RK4 step with the force ``f`` held; ``s1, c1`` = sin, cos of th."""
    h2 = 0.5 * dt
    a1, b1 = derivs(xd, s1, c1, thd, f, mu_c, mu_p)
    xd2 = xd + h2 * a1
    th2 = th + h2 * thd
    thd2 = thd + h2 * b1
    s2, c2 = sincos(th2)
    a2, b2 = derivs(xd2, s2, c2, thd2, f, mu_c, mu_p)
    xd3 = xd + h2 * a2
    th3 = th + h2 * thd2
    thd3 = thd + h2 * b2
    s3, c3 = sincos(th3)
    a3, b3 = derivs(xd3, s3, c3, thd3, f, mu_c, mu_p)
    xd4 = xd + dt * a3
    th4 = th + dt * thd3
    thd4 = thd + dt * b3
    s4, c4 = sincos(th4)
    a4, b4 = derivs(xd4, s4, c4, thd4, f, mu_c, mu_p)
    d6 = dt / 6.0
    xn = x + d6 * (xd + 2.0 * xd2 + 2.0 * xd3 + xd4)
    xdn = xd + d6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    thn = th + d6 * (thd + 2.0 * thd2 + 2.0 * thd3 + thd4)
    thdn = thd + d6 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
    return xn, xdn, thn, thdn


@njit(cache=True, inline="always", error_model="numpy")
def track_stop(x, xd, th, thd, c, limit):
    """Inelastic stop at the track end |x| = limit.

    A cart past the end is put back on it and its velocity set to zero by an
    impulse; the hinge passes the impulse to the pole, whose angular momentum
    about the hinge is conserved, which gives thd += 3 cos(th) xd / (4 l)
    (from the pole's Lagrange equation (4/3) l th_acc = g sin th - x_acc cos th);
    ``c`` is cos(th).
    """
    hit = x > limit or x < -limit
    xs = limit if x > 0.0 else -limit
    thd_s = thd + 0.75 * c * xd / L_HALF
    return (xs if hit else x), (0.0 if hit else xd), th, (thd_s if hit else thd)


@njit(cache=True, error_model="numpy")
def simulate_kernel(forces, state0, dt, mu_c, mu_p, limit, out):
    """Open-loop run: ``out[t]`` = state after applying ``forces[t]`` for one step."""
    x, xd, th, thd = state0[0], state0[1], state0[2], state0[3]
    s, c = sincos(th)
    for t in range(forces.shape[0]):
        x, xd, th, thd = rk4_step(x, xd, th, thd, s, c, forces[t], dt, mu_c, mu_p)
        s, c = sincos(th)
        x, xd, th, thd = track_stop(x, xd, th, thd, c, limit)
        out[t, 0] = x
        out[t, 1] = xd
        out[t, 2] = th
        out[t, 3] = thd


@njit(cache=True, inline="always", error_model="numpy")
def _pre(buf, p, j, u0, u1, u2, u3, u4, h0, h1, h2, h3):
    """Pre-activation of hidden neuron j of lane p (parameters in ``buf``)."""
    acc = buf[(_O_BH + j) * LMAX + p]
    k = j * N_IN
    acc += buf[k * LMAX + p] * u0 + buf[(k + 1) * LMAX + p] * u1
    acc += buf[(k + 2) * LMAX + p] * u2 + buf[(k + 3) * LMAX + p] * u3
    acc += buf[(k + 4) * LMAX + p] * u4
    r = _O_REC + j * N_HID
    acc += buf[r * LMAX + p] * h0 + buf[(r + 1) * LMAX + p] * h1
    acc += buf[(r + 2) * LMAX + p] * h2 + buf[(r + 3) * LMAX + p] * h3
    return acc


@njit(cache=True, error_model="numpy")
def episodes_lockstep(
    dense, angle_mode, state0, horizon, dt, mu_c, mu_p, limit, sensors, r_ex, final
):
    """Run P <= LMAX closed-loop episodes in lockstep.

    Parameters
    ----------
    dense : (N_DENSE, P) network parameters, one column per episode, in the
        padded layout of :data:`N_IN` inputs and :data:`N_HID` hidden neurons
        (unused connections are zero): [W_ih (N_HID x N_IN, hidden-major,
        w[j, i] at N_IN j + i); b_h (N_HID); w_ho (N_HID); w_io (N_IN); b_o;
        R (N_HID x N_HID, R[j, k] from h_k(t-1) to h_j); w_oo (output self-loop)].
    angle_mode : ANGLE_WRAPPED, ANGLE_UNWRAPPED or ANGLE_SINCOS; inputs are
        (x, xd, angle, thd, 0) or, for sincos, (x, xd, sin th, cos th, thd).
    state0 : (4, P) start states (x, xd, th, thd).
    sensors : (horizon, P) output, wrapped theta after each step.
    r_ex : (P,) output, sum over steps of 2 - |x| if |wrapped theta| < 5 deg.
    final : (4, P) output, the state after the last step.

    Network per step t (u = inputs from the state before the step):
    h(t) = tanh(W_ih u + R h(t-1) + b_h), o(t) = tanh(w_ho.h(t) + w_io.u +
    w_oo o(t-1) + b_o), force = FORCE_MAX * o(t); h(0) = o(0) = 0.

    Why this shape: the lane loop is one straight-line body (fixed N_IN,
    N_HID, written out), and parameters and lane state live in one flat
    buffer with the compile-time row stride LMAX, so LLVM proves the rows
    independent without runtime alias checks and vectorises the lane loop
    (with separate small loops or arrays it fell back to scalar code, 3x slower).
    """
    P = state0.shape[1]
    win = math.radians(5.0)
    buf = np.zeros(_NROWS * LMAX)
    for k in range(N_DENSE):
        for p in range(P):
            buf[k * LMAX + p] = dense[k, p]
    for p in range(P):
        buf[_X * LMAX + p] = state0[0, p]
        buf[_XD * LMAX + p] = state0[1, p]
        buf[_TH * LMAX + p] = state0[2, p]
        buf[_THD * LMAX + p] = state0[3, p]
        buf[_W * LMAX + p] = wrap(state0[2, p])
        sp, cp = sincos(state0[2, p])
        buf[_S * LMAX + p] = sp
        buf[_C * LMAX + p] = cp
    m_wrapped = angle_mode == ANGLE_WRAPPED
    m_sincos = angle_mode == ANGLE_SINCOS
    for t in range(horizon):
        for p in range(P):
            # -- controller inputs (from the state before the step) --------
            # (loads first, then selects: a conditional load would be a branch
            # and stop the vectorisation)
            xp = buf[_X * LMAX + p]
            xdp = buf[_XD * LMAX + p]
            thp = buf[_TH * LMAX + p]
            thdp = buf[_THD * LMAX + p]
            sp = buf[_S * LMAX + p]
            cp = buf[_C * LMAX + p]
            wp = buf[_W * LMAX + p]
            a2 = wp if m_wrapped else thp
            u2 = sp if m_sincos else a2
            u3 = cp if m_sincos else thdp
            u4 = thdp if m_sincos else 0.0
            h0 = buf[_H * LMAX + p]
            h1 = buf[(_H + 1) * LMAX + p]
            h2 = buf[(_H + 2) * LMAX + p]
            h3 = buf[(_H + 3) * LMAX + p]
            # -- hidden layer, output neuron, force (N_HID = 4 written out) ----
            n0 = tanh(_pre(buf, p, 0, xp, xdp, u2, u3, u4, h0, h1, h2, h3))
            n1 = tanh(_pre(buf, p, 1, xp, xdp, u2, u3, u4, h0, h1, h2, h3))
            n2 = tanh(_pre(buf, p, 2, xp, xdp, u2, u3, u4, h0, h1, h2, h3))
            n3 = tanh(_pre(buf, p, 3, xp, xdp, u2, u3, u4, h0, h1, h2, h3))
            acc = buf[_O_BO * LMAX + p] + buf[_O_WOO * LMAX + p] * buf[_O * LMAX + p]
            acc += buf[_O_WHO * LMAX + p] * n0 + buf[(_O_WHO + 1) * LMAX + p] * n1
            acc += buf[(_O_WHO + 2) * LMAX + p] * n2 + buf[(_O_WHO + 3) * LMAX + p] * n3
            acc += buf[_O_WIO * LMAX + p] * xp + buf[(_O_WIO + 1) * LMAX + p] * xdp
            acc += buf[(_O_WIO + 2) * LMAX + p] * u2 + buf[(_O_WIO + 3) * LMAX + p] * u3
            acc += buf[(_O_WIO + 4) * LMAX + p] * u4
            op = tanh(acc)
            # -- physics, track end, reward, record -----------------------------
            xn, xdn, thn, thdn = rk4_step(
                xp, xdp, thp, thdp, sp, cp, FORCE_MAX * op, dt, mu_c, mu_p
            )
            sn, cn = sincos(thn)  # also the next step's first RK4 stage
            xn, xdn, thn, thdn = track_stop(xn, xdn, thn, thdn, cn, limit)
            wn = wrap(thn)
            buf[_X * LMAX + p] = xn
            buf[_XD * LMAX + p] = xdn
            buf[_TH * LMAX + p] = thn
            buf[_THD * LMAX + p] = thdn
            buf[_S * LMAX + p] = sn
            buf[_C * LMAX + p] = cn
            buf[_W * LMAX + p] = wn
            buf[_H * LMAX + p] = n0
            buf[(_H + 1) * LMAX + p] = n1
            buf[(_H + 2) * LMAX + p] = n2
            buf[(_H + 3) * LMAX + p] = n3
            buf[_O * LMAX + p] = op
            buf[_R * LMAX + p] += (2.0 - abs(xn)) if abs(wn) < win else 0.0
            sensors[t, p] = wn
    for p in range(P):
        r_ex[p] = buf[_R * LMAX + p]
        final[0, p] = buf[_X * LMAX + p]
        final[1, p] = buf[_XD * LMAX + p]
        final[2, p] = buf[_TH * LMAX + p]
        final[3, p] = buf[_THD * LMAX + p]


@njit(cache=True, parallel=True, error_model="numpy")
def episodes_blocks(
    dense, angle_mode, state0, horizon, dt, mu_c, mu_p, limit, sensors, r_ex, final, block
):
    """:func:`episodes_lockstep` over blocks of ``block`` episodes, blocks in parallel.

    Each block runs the same per-lane operations, so results do not depend on
    the block size or the thread count.
    """
    P = state0.shape[1]
    block = min(block, LMAX)
    nb = (P + block - 1) // block
    for b in prange(nb):
        lo = b * block
        hi = min(P, lo + block)
        d = np.ascontiguousarray(dense[:, lo:hi])
        s0 = np.ascontiguousarray(state0[:, lo:hi])
        sens = np.empty((horizon, hi - lo))
        r = np.empty(hi - lo)
        fin = np.empty((4, hi - lo))
        episodes_lockstep(d, angle_mode, s0, horizon, dt, mu_c, mu_p, limit, sens, r, fin)
        sensors[:, lo:hi] = sens
        r_ex[lo:hi] = r
        final[:, lo:hi] = fin
