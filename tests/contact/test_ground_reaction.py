"""Centre of pressure and free moment of the predicted ground reaction: pure functions against analytic answers,
and the reporter against a shoe standing still on a plate (a real Drake plant, tests/contact/test_shoe.py)."""

import numpy as np
import pytest

from drake_limb.contact.ground_reaction import (center_of_pressure, grf_row, patch_center_of_pressure,
                                                wrench_about_origin)


def _patch(n=7, seed=0):
    """A pressure patch on the plane y = h: faces on a grid, pressures a known non-uniform field."""
    rng = np.random.default_rng(seed)
    h = -0.0075
    xs, zs = np.meshgrid(np.linspace(0.2, 0.35, n), np.linspace(0.05, 0.14, n))
    centroids = np.column_stack([xs.ravel(), np.full(xs.size, h), zs.ravel()])
    areas = np.full(xs.size, 1e-4) * (1 + 0.2 * rng.random(xs.size))
    pressures = 1e5 * (1 + 3 * (xs.ravel() - 0.2)) * (1 + rng.random(xs.size))
    return h, centroids, areas, pressures


def test_cop_of_a_pressure_patch_equals_the_wrench_cop():
    h, c, A, p = _patch()
    expected = (p * A) @ c / np.sum(p * A)
    assert np.allclose(patch_center_of_pressure(c, A, p), expected)
    # The same patch as face forces (normal along +y) with a uniform shear: the wrench CoP is the same point,
    # whatever the shear (it acts in the plate plane), and the free moment is zero.
    f = np.column_stack([0.1 * p * A, p * A, -0.05 * p * A])
    F, M = wrench_about_origin(f, np.zeros_like(f), c)
    cop, free = center_of_pressure(F, M, height=h)
    assert np.allclose(cop, expected, atol=1e-12)
    assert np.allclose(free, 0.0, atol=1e-9)


def test_free_moment_about_the_cop():
    # A vertical load at a known point plus a pure torque T about y: CoP at the point, free moment T.
    p = np.array([0.4, 0.0, 0.12])
    F, M = wrench_about_origin([[30.0, 700.0, -20.0]], [[0.0, 4.5, 0.0]], [p])
    cop, free = center_of_pressure(F, M, height=0.0)
    assert np.allclose(cop, p)
    assert np.allclose(free, [0.0, 4.5, 0.0])
    # Moved to another origin, the answer does not change (M_O' = M_O − r × F).
    r = np.array([1.0, 0.0, -2.0])
    cop2, free2 = center_of_pressure(F, M - np.cross(r, F), height=0.0)
    assert np.allclose(cop2 + r, p) and np.allclose(free2, free)


def test_other_vertical_axis():
    # z vertical (Drake's default world): a load at (0.3, −0.1, 0) with 2 N m of free moment about z.
    p = np.array([0.3, -0.1, 0.0])
    F, M = wrench_about_origin([[5.0, -3.0, 600.0]], [[0.0, 0.0, 2.0]], [p])
    cop, free = center_of_pressure(F, M, height=0.0, vertical_axis=2)
    assert np.allclose(cop, p) and np.allclose(free, [0.0, 0.0, 2.0])


def test_unloaded_plate_reports_zero_force_and_nan_cop():
    row = grf_row([1.0, 0.5, 0.0], [0.0, 0.0, 0.0], height=0.0)
    assert np.all(row[:3] == 0.0) and np.all(np.isnan(row[3:6])) and np.all(row[6:] == 0.0)


def test_compare_ground_reaction_metrics():
    from drake_limb.simulation.validation import compare_ground_reaction

    t = np.linspace(0, 1, 201)
    measured = np.zeros((len(t), 9))
    measured[:, 1] = np.where(t < 0.6, 700 * np.sin(np.pi * t / 0.6), 0.0)
    measured[:, 3] = 0.2 + 0.3 * t
    predicted = measured.copy()
    predicted[:, 1] += np.where(measured[:, 1] > 0, 70.0, 0.0)  # +70 N during stance
    predicted[:, 5] += 0.01                                     # CoP 10 mm off in z
    out = compare_ground_reaction(t, predicted, measured, 700.0)
    assert out["force_rmse_N_stance"]["y"] == pytest.approx(70.0, rel=0.05)
    assert out["force_rmse_BW_stance"]["y"] == pytest.approx(0.1, rel=0.05)
    assert out["force_rmse_N_stance"]["x"] == pytest.approx(0.0)
    assert out["cop_path_error_m"]["rms"] == pytest.approx(0.01)
