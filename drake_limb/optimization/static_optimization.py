"""Per-frame (EMG-assisted) static optimization (METHODS §5, Strategy D; Sci Rep 2020).

At each frame, with moment arms R (n_muscles, k) [m], tendon force per unit activation F_active (n,) [N]
(rigid tendon: F_max f_L f_V cos α at the frame's fiber length and velocity), passive force F_passive (n,) [N] and
the tracked coordinates' inverse-dynamics moments τ (k,) [N·m]:

    minimize    Σ_m a_m²  +  w Σ_j (r_j / r_opt)²
    subject to  Rᵀ (F_active ⊙ a + F_passive) + r = τ
                lower_m ≤ a_m ≤ upper_m

(or Σ_m a_m^p with ``exponent`` p ≠ 2, e.g. p = 3: Crowninshield & Brand 1981, J Biomech 14:793, the muscle
endurance criterion), with EMG-informed bounds [EMG_m − 0.1, EMG_m + 0.1] ∩ [0.02, 1] for muscles with EMG and
[0.02, 1] otherwise (`emg_bounds`). The reserve torques r_j (one per coordinate, optimal torque r_opt = 1 N·m,
weight w = 1000 by default: 1 N·m of reserve costs as much as 1000 fully active muscles) let frames the muscles
cannot balance still solve; frames whose reserves exceed `reserve_report` are reported. `reserve_weight=None` removes the
reserves (hard equality; an infeasible frame returns success=False with the bounded least-squares activations).

Solver. The problem is a strictly convex QP with a diagonal Hessian, box bounds and k (≈ 3) equality
constraints. Its dual is a k-dimensional concave, piecewise-quadratic, differentiable problem: for multipliers λ
the minimizer over the box is separable, x_i(λ) = clip((Aᵀλ)_i / (2 c_i), l_i, u_i) (A = [Rᵀ diag(F_active), I],
c = cost weights), and ∇q(λ) = b − A x(λ) is the constraint residual. We maximize q by semi-smooth Newton
(generalized Hessian −A D Aᵀ, D = diag(free_i / 2c_i)) with an exact line search (q' is piecewise linear along
the step, so its zero between breakpoints is found exactly; plain Newton steps can cycle when the curvatures of
muscles (~1e3) and reserves (~5e-4) differ by 1e6). It ends in a few iterations (1–2 warm-started, ≤ 10 cold on
random 19-muscle frames) at the exact optimum: stationarity and bounds hold by construction and the residual is
≤ `tol`. λ from the previous frame warm-starts the next. If it does not converge the frame is re-solved with
scipy SLSQP (analytic gradients); without reserves an infeasible frame is detected by bounded least squares.
Exact to round-off (unlike OSQP's ADMM tolerance), no MathematicalProgram built per frame: ≈ 0.2 ms per
warm-started frame (19 muscles, 3 coordinates) in numpy.
Activation dynamics (optional, ``activation_dynamics=(τ_act, τ_deact)``): the frames are solved in time order and
frame t's bounds are narrowed to the activations reachable from frame t−1's within Δt under the muscles' own
first-order dynamics (``muscles.activation.activation_step``, τ frozen over the step):

    a_t ∈ [lower_t, upper_t] ∩ [step(u = 0, a_t−1, Δt), step(u = 1, a_t−1, Δt)]

(inverse dynamic optimization including muscular dynamics: Happee 1994, J Biomech 27:953). When the two intervals
do not overlap (an EMG band jumping), the reachable end nearest to the band is used. The first frame is free.
For p ≠ 2 the problem is convex but not a QP (a ≥ 0): every frame is solved by scipy SLSQP with analytic
gradients (p a^(p−1), 2 w r / r_opt²), warm-started from the previous frame's solution (≈ 5–20 ms a frame).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from drake_limb.errors import InputError

A_MIN = 0.02
A_MAX = 1.0
EMG_BOUND_WIDTH = 0.1
DEFAULT_RESERVE_WEIGHT = 1.0e3
DEFAULT_RESERVE_OPTIMAL_FORCE = 1.0  # N·m
DEFAULT_RESERVE_REPORT = 0.1  # N·m


@dataclass(frozen=True)
class StaticOptimizationFrame:
    """One frame's solution.

    activations (n,); reserves (k,) [N·m]; muscle_forces (n,) = F_active a + F_passive [N];
    muscle_moments (k,) = Rᵀ muscle_forces [N·m]; residual (k,) = τ − muscle_moments − reserves [N·m];
    cost Σa² + w Σ(r/r_opt)²; multipliers (k,) of the moment constraints (warm start for the next frame);
    solver "dual-newton", "slsqp" or "lsq (infeasible)".
    """

    activations: np.ndarray
    reserves: np.ndarray
    muscle_forces: np.ndarray
    muscle_moments: np.ndarray
    residual: np.ndarray
    cost: float
    success: bool
    iterations: int
    multipliers: np.ndarray
    solver: str
    message: str = ""


@dataclass(frozen=True)
class StaticOptimizationResult:
    """All frames: (T, n) activations / muscle_forces, (T, k) reserves / muscle_moments / residual, (T,) success,
    iterations, cost; reserve_frames: indices of frames with max |reserve| > reserve_report."""

    time: np.ndarray
    muscles: tuple[str, ...]
    coordinates: tuple[str, ...]
    activations: np.ndarray
    reserves: np.ndarray
    muscle_forces: np.ndarray
    muscle_moments: np.ndarray
    residual: np.ndarray
    cost: np.ndarray
    success: np.ndarray
    iterations: np.ndarray
    reserve_frames: np.ndarray


def emg_bounds(excitations, width: float = EMG_BOUND_WIDTH, a_min: float = A_MIN, a_max: float = A_MAX,
               muscles: Sequence[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(lower, upper) = [e − width, e + width] ∩ [a_min, a_max] where e is finite, [a_min, a_max] where it is NaN.

    When e lies more than `width` outside [a_min, a_max] the intersection is empty; the bounds then collapse to
    the nearest limit (a = a_max or a_min) with a UserWarning naming the muscle and the number of frames — an
    envelope above 1.1 usually means the normalising maximum is too small.
    """
    e = np.asarray(excitations, dtype=float)
    lower = np.where(np.isfinite(e), np.maximum(e - width, a_min), a_min)
    upper = np.where(np.isfinite(e), np.minimum(e + width, a_max), a_max)
    empty = lower > upper
    if empty.any():
        e2 = np.atleast_2d(e)
        cols = np.flatnonzero(np.atleast_2d(empty).any(axis=0))
        names = [muscles[j] if muscles is not None else f"muscle {j}" for j in cols]
        counts = [int(np.atleast_2d(empty)[:, j].sum()) for j in cols]
        warnings.warn(f"EMG excitation outside [{a_min - width:g}, {a_max + width:g}] for "
                      f"{', '.join(f'{n} ({c} frames, max {np.nanmax(e2[:, j]):.3g})' for n, c, j in zip(names, counts, cols))}"
                      f"; its bounds collapse to the nearest limit. Check the EMG normalisation.",
                      UserWarning, stacklevel=2)
        hi = np.where(np.isfinite(e), e, 0.0) > a_max
        lower = np.where(empty, np.where(hi, a_max, a_min), lower)
        upper = np.where(empty, np.where(hi, a_max, a_min), upper)
    return lower, upper


