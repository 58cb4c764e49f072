"""The Newton ellipsoid solver against the stored L-BFGS-B results (``wrapping_reference.py``) along two gait trials,
warm-started and from cold; and its Hessian against finite differences."""

import numpy as np
import pytest

from drake_limb.muscles import wrapping as w

from .wrapping_reference import DATA, TRIALS, evaluate_sequence, trial_paths

needs_ref = pytest.mark.skipif(not DATA.is_file(), reason="stored wrapping reference missing")


def _trial(trial):
    if not all(p.is_file() for p in TRIALS[trial]):
        pytest.skip(f"{trial}: model or IK file not present")
    ref = np.load(DATA)
    paths, _, wrapped = trial_paths(trial)
    np.testing.assert_array_equal(wrapped, ref[f"{trial}_wrapped"])
    return ref, paths, ref[f"{trial}_poses"], wrapped


@needs_ref
@pytest.mark.parametrize("trial", list(TRIALS))
def test_sequence_matches_converged_reference(trial):
    """Along the trial, in order (warm starts): lengths and dl/dv within 1e-6 m of the converged L-BFGS-B optimum
    (measured on DM: 1.2e-13 m and 3e-9 m); lengths within 1e-6 m of the shipped L-BFGS-B run too (measured 1.1e-8 m),
    its dl/dv within 3e-5 m (measured 2.6e-5 m: that run stopped short of the optimum, wrapping_reference.py)."""
    ref, paths, poses, wrapped = _trial(trial)
    length, dl_dv = evaluate_sequence(paths, poses, wrapped)
    assert np.abs(length - ref[f"{trial}_length"]).max() < 1e-6
    assert np.abs(dl_dv - ref[f"{trial}_dl_dv"]).max() < 1e-6
    assert np.abs(length - ref[f"{trial}_length_shipped"]).max() < 1e-6
    assert np.abs(dl_dv - ref[f"{trial}_dl_dv_shipped"]).max() < 3e-5
    if trial == "dm_smooth1":  # the 7 ellipsoid-wrapped muscles are among those compared
        assert sum(paths.muscles[i].wraps[0].kind == "ellipsoid" for i in wrapped) == 7


@needs_ref
def test_cold_start_matches_reference():
    """Without warm starts (the cache emptied before every pose, so each solve starts from OpenSim's side choice
    and the great circle): the same optimum."""
    ref, paths, poses, wrapped = _trial("dm_smooth1")
    paths.evaluate(poses[0])
    picks = np.arange(0, len(poses), 9)
    for k in picks:
        paths._wrapping._cache = {i: {} for i in paths._wrapping._cache}
        paths._last = None
        g = paths.evaluate(poses[k])
        assert np.abs(g.length[wrapped] - ref["dm_smooth1_length"][k]).max() < 1e-6
        assert np.abs(g.dl_dv[wrapped] - ref["dm_smooth1_dl_dv"][k]).max() < 1e-6


def test_newton_hessian_and_convergence():
    """Analytic gradient and Hessian of the polyline objective = central differences of f in the solver's own
    parameters; the solver reaches |∇f| < 1e-11 and its tangent points are tangent."""
    radii = np.array([0.05, 0.03, 0.08])
    p, s = np.array([-0.1, 0.01, 0.02]), np.array([0.09, -0.005, -0.05])
    e = w.wrap_ellipsoid(p, s, radii)
    for x, t in ((p, e.t1), (s, e.t2)):
        normal = t / radii ** 2
        assert abs((x - t) @ normal) / (np.linalg.norm(x - t) * np.linalg.norm(normal)) < 1e-10
    # objective at a point off the optimum (the great-circle start), in the solver's scaled units
    k = 3.0 / radii.sum()
    A, P, S = radii * k, p * k, s * k
    rng = np.random.default_rng(0)
    Y = e.surface_path[1:-1] * k / A + rng.normal(0, 0.02, (w.ELLIPSOID_CHORDS - 1, 3))
    Y /= np.linalg.norm(Y, axis=1)[:, None]

    def horizon(y):
        n2 = y @ y
        u = y / np.sqrt(n2)
        h1 = np.cross(u, [1.0, 0.0, 0.0])
        h1 /= np.linalg.norm(h1)
        return y / n2, np.sqrt(1 - 1 / n2), h1, np.cross(u, h1)

    hp, hs = horizon(P / A), horizon(S / A)
    args = (P, S, A, hp, hs, w.ELLIPSOID_CHORDS)
    phi = np.array([0.3, -0.4])
    f, g, B, H = w._geodesic_objective(phi, Y, *args, order=2)
    n, h = len(g), 1e-4
    E = np.eye(n) * h

    def F(d):
        return w._geodesic_objective(*w._geodesic_step(phi, Y, B, d), *args, order=0)

    g_fd = np.array([(F(E[i]) - F(-E[i])) / (2 * h) for i in range(n)])
    H_fd = np.array([[(F(E[i] + E[j]) - F(E[i] - E[j]) - F(E[j] - E[i]) + F(-E[i] - E[j])) / (4 * h * h)
                      for j in range(n)] for i in range(n)])
    H_fd[[1, -1], [1, -1]] = 1.0  # the end nodes' dummy parameters
    np.testing.assert_allclose(g, g_fd, atol=1e-7 * np.abs(g).max())
    np.testing.assert_allclose(H, H_fd, atol=1e-5 * np.abs(H).max())
    phi_opt, Y_opt, iterations = w._geodesic_newton(P, S, A, hp, hs, phi[0], phi[1], Y, w.ELLIPSOID_CHORDS, 1e-11)
    assert iterations < 50  # from an arbitrary start (measured 26); warm starts take 2–5
    assert np.abs(w._geodesic_objective(phi_opt, Y_opt, *args, order=1)[1]).max() < 1e-9
