"""The one-joint arm the collocation tests solve by hand: a body of mass m (centre of mass at L along its x axis)
hinged at the origin about z ("theta"), gravity −y; muscles from the world to the arm close the problem."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RevoluteJoint, RotationalInertia, SpatialInertia

M_ARM, L_COM, G = 2.0, 0.3, 9.81


def arm_plant() -> MultibodyPlant:
    """The finalized continuous plant of the arm."""
    plant = MultibodyPlant(0.0)
    body = plant.AddRigidBody("arm", SpatialInertia.MakeFromCentralInertia(
        M_ARM, np.array([L_COM, 0.0, 0.0]), RotationalInertia(1e-3, 1e-3, 1e-3)))
    plant.AddJoint(RevoluteJoint("theta", plant.world_frame(), body.body_frame(), [0.0, 0.0, 1.0]))
    plant.mutable_gravity_field().set_gravity_vector([0.0, -G, 0.0])
    plant.Finalize()
    return plant
