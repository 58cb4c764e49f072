"""Group recruitment of muscles by a joint drive (Navacchia et al. 2019, J Biomech 84:94; METHODS §2).

Muscles form a positive and a negative group per tracked coordinate (the groups whose moment raises / lowers the
coordinate: flexors and extensors); a biarticular muscle belongs to a group of each joint it crosses. A joint drive
s_j raises its positive group and lowers the negative one:

    a_m = a_m(t0) + Σ_j W_mj s_j,   W_mj = ± n_g PCSA_m / Σ_{i∈g} PCSA_i   (PCSA recruitment)
                                    W_mj = ± 1                           (equal recruitment)

clamped to a_min ≤ a_m ≤ a_max (0.02 ≤ a ≤ 1 in the paper). Pure functions, no Drake; ``activations_from_drive``
and ``drive_for_moments`` also take numpy object arrays of AutoDiffXd (the active set then switches on values:
piecewise derivatives).
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from drake_limb.errors import InputError
from drake_limb.muscles.autodiff import is_autodiff as _is_object
from drake_limb.muscles.autodiff import values as _values


def recruitment_weights(muscles: Sequence[str], coordinates: Sequence[str],
                        groups: Mapping[str, Mapping[str, Sequence[str]]], pcsa: np.ndarray,
                        mode: str = "pcsa") -> np.ndarray:
    """Signed weights W (n_muscles, n_coordinates).

    groups: coordinate → {"positive": [muscle, ...], "negative": [muscle, ...]}.
    mode: "pcsa" (W = n_g PCSA_m / Σ PCSA) or "equal" (W = 1).
    """
    if mode not in ("pcsa", "equal"):
        raise InputError(f"recruitment must be 'pcsa' or 'equal', got {mode!r}", "controller.recruitment")
    index = {m: i for i, m in enumerate(muscles)}
    pcsa = np.asarray(pcsa, dtype=float)
    W = np.zeros((len(muscles), len(coordinates)))
    for j, coord in enumerate(coordinates):
        if coord not in groups:
            raise InputError(f"no muscle groups given for tracked coordinate {coord!r}", "model.groups")
        for sign, key in ((1.0, "positive"), (-1.0, "negative")):
            members = list(groups[coord].get(key, []))
            unknown = [m for m in members if m not in index]
            if unknown:
                raise InputError(f"group {coord}.{key} names unknown muscles {unknown}", "model.groups")
            if not members:
                raise InputError(f"group {coord}.{key} is empty", "model.groups")
            idx = np.array([index[m] for m in members])
            w = len(idx) * pcsa[idx] / pcsa[idx].sum() if mode == "pcsa" else np.ones(len(idx))
            W[idx, j] += sign * w
    return W


def activations_from_drive(a0: np.ndarray, W: np.ndarray, s: np.ndarray, lower, upper) -> np.ndarray:
    """a = clip(a0 + W s, lower, upper)."""
    return np.clip(a0 + W @ s, lower, upper)


def drive_for_moments(tau_desired: np.ndarray, R: np.ndarray, F_active: np.ndarray, F_passive: np.ndarray,
                      a0: np.ndarray, W: np.ndarray, lower, upper, iterations: int = 4):
    """Joint drives s whose recruited activations make the muscle moments equal ``tau_desired``.

    Muscle moments M = Rᵀ (F_active ⊙ a + F_passive), R (n, k) moment arms [m], F_active the tendon force per
    unit activation [N]. With a(s) = clip(a0 + W s) this is linear in s while no muscle is clamped: solve it,
    fix the muscles that crossed a bound at that bound, solve again (active-set iterations, no release). Least squares with a
    tiny Tikhonov term keeps a fully clamped group well posed. Returns (s, a, achieved moments).
    """
    n, k = W.shape
    lower = np.broadcast_to(lower, (n,))
    upper = np.broadcast_to(upper, (n,))
    free = np.ones(n, dtype=bool)
    scalar = object if any(_is_object(x) for x in (tau_desired, R, F_active, F_passive, a0, lower, upper)) else float
    fixed_a = np.zeros(n, dtype=scalar)
    B = R.T * F_active  # (k, n): moment per unit activation
    target = tau_desired - R.T @ F_passive
    eye = np.eye(k)
    s = np.zeros(k)
    for _ in range(iterations):
        Bf = B * free
        A = Bf @ W
        rhs = target - Bf @ a0 - (B - Bf) @ fixed_a
        # Square k×k system; the tiny Tikhonov term only matters when a whole group is clamped.
        s = _solve(A.T @ A + 1e-12 * (1.0 + np.abs(A).max() ** 2) * eye, A.T @ rhs)
        raw = a0 + W @ s
        violated = free & ((raw <= lower) | (raw >= upper))
        if not violated.any():
            break
        # Clamp the newly violating muscles at the bound they crossed; they stay there.
        fixed_a[violated] = np.minimum(np.maximum(raw[violated], lower[violated]), upper[violated])
        free &= ~violated
    a = np.where(free, np.minimum(np.maximum(a0 + W @ s, lower), upper), fixed_a)
    return s, a, B @ a + R.T @ F_passive


def _solve(A, b):
    """x = A⁻¹ b for floats, or for AutoDiffXd (object arrays): x₀ = A₀⁻¹ b₀ on the values, then
    x = x₀ + A₀⁻¹ (b − A x₀) carries the derivative dx = A⁻¹ (db − dA x) exactly (value unchanged)."""
    if not (_is_object(A) or _is_object(b)):
        return np.linalg.solve(A, b)
    A0 = _values(A)
    x0 = np.linalg.solve(A0, _values(b))
    return x0 + np.linalg.solve(A0, np.eye(len(x0))) @ (b - A @ x0)


def muscle_stress_criterion(forces: np.ndarray, pcsa: np.ndarray) -> np.ndarray:
    """U(t) = (Σ_i (F_i / PCSA_i)^3)^(1/3) [Pa] (Navacchia 2019, a posteriori criterion); forces (..., n)."""
    stress = np.maximum(np.asarray(forces, dtype=float), 0.0) / np.asarray(pcsa, dtype=float)
    return np.cbrt(np.sum(stress ** 3, axis=-1))
