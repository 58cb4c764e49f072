"""Strategy B: EMG-driven feedforward with feedback trim (Razu & Guess 2018; METHODS §3).

The feedforward is the muscle system itself driven by the EMG excitations (envelope → activation dynamics → Hill
force). The trim adds, per muscle, a force proportional to how much longer the musculotendon is in the forward
simulation than in the inverse-kinematics reference, with gains scaled by PCSA:

    ΔF_m = PCSA_m [k (l_FD − l_IK) + c (l̇_FD − l̇_IK)],     F_m,total = max(F_m,Hill + ΔF_m, 0)

(a muscle can be unloaded by the trim but never pushes). The trim acts through the muscle's own moment arms:
τ_trim = −(∂l/∂v)ᵀ (F_total − F_Hill).

Options (``controller.trim``; the defaults are the law above, evaluated explicitly at the step's start):

* ``integration: implicit`` — the trim as a linearly implicit (backward-Euler) spring–damper, the way SAP treats a
  joint actuator's PD: the force is the one at the END of the step, l_{n+1} = l_n + h l̇_{n+1}, with the speed change
  the trim itself causes in one step of the plant, Δl̇ = −h A ΔF, A = R M(q)⁻¹ Rᵀ (the muscles' inverse
  operational-space inertia; R = −∂l/∂v their moment-arm rows, M the plant's mass matrix):

      ΔF = K (e + h ė) + C ė − (hK + C) h A ΔF   ⇒   (I + h D A) ΔF = K (e + h ė) + C ė,   D = diag(hK + C)

  with e = l − l_IK, ė = l̇ − l̇_IK (the reference advanced by h too). Muscles the solve puts beyond their bounds are held at the bound
  and the rest re-solved (an active set, ≤ n passes). The explicit law is unstable once a light body sits on a muscle
  path: on the free 1 kg patella the quadriceps' c h / m or √(k/m) h exceed 2 at h = 1 ms; the implicit one is
  stable for any gain (for one mass m: ΔF = (k e + c ė) / (1 + (hk + c) h / m) → m (e/h + ė)/h, the force that
  stops the error in a step, never more). Other forces (contact, ligaments, the Hill force) are held at their
  step-start values in A (a linearly implicit step for the trim alone): A sees the patella as a free body. Measured
  (issue #5): it runs the contact knee with the hinge gains but loads the knee more; the no-push clamp with an
  antagonist still leaves a period-2 limit cycle (soleus / tibialis anterior in stance).
* ``bound: activation`` — the trim is an activation correction, a_total = clip(a + ΔF / (F_max f_L f_V cos α), 0, 1):
  F_total = clip(F_Hill + ΔF, F_passive, F_passive + F_max f_L f_V cos α) (a muscle can neither push nor exceed its
  fully activated force at its current length and speed). ``bound: none`` keeps the no-push clamp only.

Tried and not kept (measured on PS ss1, issue #5): a first-order lag on the trim force (diverged at τ = 2 and 10 ms
on the hinge knee, 10 ms on the contact knee) and a trim on the tracked coordinates' error through the patella-track
moment arms (NaN on the contact knee, explicit and implicit).
"""

from __future__ import annotations

import sys

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem


@TemplateSystem.define("LengthTrimController_", T_list=(float, AutoDiffXd), scope=sys.modules[__name__])
def LengthTrimController_(T):

    class Impl(LeafSystem_[T]):
        """Inputs ``musculotendon_length``, ``musculotendon_speed``, ``tendon_force`` and ``moment_arms`` from the
        muscles, ``reference_length`` [l_IK; l̇_IK] (2n). Outputs ``generalized_force`` (nv), ``total_force`` (n),
        ``trim_force`` (n). Scalar-convertible (float, AutoDiffXd); the no-push clamp gives piecewise derivatives."""

        def _construct(self, *, n: int, nv: int, pcsa: np.ndarray, stiffness: float, damping: float,
                       integration: str = "explicit", bound: str = "none", time_step: float | None = None,
                       plant=None, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._init_args = dict(n=n, nv=nv, pcsa=pcsa, stiffness=stiffness, damping=damping,
                                   integration=integration, bound=bound, time_step=time_step, plant=plant)
            if integration not in ("explicit", "implicit") or bound not in ("none", "activation"):
                raise ValueError(f"integration must be explicit | implicit, bound none | activation; got "
                                 f"{integration!r}, {bound!r}")
            if integration == "implicit" and not (time_step and time_step > 0):
                raise ValueError("an implicit trim needs the step time_step > 0")
            if integration == "implicit" and (plant is None or T is not float):
                raise ValueError("the implicit trim needs the float MultibodyPlant (its mass matrix); it has no "
                                 "AutoDiffXd form")
            self.set_name("length_trim")
            self._n, self._nv = n, nv
            self._k, self._c = np.asarray(pcsa) * stiffness, np.asarray(pcsa) * damping
            self._implicit, self._bounded = integration == "implicit", bound == "activation"
            self._h = time_step
            self._l = self.DeclareVectorInputPort("musculotendon_length", n)
            self._ldot = self.DeclareVectorInputPort("musculotendon_speed", n)
            self._f = self.DeclareVectorInputPort("tendon_force", n)
            self._r = self.DeclareVectorInputPort("moment_arms", n * nv)
            self._ref = self.DeclareVectorInputPort("reference_length", 2 * n)
            if self._implicit:
                self._plant, self._plant_context = plant, plant.CreateDefaultContext()
                self._x = self.DeclareVectorInputPort("plant_state", plant.num_positions() + nv)
            if self._bounded:
                self._active = self.DeclareVectorInputPort("active_force_per_activation", n)
                self._passive = self.DeclareVectorInputPort("passive_force", n)
            self.DeclareVectorOutputPort("generalized_force", nv, self._calc(0))
            self.DeclareVectorOutputPort("total_force", n, self._calc(1))
            self.DeclareVectorOutputPort("trim_force", n, self._calc(2))

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, **other._init_args, converter=converter)

        def _bounds(self, context, f):
            """Total-force bounds: [0, ∞) (no push) or [F_passive, F_passive + F_max f_L f_V cos α] (a ∈ [0, 1])."""
            if self._bounded:  # (F_act < 0 past the force–velocity curve's end, F_passive < 0 never: no push)
                passive = np.maximum(self._passive.Eval(context), 0.0)
                return passive, passive + np.maximum(self._active.Eval(context), 0.0)
            return np.zeros_like(f), np.full_like(f, np.inf)

        def _raw_trim(self, context, lo=None, hi=None):
            """ΔF: explicit K e + C ė, or the linearly implicit solve (module docstring); given the
            ΔF bounds [lo, hi] the implicit solve is over the muscles inside them, those at a bound held there
            (an active set, at most n passes: a clamped muscle adds no stiffness through A)."""
            ref = self._ref.Eval(context)
            e = self._l.Eval(context) - ref[: self._n]
            edot = self._ldot.Eval(context) - ref[self._n:]
            if not self._implicit:
                return self._k * e + self._c * edot
            R = np.asarray(self._r.Eval(context)).reshape(self._n, self._nv)
            h = self._h
            rhs = self._k * (e + h * edot) + self._c * edot
            self._plant.SetPositionsAndVelocities(self._plant_context, self._x.Eval(context))
            M = self._plant.CalcMassMatrix(self._plant_context)
            G = np.eye(self._n) + h * (h * self._k + self._c)[:, None] * (R @ np.linalg.solve(M, R.T))  # I + h D A
            if lo is None:
                return np.linalg.solve(G, rhs)
            dF = np.zeros(self._n)
            held = np.zeros(self._n, dtype=bool)
            for _ in range(self._n):
                free = ~held
                dF[free] = np.linalg.solve(G[np.ix_(free, free)], rhs[free] - G[np.ix_(free, held)] @ dF[held])
                out = free & ((dF < lo) | (dF > hi))
                if not out.any():
                    break
                dF[out] = np.clip(dF[out], lo[out], hi[out])
                held |= out
            return dF

        def _forces(self, context):
            f = self._f.Eval(context)
            lo, hi = self._bounds(context, f)
            trim = self._raw_trim(context, lo - f, hi - f)
            total = np.minimum(np.maximum(f + trim, lo), hi)
            return total, total - f

        def _calc(self, which: int):
            def calc(context, output: BasicVector):
                total, applied = self._forces(context)
                if which == 0:
                    R = self._r.Eval(context).reshape(self._n, self._nv)  # r = −∂l/∂q
                    output.SetFromVector(R.T @ applied)
                else:
                    output.SetFromVector(total if which == 1 else applied)
            return calc

    return Impl


LengthTrimController = LengthTrimController_[None]
