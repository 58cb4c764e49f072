"""Trapezoidal direct collocation of a muscle-driven tracking problem with implicit multibody dynamics.

Transcription (trapezoidal rule on N knots t_0 … t_{N−1}, intervals h_i = t_{i+1} − t_i):

    variables per knot i:  q_i, v_i, v̇_i (tracked coordinates, k each), activations a_i, excitations u_i
                           (n muscles each), reserve torques r_i (k; fixed at 0 when reserves are disabled)
    q_{i+1} − q_i = h_i/2 (v_i + v_{i+1})                       (linear)
    v_{i+1} − v_i = h_i/2 (v̇_i + v̇_{i+1})                       (linear)
    a_{i+1} − a_i = h_i/2 (f(u_i, a_i) + f(u_{i+1}, a_{i+1}))   f: De Groote 2016 smooth activation dynamics
    e(q_i, v_i, v̇_i, a_i, r_i; t_i) = 0                         implicit dynamics at every knot (``KnotDynamics``)
    a_lo ≤ a_i, u_i ≤ a_hi,  q_lo ≤ q_i ≤ q_hi,  |r_i| ≤ r_max
    min  Σ_i w_i [Σ_m a_im² + w_q Σ_j (q_ij − q_ref,ij)² + w_r Σ_j r_ij² + w_u Σ_m (u_im − a_im)²]
         (trapezoid weights w_i ≈ ∫ dt; the small w_u term is stated in ``CollocationWeights``)
       + Σ_i w_i [w_v Σ_j (v_ij − v_ref,ij)² + w_e Σ_m u_im² + w_F/(m g) Σ_groups |P (F_g(q_i, v_i) − F_ref,g,i)|²]
         (optional terms, zero by default, for OpenSim Moco's MocoTrack problems: speed tracking, control effort
          on the excitations, and contact-force tracking of MocoContactTrackingGoal with F_g the sum of the
          group's smooth sphere contact forces on the feet, P the projection onto a plane, m g the body weight)
    optional endpoint equalities X_0[j] = X_{N−1}[j'] (``add_endpoint_equalities``: periodicity / left-right
    symmetry of a half gait cycle, as MocoPeriodicityGoal), linear.

Elastic tendon (``KnotDynamics(tendon="elastic")``; De Groote et al. 2016's implicit formulation, METHODS §6):
per muscle also the normalized tendon force F̃ᵀ_i (state) and its rate dF̃ᵀ_i (a variable, scaled as De Groote:
s_i = dF̃ᵀ_i / 10), with
    F̃ᵀ_{i+1} − F̃ᵀ_i = h_i/2 (dF̃ᵀ_i + dF̃ᵀ_{i+1})                (linear)
    R(l_MT(q_i), v_MT(q_i, v_i), a_i, F̃ᵀ_i, dF̃ᵀ_i) = 0           fiber equilibrium at every knot
    R = F̃ᵀ − (a f_L(l̃_M) f_V(ṽ_M) + f_PE(l̃_M) + β ṽ_M) cos α,  l̃_M, ṽ_M through l_T = l_TS f_T⁻¹(F̃ᵀ)
    (``partials.elastic_tendon_partials``: the curves ``drake_limb.muscles.elastic_tendon`` simulates with),
    0 ≤ F̃ᵀ ≤ 5 (OpenSim's bounds; the simulation clamps f_T at 0 below slack), |dF̃ᵀ| ≤ 100 /s,
and the muscle force in the dynamics residual is F_max F̃ᵀ (the residual's muscle variable is F̃ᵀ instead of a);
cost + Σ_i w_i w_dF Σ_m (dF̃ᵀ_im/10)² (``CollocationWeights.tendon_force_rate``). The equilibrium rows' Jacobian
pattern is declared as well (row m: the coordinates muscle m's path depends on, and its own a, F̃ᵀ, dF̃ᵀ).

Prescribed coordinates are not variables: their q, v, v̇ per knot are given (known functions of time), and
their equations of motion are not enforced (the prescribed motion supplies whatever they need, reported).

Constraint Jacobians are hand-assembled (``KnotDynamics``, ``partials``) and handed to Drake through AutoDiffXd
outputs: a Python constraint evaluates floats, then returns value + J·(input derivatives). Their structural zeros
are declared (``SetGradientSparsityPattern``: the activation defects are diagonal per muscle, the dynamics rows
depend only on the muscles crossing their coordinate), so the solvers see 6125 instead of 22958 Jacobian nonzeros
on the 13-knot Moco walking problem. The GRF cost and the dynamics constraint of a knot share one cached contact
evaluation with its partials (``PlantContacts.evaluate``; Drake evaluates costs and constraints separately).
IPOPT option ``spral_scaling = mc64`` (see ``_options``).
The dynamics residual enters scaled by 1/torque_scale; violations are reported unscaled [N·m].
"""

from __future__ import annotations

import re
import tempfile
import time as wall
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff
from pydrake.solvers import IpoptSolver, MathematicalProgram, SnoptSolver, SolverOptions

from drake_limb.errors import InputError
from drake_limb.optimization.knot_dynamics import KnotDynamics
from drake_limb.optimization.partials import activation_dynamics_partials

SOLVERS = ("snopt", "ipopt")


def check_reference_in_range(names, times, q_reference, lo, hi, tolerance: float = 1e-6) -> None:
    """Refuse a tracking reference outside the coordinates' ranges (the collocation bounds q by them, so such a
    reference cannot be tracked and, with prescribed kinematics, is infeasible): InputError naming the coordinate,
    the first knot time, the value and the range [deg]."""
    q = np.asarray(q_reference, dtype=float)
    for j, name in enumerate(names):
        out = np.flatnonzero((q[:, j] < lo[j] - tolerance) | (q[:, j] > hi[j] + tolerance))
        if out.size:
            i = out[0]
            raise InputError(f"the reference {name} = {np.degrees(q[i, j]):.2f} deg at t = {times[i]:.3f} s "
                             f"({out.size} of {len(q)} knots) is outside the coordinate's range "
                             f"[{np.degrees(lo[j]):.2f}, {np.degrees(hi[j]):.2f}] deg: choose a window inside the "
                             f"range, or widen the range in the model if the motion is real")


