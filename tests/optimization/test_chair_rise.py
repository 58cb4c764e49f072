"""The Moco squat-to-stand model (models/moco_squat_to_stand) and the predictive chair rise."""

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "models/moco_squat_to_stand/limb.yaml"
C = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]


def _ours():
    from drake_limb.model.limb_model import load_limb_model
    from drake_limb.muscles.paths import MusclePaths
    from drake_limb.plant.limb_plant import AddLimbPlant

    m = load_limb_model(MODEL)
    limb = AddLimbPlant(None, m.description, time_step=0.0, coupled_reference=m.coupled_reference)
    return m, limb, MusclePaths(limb.plant, m.description.muscles, limb.coupled_offsets)


def test_model_builds_foot_rooted():
    m, limb, _ = _ours()
    assert limb.plant.num_positions() == 3
    assert sorted(limb.coordinates) == sorted(C)
    assert abs(sum(b.mass for b in m.description.bodies) - m.mass) < 1e-3


def _compare(pose):
    osim = pytest.importorskip("opensim")
    m, limb, paths = _ours()
    om = osim.Model(str(MODEL.parent / "squatToStand_3dof9musc.osim"))
    s = om.initSystem()
    cs = om.getCoordinateSet()
    q = np.zeros(limb.plant.num_positions())
    for c, v in zip(C, pose):
        q[limb.q_index(c)] = v
        cs.get(c).setValue(s, v, False)
    cs.get("knee_angle_r_beta").setValue(s, -pose[1], False)  # the coupler: beta = -knee
    om.realizePosition(s)
    g = paths.evaluate(q)
    dL, dr = {}, {}
    for i, mus in enumerate(m.description.muscles):
        om_m = om.getMuscles().get(mus.name)
        dL[mus.name] = abs(om_m.getLength(s) - g.length[i])
        dr[mus.name] = max(abs(om_m.computeMomentArm(s, cs.get(c)) - g.moment_arms[i, limb.v_index(c)]) for c in C)
    return dL, dr


@pytest.mark.parametrize("pose", [(-1.0, -1.0, -0.3), (-1.5, -1.5, -0.4)])
def test_paths_match_opensim_within_1mm(pose):
    dL, dr = _compare(pose)
    assert max(dL.values()) < 1e-3, dL
    assert max(dr.values()) < 1e-3, dr


def test_known_deviation_med_gas_wrap_standing():
    """Standing (all 0): med_gas_r's double-cylinder wrap is 6.2 mm longer than OpenSim's (a wrapping-module
    difference, reported); every other muscle is within 1 mm. Fails when that changes, so it gets revisited."""
    dL, _ = _compare((0.0, 0.0, 0.0))
    assert all(v < 1e-3 for k, v in dL.items() if k != "med_gas_r"), dL
    assert 5e-3 < dL["med_gas_r"] < 7.5e-3


def test_coarse_predictive_solve_meets_boundaries():
    from drake_limb.optimization.predictive import load_predictive_spec, predict

    spec = load_predictive_spec(ROOT / "diagrams/chair_rise_predict.yaml").replace(
        knots=11, tolerance=1e-3, max_iterations=500, coordinates_out=None, grf_out=None)
    pp, sol, an = predict(None, spec=spec, write=False)
    assert sol.success, sol.status
    np.testing.assert_allclose(sol.q[0], pp.q0, atol=1e-6)
    np.testing.assert_allclose(sol.q[-1], pp.q1, atol=1e-6)
    np.testing.assert_allclose(sol.v[[0, -1]], 0.0, atol=1e-6)
    np.testing.assert_allclose(sol.vdot[[0, -1]], 0.0, atol=1e-6)  # static_ends: from a hold to a hold
    assert sol.max_violation["dynamics"]["value"] < 0.1   # N m
    assert an["peak_quadriceps_N"] > 0
    assert np.abs(sol.reserve).max() < 5.0  # one side of a bilateral rise: the muscles carry it (N m)


def test_boundary_pose_outside_range_is_refused_before_solving():
    from drake_limb.errors import InputError
    from drake_limb.optimization.predictive import build_predictive_problem, load_predictive_spec

    spec = load_predictive_spec(ROOT / "diagrams/chair_rise_predict.yaml")
    bad = spec.replace(initial_deg={**spec.initial_deg, "hip_flexion_r": -125.0})  # range [-120, 30] deg
    with pytest.raises(InputError, match=r"initial hip_flexion_r = -125.00 deg is outside .*\[-120.00, 30.00\]"):
        build_predictive_problem(bad)


def test_bilateral_model_halves_the_trunk_and_drops_soleus_passive_force():
    from drake_limb.model.limb_model import load_limb_model

    one = load_limb_model(MODEL).description
    two = load_limb_model(MODEL.parent / "limb_bilateral.yaml")
    mass = {b.name: b.mass for b in one.bodies}
    for b in two.description.bodies:
        assert b.mass == pytest.approx(mass[b.name] * (0.5 if b.name in ("pelvis", "torso") else 1.0))
    legs_and_trunk = 2 * sum(m for n, m in mass.items() if n not in ("pelvis", "torso")) + mass["pelvis"] + mass["torso"]
    assert two.mass == pytest.approx(legs_and_trunk, abs=1e-2)
    soleus = next(m for m in two.description.muscles if m.name == "soleus_r")
    assert soleus.passive_fiber_strain_at_one_norm_force == 10.0


@pytest.mark.parametrize("extra, message", [
    ("body_mass_scale: {thorax: 0.5}\n", "not in the model"),
    ("body_mass_scale: {torso: -1}\n", "positive number"),
    ("muscle_overrides: {soleus_r: {colour: 1}}\n", "unknown fields"),
    ("muscle_overrides: {soleus_r: {max_isometric_force: -5}}\n", "must be positive"),
])
def test_limb_file_adjustments_reject_bad_input(tmp_path, extra, message):
    from drake_limb.errors import InputError
    from drake_limb.model.limb_model import load_limb_model

    text = MODEL.read_text() + extra
    path = MODEL.parent / f"_tmp_{tmp_path.name}.yaml"  # beside the .osim it names
    path.write_text(text)
    try:
        with pytest.raises(InputError, match=message):
            load_limb_model(path)
    finally:
        path.unlink()
