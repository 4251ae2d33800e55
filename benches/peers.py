"""ballplate against the peers a user would write instead, on the same work, in one process.

Map: h(a, b)/R and eta(a, b) of one Viviani step over the admissible cells of a 256 x 256 grid
(Fig. 9's a/R in (1/2, 1), b/R in (-1/4, 1/4)) at R = 0.2:
  - NumPy: classical RK4 of (40)-(42), 400 steps per 4 pi, vectorized over all admissible cells;
  - Numba: the same RK4 as a scalar loop, njit(parallel=True, fastmath=False), prange over cells;
  - ballplate.viviani_step(..., steps=128, extrapolate=True).
Plan: the paper's Viviani example (R = 0.2, target (0.2, 0.3), psi_des = pi/6, n = 4):
  - SciPy: scipy.optimize.fsolve for (a, b) around solve_ivp(DOP853, rtol=1e-11, atol=1e-14);
  - Numba: the same fsolve around a Numba-jitted RK4 of 800 steps;
  - ballplate.plan.

Every timing is a median of repeated calls after a warm-up call (JIT compilation, ballplate's
start table). Accuracy is checked against a reference computed here (RK4 at 4096 steps, itself
cross-checked against DOP853 at rtol 1e-13 on sampled cells). Run from the repository root:

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE python benches/peers.py

Exits non-zero if an accuracy check fails or a ratio is below its target.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit, prange
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

import ballplate

R = 0.2
GRID = 256
MAP_STEPS_PEER = 400
MAP_STEPS_BALLPLATE = 128  # Richardson-extrapolated with 64
PLAN_STEPS_NUMBA = 800
TARGET, PSI_DES, N = (0.2, 0.3), math.pi / 6, 4
MAP_TOLERANCE = 1e-9
PLAN_RESIDUAL = 1e-10
TARGETS = {"map_numpy": 20.0, "map_numba": 10.0, "plan_scipy": 1000.0, "plan_numba": 5.0}


def median_time(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


# --- (33)-(34) and (40)-(42), written out as a user would ------------------------------------


def viviani_rates(phi, a, b, psi):
    """d(u_a, v_a, psi)/d phi along the Viviani curve (a, b) at theta = 0 on a sphere of radius R.

    Works on scalars and on NumPy arrays alike (a, b, psi arrays; phi a scalar)."""
    return rates_turned(phi, a, b, 1.0, 0.0, psi, turned=False)


def rates_turned(phi, a, b, theta_c, theta_s, psi, turned=True):
    """The same along the curve turned about the body z axis by theta = atan2(theta_s, theta_c)."""
    s, c = np.sin(phi / 2), np.cos(phi / 2)
    sin, cos = np.sin(phi), np.cos(phi)
    d = a - b * s  # (34)
    dd = -0.5 * b * c
    root = np.sqrt(d * (R - d))
    dm = d - R
    x, y, z = 2 * root * s, dm * sin, -d + dm * cos  # (33)
    dx = root * c + s * (R - 2 * d) * dd / root
    dy = dd * sin + dm * cos
    dz = dd * (cos - 1) - dm * sin
    if turned:
        x, y = theta_c * x - theta_s * y, theta_s * x + theta_c * y
        dx, dy = theta_c * dx - theta_s * dy, theta_s * dx + theta_c * dy
    rho2 = x * x + z * z  # (R cos v_o)^2
    rho = np.sqrt(rho2)
    cu = z * dx - x * dz  # c_u . c_phi
    cv = (rho2 * dy - y * (x * dx + z * dz)) / rho  # c_v . c_phi
    sp, cp = np.sin(psi), np.cos(psi)
    du = -cp * cu / rho + sp * cv / R  # (40)
    dv = sp * cu / rho + cp * cv / R  # (41)
    dpsi = y * cu / (R * rho2)  # (42)
    return du, dv, dpsi


def numpy_map(a, b, steps):
    """Classical RK4 over phi in [0, 4 pi], vectorized over the cells a, b."""
    h = 4 * math.pi / steps
    u = np.zeros_like(a)
    v = np.zeros_like(a)
    psi = np.zeros_like(a)
    for i in range(steps):
        phi = i * h
        k1 = viviani_rates(phi, a, b, psi)
        k2 = viviani_rates(phi + h / 2, a, b, psi + h / 2 * k1[2])
        k3 = viviani_rates(phi + h / 2, a, b, psi + h / 2 * k2[2])
        k4 = viviani_rates(phi + h, a, b, psi + h * k3[2])
        u = u + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v = v + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        psi = psi + h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
    return np.hypot(u, v), psi


rates_turned_jit = njit(fastmath=False)(rates_turned)


@njit(fastmath=False)
def viviani_rates_jit(phi, a, b, psi):
    return rates_turned_jit(phi, a, b, 1.0, 0.0, psi, False)


@njit(fastmath=False)
def rk4_step_numba(a, b, steps):
    """One Viviani step by classical RK4, scalar: (u_a, v_a, psi) at phi = 4 pi."""
    h = 4 * math.pi / steps
    u = v = psi = 0.0
    for i in range(steps):
        phi = i * h
        k1u, k1v, k1p = viviani_rates_jit(phi, a, b, psi)
        k2u, k2v, k2p = viviani_rates_jit(phi + h / 2, a, b, psi + h / 2 * k1p)
        k3u, k3v, k3p = viviani_rates_jit(phi + h / 2, a, b, psi + h / 2 * k2p)
        k4u, k4v, k4p = viviani_rates_jit(phi + h, a, b, psi + h * k3p)
        u += h / 6 * (k1u + 2 * k2u + 2 * k3u + k4u)
        v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        psi += h / 6 * (k1p + 2 * k2p + 2 * k3p + k4p)
    return u, v, psi


@njit(parallel=True, fastmath=False)
def numba_map(a, b, steps):
    h_out = np.empty_like(a)
    eta_out = np.empty_like(a)
    for i in prange(a.size):
        u, v, psi = rk4_step_numba(a[i], b[i], steps)
        h_out[i] = math.hypot(u, v)
        eta_out[i] = psi
    return h_out, eta_out


# --- plan peers ------------------------------------------------------------------------------


def step_scipy(a, b, theta=0.0, rtol=1e-11, atol=1e-14, n=1, psi0=0.0):
    ct, st = math.cos(theta), math.sin(theta)
    sol = solve_ivp(
        lambda phi, y: rates_turned(phi, a, b, ct, st, y[2], turned=theta != 0.0),
        (0.0, 4 * math.pi * n),
        [0.0, 0.0, psi0],
        method="DOP853",
        rtol=rtol,
        atol=atol,
    )
    return sol.y[:, -1]


def wrap(angle):
    return (angle + math.pi) % (2 * math.pi) - math.pi


def plan_peer(step, guess=(0.75 * R, 0.0)):
    """Solves (12) and (18) for (a, b) with fsolve around `step(a, b) -> (u, v, psi)` on the
    branch of smallest |eta|, then theta from the direction of the n-step displacement (16)."""
    h_des = math.hypot(*TARGET)
    eta = wrap(PSI_DES) / N
    h_req = h_des * abs(math.sin(eta / 2) / math.sin(N * eta / 2))

    def residual(x):
        u, v, psi = step(x[0], x[1])
        return [math.hypot(u, v) / R - h_req / R, psi - eta]

    a, b = fsolve(residual, guess, xtol=1e-13)
    u, v, psi = step(a, b)
    gain = math.sin(N * psi / 2) / math.sin(psi / 2)
    turn = -(N - 1) * psi / 2
    tx = gain * (math.cos(turn) * u - math.sin(turn) * v)
    ty = gain * (math.sin(turn) * u + math.cos(turn) * v)
    theta = wrap(math.atan2(TARGET[1], TARGET[0]) - math.atan2(ty, tx))
    return a, b, theta


def closure_residual_scipy(a, b, theta):
    """Re-simulates the whole n-step maneuver with DOP853 at rtol 1e-13: an independent check."""
    u, v, psi = step_scipy(a, b, theta, rtol=1e-13, atol=1e-15, n=N)
    miss = math.hypot(u - TARGET[0], v - TARGET[1]) / R
    return max(miss, abs(wrap(psi - PSI_DES)))


# --- the run ---------------------------------------------------------------------------------


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--json", type=Path, default=None, help="also write the results here")
    args = parser.parse_args()
    rep = (lambda full, quick: quick) if args.quick else (lambda full, quick: full)
    ok = True
    out: dict = {}

    try:
        from threadpoolctl import threadpool_info

        blas = [(i.get("internal_api"), i.get("architecture")) for i in threadpool_info()]
    except ImportError:
        blas = "threadpoolctl not installed"
    print(
        f"cores: {os.cpu_count()}, numba threads: {__import__('numba').get_num_threads()}, "
        f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE')}, BLAS: {blas}"
    )

    # ---- map
    centres = (np.arange(GRID) + 0.5) / GRID
    A, B = np.meshgrid((0.5 + 0.5 * centres) * R, (-0.25 + 0.5 * centres) * R, indexing="ij")
    admissible = ballplate.viviani_admissible(A, B, R)
    a, b = np.ascontiguousarray(A[admissible]), np.ascontiguousarray(B[admissible])
    interior = (a - np.abs(b) >= 0.55 * R) & (a + np.abs(b) <= 0.95 * R)
    print(f"\nMAP: {GRID}x{GRID} grid, R = {R}: {a.size} admissible cells, {interior.sum()} interior")

    ref_h, ref_eta = ballplate.viviani_step(a, b, R, steps=4096, extrapolate=False)
    sample = np.random.default_rng(5).choice(np.flatnonzero(interior), 12, replace=False)
    ref_check = max(
        max(
            abs(math.hypot(*step_scipy(a[i], b[i], rtol=1e-13, atol=1e-15)[:2]) - ref_h[i]) / R,
            abs(step_scipy(a[i], b[i], rtol=1e-13, atol=1e-15)[2] - ref_eta[i]),
        )
        for i in sample
    )
    print(f"  reference: RK4 at 4096 steps; vs DOP853 rtol 1e-13 on 12 interior cells: {ref_check:.1e}")

    numba_map(a[:64], b[:64], 8)  # compile
    runs = {
        "numpy": (lambda: numpy_map(a, b, MAP_STEPS_PEER), rep(3, 1)),
        "numba": (lambda: numba_map(a, b, MAP_STEPS_PEER), rep(5, 2)),
        "ballplate": (lambda: ballplate.viviani_step(a, b, R, steps=MAP_STEPS_BALLPLATE, extrapolate=True), rep(15, 5)),
    }
    runs["ballplate"][0]()  # warm-up
    map_t = {}
    for name, (fn, repeats) in runs.items():
        t, (h, eta) = median_time(fn, repeats)
        if name == "ballplate":
            h, eta = np.asarray(h), np.asarray(eta)
        err_h = float(np.max(np.abs(h - ref_h)[interior]) / R)
        err_eta = float(np.max(np.abs(eta - ref_eta)[interior]))
        good = err_h <= MAP_TOLERANCE and err_eta <= MAP_TOLERANCE and bool(np.isfinite(h).all())
        ok &= good
        map_t[name] = t
        print(
            f"  {name:<10} median {t * 1e3:9.2f} ms   interior max |dh/R| {err_h:.1e}  |deta| {err_eta:.1e}  "
            f"{'ok' if good else 'FAIL'}"
        )
        out[f"map_{name}_s"] = t
        out[f"map_{name}_err"] = [err_h, err_eta]

    # ---- plan
    print(f"\nPLAN: the paper's Viviani example, R = {R}, target {TARGET}, psi_des = pi/6, n = {N}")
    shared = Path(__file__).resolve().parents[2] / "shared" / "reference-values.json"
    shared = shared if shared.exists() else Path("/work/shared/reference-values.json")
    reference = json.loads(shared.read_text()) if shared.exists() else None

    first = time.perf_counter()
    p = ballplate.plan(TARGET, PSI_DES, N, method="viviani", radius=R)
    first = time.perf_counter() - first
    plan_numba = lambda: plan_peer(lambda a_, b_: rk4_step_numba(a_, b_, PLAN_STEPS_NUMBA))  # noqa: E731
    plan_numba()  # compile
    plans = {
        "scipy": (lambda: plan_peer(step_scipy), rep(5, 2)),
        "numba": (plan_numba, rep(21, 5)),
        "ballplate": (lambda: ballplate.plan(TARGET, PSI_DES, N, method="viviani", radius=R), rep(501, 101)),
    }
    plan_t = {}
    solutions = {}
    for name, (fn, repeats) in plans.items():
        t, sol = median_time(fn, repeats)
        if name == "ballplate":
            sol = (sol.a, sol.b, sol.theta)
        solutions[name] = sol
        plan_t[name] = t
        out[f"plan_{name}_s"] = t
    residual_scipy = closure_residual_scipy(p.a, p.b, p.theta)
    for name, (sa, sb, st) in solutions.items():
        dev = max(abs(sa - p.a), abs(sb - p.b), abs(st - p.theta))
        line = f"  {name:<10} median {plan_t[name] * 1e3:9.3f} ms   a {sa:.12f}  b {sb:.12f}  theta {st:.12f}"
        if name == "ballplate":
            good = p.residual <= PLAN_RESIDUAL and residual_scipy <= PLAN_RESIDUAL
            line += f"\n{'':13}residual {p.residual:.1e} (own re-simulation), {residual_scipy:.1e} (DOP853 rtol 1e-13)"
            line += f"; first call {first * 1e3:.2f} ms (builds the start table)"
            if reference is not None:
                r = reference["viviani"]
                dref = max(abs(p.a - r["a"]), abs(p.b - r["b"]), abs(p.theta - r["theta"]))
                good &= dref <= 1e-8
                line += f"\n{'':13}vs reference-values.json: max |d(a, b, theta)| {dref:.1e}"
        else:
            good = dev <= 1e-8
            line += f"   vs ballplate {dev:.1e}"
        ok &= good
        print(line + f"  {'ok' if good else 'FAIL'}")

    # ---- ratios
    ratios = {
        "map_numpy": map_t["numpy"] / map_t["ballplate"],
        "map_numba": map_t["numba"] / map_t["ballplate"],
        "plan_scipy": plan_t["scipy"] / plan_t["ballplate"],
        "plan_numba": plan_t["numba"] / plan_t["ballplate"],
    }
    print("\nRATIOS (peer median / ballplate median)")
    for key, value in ratios.items():
        good = value >= TARGETS[key]
        ok &= good
        print(f"  {key:<11} {value:8.1f}x   target >= {TARGETS[key]:g}x   {'ok' if good else 'BELOW TARGET'}")
    out["ratios"] = ratios
    print(f"\n{'ALL CHECKS PASS' if ok else 'SOME CHECKS FAIL'}")
    if args.json:
        args.json.write_text(json.dumps(out, indent=2))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
