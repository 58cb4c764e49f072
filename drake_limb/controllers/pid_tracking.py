"""Strategy A: PID tracking of joint angles with group recruitment (Navacchia et al. 2019; METHODS §2).

Two forms of the PID, chosen by ``mode``:

* ``"activation"`` — the paper's form: the PID output is the group activation change
  Δa_g(t) = k_p e + k_i ∫e dt + k_d ė  (e = target − model angle, gains in 1/rad, s/rad, 1/(rad s)),
  recruited as a_m = a_m(t0) + W Δa (``recruitment``).
* ``"moment"`` (default) — the PID output is a joint moment added to an inverse-dynamics feedforward,
  τ*_j = τ_ID,j(t) + k_p e + k_i ∫e + k_d ė  [N·m/rad, N·m/(rad·s), N·m·s/rad], and the group drives s are
  solved so that the recruited muscles produce τ* (``drive_for_moments``). Stated departure from the paper: the
  prototype of this project found the activation form drifts at usable gains on a 1 ms explicit muscle loop
  (DESIGN.md); the feedforward + moment PID keeps the paper's recruitment law and activation bounds.

Where the recruited muscles cannot produce τ* (all of a group saturated), the shortfall is supplied by a reserve
moment on that coordinate, |τ_res| ≤ ``reserve_limit``, as OpenSim's CMC and static optimization do with reserve
actuators; it is an output, logged and reported, never hidden.

Activations are bounded by 0.02 ≤ a ≤ 1 and by what first-order activation dynamics can reach within one step;
the excitation that reaches the recruited activation is found by inverting the activation step (as CMC inverts
activation dynamics, Thelen & Anderson 2006).
"""

from __future__ import annotations

import sys

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_limb.controllers.recruitment import activations_from_drive, drive_for_moments
from drake_limb.muscles.activation import activation_step, excitation_for_activation


