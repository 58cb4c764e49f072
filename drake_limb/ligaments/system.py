"""One vectorized LeafSystem for all ligament bundles (Blankevoort 1991 law along polyline paths), METHODS §5.

Input:   ``plant_state`` [q; v].
Outputs: ``generalized_force`` τ = −(∂l/∂v)ᵀ f (nv,) into the plant's applied generalized force;
         ``force`` f (n,) bundle tension [N] (spring + damping, ≥ 0); ``strain`` ε (n,); ``length`` l (n,) [m].
Every output depends only on ``plant_state`` (declared), so no algebraic loop forms with the plant.
Scalar types: ``LigamentSystem_[T]``, T = float or AutoDiffXd (``LigamentSystem`` is the float one).

Path length, ∂l/∂v and l̇ come from ``drake_limb.muscles.paths.MusclePaths`` (the same polyline kinematics as the
muscles, coupled-offset corrections included; wrap surfaces are not modelled). Strain ε = (l − l0)/l0, strain
rate ε̇ = l̇/l0, f = max(0, f_spring(ε) + f_damping(ε, ε̇)) (``drake_limb.ligaments.law``).
"""

from __future__ import annotations

import sys

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_limb.errors import InputError
from drake_limb.ligaments.description import Ligament
from drake_limb.ligaments.law import blankevoort_force, damping_force
from drake_limb.muscles.paths import MusclePaths


@TemplateSystem.define("LigamentSystem_", T_list=(float, AutoDiffXd), scope=sys.modules[__name__])
def LigamentSystem_(T):

    class Impl(LeafSystem_[T]):
        """Ligament forces of ``ligaments`` on a finalized float ``plant`` (see module docstring).

        Args:
            plant: the MultibodyPlant (finalized) the path points' bodies belong to.
            ligaments: the bundles (``Ligament``), at least one.
            coupled_offsets: ``LimbPlant.coupled_offsets`` of a hinge-approximated knee (None: none).

        Scalar-convertible (float, AutoDiffXd): ``ToAutoDiffXd()`` evaluates the paths on the plant's
        ``ToAutoDiffXd()`` (``MusclePaths.for_scalar``); the law's pieces (slack, toe, linear, damping on/off,
        tension only) give piecewise derivatives.
        """

        def _construct(self, plant, ligaments, coupled_offsets: dict | None = None, converter=None):
            ligaments = tuple(ligaments)
            if not ligaments:
                raise InputError("LigamentSystem needs at least one ligament")
            if not all(isinstance(lig, Ligament) for lig in ligaments):
                raise InputError("LigamentSystem: ligaments must be Ligament objects")
            for lig in ligaments:
                for body in lig.bodies:
                    if not plant.HasBodyNamed(body):
                        raise InputError(f"ligament {lig.name!r}: path point on body {body!r}, not in the plant")
            self._setup(MusclePaths(plant, ligaments, coupled_offsets), converter)

        def _construct_copy(self, other, converter=None):
            self._setup(other._paths, converter)

        def _setup(self, paths: MusclePaths, converter):
            LeafSystem_[T].__init__(self, converter)
            self.set_name("ligaments")
            ligaments = paths.muscles
            self.ligaments = ligaments
            self._float = T is float
            self._paths = paths.for_scalar(T)
            plant = self._paths._plant
            self._nq, self._nv = plant.num_positions(), plant.num_velocities()
            self._n = len(ligaments)
            self._k = np.array([lig.linear_stiffness for lig in ligaments])
            self._l0 = np.array([lig.slack_length for lig in ligaments])
            self._e1 = np.array([lig.transition_strain for lig in ligaments])
            self._c = np.array([lig.damping_coefficient for lig in ligaments])
            self._state_port = self.DeclareVectorInputPort("plant_state", self._nq + self._nv)
            deps = {self.input_port_ticket(self._state_port.get_index())}
            self._cache_key = None
            self._cache = None
            for name, size in (("generalized_force", self._nv), ("force", self._n), ("strain", self._n),
                               ("length", self._n)):
                self.DeclareVectorOutputPort(name, size, self._make_calc(name), prerequisites_of_calc=deps)

        @property
        def num_ligaments(self) -> int:
            return self._n

        @property
        def paths(self) -> MusclePaths:
            return self._paths

        def get_plant_state_input_port(self):
            return self._state_port

        def _make_calc(self, key: str):
            def calc(context, output: BasicVector):
                output.SetFromVector(self._evaluate(context)[key])
            return calc

        def _evaluate(self, context):
            if not self._float:  # AutoDiffXd: no cache (equal values may carry different derivatives)
                x = self._state_port.Eval(context)
                return self.evaluate(x[: self._nq], x[self._nq:])
            x = np.asarray(self._state_port.Eval(context), dtype=float)
            key = x.tobytes()
            if key == self._cache_key:
                return self._cache
            self._cache = self.evaluate(x[: self._nq], x[self._nq:])
            self._cache_key = key
            return self._cache

        def evaluate(self, q: np.ndarray, v: np.ndarray) -> dict[str, np.ndarray]:
            """Outputs at (q, v) without a context: generalized_force, force, strain, length, strain_rate,
            spring_force, damping_force. q, v: floats or AutoDiffXd object arrays."""
            geom = self._paths.evaluate(_scalars(q), _scalars(v))
            eps = (geom.length - self._l0) / self._l0
            rate = geom.lengthening_speed / self._l0
            spring = blankevoort_force(eps, self._k, self._e1)
            damping = damping_force(eps, rate, self._c)
            force = np.maximum(spring + damping, 0.0)
            return {"generalized_force": -geom.dl_dv.T @ force, "force": force, "strain": eps,
                    "length": geom.length, "strain_rate": rate, "spring_force": spring, "damping_force": damping}

    return Impl


def _scalars(x):
    """Float array, or the object array of AutoDiffXd as given."""
    x = np.asarray(x)
    return x if x.dtype == object else np.asarray(x, dtype=float)


LigamentSystem = LigamentSystem_[None]
