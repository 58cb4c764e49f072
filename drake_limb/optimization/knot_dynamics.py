"""The implicit equations of motion of the tracked coordinates at one collocation knot, with their Jacobian.

Residual (generalized forces of the tracked coordinates T, all terms in N·m or N):

    e(q, v, v̇, a, r) = [M(q) v̇ + C(q, v) − τ_g(q) − J_footᵀ F_GRF − Σ_s J_sᵀ F_s(q, v)]_T  −  τ_muscle(q, v, a)_T  −  r
    τ_muscle = −(∂l_MT/∂v)ᵀ F_T(l_MT(q), v_MT(q, v), a),   v_MT = (∂l_MT/∂v) v

The multibody part is Drake's ``CalcInverseDynamics`` on the continuous float plant with gravity
(``CalcForceElementsContribution``) and the measured ground force (``add_ground_force``), exactly as
``drake_limb.plant.inverse_dynamics``; optionally also the model's smooth sphere–half-space contact forces F_s(q, v)
(``smooth_contact.PlantContacts``: OpenSim's SmoothSphereHalfSpaceForce) as their generalized force τ_c(q, v) =
Σ J_Pᵀ F_s with its own partials (``PlantContacts.evaluate``: ∂/∂v analytic, ∂/∂q by central differences of the
kinematics through the batched force law), cached per state and shared with the GRF tracking cost. Only the tracked
entries of q, v, v̇ are decision variables; the others (prescribed coordinates) are given per knot.

Jacobian (how, stated):
- ∂e/∂v̇_T = M_TT (exact, ``CalcMassMatrix``); ∂e/∂q_T, ∂e/∂v_T of the multibody part without the contacts:
  central finite differences of the float inverse dynamics (step 1e-6); the contacts' part from ``PlantContacts``. Measured on the 13-DOF gait2392 leg: one float ID 10 µs, so the 12
  evaluations cost 0.12 ms per knot; the AutoDiff plant (``ToAutoDiffXd``) took 0.50 ms for one ID with 39
  derivatives and agreed with the finite differences to 1e-9 N·m (max entry 62). Finite differences are kept:
  as fast, and the GRF helper stays float.
- muscle part: chain rule with ∂l_MT/∂q = ∂l_MT/∂v from ``MusclePaths`` (analytic), the analytic curve
  derivatives (``partials.rigid_tendon_force_partials``), and ∂(∂l_MT/∂v)/∂q_T (the moment arms' change, needed
  for ∂τ_muscle/∂q and ∂v_MT/∂q) by forward differences of ``MusclePaths.evaluate`` (step 1e-6 rad; one path
  evaluation costs 0.25 ms, so forward rather than central differences; error ~1e-6 relative). Only coordinates a
  muscle's path depends on are perturbed, and coordinates no muscle shares are perturbed together in one
  evaluation (column grouping, Curtis–Powell–Reid): a path depends on coordinate j iff j's joint moves some but not
  all of the bodies of its points and wrap surfaces, or j drives one of its moving / conditional points or a coupled
  offset of its bodies (``path_dependencies``); the others give exactly zero. On the 2-D walking model: 3 path
  evaluations per knot instead of 10.
      ∂τ_m/∂q_j = −(∂D/∂q_j)ᵀ F − Dᵀ (∂F/∂l ⊙ D_j + ∂F/∂v_MT ⊙ (∂D/∂q_j) v),   D = ∂l_MT/∂v
      ∂τ_m/∂v_j = −Dᵀ (∂F/∂v_MT ⊙ D_j),  ∂τ_m/∂a = −Dᵀ diag(∂F/∂a).
  Every joint is single-axis, so q̇ = v and ∂/∂q_j = ∂/∂v_j for the same coordinate.

Elastic tendon (``tendon="elastic"``; De Groote et al. 2016's implicit formulation): the muscle variable of the
residual is then the normalized tendon force F̃ᵀ instead of the activation, F_T = F_max F̃ᵀ, so
∂τ_m/∂F̃ᵀ = −Dᵀ diag(F_max) and F_T has no length/speed partials (the path's change still enters through ∂D/∂q_j).
The fiber equilibrium R(l_MT(q), v_MT(q, v), a, F̃ᵀ, dF̃ᵀ) = 0 (``partials.elastic_tendon_partials``) is its own
residual (``fiber_equilibrium``), chained the same way:
      ∂R/∂q_j = ∂R/∂l_MT ⊙ D_j + ∂R/∂v_MT ⊙ (∂D/∂q_j) v,   ∂R/∂v_j = ∂R/∂v_MT ⊙ D_j,   ∂R/∂(a, F̃ᵀ, dF̃ᵀ) diagonal.
The path geometry with its ∂D/∂q_j is cached per (q, v) (``path_state``), so a knot's dynamics and fiber
equilibrium share one path evaluation and one set of path differences.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import NamedTuple

import numpy as np
from pydrake.multibody.tree import MultibodyForces

from drake_limb.muscles.contraction import MuscleArrays
from drake_limb.optimization.partials import (MuscleForcePartials, elastic_fiber_length, elastic_tendon_partials,
                                              rigid_tendon_force_partials)
from drake_limb.plant.inverse_dynamics import add_ground_force


class KnotResidual(NamedTuple):
    value: np.ndarray            # e (k,)
    J_q: np.ndarray | None       # (k, k)
    J_v: np.ndarray | None
    J_vdot: np.ndarray | None
    J_a: np.ndarray | None       # (k, n_muscles): w.r.t. the muscle variable (a; F̃ᵀ for the elastic tendon)
    inverse_dynamics: np.ndarray  # ID generalized forces of the tracked coordinates (k,)
    muscle_moment: np.ndarray    # τ_muscle (k,)
    muscle_force: np.ndarray     # F_T (n,)
    norm_fiber_length: np.ndarray


def path_dependencies(plant, paths, tracked_q) -> list[np.ndarray]:
    """Per tracked coordinate (position indices ``tracked_q``), the muscles whose path geometry (length and
    ∂l_MT/∂v) depends on it (module docstring); every muscle for every coordinate when ``paths`` lacks the
    description (``muscles``)."""
    muscles = getattr(paths, "muscles", None)
    n = len(muscles) if muscles is not None else paths.num_muscles
    if muscles is None:
        return [np.arange(n) for _ in tracked_q]
    coupled = getattr(paths, "_coupled_offsets", None) or {}
    by_position = {}
    for j in plant.GetJointIndices():
        joint = plant.get_joint(j)
        for d in range(joint.num_positions()):
            by_position[joint.position_start() + d] = joint
    name_of = {joint.position_start(): joint.name() for joint in by_position.values()}
    out = []
    for qi in tracked_q:
        joint = by_position[int(qi)]
        moved = {plant.get_body(b).name() for b in plant.GetBodiesKinematicallyAffectedBy([joint.index()])}
        coordinate = name_of.get(int(qi))
        rows = []
        for m, muscle in enumerate(muscles):
            bodies = {p.body for p in muscle.path} | {w.body for w in getattr(muscle, "wraps", ())}
            inside = bodies & moved
            drives = any(p.coordinate == coordinate for p in muscle.path) or any(
                c.coordinate == coordinate and bodies & set(c.bodies) for c in coupled.values())
            if (inside and inside != bodies) or drives:
                rows.append(m)
        out.append(np.array(rows, dtype=int))
    return out


def column_groups(dependencies) -> list[list[int]]:
    """Greedy grouping of columns (coordinates) whose row sets (muscles) are pairwise disjoint; empty columns are
    left out (their derivative is zero)."""
    groups, used = [], []
    for j, rows in enumerate(dependencies):
        if not len(rows):
            continue
        for g, taken in zip(groups, used):
            if not taken & set(rows.tolist()):
                g.append(j)
                taken |= set(rows.tolist())
                break
        else:
            groups.append([j])
            used.append(set(rows.tolist()))
    return groups


class KnotDynamics:
    """Residual and Jacobian of the tracked coordinates' equations of motion at one knot.

    Args:
        plant: a finalized continuous float ``MultibodyPlant`` (every joint single-axis).
        tracked: joint (coordinate) names whose equations are enforced and whose q, v, v̇ are variables.
        paths: ``MusclePaths`` on ``plant`` (or None: no muscles).
        arrays: the muscles' ``MuscleArrays``.
        grf_body: body the measured ground force acts on (or None).
        contacts: ``PlantContacts`` whose forces act on the plant (or None).
        fiber_damping: (n,) fiber damping β overriding the muscles' own (None: ``Muscle.fiber_damping``).
        tendon: "rigid" (muscle variable a) or "elastic" (muscle variable F̃ᵀ, plus ``fiber_equilibrium``).
    """

    TENDONS = ("rigid", "elastic")
    PATH_CACHE = 512

    def __init__(self, plant, tracked, *, paths=None, arrays: MuscleArrays | None = None, grf_body: str | None = None,
                 fd_step: float = 1e-6, path_fd_step: float = 1e-6, contacts=None, fiber_damping=None,
                 tendon: str = "rigid"):
        self.plant = plant
        self.tracked = list(tracked)
        self.qi = np.array([plant.GetJointByName(c).position_start() for c in self.tracked], dtype=int)
        self.vi = np.array([plant.GetJointByName(c).velocity_start() for c in self.tracked], dtype=int)
        if (paths is None) != (arrays is None):
            raise ValueError("KnotDynamics: give both paths and arrays, or neither")
        if tendon not in self.TENDONS:
            raise ValueError(f"KnotDynamics: tendon must be one of {self.TENDONS}, got {tendon!r}")
        self.tendon = tendon
        self._path_cache: OrderedDict = OrderedDict()
        self.paths, self.arrays = paths, arrays
        self.n_muscles = 0 if arrays is None else len(arrays)
        self._context = plant.CreateDefaultContext()
        self._forces = MultibodyForces(plant)
        self._body = plant.GetBodyByName(grf_body) if grf_body else None
        self._h, self._hp = fd_step, path_fd_step
        self.contacts = contacts
        self.fiber_damping = None if fiber_damping is None else np.asarray(fiber_damping, dtype=float)
        if paths is not None:
            self.path_rows = path_dependencies(plant, paths, self.qi)
            self.path_groups = column_groups(self.path_rows)
        else:
            self.path_rows, self.path_groups = [], []

    @property
    def k(self) -> int:
        return len(self.tracked)

    def jacobian_pattern(self) -> list[tuple[int, int]]:
        """Structural nonzeros (row, column) of the residual's Jacobian w.r.t. [q_T, v_T, v̇_T, a, r]: dense in q, v,
        v̇; ∂e_j/∂a_m only for the muscles whose path depends on coordinate j (``path_dependencies``: elsewhere
        the moment arm is 0); ∂e/∂r = −I."""
        k, n = self.k, self.n_muscles
        pattern = [(i, j) for i in range(k) for j in range(3 * k)]
        for j in range(k):
            pattern += [(j, 3 * k + int(m)) for m in (self.path_rows[j] if n else ())]
            pattern.append((j, 3 * k + n + j))
        return pattern

    def _multibody(self, q, v, vdot, grf_row=None) -> np.ndarray:
        """M v̇ + C − τ_g − J_footᵀ F_GRF (nv,), without the smooth contacts."""
        plant, ctx, forces = self.plant, self._context, self._forces
        plant.SetPositions(ctx, q)
        plant.SetVelocities(ctx, v)
        forces.SetZero()
        plant.CalcForceElementsContribution(ctx, forces)
        if self._body is not None and grf_row is not None:
            add_ground_force(plant, ctx, self._body, grf_row, forces)
        return plant.CalcInverseDynamics(ctx, vdot, forces)

    def contact_state(self, q, v, derivatives: bool = False):
        """``PlantContacts.evaluate`` at full plant vectors q, v, partials w.r.t. the tracked coordinates (cached)."""
        return self.contacts.evaluate(q, v, (self.qi, self.vi), derivatives=derivatives, step=self._h)

    def inverse_dynamics(self, q, v, vdot, grf_row=None) -> np.ndarray:
        """Full generalized forces M v̇ + C − τ_g − J_footᵀ F_GRF − τ_contacts (nv,)."""
        tau = self._multibody(q, v, vdot, grf_row)
        if self.contacts is not None:
            tau = tau - self.contact_state(q, v).tau
        return tau

    def contact_forces(self, q, v):
        """[(force on sphere (3,), point (3,)) or None (sphere > 0.1 m off)] per contact at full plant vectors q, v."""
        st = self.contact_state(np.asarray(q, dtype=float), np.asarray(v, dtype=float))
        active = set(st.active.tolist())
        return [(st.force[s].copy(), st.point[s].copy()) if s in active else None
                for s in range(len(self.contacts.contacts))]

    @property
    def elastic(self) -> bool:
        return self.tendon == "elastic" and self.n_muscles > 0

    def path_state(self, q, v, derivatives: bool = False):
        """(``PathGeometry`` at q, v; [∂D/∂q_j (n, nv) or None (zero) per tracked j] or None without
        ``derivatives``), cached per (q, v): forward differences of D = ∂l_MT/∂v (module docstring)."""
        key = (q.tobytes(), v.tobytes())
        hit = self._path_cache.get(key)
        if hit is not None and (hit[1] is not None or not derivatives):
            return hit
        g = hit[0] if hit is not None else self.paths.evaluate(q, v)
        dDs = None
        if derivatives:
            D, qi, hp = g.dl_dv, self.qi, self._hp
            dDs = [None] * self.k
            for group in self.path_groups:
                dq = np.zeros_like(q)
                dq[qi[group]] = hp
                Dp = self.paths.evaluate(q + dq).dl_dv
                for j in group:
                    rows = self.path_rows[j]
                    dD = np.zeros_like(D)
                    dD[rows] = (Dp[rows] - D[rows]) / hp
                    dDs[j] = dD
        if len(self._path_cache) >= self.PATH_CACHE:
            self._path_cache.popitem(last=False)
        self._path_cache[key] = (g, dDs)
        return g, dDs

    def _muscles(self, q, v, a, derivatives=False):
        g, dDs = self.path_state(q, v, derivatives)
        if self.elastic:   # a is F̃ᵀ: F_T = F_max F̃ᵀ
            F, zero = self.arrays.F_max, np.zeros(self.n_muscles)
            nl = elastic_fiber_length(g.length, a, self.arrays) / self.arrays.l_opt
            return g, dDs, MuscleForcePartials(F * np.asarray(a, dtype=float), zero, zero, F.copy(), nl)
        p = rigid_tendon_force_partials(g.length, g.lengthening_speed, a, self.arrays, self.fiber_damping)
        return g, dDs, p

    def equilibrium_pattern(self) -> list[tuple[int, int]]:
        """Structural nonzeros of ``fiber_equilibrium``'s Jacobian w.r.t. [q_T, v_T, a, F̃ᵀ, dF̃ᵀ]: row m in column j
        (q and v) only where muscle m's path depends on coordinate j; diagonal in a, F̃ᵀ, dF̃ᵀ."""
        k, n = self.k, self.n_muscles
        pattern = []
        for j in range(k):
            for m in self.path_rows[j]:
                pattern += [(int(m), j), (int(m), k + j)]
        for c in range(3):
            pattern += [(m, 2 * k + c * n + m) for m in range(n)]
        return sorted(pattern)

    def fiber_equilibrium(self, q, v, a, ft, dft, *, jacobian: bool = True):
        """Residual R (n,) of the elastic tendon's fiber equilibrium at full plant vectors q, v (module docstring),
        activations a, normalized tendon forces F̃ᵀ and their rates dF̃ᵀ [1/s]; with ``jacobian`` also
        J (n, 2k + 3n) w.r.t. [q_T, v_T, a, F̃ᵀ, dF̃ᵀ]; and the ``ElasticTendonPartials`` (fiber length, velocity)."""
        q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
        g, dDs = self.path_state(q, v, jacobian)
        p = elastic_tendon_partials(g.length, g.lengthening_speed, a, ft, dft, self.arrays, self.fiber_damping)
        if not jacobian:
            return p.residual, None, p
        k, n, vi = self.k, self.n_muscles, self.vi
        D = g.dl_dv
        J = np.zeros((n, 2 * k + 3 * n))
        for j in range(k):
            J[:, j] = p.d_length * D[:, vi[j]]
            if dDs[j] is not None:
                J[:, j] += p.d_speed * (dDs[j] @ v)
            J[:, k + j] = p.d_speed * D[:, vi[j]]
        idx = np.arange(n)
        J[idx, 2 * k + idx] = p.d_activation
        J[idx, 2 * k + n + idx] = p.d_force
        J[idx, 2 * k + 2 * n + idx] = p.d_force_rate
        return p.residual, J, p

    def evaluate(self, q, v, vdot, a, r, grf_row=None, *, jacobian: bool = True) -> KnotResidual:
        """Residual at full plant vectors q, v, v̇ (tracked entries = the knot's variables), activations a (n,),
        reserves r (k,). For the elastic tendon ``a`` is the normalized tendon force F̃ᵀ (n,)."""
        q, v, vdot = (np.array(x, dtype=float) for x in (q, v, vdot))
        qi, vi, k = self.qi, self.vi, self.k
        contact = self.contact_state(q, v, derivatives=jacobian) if self.contacts is not None else None
        tau = self._multibody(q, v, vdot, grf_row)
        if contact is not None:
            tau = tau - contact.tau
        id_T = tau[vi]
        n = self.n_muscles
        if n:
            g, dDs, p = self._muscles(q, v, a, derivatives=jacobian)
            D = g.dl_dv
            tau_m = -D[:, vi].T @ p.force
            force, nfl = p.force, p.norm_fiber_length
        else:
            tau_m, force, nfl = np.zeros(k), np.zeros(0), np.zeros(0)
        value = id_T - tau_m - np.asarray(r, dtype=float)
        if not jacobian:
            return KnotResidual(value, None, None, None, None, id_T, tau_m, force, nfl)
        h = self._h
        J_q, J_v = np.empty((k, k)), np.empty((k, k))
        for j in range(k):
            dq = np.zeros_like(q)
            dq[qi[j]] = h
            J_q[:, j] = (self._multibody(q + dq, v, vdot, grf_row)[vi]
                         - self._multibody(q - dq, v, vdot, grf_row)[vi]) / (2 * h)
            dv = np.zeros_like(v)
            dv[vi[j]] = h
            J_v[:, j] = (self._multibody(q, v + dv, vdot, grf_row)[vi]
                         - self._multibody(q, v - dv, vdot, grf_row)[vi]) / (2 * h)
        if contact is not None:
            J_q -= contact.d_tau_dq[vi]
            J_v -= contact.d_tau_dv[vi]
        self.plant.SetPositions(self._context, q)
        J_vdot = self.plant.CalcMassMatrix(self._context)[np.ix_(vi, vi)]
        J_a = np.zeros((k, n))
        if n:
            DT = D[:, vi]                       # (n, k)
            J_a = DT.T * p.d_activation[None, :]   # ∂e/∂a = −∂τ_m/∂a = Dᵀ diag(∂F/∂a)
            # dDs: ∂D/∂q_j (n, nv) by forward differences (``path_state``); None: zero
            for j in range(k):
                dF = p.d_length * D[:, vi[j]]
                dtau_m = -DT.T @ dF
                if dDs[j] is not None:
                    dD = dDs[j]
                    dtau_m = dtau_m - dD[:, vi].T @ p.force - DT.T @ (p.d_speed * (dD @ v))
                J_q[:, j] -= dtau_m
                J_v[:, j] -= -DT.T @ (p.d_speed * D[:, vi[j]])
        return KnotResidual(value, J_q, J_v, J_vdot, J_a, id_T, tau_m, force, nfl)