@TemplateSystem.define("PidRecruitmentController_", T_list=(float, AutoDiffXd), scope=sys.modules[__name__])
def PidRecruitmentController_(T):

    class Impl(LeafSystem_[T]):
        """Inputs: ``plant_state``, ``desired_state`` [q_d; v_d] of the k tracked coordinates, ``feedforward``
        (k) joint moments, ``baseline_activation`` a_m(t0) (or a time-varying baseline), and the muscle outputs
        ``moment_arms``, ``active_force_per_activation``, ``passive_force``, ``activation``. State: ∫e (k).
        Outputs: ``excitation`` (n), ``target_activation`` (n), ``moment_command`` (k), ``reserve_moment`` (k) and
        ``reserve_generalized_force`` (nv).

        Scalar-convertible (float, AutoDiffXd). Non-smooth by meaning: activation bounds, the active set of the
        recruitment, the reserve saturation and the τ switch of the activation step give piecewise derivatives."""

        def _construct(self, *, nq: int, nv: int, q_indices, v_indices, gains: np.ndarray, W: np.ndarray,
                       time_step: float, tau_act: np.ndarray, tau_deact: np.ndarray,
                       mode: str = "moment", a_min: float = 0.02, a_max: float = 1.0, reserve_limit: float = 0.0,
                       converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._init_args = dict(nq=nq, nv=nv, q_indices=q_indices, v_indices=v_indices, gains=gains, W=W,
                                   time_step=time_step, tau_act=tau_act, tau_deact=tau_deact, mode=mode, a_min=a_min,
                                   a_max=a_max, reserve_limit=reserve_limit)
            self._float = T is float
            self.set_name("pid_recruitment")
            self._nq, self._nv = nq, nv
            self._qi, self._vi = np.asarray(q_indices), np.asarray(v_indices)
            k = len(self._qi)
            n = W.shape[0]
            self._n, self._k = n, k
            self._gains = np.asarray(gains, dtype=float).reshape(k, 3)
            self._W = np.asarray(W, dtype=float)
            self._dt, self._tau_act, self._tau_deact = time_step, tau_act, tau_deact
            self._mode, self._a_min, self._a_max, self._reserve_limit = mode, a_min, a_max, reserve_limit
            self._x = self.DeclareVectorInputPort("plant_state", nq + nv)
            self._xd = self.DeclareVectorInputPort("desired_state", 2 * k)
            self._ff = self.DeclareVectorInputPort("feedforward", k)
            self._r = self.DeclareVectorInputPort("moment_arms", n * nv)
            self._fa = self.DeclareVectorInputPort("active_force_per_activation", n)
            self._fp = self.DeclareVectorInputPort("passive_force", n)
            self._a = self.DeclareVectorInputPort("activation", n)
            self._base = self.DeclareVectorInputPort("baseline_activation", n)
            self._int_index = self.DeclareDiscreteState(k)
            self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._integrate)
            self._cache_key = None
            self.DeclareVectorOutputPort("excitation", n, self._calc(lambda r: r[0]))
            self.DeclareVectorOutputPort("target_activation", n, self._calc(lambda r: r[1]))
            self.DeclareVectorOutputPort("moment_command", k, self._calc(lambda r: r[2]))
            self.DeclareVectorOutputPort("reserve_moment", k, self._calc(lambda r: r[3]))
            self.DeclareVectorOutputPort("reserve_generalized_force", nv, self._calc(lambda r: r[4]))

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, **other._init_args, converter=converter)

        def _error(self, context):
            x = self._x.Eval(context)
            xd = self._xd.Eval(context)
            e = xd[: self._k] - x[self._qi]
            edot = xd[self._k:] - x[self._nq + self._vi]
            return e, edot

        def _integrate(self, context, discrete_state):
            e, _ = self._error(context)
            integral = context.get_discrete_state(self._int_index).CopyToVector()
            discrete_state.get_mutable_vector(self._int_index).SetFromVector(integral + e * self._dt)

        def _calc(self, pick):
            def calc(context, output: BasicVector):
                output.SetFromVector(pick(self._compute(context)))
            return calc

        def _compute(self, context):
            integral = context.get_discrete_state(self._int_index).CopyToVector()
            if not self._float:  # AutoDiffXd: no cache (equal values may carry different derivatives)
                return self._outputs(context, integral)
            key = (context.get_time(), self._x.Eval(context).tobytes(), self._a.Eval(context).tobytes(),
                   integral.tobytes())
            if key == self._cache_key:
                return self._cache
            self._cache = self._outputs(context, integral)
            self._cache_key = key
            return self._cache

        def _outputs(self, context, integral):
            e, edot = self._error(context)
            kp, ki, kd = self._gains.T
            pid = kp * e + ki * integral + kd * edot
            a = self._a.Eval(context)
            # Activations reachable within one step of the activation dynamics.
            step = (self._dt, self._tau_act, self._tau_deact)
            lower = np.maximum(self._a_min, activation_step(0.0, a, *step, check=False))
            upper = np.minimum(self._a_max, activation_step(1.0, a, *step, check=False))
            if self._mode == "moment":
                R = self._r.Eval(context).reshape(self._n, self._nv)[:, self._vi]
                tau = self._ff.Eval(context) + pid
                _, target, achieved = drive_for_moments(tau, R, self._fa.Eval(context), self._fp.Eval(context),
                                                        self._base.Eval(context), self._W, lower, upper)
                reserve = np.clip(tau - achieved, -self._reserve_limit, self._reserve_limit)
            else:
                tau = pid
                target = activations_from_drive(self._base.Eval(context), self._W, pid, lower, upper)
                reserve = np.zeros(self._k)
            u = excitation_for_activation(target, a, *step, check=False)
            generalized = np.zeros(self._nv, dtype=float if self._float else object)
            generalized[self._vi] = reserve
            return u, target, tau, reserve, generalized

    return Impl


PidRecruitmentController = PidRecruitmentController_[None]
