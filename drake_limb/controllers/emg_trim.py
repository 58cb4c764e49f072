"""Strategy B: EMG-driven feedforward with feedback trim (Razu & Guess 2018; METHODS §3).

The feedforward is the muscle system itself driven by the EMG excitations (envelope → activation dynamics → Hill
force). The trim adds, per muscle, a force proportional to how much longer the musculotendon is in the forward
simulation than in the inverse-kinematics reference, with gains scaled by PCSA:

    ΔF_m = PCSA_m [k (l_FD − l_IK) + c (l̇_FD − l̇_IK)],     F_m,total = max(F_m,Hill + ΔF_m, 0)

(a muscle can be unloaded by the trim but never pushes). The trim acts through the muscle's own moment arms:
τ_trim = −(∂l/∂v)ᵀ (F_total − F_Hill).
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

        def _construct(self, *, n: int, nv: int, pcsa: np.ndarray, stiffness: float, damping: float, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._init_args = dict(n=n, nv=nv, pcsa=pcsa, stiffness=stiffness, damping=damping)
            self.set_name("length_trim")
            self._n, self._nv = n, nv
            self._k, self._c = np.asarray(pcsa) * stiffness, np.asarray(pcsa) * damping
            self._l = self.DeclareVectorInputPort("musculotendon_length", n)
            self._ldot = self.DeclareVectorInputPort("musculotendon_speed", n)
            self._f = self.DeclareVectorInputPort("tendon_force", n)
            self._r = self.DeclareVectorInputPort("moment_arms", n * nv)
            self._ref = self.DeclareVectorInputPort("reference_length", 2 * n)
            self.DeclareVectorOutputPort("generalized_force", nv, self._calc(0))
            self.DeclareVectorOutputPort("total_force", n, self._calc(1))
            self.DeclareVectorOutputPort("trim_force", n, self._calc(2))

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, **other._init_args, converter=converter)

        def _forces(self, context):
            ref = self._ref.Eval(context)
            f = self._f.Eval(context)
            trim = self._k * (self._l.Eval(context) - ref[: self._n]) + self._c * (self._ldot.Eval(context)
                                                                                     - ref[self._n:])
            total = np.maximum(f + trim, 0.0)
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