@dataclass(frozen=True)
class CollocationWeights:
    """Cost weights: activation (per a²), tracking w_q [1/rad²] (per (q − q_ref)²), reserve w_r [1/(N·m)²],
    excitation w_u (per (u − a)²).

    The excitation term is an addition to METHODS §6's cost, stated: the cost has no u, and the trapezoidal
    activation defect leaves a null mode (f(u_i, a_i) = −f(u_{i+1}, a_{i+1}): u rings about a at constant a),
    which w_u = 1e-3 removes; it is zero at any steady state (u = a) and reported as its own term.
    The elastic tendon's defect F̃ᵀ_{i+1} − F̃ᵀ_i = h/2 (dF̃ᵀ_i + dF̃ᵀ_{i+1}) has the same mode (dF̃ᵀ alternating at
    constant F̃ᵀ; with two synergists their forces then alternate in antiphase): w_dF = 0.01 on the scaled rate
    (dF̃ᵀ/10)², the weight and scaling of De Groote et al.'s own solver (KULeuvenNeuromechanics
    MuscleRedundancySolver, ``w2 = 0.01``, ``scaling.dFTtilde = 10``), also reported as its own term."""

    activation: float = 1.0
    tracking: float = 1.0e3
    reserve: float = 1.0
    excitation: float = 1.0e-3
    speed_tracking: float = 0.0   # w_v [s²/rad²] per (v − v_ref)²
    excitation_effort: float = 0.0  # w_e per u²
    grf_tracking: float = 0.0     # w_F [1/N] per |ΔF|² / (m g)
    tendon_force_rate: float = 0.01  # w_dF per (dF̃ᵀ/10)² (elastic tendon only; see below)


@dataclass
class CollocationSolution:
    """The solved trajectory (knot values) and the solver's report."""

    times: np.ndarray
    tracked: list[str]
    muscles: list[str]
    q: np.ndarray             # (N, k) tracked coordinates
    v: np.ndarray
    vdot: np.ndarray
    activation: np.ndarray    # (N, n)
    excitation: np.ndarray
    reserve: np.ndarray       # (N, k) [N m]
    muscle_force: np.ndarray  # (N, n) [N]
    norm_fiber_length: np.ndarray
    muscle_moment: np.ndarray     # (N, k) [N m]
    inverse_dynamics: np.ndarray  # (N, k) [N m]: what the muscles + reserves must supply
    q_full: np.ndarray        # (N, nq) plant positions (prescribed + tracked)
    v_full: np.ndarray
    solver: str
    status: str
    success: bool
    iterations: int | None    # IPOPT's iteration count (not available from Drake's SNOPT wrapper)
    function_evaluations: int | None  # evaluations of all constraints (both solvers)
    solve_time: float
    objective: float
    objective_terms: dict
    max_violation: dict
    violations: list = field(default_factory=list)  # the worst constraint per group (descending)
    contact_force: np.ndarray | None = None  # (N, groups, 3) [N] summed smooth-contact force per group
    tendon: str = "rigid"
    # elastic tendon only (None for the rigid tendon): F̃ᵀ (N, n), dF̃ᵀ [1/s], fiber length l_M [m], ṽ_M
    norm_tendon_force: np.ndarray | None = None
    norm_tendon_force_rate: np.ndarray | None = None
    fiber_length: np.ndarray | None = None
    norm_fiber_velocity: np.ndarray | None = None

    def report(self) -> dict:
        return {"solver": self.solver, "tendon": self.tendon, "status": self.status, "success": self.success,
                "iterations": self.iterations, "function_evaluations": self.function_evaluations,
                "solve_time_s": self.solve_time, "objective": self.objective,
                "objective_terms": self.objective_terms, "max_violation": self.max_violation,
                "largest_violations": self.violations[:5], "knots": len(self.times)}


def _autodiff_out(x, value: np.ndarray, J: np.ndarray):
    """Return floats for float input, else AutoDiffXd with gradient J · ∂x."""
    if x.dtype != object:
        return value
    return InitializeAutoDiff(value.reshape(-1, 1), J @ ExtractGradient(x)).ravel()


