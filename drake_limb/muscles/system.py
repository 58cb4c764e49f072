"""One vectorized LeafSystem for all muscles: activation dynamics + rigid-tendon Hill contraction + paths.

Inputs:  ``plant_state`` [q; v], ``excitation`` u (n,) in [0, 1].
State:   activation a (n,), discrete, advanced every ``time_step`` by the exact exponential step of the
         first-order activation dynamics (Thelen 2003 / Winters 1995; τ frozen over the step); with
         ``tendon="elastic"`` also the fiber lengths l_M (n,), advanced by the implicit fiber–tendon step of
         ``drake_limb.muscles.elastic_tendon`` (the rigid tendon has no contraction state).
Outputs: ``generalized_force`` τ = −(∂l_MT/∂v)ᵀ F_T (nv,) into the plant's applied generalized force;
         ``activation``, ``tendon_force``, ``musculotendon_length``, ``norm_fiber_length``,
         ``active_force_per_activation`` (F_max f_L f_V cos α), ``passive_force`` (F_max f_PE cos α),
         ``moment_arms`` (n·nv, row-major, r = −∂l_MT/∂q).
Every output depends only on the plant state and the activation state (declared), so feeding the
excitation back from a controller that reads these outputs forms no algebraic loop.

Scalar types (``MuscleSystem_[T]``, T = float or AutoDiffXd; ``MuscleSystem`` is the float one): ``ToAutoDiffXd()``
converts it for direct collocation and linearization (see ``Impl``'s docstring).

One system for all muscles because Python per-system, per-step overhead dominates (DESIGN.md: ten separate
muscle systems cost 1.4 s per simulated second, one vectorized system 0.07–0.17 s).
"""

from __future__ import annotations

import sys

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_limb.errors import InputError
from drake_limb.muscles.activation import activation_step
from drake_limb.muscles.curves import FusedCurves
from drake_limb.muscles.elastic_tendon import elastic_tendon_step
from drake_limb.muscles.contraction import MuscleArrays, rigid_tendon_force, rigid_tendon_state
from drake_limb.muscles.paths import MusclePaths