def _check_frame(R, F_active, F_passive, tau, lower, upper):
    R = np.atleast_2d(np.asarray(R, dtype=float))
    n, k = R.shape
    Fa = np.broadcast_to(np.asarray(F_active, dtype=float), (n,))
    Fp = np.broadcast_to(np.asarray(F_passive, dtype=float), (n,))
    tau = np.broadcast_to(np.asarray(tau, dtype=float), (k,))
    lo = np.broadcast_to(np.asarray(lower, dtype=float), (n,))
    hi = np.broadcast_to(np.asarray(upper, dtype=float), (n,))
    for name, v in (("R", R), ("F_active", Fa), ("F_passive", Fp), ("tau", tau), ("lower", lo), ("upper", hi)):
        if not np.all(np.isfinite(v)):
            raise InputError(f"static optimization: {name} has NaN/inf entries {np.argwhere(~np.isfinite(v))[:3].tolist()}.")
    if np.any(lo > hi):
        j = int(np.argmax(lo > hi))
        raise InputError(f"static optimization: muscle {j} has lower bound {lo[j]:g} > upper bound {hi[j]:g}.")
    return R, Fa, Fp, tau, lo, hi


def static_optimization_frame(R, F_active, F_passive, tau, lower=A_MIN, upper=A_MAX, *,
                              reserve_weight: float | None = DEFAULT_RESERVE_WEIGHT,
                              reserve_optimal_force: float = DEFAULT_RESERVE_OPTIMAL_FORCE,
                              multipliers0=None, tol: float = 1e-9, max_iterations: int = 60,
                              exponent: float = 2.0, x0=None) -> StaticOptimizationFrame:
    """Solve one frame (see the module docstring). R (n, k); F_active, F_passive, lower, upper (n,); tau (k,).

    tol: accepted moment residual [N·m], relative to max(1, |τ − Rᵀ F_passive|).
    multipliers0: the previous frame's `multipliers` (warm start); None starts from the unbounded solution.
    exponent: p of the activation cost Σ a^p (2: the QP below; otherwise SLSQP, warm-started from ``x0``, the
    previous frame's [activations; reserves]).
    """
    R, Fa, Fp, tau, lo, hi = _check_frame(R, F_active, F_passive, tau, lower, upper)
    if exponent != 2.0:
        return _power_frame(R, Fa, Fp, tau, lo, hi, float(exponent), reserve_weight, reserve_optimal_force, tol, x0)
    n, k = R.shape
    with_reserves = reserve_weight is not None
    if with_reserves and not (reserve_weight > 0 and reserve_optimal_force > 0):
        raise InputError(f"reserve_weight {reserve_weight!r} and reserve_optimal_force {reserve_optimal_force!r} "
                         f"must be positive (or reserve_weight=None for no reserves).")
    B = R.T * Fa  # (k, n) moment per unit activation
    b = tau - R.T @ Fp
    if with_reserves:
        A = np.hstack([B, np.eye(k)])
        c = np.concatenate([np.ones(n), np.full(k, reserve_weight / reserve_optimal_force ** 2)])
        l = np.concatenate([lo, np.full(k, -np.inf)])
        u = np.concatenate([hi, np.full(k, np.inf)])
    else:
        A, c, l, u = B, np.ones(n), lo, hi
    inv2c = 0.5 / c
    atol = tol * max(1.0, float(np.max(np.abs(b))) if k else 1.0)

    def primal(lam):
        z = (A.T @ lam) * inv2c
        x = np.clip(z, l, u)
        return x, (z > l) & (z < u)

    J_full = (A * inv2c) @ A.T
    mu = 1e-12 * max(1.0, float(np.max(np.diag(J_full)))) if k else 0.0
    if multipliers0 is None:
        lam = np.linalg.solve(J_full + mu * np.eye(k), b) if k else np.zeros(0)
    else:
        lam = np.array(multipliers0, dtype=float)
    x, free = primal(lam)
    g = b - A @ x
    it, converged = 0, bool(np.max(np.abs(g), initial=0.0) <= atol)
    while not converged and it < max_iterations:
        it += 1
        J = (A * (free * inv2c)) @ A.T
        d = np.linalg.solve(J + mu * np.eye(k), g)
        t = _exact_line_search(A.T @ lam * inv2c, (A.T @ d) * inv2c, l, u, A, b, d, c)
        if t is None or t <= 0:  # dual unbounded along d (infeasible without reserves) or no ascent
            break
        lam = lam + t * d
        x, free = primal(lam)
        g = b - A @ x
        converged = bool(np.max(np.abs(g)) <= atol)
    solver, message = "dual-newton", ""
    if not converged:
        x, lam, solver, converged, message = _fallback(A, b, c, l, u, x, atol, with_reserves, n)
    a = x[:n]
    r = x[n:] if with_reserves else np.zeros(k)
    forces = Fa * a + Fp
    moments = R.T @ forces
    residual = tau - moments - r
    cost = float(a @ a + (reserve_weight * np.sum((r / reserve_optimal_force) ** 2) if with_reserves else 0.0))
    return StaticOptimizationFrame(a, r, forces, moments, residual, cost, converged, it, np.asarray(lam), solver,
                                   message)


