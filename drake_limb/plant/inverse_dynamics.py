"""Inverse dynamics of the limb plant along a trial, with gravity and the measured ground force.

τ_ID = M(q) q̈ + C(q, q̇) q̇ − τ_g(q) − Σ J_Bᵀ F_B,ext
computed with ``CalcInverseDynamics``; gravity comes in through ``CalcForceElementsContribution`` (Drake's
inverse dynamics leaves force elements out) and the ground force as a body spatial force on the foot at the
centre of pressure. These are the generalized forces the muscles (tracked coordinates) and the PD actuators
(prescribed coordinates) must supply.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.tree import MultibodyForces

from drake_limb.model.trial import Trial


def add_ground_force(plant, context, body, grf_row: np.ndarray, forces: MultibodyForces, vertical_axis: int = 1,
                     threshold: float = 1.0) -> None:
    """Add the measured force/CoP/free moment row (9,) on ``body`` at the CoP (skipped in swing: see
    ``AppliedGroundForce``)."""
    if grf_row[vertical_axis] <= threshold:
        return
    p_BCoP_W = grf_row[3:6] - body.EvalPoseInWorld(context).translation()
    body.AddInForce(context, p_BCoP_W, SpatialForce(grf_row[6:9], grf_row[0:3]), plant.world_frame(), forces)


def plant_positions(limb, trial: Trial, q_trial: np.ndarray) -> np.ndarray:
    """Map rows of trial coordinates (trial order) to plant position vectors; coordinates the trial lacks keep the
    plant's default positions."""
    plant = limb.plant
    q = np.tile(plant.GetDefaultPositions(), (q_trial.shape[0], 1))
    for j, name in enumerate(trial.coordinates):
        q[:, limb.q_index(name)] = q_trial[:, j]
    return q


def storage_positions(limb, description, storage) -> np.ndarray:
    """(T, nq) plant positions of every row of a coordinates ``Storage`` (.mot/.sto): the columns named after
    the description's independent coordinates (degrees → rad for rotations when the file says ``inDegrees``),
    every other position at the plant's default."""
    q0 = limb.plant.GetPositions(limb.plant.CreateDefaultContext())
    q = np.tile(q0, (len(storage.data), 1))
    for c in description.independent_coordinates:
        if c.name in storage.columns:
            x = np.asarray(storage.data)[:, storage.columns.index(c.name)]
            q[:, limb.q_index(c.name)] = np.radians(x) if (storage.in_degrees and c.is_rotation) else x
    return q


def plant_velocities(limb, trial: Trial, v_trial: np.ndarray) -> np.ndarray:
    plant = limb.plant
    v = np.zeros((v_trial.shape[0], plant.num_velocities()))
    for j, name in enumerate(trial.coordinates):
        v[:, limb.v_index(name)] = v_trial[:, j]
    return v


def inverse_dynamics(limb, trial: Trial, times: np.ndarray, grf_body: str) -> np.ndarray:
    """Generalized forces (len(times), nv) that reproduce the trial's motion under gravity and measured GRF."""
    plant = limb.plant
    context = plant.CreateDefaultContext()
    body = plant.GetBodyByName(grf_body)
    q = plant_positions(limb, trial, trial.q(times))
    v = plant_velocities(limb, trial, trial.q(times, 1))
    vdot = plant_velocities(limb, trial, trial.q(times, 2))
    grf = trial.grf_at(times)
    forces = MultibodyForces(plant)
    tau = np.empty((len(times), plant.num_velocities()))
    for k in range(len(times)):
        plant.SetPositions(context, q[k])
        plant.SetVelocities(context, v[k])
        forces.SetZero()
        plant.CalcForceElementsContribution(context, forces)
        add_ground_force(plant, context, body, grf[k], forces)
        tau[k] = plant.CalcInverseDynamics(context, vdot[k], forces)
    return tau
