"""Moco example2DWalking tracking pieces: the smooth sphere contact force against OpenSim, and a tiny tracking
problem that converges and meets its symmetry / periodicity constraints."""

from pathlib import Path

import numpy as np
import pytest

from drake_limb.model.limb_model import load_limb_model
from drake_limb.optimization.moco_tracking import MODEL, build_moco_tracking, spline_references, symmetry_pairs
from drake_limb.optimization.smooth_contact import PlantContacts, read_smooth_sphere_contacts
from drake_limb.plant.limb_plant import AddLimbPlant

DATA = Path(MODEL).parent
OSIM = DATA / "2D_gait.osim"


def _plant():
    m = load_limb_model(MODEL)
    limb = AddLimbPlant(None, m.description, time_step=0.0, coupled_reference=m.coupled_reference)
    return m, limb.plant


def test_contact_force_matches_opensim():
    osim = pytest.importorskip("opensim")
    m, plant = _plant()
    ctx = plant.CreateDefaultContext()
    pc = PlantContacts(plant, read_smooth_sphere_contacts(OSIM))
    om = osim.Model(str(OSIM))
    state = om.initSystem()
    coords = m.tracked_coordinates
    times = np.array([0.0, 0.1, 0.24, 0.38])
    q, v, _, _ = spline_references(times, coords, DATA / "referenceCoordinates.sto", DATA / "referenceGRF.sto")
    rng = np.random.default_rng(1)
    v = v + rng.normal(0.0, 0.3, v.shape)   # slip and normal speeds off the reference
    checked = 0
    for qi, vi in zip(q, v):
        qp, vp = np.zeros(plant.num_positions()), np.zeros(plant.num_velocities())
        for c, x, xd in zip(coords, qi, vi):
            om.getCoordinateSet().get(c).setValue(state, float(x), False)
            om.getCoordinateSet().get(c).setSpeedValue(state, float(xd))
            j = plant.GetJointByName(c)
            qp[j.position_start()], vp[j.velocity_start()] = x, xd
        om.realizeVelocity(state)
        plant.SetPositions(ctx, qp)
        plant.SetVelocities(ctx, vp)
        for c, fp in zip(pc.contacts, pc.forces(ctx)):
            rec = osim.Force.safeDownCast(om.getComponent("/" + c.name)).getRecordValues(state)
            ref = np.array([rec.get(k) for k in range(3)])   # force on the sphere, ground frame
            ours = np.zeros(3) if fp is None else fp[0]
            assert np.linalg.norm(ours - ref) <= 1e-6 * max(np.linalg.norm(ref), 1.0), (c.name, ours, ref)
            checked += np.linalg.norm(ref) > 10.0
    assert checked >= 4   # several loaded contacts were compared, not only zeros


def test_symmetry_pairs_as_the_example():
    coords = load_limb_model(MODEL).tracked_coordinates
    pairs = symmetry_pairs(coords, ["soleus_r", "soleus_l"])
    assert ("q", "hip_flexion_r", "hip_flexion_l") in pairs and ("v", "knee_angle_l", "knee_angle_r") in pairs
    assert ("q", "pelvis_tx", "pelvis_tx") not in pairs and ("v", "pelvis_tx", "pelvis_tx") in pairs
    assert ("q", "lumbar", "lumbar") in pairs and ("r", "lumbar", "lumbar") in pairs
    assert ("a", "soleus_r", "soleus_l") in pairs and ("a", "soleus_l", "soleus_r") in pairs


def test_tiny_tracking_problem_converges_and_is_symmetric():
    coords = load_limb_model(MODEL).tracked_coordinates
    T, N = 0.47, 3
    t = np.linspace(0.0, T, N)
    q, v, vd, grf = spline_references(t, coords, DATA / "referenceCoordinates.sto", DATA / "referenceGRF.sto")
    P = build_moco_tracking(t, q, v, grf, vdot_guess=vd)
    sol = P.problem.solve("ipopt", tolerance=1e-3, max_iterations=500)
    assert sol.success, sol.status
    # symmetry: right at t=0 equals left at T (and the reverse), periodic pelvis tilt/height, lumbar.
    ix = {c: j for j, c in enumerate(coords)}
    for side, other in (("r", "l"), ("l", "r")):
        for joint in ("hip_flexion", "knee_angle", "ankle_angle"):
            assert abs(sol.q[0, ix[f"{joint}_{side}"]] - sol.q[-1, ix[f"{joint}_{other}"]]) < 1e-6
            assert abs(sol.v[0, ix[f"{joint}_{side}"]] - sol.v[-1, ix[f"{joint}_{other}"]]) < 1e-6
    for c in ("pelvis_tilt", "pelvis_ty", "lumbar"):
        assert abs(sol.q[0, ix[c]] - sol.q[-1, ix[c]]) < 1e-6
    assert abs(sol.v[0, ix["pelvis_tx"]] - sol.v[-1, ix["pelvis_tx"]]) < 1e-6
    m = P.muscles
    for j, name in enumerate(m):
        mirror = name[:-1] + ("l" if name.endswith("r") else "r")
        assert abs(sol.activation[0, j] - sol.activation[-1, m.index(mirror)]) < 1e-6
    # the dynamics hold with no pelvis reserve (unactuated), and the contact forces carry the body weight
    assert sol.max_violation["dynamics"]["value"] < 1e-1
    assert np.allclose(sol.reserve[:, [ix[c] for c in coords if c != "lumbar"]], 0.0)
    assert set(sol.objective_terms) >= {"tracking", "speed_tracking", "excitation_effort", "grf_tracking"}
    mid_support = sol.contact_force[:, :, 1].sum(axis=1)
    assert np.all(mid_support > 0.3 * P.body_weight)