class TrapezoidalTracking:
    """Build the MathematicalProgram of the module docstring.

    Args:
        dynamics: the knot residual (plant, tracked coordinates, muscles, ground-force body).
        times: knot times (N,).
        q_full, v_full, vdot_full: (N, nq/nv) plant vectors per knot; the prescribed entries are used as given,
            the tracked entries only as a default initial guess.
        q_reference: (N, k) tracking target of the tracked coordinates (ignored when weights.tracking = 0).
        grf: (N, 9) measured ground force rows per knot, or None.
        tau_act, tau_deact: (n,) activation time constants [s].
        activation_bounds: (lo, hi) for a and u.
        reserve_bound: |r| ≤ reserve_bound [N m]; None disables the reserves (r ≡ 0).
        q_bounds: (lo (k,), hi (k,)) or None.
        boundary: optional {"initial"|"final": {"q": (k,), "v": (k,), "vdot": (k,)}} fixed boundary values
            (zero ``v`` and ``vdot``: the motion starts or ends from a static hold). A boundary ``q`` outside
            ``q_bounds`` is refused before solving (InputError naming the coordinate).
        torque_scale: the dynamics residual is divided by it [N m].
        reserve_bound may also be a (k,) array (0 = no reserve on that coordinate).
        v_reference: (N, k) speed target (with weights.speed_tracking).
        grf_reference: (N, G, 3) contact-force target per group [N]; grf_groups: G lists of contact indices of
            ``dynamics.contacts``; grf_normalization: m g [N]; grf_plane_normal: the error is projected onto the
            plane normal to it (MocoContactTrackingGoal "plane" projection).
        activation_smoothing: b of the activation dynamics' tanh switch (10; OpenSim 4.6's DeGrooteFregly2016Muscle
            ``activation_dynamics_smoothing`` defaults to 0.1).
        tendon_force_bounds: (lo, hi) of F̃ᵀ; tendon_force_rate_bound: |dF̃ᵀ| ≤ it [1/s] (elastic tendon only).
    """

    FORCE_RATE_SCALE = 10.0   # s = dF̃ᵀ / 10 (De Groote et al. 2016's scaling of the tendon force derivative)

    def __init__(self, dynamics: KnotDynamics, times, q_full, v_full, vdot_full, q_reference, *, grf=None,
                 tau_act=None, tau_deact=None, weights: CollocationWeights = CollocationWeights(),
                 activation_bounds=(0.02, 1.0), reserve_bound: float | None = 100.0, q_bounds=None,
                 boundary: dict | None = None, torque_scale: float = 10.0, muscles: list[str] | None = None,
                 v_reference=None, grf_reference=None, grf_groups=None, grf_normalization: float = 1.0,
                 grf_plane_normal=(0.0, 0.0, 1.0), activation_smoothing: float = 10.0,
                 tendon_force_bounds=(0.0, 5.0), tendon_force_rate_bound: float = 100.0):
        self.dyn = dynamics
        self.times = np.asarray(times, dtype=float)
        N = len(self.times)
        if N < 2 or np.any(np.diff(self.times) <= 0):
            raise InputError("collocation needs at least 2 strictly increasing knot times")
        k, n = dynamics.k, dynamics.n_muscles
        self.k, self.n, self.N = k, n, N
        self.q_full = np.array(q_full, dtype=float)
        self.v_full = np.array(v_full, dtype=float)
        self.vdot_full = np.array(vdot_full, dtype=float)
        self.q_reference = np.asarray(q_reference, dtype=float)
        self.grf = None if grf is None else np.asarray(grf, dtype=float)
        self.weights = weights
        self.activation_bounds = tuple(float(b) for b in activation_bounds)
        self.reserve_bound = reserve_bound
        self.v_reference = None if v_reference is None else np.asarray(v_reference, dtype=float)
        self.grf_reference = None if grf_reference is None else np.asarray(grf_reference, dtype=float)
        self.grf_groups = [list(g) for g in (grf_groups or [])]
        self.grf_normalization = float(grf_normalization)
        nrm = np.asarray(grf_plane_normal, dtype=float)
        self.grf_projection = np.eye(3) - np.outer(nrm, nrm) / float(nrm @ nrm)
        if weights.speed_tracking and self.v_reference is None:
            raise InputError("weights.speed_tracking needs v_reference")
        if weights.grf_tracking and (self.grf_reference is None or not self.grf_groups
                                     or dynamics.contacts is None):
            raise InputError("weights.grf_tracking needs grf_reference, grf_groups and contacts in the dynamics")
        self.torque_scale = float(torque_scale)
        self.muscles = list(muscles) if muscles is not None else [f"muscle_{i}" for i in range(n)]
        self.tau_act = np.broadcast_to(np.asarray(0.01 if tau_act is None else tau_act, dtype=float), (n,))
        self.tau_deact = np.broadcast_to(np.asarray(0.04 if tau_deact is None else tau_deact, dtype=float), (n,))
        self.activation_smoothing = float(activation_smoothing)   # b of the De Groote tanh switch
        self.h = np.diff(self.times)
        w = np.zeros(N)
        w[:-1] += self.h / 2
        w[1:] += self.h / 2
        self.quad_weights = w
        self.evaluations = 0           # knot-dynamics evaluations
        self.function_evaluations = 0  # evaluations of the whole problem (counted at knot 0)

        prog = self.prog = MathematicalProgram()
        self.Q = prog.NewContinuousVariables(N, k, "q")
        self.V = prog.NewContinuousVariables(N, k, "v")
        self.Vd = prog.NewContinuousVariables(N, k, "vdot")
        self.A = prog.NewContinuousVariables(N, n, "a") if n else np.zeros((N, 0), dtype=object)
        self.U = prog.NewContinuousVariables(N, n, "u") if n else np.zeros((N, 0), dtype=object)
        self.R = prog.NewContinuousVariables(N, k, "r")
        self.elastic = bool(getattr(dynamics, "elastic", False))
        self.tendon_force_bounds = tuple(float(b) for b in tendon_force_bounds)
        self.tendon_force_rate_bound = float(tendon_force_rate_bound)
        if self.elastic:
            self.FT = prog.NewContinuousVariables(N, n, "ft")     # F̃ᵀ
            self.S = prog.NewContinuousVariables(N, n, "dft_s")   # dF̃ᵀ / FORCE_RATE_SCALE
        else:
            self.FT = self.S = np.zeros((N, 0), dtype=object)
        self._bindings = []  # (group, knot, binding, scale, labels)

        # Variable scaling (SNOPT and IPOPT honour it): speeds ~ 5 rad/s, accelerations ~ 50 rad/s².
        for i in range(N):
            for j in range(k):
                prog.SetVariableScaling(self.V[i, j], 5.0)
                prog.SetVariableScaling(self.Vd[i, j], 50.0)
                prog.SetVariableScaling(self.R[i, j], 10.0)

        # Kinematic defects (linear).
        for i in range(N - 1):
            hi = self.h[i]
            for j in range(k):
                b = prog.AddLinearEqualityConstraint(
                    np.array([[1.0, -1.0, -hi / 2, -hi / 2]]), np.zeros(1),
                    [self.Q[i + 1, j], self.Q[i, j], self.V[i, j], self.V[i + 1, j]])
                self._bindings.append(("q_defect", i, b, 1.0, [dynamics.tracked[j]]))
                b = prog.AddLinearEqualityConstraint(
                    np.array([[1.0, -1.0, -hi / 2, -hi / 2]]), np.zeros(1),
                    [self.V[i + 1, j], self.V[i, j], self.Vd[i, j], self.Vd[i + 1, j]])
                self._bindings.append(("v_defect", i, b, 1.0, [dynamics.tracked[j]]))
        # Activation defects (nonlinear, per interval).
        for i in range(N - 1) if n else ():
            vars_ = np.concatenate([self.A[i], self.U[i], self.A[i + 1], self.U[i + 1]])
            b = prog.AddConstraint(self._activation_defect(i), np.zeros(n), np.zeros(n), vars_,
                                   description=f"activation_defect_{i}")
            # row m depends on a_i[m], u_i[m], a_{i+1}[m], u_{i+1}[m] only (diagonal blocks)
            b.evaluator().SetGradientSparsityPattern([(m, c * n + m) for m in range(n) for c in range(4)])
            self._bindings.append(("activation_defect", i, b, 1.0, self.muscles))
        # Elastic tendon: tendon-force defects (linear) and the fiber equilibrium per knot.
        if self.elastic:
            c = self.FORCE_RATE_SCALE
            eye = np.eye(n)
            for i in range(N - 1):
                hi = self.h[i]
                b = prog.AddLinearEqualityConstraint(
                    np.hstack([eye, -eye, -hi / 2 * c * eye, -hi / 2 * c * eye]), np.zeros(n),
                    np.concatenate([self.FT[i + 1], self.FT[i], self.S[i], self.S[i + 1]]))
                self._bindings.append(("tendon_force_defect", i, b, 1.0, self.muscles))
            for i in range(N):
                vars_ = np.concatenate([self.Q[i], self.V[i], self.A[i], self.FT[i], self.S[i]])
                b = prog.AddConstraint(self._fiber_equilibrium(i), np.zeros(n), np.zeros(n), vars_,
                                       description=f"fiber_equilibrium_{i}")
                b.evaluator().SetGradientSparsityPattern(dynamics.equilibrium_pattern())
                self._bindings.append(("fiber_equilibrium", i, b, 1.0, self.muscles))
        # Implicit dynamics per knot (muscle variable: a, or F̃ᵀ for the elastic tendon).
        M = self.FT if self.elastic else self.A
        for i in range(N):
            vars_ = np.concatenate([self.Q[i], self.V[i], self.Vd[i], M[i], self.R[i]])
            b = prog.AddConstraint(self._dynamics(i), np.zeros(k), np.zeros(k), vars_,
                                   description=f"dynamics_{i}")
            b.evaluator().SetGradientSparsityPattern(dynamics.jacobian_pattern())
            self._bindings.append(("dynamics", i, b, self.torque_scale, dynamics.tracked))

        # Bounds.
        lo, hi = self.activation_bounds
        if n:
            prog.AddBoundingBoxConstraint(lo, hi, self.A.ravel())
            prog.AddBoundingBoxConstraint(lo, hi, self.U.ravel())
        if self.elastic:
            prog.AddBoundingBoxConstraint(*self.tendon_force_bounds, self.FT.ravel())
            sb = self.tendon_force_rate_bound / self.FORCE_RATE_SCALE
            prog.AddBoundingBoxConstraint(-sb, sb, self.S.ravel())
        rb = np.broadcast_to(np.zeros(k) if reserve_bound is None else np.asarray(reserve_bound, dtype=float), (k,))
        for i in range(N):
            prog.AddBoundingBoxConstraint(-rb, rb, self.R[i])
        if q_bounds is not None:
            qlo, qhi = (np.asarray(b, dtype=float) for b in q_bounds)
            if weights.tracking > 0:  # a reference that is tracked (ignored at weight 0, e.g. a predictive guess)
                check_reference_in_range(dynamics.tracked, self.times, self.q_reference, qlo, qhi)
            for i in range(N):
                prog.AddBoundingBoxConstraint(qlo, qhi, self.Q[i])
        for where, row in (("initial", 0), ("final", N - 1)):
            spec = (boundary or {}).get(where)
            if spec is None:
                continue
            if q_bounds is not None and spec.get("q") is not None:
                for name, x, a, b in zip(dynamics.tracked, spec["q"], *q_bounds):
                    if not a - 1e-9 <= x <= b + 1e-9:
                        raise InputError(f"{where} {name} = {np.degrees(x):.2f} deg is outside the coordinate's "
                                         f"range [{np.degrees(a):.2f}, {np.degrees(b):.2f}] deg: move the pose "
                                         f"inside the range (or widen the range in the model)")
                spec = {**spec, "q": np.clip(spec["q"], *q_bounds)}  # (rounding of deg -> rad at a bound)
            for key, X in (("q", self.Q), ("v", self.V), ("vdot", self.Vd)):
                if spec.get(key) is not None:
                    val = np.asarray(spec[key], dtype=float)
                    b = prog.AddBoundingBoxConstraint(val, val, X[row])
                    self._bindings.append((f"{where}_{key}", row, b, 1.0, dynamics.tracked))

        # Cost: trapezoidal quadrature of Σa² + w_q Σ(q − q_ref)² + w_r Σ r².
        for i in range(N):
            wi = w[i]
            if n and weights.activation:
                prog.AddQuadraticCost(2 * wi * weights.activation * np.eye(n), np.zeros(n), self.A[i],
                                      is_convex=True)
            if weights.tracking:
                c = wi * weights.tracking
                prog.AddQuadraticCost(2 * c * np.eye(k), -2 * c * self.q_reference[i],
                                      c * float(self.q_reference[i] @ self.q_reference[i]), self.Q[i],
                                      is_convex=True)
            if n and weights.excitation:
                c = 2 * wi * weights.excitation
                prog.AddQuadraticCost(np.block([[c * np.eye(n), -c * np.eye(n)], [-c * np.eye(n), c * np.eye(n)]]),
                                      np.zeros(2 * n), np.concatenate([self.A[i], self.U[i]]), is_convex=True)
            if weights.reserve and reserve_bound is not None:
                prog.AddQuadraticCost(2 * wi * weights.reserve * np.eye(k), np.zeros(k), self.R[i], is_convex=True)
            if weights.speed_tracking:
                c = wi * weights.speed_tracking
                prog.AddQuadraticCost(2 * c * np.eye(k), -2 * c * self.v_reference[i],
                                      c * float(self.v_reference[i] @ self.v_reference[i]), self.V[i],
                                      is_convex=True)
            if n and weights.excitation_effort:
                prog.AddQuadraticCost(2 * wi * weights.excitation_effort * np.eye(n), np.zeros(n), self.U[i],
                                      is_convex=True)
            if weights.grf_tracking:
                prog.AddCost(self._grf_cost(i), np.concatenate([self.Q[i], self.V[i]]))
            if self.elastic and weights.tendon_force_rate:
                prog.AddQuadraticCost(2 * wi * weights.tendon_force_rate * np.eye(n), np.zeros(n), self.S[i],
                                      is_convex=True)

        # Default initial guess: the given tracked entries, activations at the lower bound.
        self.set_initial_guess(q=self.q_full[:, dynamics.qi], v=self.v_full[:, dynamics.vi],
                               vdot=self.vdot_full[:, dynamics.vi], a=np.full((N, n), max(lo, 0.05)),
                               u=np.full((N, n), max(lo, 0.05)), r=np.zeros((N, k)))
        if self.elastic:   # the static fiber–tendon equilibrium at that guess
            ft = self.equilibrium_tendon_force(np.full((N, n), max(lo, 0.05)))
            self.set_initial_guess(ft=ft, dft=np.gradient(ft, self.times, axis=0))

    def fix_kinematics(self, q, v, vdot=None) -> None:
        """Make the tracked coordinates follow q (N, k), v (N, k) exactly (bounds q_i = q, v_i = v): the muscle
        redundancy problem of De Groote et al. 2016 (activations and reserves only; v̇ by the defects).
        With ``vdot`` (N, k) also v̇_i = vdot and the kinematic defects are removed (as MocoInverse: q, q̇, q̈ are
        data; spline data meet the trapezoidal q defect only to O(h³), which made the problem infeasible)."""
        fixed = [("fixed_q", self.Q, q), ("fixed_v", self.V, v)]
        if vdot is not None:
            fixed.append(("fixed_vdot", self.Vd, vdot))
            for group, _, b, _, _ in self._bindings:
                if group in ("q_defect", "v_defect"):
                    self.prog.RemoveConstraint(b)
            self._bindings = [e for e in self._bindings if e[0] not in ("q_defect", "v_defect")]
        for i in range(self.N):
            for key, X, val in fixed:
                row = np.asarray(val, dtype=float)[i]
                b = self.prog.AddBoundingBoxConstraint(row, row, X[i])
                self._bindings.append((key, i, b, 1.0, self.dyn.tracked))
        self.set_initial_guess(q=q, v=v, vdot=vdot)

    def add_endpoint_equalities(self, pairs) -> None:
        """Linear equalities X_0[a] = X_{N−1}[b] for pairs (kind, a, b), kind in q, v, a, u, r; a, b are coordinate
        names (q, v, r) or muscle names (a, u). Periodicity: a = b; left-right symmetry of a half cycle: a = the
        mirror of b (MocoPeriodicityGoalPair(initial, final))."""
        table = {"q": (self.Q, self.dyn.tracked), "v": (self.V, self.dyn.tracked), "r": (self.R, self.dyn.tracked),
                 "a": (self.A, self.muscles), "u": (self.U, self.muscles)}
        if self.elastic:
            table["ft"] = (self.FT, self.muscles)
        for kind, first, last in pairs:
            if kind not in table:
                raise InputError(f"endpoint equality kind must be one of {sorted(table)}, got {kind!r}")
            X, names = table[kind]
            for nm in (first, last):
                if nm not in names:
                    raise InputError(f"endpoint equality: {nm!r} is not among the {kind} variables {names}")
            b = self.prog.AddLinearEqualityConstraint(np.array([[1.0, -1.0]]), np.zeros(1),
                                                      [X[0, names.index(first)], X[-1, names.index(last)]])
            self._bindings.append((f"endpoint_{kind}", 0, b, 1.0, [f"{first}(0)={last}(T)"]))

    def contact_group_forces(self, q_full, v_full) -> np.ndarray:
        """(G, 3) summed contact force on the spheres of each group [N] at full plant vectors."""
        st = self.dyn.contact_state(np.asarray(q_full, dtype=float), np.asarray(v_full, dtype=float))
        return np.array([st.force[g].sum(axis=0) for g in self.grf_groups]).reshape(-1, 3)

    def grf_cost(self, i, x, gradient=True):
        """w_i w_F/(m g) Σ_g |P(F_g − F_ref)|² at knot i for x = [q_i, v_i] (tracked), and its gradient
        2 w_i w_F/(m g) Σ_g (P(F_g − F_ref))ᵀ P [∂F_g/∂q, ∂F_g/∂v] from the contact partials of
        ``KnotDynamics.contact_state`` (the same cached evaluation as the knot's dynamics constraint)."""
        k = self.k
        scale = self.quad_weights[i] * self.weights.grf_tracking / self.grf_normalization
        qf, vf, _ = self._plant_vectors(i, x[:k], x[k:], np.zeros(k))
        st = self.dyn.contact_state(qf, vf, derivatives=gradient)
        P = self.grf_projection
        err = (np.array([st.force[g].sum(axis=0) for g in self.grf_groups]) - self.grf_reference[i]) @ P.T
        c = scale * float(np.sum(err * err))
        if not gradient:
            return c, None
        g = np.zeros(2 * k)
        for e, members in zip(err, self.grf_groups):
            dF = np.concatenate([st.d_force_dq[members].sum(axis=0), st.d_force_dv[members].sum(axis=0)], axis=1)
            g += 2 * scale * (e @ P) @ dF
        return c, g

    def _grf_cost(self, i):
        def cost(x):
            xv = ExtractValue(x).ravel() if x.dtype == object else np.asarray(x, dtype=float)
            c, g = self.grf_cost(i, xv, gradient=x.dtype == object)
            if g is None:
                return c
            return _autodiff_out(x, np.array([c]), g[None, :])[0]
        return cost

    # ---------------------------------------------------------------------------------------------------------
    def _plant_vectors(self, i, q, v, vd):
        qf, vf, vdf = self.q_full[i].copy(), self.v_full[i].copy(), self.vdot_full[i].copy()
        qf[self.dyn.qi], vf[self.dyn.vi], vdf[self.dyn.vi] = q, v, vd
        return qf, vf, vdf

    def knot_residual(self, i, x, jacobian=True):
        """Residual (unscaled) and Jacobian (k, 3k + n + k) at knot i for the local variables x = [q, v, v̇, a, r]
        (elastic tendon: [q, v, v̇, F̃ᵀ, r])."""
        k, n = self.k, self.n
        q, v, vd, a, r = x[:k], x[k:2 * k], x[2 * k:3 * k], x[3 * k:3 * k + n], x[3 * k + n:]
        qf, vf, vdf = self._plant_vectors(i, q, v, vd)
        res = self.dyn.evaluate(qf, vf, vdf, a, r, None if self.grf is None else self.grf[i], jacobian=jacobian)
        if not jacobian:
            return res, None
        J = np.hstack([res.J_q, res.J_v, res.J_vdot, res.J_a, -np.eye(k)])
        return res, J

    def _dynamics(self, i):
        def constraint(x):
            self.evaluations += 1
            if i == 0:
                self.function_evaluations += 1
            xv = ExtractValue(x).ravel() if x.dtype == object else np.asarray(x, dtype=float)
            res, J = self.knot_residual(i, xv, jacobian=x.dtype == object)
            return _autodiff_out(x, res.value / self.torque_scale, None if J is None else J / self.torque_scale)
        return constraint

    def fiber_equilibrium(self, i, x, jacobian=True):
        """Fiber-equilibrium residual (n,) and Jacobian (n, 2k + 3n) at knot i for x = [q, v, a, F̃ᵀ, dF̃ᵀ] (dF̃ᵀ in
        1/s, unscaled), and the ``ElasticTendonPartials`` (fiber length and velocity)."""
        k, n = self.k, self.n
        q, v = x[:k], x[k:2 * k]
        a, ft, dft = x[2 * k:2 * k + n], x[2 * k + n:2 * k + 2 * n], x[2 * k + 2 * n:]
        qf, vf, _ = self._plant_vectors(i, q, v, np.zeros(k))
        return self.dyn.fiber_equilibrium(qf, vf, a, ft, dft, jacobian=jacobian)

    def _fiber_equilibrium(self, i):
        k, n, c = self.k, self.n, self.FORCE_RATE_SCALE

        def constraint(x):
            xv = ExtractValue(x).ravel() if x.dtype == object else np.array(x, dtype=float)
            xv[2 * k + 2 * n:] *= c            # the variable is dF̃ᵀ / c
            value, J, _ = self.fiber_equilibrium(i, xv, jacobian=x.dtype == object)
            if J is not None:
                J[:, 2 * k + 2 * n:] *= c
            return _autodiff_out(x, value, J)
        return constraint

    def equilibrium_tendon_force(self, a) -> np.ndarray:
        """(N, n) F̃ᵀ of the static fiber–tendon equilibrium (``contraction.elastic_tendon_equilibrium``, zero fiber
        velocity) at activations a (N, n) and the current default tracked q (the given ``q_full``); where it has
        no root in [0, 5], the rigid tendon's force / F_max (clipped to the bounds)."""
        from drake_limb.muscles.contraction import elastic_tendon_equilibrium, rigid_tendon_force, rigid_tendon_state

        arrays, out = self.dyn.arrays, np.zeros((self.N, self.n))
        for i in range(self.N):
            g = self.dyn.paths.evaluate(self.q_full[i], self.v_full[i])
            eq = elastic_tendon_equilibrium(a[i], g.length, arrays)
            rigid = rigid_tendon_force(a[i], rigid_tendon_state(g.length, 0.0 * g.length, arrays), arrays)
            out[i] = np.where(eq.converged, eq.norm_tendon_force, rigid.tendon_force / arrays.F_max)
        return np.clip(out, *self.tendon_force_bounds)

    def activation_defect(self, i, x):
        """Value and Jacobian (n, 4n) of a_{i+1} − a_i − h/2 (f_i + f_{i+1}) for x = [a_i, u_i, a_{i+1}, u_{i+1}]."""
        n, h = self.n, self.h[i]
        a0, u0, a1, u1 = x[:n], x[n:2 * n], x[2 * n:3 * n], x[3 * n:]
        b = self.activation_smoothing
        f0, f0u, f0a = activation_dynamics_partials(u0, a0, self.tau_act, self.tau_deact, b)
        f1, f1u, f1a = activation_dynamics_partials(u1, a1, self.tau_act, self.tau_deact, b)
        value = a1 - a0 - h / 2 * (f0 + f1)
        J = np.hstack([np.diag(-1 - h / 2 * f0a), np.diag(-h / 2 * f0u), np.diag(1 - h / 2 * f1a),
                       np.diag(-h / 2 * f1u)])
        return value, J

    def _activation_defect(self, i):
        def constraint(x):
            xv = ExtractValue(x).ravel() if x.dtype == object else np.asarray(x, dtype=float)
            value, J = self.activation_defect(i, xv)
            return _autodiff_out(x, value, J)
        return constraint

    # ---------------------------------------------------------------------------------------------------------
    def set_initial_guess(self, *, q=None, v=None, vdot=None, a=None, u=None, r=None, ft=None, dft=None):
        """Initial values per knot; ft: F̃ᵀ (N, n), dft: dF̃ᵀ [1/s] (elastic tendon; clipped to the bounds)."""
        if self.elastic:
            ft = None if ft is None else np.clip(ft, *self.tendon_force_bounds)
            sb = self.tendon_force_rate_bound
            dft = None if dft is None else np.clip(dft, -sb, sb) / self.FORCE_RATE_SCALE
        for X, val in ((self.Q, q), (self.V, v), (self.Vd, vdot), (self.A, a), (self.U, u), (self.R, r),
                       (self.FT, ft), (self.S, dft)):
            if val is not None and X.size:
                self.prog.SetInitialGuess(X, np.asarray(val, dtype=float).reshape(X.shape))

    def _options(self, solver: str, tolerance: float, max_iterations: int, log: Path) -> SolverOptions:
        opts = SolverOptions()
        if solver == "snopt":
            sid = SnoptSolver().solver_id()
            opts.SetOption(sid, "Major optimality tolerance", tolerance)
            opts.SetOption(sid, "Major feasibility tolerance", tolerance)
            opts.SetOption(sid, "Minor feasibility tolerance", tolerance)
            opts.SetOption(sid, "Major iterations limit", int(max_iterations))
            opts.SetOption(sid, "Iterations limit", int(max_iterations) * 200)
        else:
            sid = IpoptSolver().solver_id()
            opts.SetOption(sid, "tol", tolerance)
            opts.SetOption(sid, "constr_viol_tol", tolerance)
            opts.SetOption(sid, "acceptable_tol", 10 * tolerance)
            opts.SetOption(sid, "max_iter", int(max_iterations))
            opts.SetOption(sid, "print_level", 0)
            opts.SetOption(sid, "output_file", str(log))
            opts.SetOption(sid, "file_print_level", 3)
            opts.SetOption(sid, "mu_strategy", "adaptive")
            # Drake's IPOPT factorizes with SPRAL, whose default matching-based scaling took 87 % of the IPOPT
            # time on the Moco walking problem (0.27 s per iteration at 13 knots); MC64 scaling: 8x faster.
            opts.SetOption(sid, "spral_scaling", "mc64")
        return opts

    @staticmethod
    def _iterations(solver: str, log: Path) -> int | None:
        try:
            text = log.read_text(errors="replace")
        except OSError:
            return None
        # SNOPT: Drake's wrapper leaves its print file empty, so only IPOPT's count is available; the number of
        # function evaluations is reported for both (``CollocationSolution.function_evaluations``).
        found = re.findall(r"Number of Iterations\.*:\s*(\d+)", text)
        return int(found[-1]) if found else None

    def solve(self, solver: str = "snopt", *, tolerance: float = 1e-6, max_iterations: int = 1000
              ) -> CollocationSolution:
        if solver not in SOLVERS:
            raise InputError(f"solver must be one of {SOLVERS}, got {solver!r}")
        impl = SnoptSolver() if solver == "snopt" else IpoptSolver()
        if not impl.available():
            raise InputError(f"solver {solver!r} is not available in this drake build")
        with tempfile.TemporaryDirectory() as tmp:
            log = Path(tmp) / f"{solver}.log"
            opts = self._options(solver, tolerance, max_iterations, log)
            start = wall.perf_counter()
            evaluations0 = self.function_evaluations
            result = impl.Solve(self.prog, None, opts)
            elapsed = wall.perf_counter() - start
            iterations = self._iterations(solver, log) if solver == "ipopt" else None
            evaluations = self.function_evaluations - evaluations0
        details = result.get_solver_details()
        status = str(result.get_solution_result()).split(".")[-1]
        if solver == "snopt":
            status = f"{status} (SNOPT info {details.info}: {_SNOPT_INFO.get(details.info, 'see SNOPT manual')})"
        else:
            status = f"{status} (IPOPT: {details.ConvertStatusToString()})"
        x = result.GetSolution()
        return self.solution_from(x, solver=solver, status=status, success=result.is_success(),
                                  iterations=iterations, solve_time=elapsed, function_evaluations=evaluations)

    # ---------------------------------------------------------------------------------------------------------
    def solution_from(self, x, *, solver="none", status="", success=False, iterations=None, solve_time=0.0,
                      function_evaluations=None) -> CollocationSolution:
        """Evaluate a decision vector: trajectories, objective terms and constraint violations."""
        x = np.asarray(x, dtype=float)
        val = lambda X: self._values(X, x)  # noqa: E731
        q, v, vd, a, u, r, ft, s = (np.asarray(val(X), dtype=float).reshape(X.shape)
                                    for X in (self.Q, self.V, self.Vd, self.A, self.U, self.R, self.FT, self.S))
        dft = s * self.FORCE_RATE_SCALE
        N, k, n = self.N, self.k, self.n
        lm, nvel = (np.zeros((N, n)), np.zeros((N, n))) if self.elastic else (None, None)
        force, nfl = np.zeros((N, n)), np.zeros((N, n))
        mom, idm = np.zeros((N, k)), np.zeros((N, k))
        qf_all, vf_all = self.q_full.copy(), self.v_full.copy()
        G = len(self.grf_groups) if self.dyn.contacts is not None else 0
        contact = np.zeros((N, G, 3))
        for i in range(N):
            res, _ = self.knot_residual(i, np.concatenate([q[i], v[i], vd[i], ft[i] if self.elastic else a[i], r[i]]),
                                        jacobian=False)
            if self.elastic:
                *_, pe = self.fiber_equilibrium(i, np.concatenate([q[i], v[i], a[i], ft[i], dft[i]]), jacobian=False)
                lm[i], nvel[i] = pe.fiber_length, pe.norm_fiber_velocity
            force[i], nfl[i], mom[i], idm[i] = res.muscle_force, res.norm_fiber_length, res.muscle_moment, \
                res.inverse_dynamics
            qf_all[i, self.dyn.qi], vf_all[i, self.dyn.vi] = q[i], v[i]
            if G:
                contact[i] = self.contact_group_forces(qf_all[i], vf_all[i])
        w, W = self.quad_weights, self.weights
        terms = {
            "activation": float(W.activation * np.sum(w[:, None] * a**2)) if n else 0.0,
            "tracking": float(W.tracking * np.sum(w[:, None] * (q - self.q_reference) ** 2)),
            "reserve": float(W.reserve * np.sum(w[:, None] * r**2)) if self.reserve_bound is not None else 0.0,
            "excitation": float(W.excitation * np.sum(w[:, None] * (u - a) ** 2)) if n else 0.0,
        }
        if W.speed_tracking:
            terms["speed_tracking"] = float(W.speed_tracking * np.sum(w[:, None] * (v - self.v_reference) ** 2))
        if n and W.excitation_effort:
            terms["excitation_effort"] = float(W.excitation_effort * np.sum(w[:, None] * u**2))
        if self.elastic and W.tendon_force_rate:
            terms["tendon_force_rate"] = float(W.tendon_force_rate * np.sum(w[:, None] * s**2))
        if W.grf_tracking:
            err = (contact - self.grf_reference) @ self.grf_projection.T
            terms["grf_tracking"] = float(W.grf_tracking / self.grf_normalization
                                          * np.sum(w[:, None, None] * err * err))
        terms["unweighted"] = {"integral_sum_a2": float(np.sum(w[:, None] * a**2)) if n else 0.0,
                               "integral_sum_q_error2_rad2": float(np.sum(w[:, None] * (q - self.q_reference)**2)),
                               "integral_sum_r2_N2m2": float(np.sum(w[:, None] * r**2))}
        violations = self._violations(x)
        groups = {}
        for item in violations:
            g = item["constraint"]
            if g not in groups or item["violation"] > groups[g]["violation"]:
                groups[g] = item
        worst = sorted(groups.values(), key=lambda d: -d["normalized"])
        max_violation = {g: {"value": d["violation"], "unit": d["unit"]} for g, d in groups.items()}
        return CollocationSolution(
            times=self.times, tracked=list(self.dyn.tracked), muscles=self.muscles, q=q, v=v, vdot=vd,
            activation=a, excitation=u, reserve=r, muscle_force=force, norm_fiber_length=nfl, muscle_moment=mom,
            inverse_dynamics=idm, q_full=qf_all, v_full=vf_all, solver=solver, status=status, success=success,
            iterations=iterations, function_evaluations=function_evaluations, solve_time=solve_time,
            objective=float(sum(val for key, val in terms.items() if key != "unweighted")),
            objective_terms=terms,
            max_violation=max_violation, violations=worst, contact_force=contact if G else None,
            tendon="elastic" if self.elastic else "rigid", norm_tendon_force=ft if self.elastic else None,
            norm_tendon_force_rate=dft if self.elastic else None, fiber_length=lm, norm_fiber_velocity=nvel)

    def _reserve_limits(self) -> np.ndarray:
        rb = np.zeros(self.k) if self.reserve_bound is None else np.asarray(self.reserve_bound, dtype=float)
        return np.broadcast_to(rb, (self.k,))

    def _values(self, X, x) -> np.ndarray:
        if not X.size:
            return np.zeros(X.shape)
        idx = self.prog.FindDecisionVariableIndices(X.ravel())
        return np.asarray(x)[idx].reshape(X.shape)

    def _violations(self, x) -> list[dict]:
        """Per constraint row: violation in physical units (N·m for dynamics), with group, knot and label."""
        out = []
        units = {"dynamics": "N m", "q_defect": "rad", "v_defect": "rad/s", "activation_defect": "-",
                 "initial_q": "rad", "final_q": "rad", "initial_v": "rad/s", "final_v": "rad/s",
                 "fixed_q": "rad", "fixed_v": "rad/s", "fixed_vdot": "rad/s2", "endpoint_q": "rad",
                 "endpoint_v": "rad/s", "endpoint_a": "-", "endpoint_u": "-", "endpoint_r": "N m",
                 "endpoint_ft": "-", "tendon_force_defect": "-", "fiber_equilibrium": "-"}
        for group, i, b, scale, labels in self._bindings:
            value = np.atleast_1d(self.prog.EvalBinding(b, x))
            lo, hi = b.evaluator().lower_bound(), b.evaluator().upper_bound()
            viol = np.maximum(lo - value, 0) + np.maximum(value - hi, 0)
            j = int(np.argmax(viol))
            out.append({"constraint": group, "knot": int(i), "time": float(self.times[i]),
                        "label": labels[j % len(labels)] if labels else "", "violation": float(viol[j] * scale),
                        "normalized": float(viol[j]), "unit": units.get(group, "")})
        # Bounds on a, u, r, q (reported as one group each).
        lo_a, hi_a = self.activation_bounds
        for name, X, lo, hi, labels, unit in (
                ("activation_bounds", self.A, lo_a, hi_a, self.muscles, "-"),
                ("excitation_bounds", self.U, lo_a, hi_a, self.muscles, "-"),
                ("reserve_bounds", self.R, -self._reserve_limits(), self._reserve_limits(),
                 list(self.dyn.tracked), "N m"),
                ("tendon_force_bounds", self.FT, *self.tendon_force_bounds, self.muscles, "-"),
                ("tendon_force_rate_bounds", self.S, -self.tendon_force_rate_bound / self.FORCE_RATE_SCALE,
                 self.tendon_force_rate_bound / self.FORCE_RATE_SCALE, self.muscles, "-")):
            if not X.size:
                continue
            vals = self._values(X, x)
            viol = np.maximum(lo - vals, 0) + np.maximum(vals - hi, 0)
            i, j = np.unravel_index(int(np.argmax(viol)), viol.shape)
            out.append({"constraint": name, "knot": int(i), "time": float(self.times[i]), "label": labels[j],
                        "violation": float(viol[i, j]), "normalized": float(viol[i, j]), "unit": unit})
        return out