def _exact_line_search(z0, w, l, u, A, b, d, c):
    """argmax_t≥0 q(λ + t d) for the piecewise-quadratic dual: q'(t) = dᵀ(b − A x(t)), x(t) = clip(z0 + t w, l, u),
    is piecewise linear and non-increasing in t; find its zero between consecutive breakpoints (exactly).
    Returns None if q' stays positive with zero slope (the dual is unbounded: the moments are infeasible)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        tl = (l - z0) / w
        tu = (u - z0) / w
    br = np.concatenate([tl, tu])
    br = np.unique(br[np.isfinite(br) & (br > 0)])
    db = float(d @ b)
    v = A.T @ d  # q'(t) = dᵀb − vᵀ x(t)
    if br.size:
        X = np.clip(z0[None, :] + br[:, None] * w[None, :], l, u)
        qp = db - X @ v
        k = int(np.argmax(qp <= 0)) if np.any(qp <= 0) else -1
    else:
        qp, k = np.zeros(0), -1
    q0 = db - float(v @ np.clip(z0, l, u))
    if q0 <= 0:
        return 0.0
    if k >= 0:
        ta, qa = (0.0, q0) if k == 0 else (float(br[k - 1]), float(qp[k - 1]))
        tb, qb = float(br[k]), float(qp[k])
        return ta + qa * (tb - ta) / (qa - qb) if qa > qb else tb
    t_last = float(br[-1]) if br.size else 0.0
    q_last = float(qp[-1]) if br.size else q0
    z_last = z0 + (t_last + 1.0) * w  # which variables are free beyond the last breakpoint
    free = (z_last > l) & (z_last < u)
    slope = float(np.sum(free * v * w))  # −d/dt q'(t) beyond the last breakpoint
    if slope <= 0:
        return None
    return t_last + q_last / slope


def _fallback(A, b, c, l, u, x0, atol, with_reserves, n):
    """SLSQP re-solve (with reserves always feasible); without reserves first test feasibility by bounded LSQ."""
    from scipy.optimize import lsq_linear, minimize

    lam = np.zeros(len(b))
    if not with_reserves:
        ls = lsq_linear(A, b, bounds=(l, u), method="bvls")
        worst = float(np.max(np.abs(A @ ls.x - b), initial=0.0))
        if worst > atol:
            return (ls.x, lam, "lsq (infeasible)", False,
                    f"the muscles cannot produce the moments within their bounds (closest: residual {worst:.3g} "
                    f"N·m); add reserves (reserve_weight) or widen the bounds.")
        x0 = ls.x
    bounds = [(None if not np.isfinite(lo) else lo, None if not np.isfinite(hi) else hi) for lo, hi in zip(l, u)]
    res = minimize(lambda x: float(c @ (x * x)), np.clip(x0, l, u), jac=lambda x: 2 * c * x, method="SLSQP",
                   bounds=bounds, constraints=[{"type": "eq", "fun": lambda x: A @ x - b, "jac": lambda x: A}],
                   options={"ftol": 1e-14, "maxiter": 500})
    x = np.clip(res.x, l, u)
    ok = bool(np.max(np.abs(A @ x - b), initial=0.0) <= max(atol, 1e-6))
    return x, lam, "slsqp", ok, "" if ok else f"SLSQP: {res.message}"


def _power_frame(R, Fa, Fp, tau, lo, hi, p, reserve_weight, reserve_optimal_force, tol, x0):
    """One frame of min Σ a^p + w Σ (r/r_opt)² s.t. Rᵀ(F_active ⊙ a + F_passive) + r = τ, lo ≤ a ≤ hi (p > 1,
    lo ≥ 0: convex), by SLSQP with analytic gradients; without reserves an infeasible frame is reported as such."""
    from scipy.optimize import lsq_linear, minimize

    if not p > 1.0:
        raise InputError(f"static optimization: the activation cost exponent must be > 1 (convex), got {p:g}.")
    if np.any(lo < 0):
        raise InputError(f"static optimization: an activation cost a^{p:g} needs lower bounds >= 0, got {lo.min():g}.")
    n, k = R.shape
    B = R.T * Fa
    b = tau - R.T @ Fp
    with_reserves = reserve_weight is not None
    cr = reserve_weight / reserve_optimal_force ** 2 if with_reserves else 0.0
    A = np.hstack([B, np.eye(k)]) if with_reserves else B
    l = np.concatenate([lo, np.full(k, -np.inf)]) if with_reserves else lo
    u = np.concatenate([hi, np.full(k, np.inf)]) if with_reserves else hi
    atol = tol * max(1.0, float(np.max(np.abs(b))) if k else 1.0)
    if x0 is None or len(x0) != len(l):
        x0 = lsq_linear(A, b, bounds=(l, u), method="bvls").x
    pos = lambda x: np.maximum(x[:n], 0.0)  # noqa: E731  (= a on the feasible set; SLSQP may step just outside)
    cost = lambda x: float(np.sum(pos(x) ** p) + cr * np.sum(x[n:] ** 2))  # noqa: E731
    grad = lambda x: np.concatenate([p * pos(x) ** (p - 1.0), 2.0 * cr * x[n:]])  # noqa: E731
    bounds = [(lo_i, None if not np.isfinite(hi_i) else hi_i) if np.isfinite(lo_i) else (None, None)
              for lo_i, hi_i in zip(l, u)]
    res = minimize(cost, np.clip(x0, l, u), jac=grad, method="SLSQP", bounds=bounds,
                   constraints=[{"type": "eq", "fun": lambda x: A @ x - b, "jac": lambda x: A}],
                   options={"ftol": 1e-15, "maxiter": 500})
    x = np.clip(res.x, l, u)
    worst = float(np.max(np.abs(A @ x - b), initial=0.0))
    ok = worst <= max(atol, 1e-6)
    a = x[:n]
    r = x[n:] if with_reserves else np.zeros(k)
    forces = Fa * a + Fp
    moments = R.T @ forces
    return StaticOptimizationFrame(a, r, forces, moments, tau - moments - r, cost(x), ok, int(res.nit), np.zeros(k),
                                   "slsqp (a^p)", "" if ok else f"SLSQP: {res.message} (residual {worst:.3g} N·m)")


def reachable_bounds(a_prev, dt: float, lower, upper, tau_act, tau_deact) -> tuple[np.ndarray, np.ndarray]:
    """[lower, upper] ∩ the activations reachable from ``a_prev`` in ``dt`` (full excitation 0 or 1 over the step,
    ``activation_step``; module docstring); where they do not overlap, the reachable end nearest to the band."""
    from drake_limb.muscles.activation import activation_step

    if not dt > 0:
        raise InputError(f"static optimization: frame times must increase (a step of {dt!r} s).")
    a_prev = np.asarray(a_prev, dtype=float)
    fall = activation_step(np.zeros_like(a_prev), a_prev, dt, tau_act, tau_deact)
    rise = activation_step(np.ones_like(a_prev), a_prev, dt, tau_act, tau_deact)
    lower, upper = np.broadcast_to(lower, a_prev.shape), np.broadcast_to(upper, a_prev.shape)
    lo, hi = np.maximum(lower, fall), np.minimum(upper, rise)
    apart = lo > hi  # the band lies wholly above (below) what is reachable: the nearest reachable end
    lo = np.where(apart, np.where(lower > rise, rise, fall), lo)
    return lo, np.where(apart, lo, hi)


def static_optimization(R, F_active, F_passive, tau, lower=A_MIN, upper=A_MAX, *,
                        reserve_weight: float | None = DEFAULT_RESERVE_WEIGHT,
                        reserve_optimal_force: float = DEFAULT_RESERVE_OPTIMAL_FORCE,
                        time=None, muscles: Sequence[str] | None = None, coordinates: Sequence[str] | None = None,
                        reserve_report: float = DEFAULT_RESERVE_REPORT, tol: float = 1e-9,
                        exponent: float = 2.0, activation_dynamics=None) -> StaticOptimizationResult:
    """Solve T frames, warm-starting each from the previous frame's multipliers.

    R (T, n, k) or (n, k) for constant moment arms; F_active, F_passive (T, n) or (n,); tau (T, k);
    lower, upper (T, n), (n,) or scalars (e.g. from `emg_bounds`). Frames whose reserves exceed `reserve_report`
    [N·m] are listed in `reserve_frames` and summarised in one UserWarning (coordinate, worst time and value);
    failed frames (no reserves, infeasible) likewise. ``exponent``: p of the activation cost Σ a^p (module
    docstring). ``activation_dynamics`` (τ_act, τ_deact) [s], scalars or (n,): each frame's bounds narrowed to the
    activations reachable from the previous frame's (module docstring; needs ``time``).
    """
    tau = np.atleast_2d(np.asarray(tau, dtype=float))
    T, k = tau.shape
    R = np.asarray(R, dtype=float)
    if R.ndim == 2:
        R = np.broadcast_to(R, (T,) + R.shape)
    if R.ndim != 3 or R.shape[0] != T or R.shape[2] != k:
        raise InputError(f"static optimization: R must be (T={T}, n, k={k}) or (n, k), got {np.shape(R)}.")
    n = R.shape[1]

    def per_frame(v, what):
        v = np.asarray(v, dtype=float)
        try:
            return np.broadcast_to(v, (T, n))
        except ValueError:
            raise InputError(f"static optimization: {what} must be (T={T}, n={n}), (n,) or scalar, got "
                             f"{v.shape}.") from None

    Fa, Fp, lo, hi = (per_frame(v, w) for v, w in ((F_active, "F_active"), (F_passive, "F_passive"),
                                                   (lower, "lower"), (upper, "upper")))
    if activation_dynamics is not None and time is None:
        raise InputError("static optimization: activation_dynamics needs the frames' times (time=...).")
    time = np.arange(T, dtype=float) if time is None else np.asarray(time, dtype=float)
    muscles = tuple(muscles) if muscles is not None else tuple(f"muscle {i}" for i in range(n))
    coordinates = tuple(coordinates) if coordinates is not None else tuple(f"coordinate {j}" for j in range(k))
    out = {key: np.zeros((T, m)) for key, m in (("a", n), ("r", k), ("f", n), ("mom", k), ("res", k))}
    cost, success, iters = np.zeros(T), np.zeros(T, dtype=bool), np.zeros(T, dtype=int)
    lam, x_prev = None, None
    for t in range(T):
        lo_t, hi_t = lo[t], hi[t]
        if activation_dynamics is not None and t > 0:
            lo_t, hi_t = reachable_bounds(out["a"][t - 1], time[t] - time[t - 1], lo_t, hi_t, *activation_dynamics)
        fr = static_optimization_frame(R[t], Fa[t], Fp[t], tau[t], lo_t, hi_t, reserve_weight=reserve_weight,
                                       reserve_optimal_force=reserve_optimal_force, multipliers0=lam, tol=tol,
                                       exponent=exponent, x0=x_prev)
        if fr.solver == "dual-newton":
            lam = fr.multipliers
        x_prev = np.concatenate([fr.activations, fr.reserves]) if reserve_weight is not None else fr.activations
        out["a"][t], out["r"][t], out["f"][t] = fr.activations, fr.reserves, fr.muscle_forces
        out["mom"][t], out["res"][t] = fr.muscle_moments, fr.residual
        cost[t], success[t], iters[t] = fr.cost, fr.success, fr.iterations
    big = np.abs(out["r"]) > reserve_report
    reserve_frames = np.flatnonzero(big.any(axis=1))
    if reserve_frames.size:
        parts = []
        for j in np.flatnonzero(big.any(axis=0)):
            w = int(np.argmax(np.abs(out["r"][:, j])))
            parts.append(f"{coordinates[j]} in {int(big[:, j].sum())} frames (worst {out['r'][w, j]:.3g} N·m at "
                         f"t = {time[w]:g} s)")
        warnings.warn(f"static optimization needed reserve torques above {reserve_report:g} N·m: "
                      f"{'; '.join(parts)}. The muscles cannot balance those moments within their bounds.",
                      UserWarning, stacklevel=2)
    if not success.all():
        bad = np.flatnonzero(~success)
        warnings.warn(f"static optimization failed in {bad.size} of {T} frames (first at t = {time[bad[0]]:g} s, "
                      f"residual {np.abs(out['res'][bad[0]]).max():.3g} N·m); add reserves or widen the bounds.",
                      UserWarning, stacklevel=2)
    return StaticOptimizationResult(time, muscles, coordinates, out["a"], out["r"], out["f"], out["mom"],
                                    out["res"], cost, success, iters, reserve_frames)
