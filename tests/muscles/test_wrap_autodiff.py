"""AutoDiffXd sphere and ellipsoid wraps (drake_limb/muscles/wrapping.py; issue 6): tangent points, surface length
and wrapped length vs central finite differences of the float wraps, and ``MusclePaths`` on the AutoDiff plant
(length, ∂l/∂v and its derivative ∂(∂l/∂v)/∂(q, v)) on the DM hinge model's ellipsoids — and on the same model with
the gastrocnemius ellipsoid replaced by a sphere.

Stated tolerances: pure wraps, max |J_AD − J_FD| ≤ 1e-7 · max |J_FD| (measured 3e-10 sphere, 1.3e-10 … 5.6e-10
ellipsoid at step 1e-6); paths, ≤ 1e-7 · max |J_FD| per muscle at step 1e-5 (measured ≤ 1e-9; at 1e-6 the FD of
psoas_r's ∂l/∂v carries the Newton solve's 1e-11 stopping noise / 1e-6 ≈ 3e-6). The ellipsoid's derivatives come
from the implicit-function theorem at the converged geodesic (``ellipsoid_wrap_jacobian``), not from the iterations;
the envelope theorem alone (tangent points held) would miss the chord → arc correction's θ-dependence: measured
5e-6 … 2.4e-5 relative error in dl/d(p, s), checked here to be the part the IFT adds.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff

from drake_limb.model.description import WrapSurface
from drake_limb.muscles import wrapping as w


def _fd(fun, z, h):
    return np.column_stack([(fun(z + h * e) - fun(z - h * e)) / (2 * h) for e in np.eye(len(z))])


def _pack(res, p, s):
    return np.concatenate([res.t1, res.t2, [res.arc, res.length(p, s)]])


def _ad_pack(t1, t2, arc, p, s):
    length = np.sqrt(np.sum((p - t1) ** 2)) + arc + np.sqrt(np.sum((s - t2) ** 2))
    return np.concatenate([t1, t2, [arc, length]])


@pytest.mark.parametrize("quadrant", ["all", "+x", "-y"])
def test_sphere_wrap_autodiff_vs_finite_differences(quadrant):
    p, s = np.array([-1.6, 0.4, 0.3]), np.array([1.5, 0.2, -0.35])
    base = w.wrap_sphere(p, s, 1.0, quadrant)
    assert base.status in (w.WRAPPED, w.MANDATORY)
    surface = WrapSurface(name="ball", body="b", kind="sphere", dimensions=(1.0,), quadrant=quadrant)
    z = InitializeAutoDiff(np.concatenate([p, s])).ravel()
    y = _ad_pack(*w.wrap_autodiff(surface, z[:3], z[3:], base), z[:3], z[3:])

    def floats(x):
        r = w.wrap_sphere(x[:3], x[3:], 1.0, quadrant)
        assert r.sigma == base.sigma  # the same side throughout the differences
        return _pack(r, x[:3], x[3:])

    np.testing.assert_allclose(ExtractValue(y).ravel(), _pack(base, p, s), rtol=0, atol=1e-15)
    J_fd = _fd(floats, np.concatenate([p, s]), 1e-6)
    assert np.abs(J_fd).max() > 0.1
    assert np.abs(ExtractGradient(y) - J_fd).max() <= 1e-7 * np.abs(J_fd).max()


@pytest.mark.parametrize("radii, p, s", [
    ((0.0385, 0.0385, 0.0578), (-0.06, 0.02, 0.03), (0.055, 0.01, -0.04)),   # DM Gmax_at_pelvis_r's axes
    ((0.0316, 0.0264, 0.1583), (-0.02, 0.05, 0.06), (0.01, -0.045, -0.05))])  # DM Gastroc_at_Condyles_r's
def test_ellipsoid_wrap_autodiff_vs_finite_differences(radii, p, s):
    p, s = np.array(p), np.array(s)
    base = w.wrap_ellipsoid(p, s, radii)
    assert base.status == w.MANDATORY
    z = InitializeAutoDiff(np.concatenate([p, s])).ravel()
    t1, t2, arc = w.ellipsoid_wrap_autodiff(z[:3], z[3:], radii, base)
    y = _ad_pack(t1, t2, arc, z[:3], z[3:])
    # values exactly the float solution's
    np.testing.assert_array_equal(ExtractValue(np.concatenate([t1, t2, [arc]])).ravel(),
                                  np.concatenate([base.t1, base.t2, [base.arc]]))

    def floats(x):  # the reference solves tighter than the default, warm-started on the same side
        r = w.wrap_ellipsoid(x[:3], x[3:], radii, tol=1e-13, init=base.surface_path)
        return _pack(r, x[:3], x[3:])

    J_fd = _fd(floats, np.concatenate([p, s]), 1e-6)
    J_ad = ExtractGradient(y)
    assert np.abs(J_fd).max() > 0.1
    assert np.abs(J_ad - J_fd).max() <= 1e-7 * np.abs(J_fd).max()
    # The envelope theorem alone (tangent points fixed: dl = ê_P·dp + ê_S·ds) misses the arc correction's part.
    env = np.concatenate([(p - base.t1) / np.linalg.norm(p - base.t1), (s - base.t2) / np.linalg.norm(s - base.t2)])
    assert np.abs(env - J_fd[-1]).max() > 100 * np.abs(J_ad[-1] - J_fd[-1]).max()


def _dm_paths(root, sphere: bool):
    from drake_limb.model.limb_model import load_limb_model
    from drake_limb.muscles.paths import MusclePaths
    from drake_limb.plant.limb_plant import ContinuousLimbPlant

    model = load_limb_model(root / "models" / "dm_right_hinge" / "limb.yaml")
    limb = ContinuousLimbPlant(model)
    wrapped = [m for m in model.description.muscles if m.wraps]
    if sphere:  # the gastrocnemius condyle ellipsoid as a sphere of radius 29 mm (its smaller axes' mean)
        wrapped = [dataclasses.replace(m, wraps=tuple(dataclasses.replace(x, kind="sphere", dimensions=(0.029,))
                                                      for x in m.wraps)) if m.name.startswith("gas") else m
                   for m in wrapped]
    return limb, wrapped, MusclePaths(limb.plant, wrapped, limb.coupled_offsets)


@pytest.mark.parametrize("sphere", [False, True], ids=["ellipsoids", "gastrocnemius-sphere"])
def test_wrapped_paths_autodiff_second_derivatives_dm(root, sphere):
    if not (root / "models" / "dm_right_hinge" / "limb.yaml").is_file():
        pytest.skip("dm_right_hinge model not found")
    limb, wrapped, paths = _dm_paths(root, sphere)
    plant = limb.plant
    polyline = type(paths)(plant, [dataclasses.replace(m, wraps=()) for m in wrapped], limb.coupled_offsets)
    q = plant.GetPositions(plant.CreateDefaultContext())
    q[plant.GetJointByName("knee_flex_r").position_start()] = 0.0 if sphere else 0.3  # the sphere wraps at 0
    shortened = paths.evaluate(q).length - polyline.evaluate(q).length
    kinds = {x.kind for m, d in zip(wrapped, shortened) if abs(d) > 1e-6 for x in m.wraps}
    assert kinds == ({"ellipsoid", "sphere"} if sphere else {"ellipsoid"})  # the wraps in action here
    if sphere:  # both gastrocnemii over the sphere (0.2 mm and 0.07 mm shorter than their polylines)
        assert all(abs(d) > 5e-5 for m, d in zip(wrapped, shortened) if m.name.startswith("gas"))
    nq, nv = plant.num_positions(), plant.num_velocities()
    v = 0.5 * np.random.default_rng(3).normal(size=nv)
    g = paths.evaluate(*np.split(InitializeAutoDiff(np.concatenate([q, v])).ravel(), [nq]))
    floats = paths.evaluate(q, v)
    np.testing.assert_allclose(ExtractValue(g.length).ravel(), floats.length, rtol=1e-14)
    np.testing.assert_allclose(ExtractValue(g.dl_dv), floats.dl_dv, rtol=1e-12, atol=1e-15)
    h = 1e-5  # above the ellipsoid solve's stopping noise (module docstring)
    fd = []
    for j in range(nq + nv):
        x = np.zeros(nq + nv)
        x[j] = h
        up, down = paths.evaluate(q + x[:nq], v + x[nq:]), paths.evaluate(q - x[:nq], v - x[nq:])
        fd.append(np.hstack([(up.length - down.length)[:, None], up.dl_dv - down.dl_dv]) / (2 * h))
    J_fd = np.stack(fd, axis=-1)
    J_ad = np.concatenate([ExtractGradient(g.length)[:, None, :],
                           ExtractGradient(g.dl_dv.ravel()).reshape(len(wrapped), nv, -1)], axis=1)
    for i, m in enumerate(wrapped):
        if abs(shortened[i]) < 1e-6:
            continue
        scale = np.abs(J_fd[i]).max()
        assert scale > 0.01, m.name
        assert np.abs(J_ad[i] - J_fd[i]).max() <= 1e-7 * scale, m.name


def test_muscle_system_with_ellipsoid_wrapping_autodiff_jacobian(root):
    # The whole (rigid-tendon) muscle system over the DM hinge model's wrapped muscles: generalized force, moment
    # arms, tendon force and the activation update vs differences (step 1e-5, as for the paths).
    if not (root / "models" / "dm_right_hinge" / "limb.yaml").is_file():
        pytest.skip("dm_right_hinge model not found")
    from tests.optimization.test_autodiff_systems import _check, _muscle_system

    limb, wrapped, paths = _dm_paths(root, sphere=False)
    plant = limb.plant
    q = plant.GetPositions(plant.CreateDefaultContext())
    q[plant.GetJointByName("knee_flex_r").position_start()] = 0.3
    v = 0.5 * np.random.default_rng(4).normal(size=plant.num_velocities())
    system, z, _ = _muscle_system((plant, paths, q, v), "rigid")
    _check(system, z, h=1e-5, must_vary=("generalized_force", "tendon_force", "moment_arms"))