# SNOPT 7 exit codes (SNOPT User's Guide, "EXIT conditions"): the common ones.
_SNOPT_INFO = {
    1: "optimality conditions satisfied", 2: "feasible point found", 3: "requested accuracy could not be achieved",
    11: "infeasible linear constraints", 12: "infeasible linear equalities", 13: "nonlinear infeasibilities minimized",
    14: "infeasibilities minimized", 15: "infeasible linear constraints in QP subproblem",
    21: "unbounded objective", 22: "constraint violation limit reached", 31: "iteration limit reached",
    32: "major iteration limit reached", 33: "the superbasics limit is too small",
    41: "current point cannot be improved", 42: "singular basis", 43: "cannot satisfy the general constraints",
    44: "ill-conditioned null-space basis", 51: "incorrect objective derivatives",
    52: "incorrect constraint derivatives", 61: "undefined function at the first feasible point",
    62: "undefined function at the initial point", 63: "unable to proceed into undefined region",
    71: "terminated during function evaluation", 72: "terminated during constraint evaluation",
    73: "terminated during objective evaluation", 74: "terminated from monitor routine",
    81: "work arrays must have at least 500 elements", 82: "not enough character storage",
    83: "not enough integer storage", 84: "not enough real storage", 91: "invalid input argument",
    92: "basis file dimensions do not match this problem",
}
