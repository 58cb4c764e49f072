"""The batched smooth sphere contact law and its partials, and the knot dynamics' hand-assembled Jacobian (contact
partials, grouped path differences, declared sparsity) against central differences, on Moco's 2-D walking model."""

from pathlib import Path

import numpy as np
import pytest
from pydrake.multibody.tree import MultibodyForces

from drake_limb.model.limb_model import load_limb_model
from drake_limb.optimization.knot_dynamics import column_groups
from drake_limb.optimization.moco_tracking import MODEL, build_moco_tracking, spline_references
from drake_limb.optimization.smooth_contact import (ContactArrays, contact_force, contact_forces_batch,
                                                    read_smooth_sphere_contacts)

DATA = Path(MODEL).parent
OSIM = DATA / "2D_gait.osim"


@pytest.fixture(scope="module")
def problem():
    coords = load_limb_model(MODEL).tracked_coordinates
    t = np.array([0.0, 0.05, 0.1])      # right heel strike: both feet loaded
    q, v, vd, grf = spline_references(t, coords, DATA / "referenceCoordinates.sto", DATA / "referenceGRF.sto")
    return build_moco_tracking(t, q, v, grf, vdot_guess=vd, symmetric=False)


def _states(rng, m):
    contacts = read_smooth_sphere_contacts(OSIM)
    idx = rng.integers(0, len(contacts), m)
    arr = ContactArrays.from_contacts(contacts).take(idx)
    # centres from 3 cm inside to 2 cm above the ground (normal -y), point velocities with slip and approach
    center = np.column_stack([rng.uniform(-1, 1, m), arr.radius + rng.uniform(-0.03, 0.02, m), rng.normal(0, .01, m)])
    vel = rng.normal(0.0, 0.5, (m, 3))
    vel[: m // 4] *= 1e-3   # near-sticking
    return contacts, idx, arr, center, vel


def test_batch_equals_scalar_law():
    rng = np.random.default_rng(3)
    contacts, idx, arr, center, vel = _states(rng, 60)
    out = contact_forces_batch(center, vel, arr)
    loaded = 0
    for row, s in enumerate(idx):
        c = contacts[s]
        # the scalar law takes the centre's velocity and ω; with ω = 0 the point velocity is the centre's
        f, point = contact_force(center[row], vel[row], np.zeros(3), c.radius, c.normal, c.plane_point, c.parameters)
        assert np.allclose(out.force[row], f, rtol=1e-12, atol=1e-12)
        assert np.allclose(out.point[row], point, rtol=0, atol=1e-15)
        loaded += np.linalg.norm(f) > 10
    assert loaded > 10


def test_velocity_partials_against_central_differences():
    rng = np.random.default_rng(4)
    _, _, arr, center, vel = _states(rng, 40)
    out = contact_forces_batch(center, vel, arr, velocity_partials=True)
    h = 1e-7
    for j in range(3):
        d = np.zeros(3)
        d[j] = h
        fd = (contact_forces_batch(center, vel + d, arr).force - contact_forces_batch(center, vel - d, arr).force) / (2 * h)
        scale = np.maximum(np.abs(fd), 1.0)
        assert np.all(np.abs(out.d_velocity[:, :, j] - fd) <= 1e-5 * scale), j


def test_contact_generalized_force_equals_drake_spatial_forces(problem):
    """τ_c = Σ J_Pᵀ F equals Drake's generalized force of the same spatial forces (AddInForce at x_P)."""
    dyn, pc = problem.dynamics, problem.contacts
    plant = dyn.plant
    pr = problem.problem
    ctx = plant.CreateDefaultContext()
    checked = 0
    for i in range(pr.N):
        q, v = pr.q_full[i], pr.v_full[i]
        st = pc.evaluate(q, v)
        plant.SetPositions(ctx, q)
        plant.SetVelocities(ctx, v)
        forces = MultibodyForces(plant)
        pc.add_in_forces(ctx, forces)     # the per-sphere scalar law, through Drake
        zero = np.zeros(plant.num_velocities())
        free = MultibodyForces(plant)
        tau = plant.CalcInverseDynamics(ctx, zero, free) - plant.CalcInverseDynamics(ctx, zero, forces)
        assert np.allclose(st.tau, tau, rtol=1e-10, atol=1e-9 * max(1.0, np.abs(tau).max()))
        checked += np.abs(tau).max() > 50
    assert checked >= 2


def test_knot_jacobian_and_sparsity_against_central_differences(problem):
    """The whole residual Jacobian [q, v, v̇, a, r] (contacts + muscles + multibody) and the GRF cost gradient
    against central differences of the values; the declared sparsity pattern holds every nonzero."""
    pr, dyn = problem.problem, problem.dynamics
    k, n = pr.k, pr.n
    rng = np.random.default_rng(5)
    pattern = np.zeros((k, 4 * k + n), dtype=bool)
    for r, c in dyn.jacobian_pattern():
        pattern[r, c] = True
    for i in range(pr.N):
        x = np.concatenate([pr.q_full[i][dyn.qi], pr.v_full[i][dyn.vi] + rng.normal(0, 0.2, k),
                            pr.vdot_full[i][dyn.vi], rng.uniform(0.05, 0.6, n), rng.normal(0, 5, k)])
        res, J = pr.knot_residual(i, x)
        fd = np.empty_like(J)
        for j in range(len(x)):
            h = 1e-6 if j < 2 * k else 1e-4
            d = np.zeros_like(x)
            d[j] = h
            fd[:, j] = (pr.knot_residual(i, x + d, jacobian=False)[0].value
                        - pr.knot_residual(i, x - d, jacobian=False)[0].value) / (2 * h)
        scale = max(np.abs(fd).max(), 1.0)
        assert np.abs(J - fd).max() <= 2e-5 * scale, (i, np.unravel_index(np.argmax(np.abs(J - fd)), J.shape))
        assert np.abs(fd[~pattern]).max() <= 1e-7 * scale
        c, g = pr.grf_cost(i, x[:2 * k])
        gfd = np.empty(2 * k)
        for j in range(2 * k):
            d = np.zeros(2 * k)
            d[j] = 1e-6
            gfd[j] = (pr.grf_cost(i, x[:2 * k] + d, gradient=False)[0]
                      - pr.grf_cost(i, x[:2 * k] - d, gradient=False)[0]) / 2e-6
        assert np.allclose(g, gfd, rtol=1e-4, atol=1e-6 * max(1.0, np.abs(gfd).max()))


def test_path_dependencies_of_the_walking_model(problem):
    dyn = problem.dynamics
    coords, muscles = problem.coordinates, problem.muscles
    for c, rows in zip(coords, dyn.path_rows):
        names = {muscles[m] for m in rows}
        if c.startswith("pelvis") or c == "lumbar":
            assert not names            # every muscle moves rigidly with the pelvis; none crosses the lumbar joint
        else:
            side = c[-1]
            assert names and all(m.endswith("_" + side) for m in names)
    assert "soleus_r" in {muscles[m] for m in dyn.path_rows[coords.index("ankle_angle_r")]}
    assert "soleus_r" not in {muscles[m] for m in dyn.path_rows[coords.index("knee_angle_r")]}
    assert len(dyn.path_groups) < len(coords)


def test_column_groups_are_disjoint():
    deps = [np.array([0, 1]), np.array([], dtype=int), np.array([2]), np.array([1, 3]), np.array([4])]
    groups = column_groups(deps)
    assert sorted(j for g in groups for j in g) == [0, 2, 3, 4]
    for g in groups:
        rows = [m for j in g for m in deps[j]]
        assert len(rows) == len(set(rows))