@TemplateSystem.define("MuscleSystem_", T_list=(float, AutoDiffXd), scope=sys.modules[__name__])
def MuscleSystem_(T):

    class Impl(LeafSystem_[T]):
        """Scalar-convertible (float, AutoDiffXd): ``ToAutoDiffXd()`` gives a copy whose paths run on the
        plant's ``ToAutoDiffXd()`` (``MusclePaths.for_scalar``). Every step is scalar-generic except the clip of
        the excitation to [0, 1], the τ switch of the activation step and the slack-tendon clamp (piecewise
        derivatives there); the elastic fiber solve gets implicit-function-theorem derivatives."""

        def _construct(self, paths: MusclePaths, *, nq: int, nv: int, time_step: float,
                       initial_activation: np.ndarray | float = 0.02, tendon: str = "rigid",
                       initial_fiber_length: np.ndarray | None = None, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self.set_name("muscles")
            self._float = T is float
            self._init_args = dict(nq=nq, nv=nv, time_step=time_step, initial_activation=initial_activation,
                                   tendon=tendon, initial_fiber_length=initial_fiber_length)
            self._paths = paths.for_scalar(T)
            self._arrays = MuscleArrays.from_muscles(paths.muscles)
            self._nq, self._nv, self._dt = nq, nv, time_step
            n = paths.num_muscles
            self._n = n
            self._tau_act = np.array([m.activation_time_constant for m in paths.muscles])
            self._tau_deact = np.array([m.deactivation_time_constant for m in paths.muscles])
            activation_step(0.0, 0.0, time_step, self._tau_act, self._tau_deact)  # checks the time constants once
            a0 = np.broadcast_to(np.asarray(initial_activation, dtype=float), (n,)).copy()
            self._state_port = self.DeclareVectorInputPort("plant_state", nq + nv)
            self._u_port = self.DeclareVectorInputPort("excitation", n)
            self._a_index = self.DeclareDiscreteState(a0)
            if tendon not in ("rigid", "elastic"):
                raise InputError(f"tendon must be 'rigid' or 'elastic', got {tendon!r}", "muscles.tendon")
            self._elastic = tendon == "elastic"
            if self._elastic:
                if initial_fiber_length is None:
                    raise InputError("an elastic tendon needs initial fiber lengths", "muscles.tendon")
                self._fused = FusedCurves(self._arrays.passive_strain, self._arrays.tendon_strain,
                                          self._arrays.passive_zero_length)
                self._lm_index = self.DeclareDiscreteState(np.asarray(initial_fiber_length, dtype=float))
            self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update_activation)
            deps = {self.input_port_ticket(self._state_port.get_index()), self.xd_ticket()}
            self._cache_key = None
            for name, size, fn in [
                ("generalized_force", nv, lambda r: r["tau"]),
                ("activation", n, lambda r: r["a"]),
                ("tendon_force", n, lambda r: r["force"]),
                ("musculotendon_length", n, lambda r: r["l_mt"]),
                ("musculotendon_speed", n, lambda r: r["l_mt_speed"]),
                ("norm_fiber_length", n, lambda r: r["norm_l"]),
                ("active_force_per_activation", n, lambda r: r["active"]),
                ("passive_force", n, lambda r: r["passive"]),
                ("moment_arms", n * nv, lambda r: r["moment_arms"]),
            ]:
                self.DeclareVectorOutputPort(name, size, self._make_calc(fn), prerequisites_of_calc=deps)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._paths, **other._init_args, converter=converter)

        @property
        def num_muscles(self) -> int:
            return self._n

        def _make_calc(self, pick):
            def calc(context, output: BasicVector):
                output.SetFromVector(pick(self._evaluate(context)))
            return calc

        def _evaluate(self, context):
            x = self._state_port.Eval(context)
            # Copies: the arrays Drake hands out view the context's memory, which the cache must not outlive.
            a = context.get_discrete_state(self._a_index).CopyToVector()
            l_prev = context.get_discrete_state(self._lm_index).CopyToVector() if self._elastic else None
            if not self._float:  # AutoDiffXd: no cache (entries equal in value may differ in derivatives)
                return self._outputs(x, a, l_prev)
            key = (context.get_time(), x.tobytes(), a.tobytes(), None if l_prev is None else l_prev.tobytes())
            if key == self._cache_key:
                return self._cache
            self._cache = self._outputs(x, a, l_prev)
            self._cache_key = key
            return self._cache

        def _outputs(self, x, a, l_prev):
            q, v = x[: self._nq], x[self._nq:]
            geom = self._paths.evaluate(q, v)
            if self._elastic:
                st = elastic_tendon_step(a, geom.length, l_prev, self._dt, self._arrays, fused=self._fused,
                                         l_mt_speed=geom.lengthening_speed)
                force, active, passive = st.tendon_force, st.active_per_activation, st.passive
                norm_l, fiber_length = st.norm_fiber_length, st.fiber_length
            else:
                state = rigid_tendon_state(geom.length, geom.lengthening_speed, self._arrays)
                force, active, passive = rigid_tendon_force(a, state, self._arrays)
                norm_l, fiber_length = state.norm_fiber_length, None
            return {
                "tau": -geom.dl_dv.T @ force,
                "a": a,
                "force": force,
                "l_mt": geom.length,
                "l_mt_speed": geom.lengthening_speed,
                "norm_l": norm_l,
                "fiber_length": fiber_length,
                "active": active,
                "passive": passive,
                "moment_arms": geom.moment_arms.ravel(),
            }

        def _update_activation(self, context, discrete_state):
            u = np.clip(self._u_port.Eval(context), 0.0, 1.0)
            a = context.get_discrete_state(self._a_index).CopyToVector()
            discrete_state.get_mutable_vector(self._a_index).SetFromVector(
                activation_step(u, a, self._dt, self._tau_act, self._tau_deact, check=False))
            if self._elastic:
                discrete_state.get_mutable_vector(self._lm_index).SetFromVector(self._evaluate(context)["fiber_length"])

    return Impl


MuscleSystem = MuscleSystem_[None]
