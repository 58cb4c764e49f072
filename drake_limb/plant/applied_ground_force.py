"""Measured ground reaction force applied to a foot body at the measured centre of pressure.

Input ``grf`` (9,): force f_W [N], centre of pressure p_WCoP [m], free moment τ_W [N·m], all in world. Input
``body_poses`` from the plant. Output ``spatial_forces``: one ExternallyAppliedSpatialForce on the foot whose
application point is the CoP expressed in the body frame, p_BoCoP_B = X_WB⁻¹ p_WCoP (Drake wants it in B).
Below ``threshold`` [N] of vertical force the foot is in swing and nothing is applied (CoP is undefined there).
Scalar types: ``AppliedGroundForce_[T]``, T = float or AutoDiffXd (``AppliedGroundForce`` is the float one).
"""

from __future__ import annotations

import sys

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform_
from pydrake.multibody.math import SpatialForce_
from pydrake.multibody.plant import ExternallyAppliedSpatialForce_
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem


@TemplateSystem.define("AppliedGroundForce_", T_list=(float, AutoDiffXd), scope=sys.modules[__name__])
def AppliedGroundForce_(T):

    class Impl(LeafSystem_[T]):
        """Scalar-convertible (float, AutoDiffXd); the swing/stance switch on the vertical force is a threshold,
        so derivatives are those of the active branch (zero in swing)."""

        def _construct(self, plant, body_name: str, *, vertical_axis: int = 1, threshold: float = 1.0,
                       converter=None):
            body = plant.GetBodyByName(body_name)
            self._setup(body_name, body.index(), plant.num_bodies(), vertical_axis, threshold, converter)

        def _construct_copy(self, other, converter=None):
            self._setup(*other._args, converter)

        def _setup(self, body_name, body_index, num_bodies, vertical_axis, threshold, converter):
            LeafSystem_[T].__init__(self, converter)
            self._args = (body_name, body_index, num_bodies, vertical_axis, threshold)
            self.set_name(f"applied_grf_{body_name}")
            self._body_index = body_index
            self._vertical, self._threshold = vertical_axis, threshold
            self._zero = np.zeros(3) if T is float else np.array([AutoDiffXd(0.0)] * 3, dtype=object)
            self._force_type, self._spatial_force = ExternallyAppliedSpatialForce_[T], SpatialForce_[T]
            # The plant's body_poses port: one X_WB per body (std::vector<RigidTransform<T>>).
            self._poses = self.DeclareAbstractInputPort("body_poses",
                                                        AbstractValue.Make([RigidTransform_[T]()] * num_bodies))
            self._grf = self.DeclareVectorInputPort("grf", 9)
            self.DeclareAbstractOutputPort(
                "spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce_[T]()]), self._calc)

        def _calc(self, context, output):
            g = self._grf.Eval(context)
            force = self._force_type()
            force.body_index = self._body_index
            if g[self._vertical] > self._threshold:
                X_WB = self._poses.Eval(context)[int(self._body_index)]
                force.p_BoBq_B = X_WB.inverse().multiply(g[3:6])
                force.F_Bq_W = self._spatial_force(g[6:9], g[0:3])
            else:
                force.p_BoBq_B = self._zero
                force.F_Bq_W = self._spatial_force(self._zero, self._zero)
            output.set_value([force])

    return Impl


AppliedGroundForce = AppliedGroundForce_[None]
