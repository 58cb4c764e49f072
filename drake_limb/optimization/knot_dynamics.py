"""The implicit equations of motion of the tracked coordinates at one collocation knot, with their Jacobian.

Residual (generalized forces of the tracked coordinates T, all terms in N·m or N):

    e(q, v, v̇, a, r) = [M(q) v̇ + C(q, v) − τ_g(q) − J_footᵀ F_GRF − Σ_s J_sᵀ F_s(q, v)]_T  −  τ_muscle(q, v, a)_T  −  r
    τ_muscle = −(∂l_MT/∂v)ᵀ F_T(l_MT(q), v_MT(q, v), a),   v_MT = (∂l_MT/∂v) v

The multibody part is Drake's ``CalcInverseDynamics`` on the continuous float plant with gravity
(``CalcForceElementsContribution``) and the measured ground force (``add_ground_force``), exactly as
``drake_limb.plant.inverse_dynamics``; optionally also the model's smooth sphere–half-space contact forces F_s(q, v)
(``smooth_contact.PlantContacts``: OpenSim's SmoothSphereHalfSpaceForce), added to the same ``MultibodyForces`` so
that the finite-difference partials below cover them. Only the tracked entries of q, v, v̇ are decision variables; the others
(prescribed coordinates) are given per knot.

Jacobian (how, stated):
- ∂e/∂v̇_T = M_TT (exact, ``CalcMassMatrix``); ∂e/∂q_T, ∂e/∂v_T of the multibody part: central finite differences
  of the float inverse dynamics (step 1e-6). Measured on the 13-DOF gait2392 leg: one float ID 10 µs, so the 12
  evaluations cost 0.12 ms per knot; the AutoDiff plant (``ToAutoDiffXd``) took 0.50 ms for one ID with 39
  derivatives and agreed with the finite differences to 1e-9 N·m (max entry 62). Finite differences are kept:
  as fast, and the GRF helper stays float.
- muscle part: chain rule with ∂l_MT/∂q = ∂l_MT/∂v from ``MusclePaths`` (analytic), the analytic curve
  derivatives (``partials.rigid_tendon_force_partials``), and ∂(∂l_MT/∂v)/∂q_T (the moment arms' change, needed
  for ∂τ_muscle/∂q and ∂v_MT/∂q) by forward differences of ``MusclePaths.evaluate`` (step 1e-6 rad; one path
  evaluation costs 0.25 ms, so 3 more per knot instead of 6 for central differences; error ~1e-6 relative):
      ∂τ_m/∂q_j = −(∂D/∂q_j)ᵀ F − Dᵀ (∂F/∂l ⊙ D_j + ∂F/∂v_MT ⊙ (∂D/∂q_j) v),   D = ∂l_MT/∂v
      ∂τ_m/∂v_j = −Dᵀ (∂F/∂v_MT ⊙ D_j),  ∂τ_m/∂a = −Dᵀ diag(∂F/∂a).
  Every joint is single-axis, so q̇ = v and ∂/∂q_j = ∂/∂v_j for the same coordinate.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.multibody.tree import MultibodyForces

from drake_limb.muscles.contraction import MuscleArrays
from drake_limb.optimization.partials import rigid_tendon_force_partials
from drake_limb.plant.inverse_dynamics import add_ground_force


class KnotResidual(NamedTuple):
    value: np.ndarray            # e (k,)
    J_q: np.ndarray | None       # (k, k)
    J_v: np.ndarray | None
    J_vdot: np.ndarray | None
    J_a: np.ndarray | None       # (k, n_muscles)
    inverse_dynamics: np.ndarray  # ID generalized forces of the tracked coordinates (k,)
    muscle_moment: np.ndarray    # τ_muscle (k,)
    muscle_force: np.ndarray     # F_T (n,)
    norm_fiber_length: np.ndarray


class KnotDynamics:
    """Residual and Jacobian of the tracked coordinates' equations of motion at one knot.

    Args:
        plant: a finalized continuous float ``MultibodyPlant`` (every joint single-axis).
        tracked: joint (coordinate) names whose equations are enforced and whose q, v, v̇ are variables.
        paths: ``MusclePaths`` on ``plant`` (or None: no muscles).
        arrays: the muscles' ``MuscleArrays`` (rigid tendon).
        grf_body: body the measured ground force acts on (or None).
        contacts: ``PlantContacts`` whose forces act on the plant (or None).
        fiber_damping: (n,) DeGrooteFregly2016 fiber damping β (or None: 0).
    """

    def __init__(self, plant, tracked, *, paths=None, arrays: MuscleArrays | None = None, grf_body: str | None = None,
                 fd_step: float = 1e-6, path_fd_step: float = 1e-6, contacts=None, fiber_damping=None):
        self.plant = plant
        self.tracked = list(tracked)
        self.qi = np.array([plant.GetJointByName(c).position_start() for c in self.tracked], dtype=int)
        self.vi = np.array([plant.GetJointByName(c).velocity_start() for c in self.tracked], dtype=int)
        if (paths is None) != (arrays is None):
            raise ValueError("KnotDynamics: give both paths and arrays, or neither")
        self.paths, self.arrays = paths, arrays
        self.n_muscles = 0 if arrays is None else len(arrays)
        self._context = plant.CreateDefaultContext()
        self._forces = MultibodyForces(plant)
        self._body = plant.GetBodyByName(grf_body) if grf_body else None
        self._h, self._hp = fd_step, path_fd_step
        self.contacts = contacts
        self.fiber_damping = None if fiber_damping is None else np.asarray(fiber_damping, dtype=float)

    @property
    def k(self) -> int:
        return len(self.tracked)

    def inverse_dynamics(self, q, v, vdot, grf_row=None) -> np.ndarray:
        """Full generalized forces M v̇ + C − τ_g − J_footᵀ F_GRF (nv,)."""
        plant, ctx, forces = self.plant, self._context, self._forces
        plant.SetPositions(ctx, q)
        plant.SetVelocities(ctx, v)
        forces.SetZero()
        plant.CalcForceElementsContribution(ctx, forces)
        if self._body is not None and grf_row is not None:
            add_ground_force(plant, ctx, self._body, grf_row, forces)
        if self.contacts is not None:
            self.contacts.add_in_forces(ctx, forces)
        return plant.CalcInverseDynamics(ctx, vdot, forces)

    def contact_forces(self, q, v):
        """[(force on sphere (3,), point (3,))] per contact at full plant vectors q, v (``PlantContacts.forces``)."""
        self.plant.SetPositions(self._context, q)
        self.plant.SetVelocities(self._context, v)
        return self.contacts.forces(self._context)

    def _muscles(self, q, v, a):
        g = self.paths.evaluate(q, v)
        p = rigid_tendon_force_partials(g.length, g.lengthening_speed, a, self.arrays, self.fiber_damping)
        return g, p

    def evaluate(self, q, v, vdot, a, r, grf_row=None, *, jacobian: bool = True) -> KnotResidual:
        """Residual at full plant vectors q, v, v̇ (tracked entries = the knot's variables), activations a (n,),
        reserves r (k,)."""
        q, v, vdot = (np.array(x, dtype=float) for x in (q, v, vdot))
        qi, vi, k = self.qi, self.vi, self.k
        tau = self.inverse_dynamics(q, v, vdot, grf_row)
        id_T = tau[vi]
        n = self.n_muscles
        if n:
            g, p = self._muscles(q, v, a)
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
            J_q[:, j] = (self.inverse_dynamics(q + dq, v, vdot, grf_row)[vi]
                         - self.inverse_dynamics(q - dq, v, vdot, grf_row)[vi]) / (2 * h)
            dv = np.zeros_like(v)
            dv[vi[j]] = h
            J_v[:, j] = (self.inverse_dynamics(q, v + dv, vdot, grf_row)[vi]
                         - self.inverse_dynamics(q, v - dv, vdot, grf_row)[vi]) / (2 * h)
        self.plant.SetPositions(self._context, q)
        J_vdot = self.plant.CalcMassMatrix(self._context)[np.ix_(vi, vi)]
        J_a = np.zeros((k, n))
        if n:
            DT = D[:, vi]                       # (n, k)
            J_a = DT.T * p.d_activation[None, :]   # ∂e/∂a = −∂τ_m/∂a = Dᵀ diag(∂F/∂a)
            hp = self._hp
            for j in range(k):
                dq = np.zeros_like(q)
                dq[qi[j]] = hp
                dD = (self.paths.evaluate(q + dq).dl_dv - D) / hp   # ∂D/∂q_j (n, nv), forward difference
                dF = p.d_length * D[:, vi[j]] + p.d_speed * (dD @ v)
                dtau_m = -dD[:, vi].T @ p.force - DT.T @ dF
                J_q[:, j] -= dtau_m
                J_v[:, j] -= -DT.T @ (p.d_speed * D[:, vi[j]])
            self.paths.evaluate(q, v)  # leave the paths' cache at the knot
        return KnotResidual(value, J_q, J_v, J_vdot, J_a, id_T, tau_m, force, nfl)
