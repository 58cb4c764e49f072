"""Muscle-path wrapping over cylinders, spheres and ellipsoids fixed in body frames (OpenSim WrapObjects).

Geometry of one path segment P → S over one surface, in the surface frame (``wrap_line``):

* cylinder (axis z, radius r): exact shortest path. In the plane ⟂ z the path is tangent line + circular arc +
  tangent line, of length L₂ = t_P + r θ + t_S (t = √(ρ² − r²)); unrolled on the cylinder the three pieces form one
  straight line, so l = √(L₂² + Δz²) and the tangent points sit at heights z_P + Δz t_P/L₂, z_P + Δz (t_P + rθ)/L₂.
  OpenSim computes the same path (its tangent points are slid along the axis until tangent to within 1°);
* sphere (radius r): exact shortest path, in the plane through P, S and the centre (great-circle arc);
* ellipsoid (semi-axes a, b, c): the geodesic (shortest) wrapping path, computed numerically: the tangent points
  are parametrized on the "horizon" circles of P and S (tangency is affine-invariant, so in the unit-sphere
  coordinates y = diag(a,b,c)⁻¹ x the horizon of P is the circle y·ỹ_P = 1 of the unit sphere), the surface part is
  a 24-chord polyline on the ellipsoid, and the length |P−T₁| + √(M Σ|d_k|²) + |T₂−S| is minimized (the
  √(M·energy) form keeps the chords equal, so they cannot collapse into one chord through the body) by Newton's
  method with the analytic Hessian (``_geodesic_newton``), warm-started from the previous surface path of the same
  wrap (``wrap_path``'s cache; a simulation moves continuously) or else from the great circle. OpenSim's
  WrapEllipsoid instead keeps the path in one plane (P, S and a point c₁ picked by the hybrid/midpoint/axial
  heuristic), so its path is a little longer than the geodesic; the difference is measured in the tests.

Which segments wrap follows OpenSim (``WrapCylinder/WrapSphere/WrapEllipsoid::wrapLine``,
``GeometryPath::applyWrapObjects``): no wrap when P or S is inside the surface; unconstrained cylinder — wrap when the
segment passes within r of the axis (mandatory), no wrap when both tangent points lie beyond the finite length;
sphere and ellipsoid — wrap when the segment crosses the surface; ``quadrant`` (±x/±y/±z) picks the side of the
surface the path goes round and, for cylinders, OpenSim's rules (a segment with a point on the active side wraps
only if it crosses the cylinder, or passes it on the inactive side with its end points on either side; a
segment with both points on the inactive side always wraps round the active side). A PathWrap's ``range`` limits
the segments considered (1-based path-point indices, inactive conditional points counted); among them a
"mandatory" wrap (the segment intersects) is taken first, else the one changing the length least. Several wraps on
one path are iterated as OpenSim does (up to 8 passes, until the length changes < 0.5 mm), each wrap seeing the
tangent points of the others as path points.

Length derivative (envelope theorem). At the shortest path the tangent points can be held fixed in the surface's
body B to first order, so only the motion of the path's straight segments relative to B counts:

    dl/dv = Σ_straight segments u_kᵀ (J_{k+1} − J_k),   J_T = J_{B,o} − [p_T − o]× J_{ω,B}   for a tangent point T,

(u_k the unit vector along the segment, o the origin of B's wrap frame); for one wrap between P and S this is
dl/dv = −ê_Pᵀ (J_P − J_B(P)) − ê_Sᵀ (J_S − J_B(S)), ê pointing from the point toward its tangent point. Verified
against finite differences of the length in the tests.

AutoDiffXd (``PathWrapping.apply_autodiff``, used by ``MusclePaths`` on the AutoDiff plant; ``wrap_autodiff``): the
tangent points and surface lengths are recomputed in AutoDiff so that the formula above carries exact second
derivatives — cylinders and spheres in closed form (``cylinder_wrap_autodiff``, ``sphere_wrap_autodiff``: the float
formulas with the side chosen on the values), ellipsoids by the implicit-function theorem at the converged geodesic
(``ellipsoid_wrap_jacobian``: dθ*/dz = −(∇²_θθ f)⁻¹ ∂∇_θ f/∂z with the analytic Hessian, so nothing is differentiated
through the Newton iterations; values stay exactly the float solution's).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from scipy.linalg.lapack import dpotrf as _dpotrf
from scipy.linalg.lapack import dpotrs as _dpotrs

from drake_limb.errors import InputError
from drake_limb.model.description import WrapSurface
from drake_limb.muscles.autodiff import values as _values

# OpenSim WrapObject::WrapAction
INSIDE, NO_WRAP, WRAPPED, MANDATORY = -1, 0, 1, 2
ELLIPSOID_CHORDS = 24


@dataclass
class SegmentWrap:
    """Result of wrapping one segment: status (INSIDE/NO_WRAP/WRAPPED/MANDATORY), tangent points t1 (near P), t2
    (near S) in the surface frame [m], and the length on the surface between them [m]."""

    status: int
    t1: np.ndarray | None = None
    t2: np.ndarray | None = None
    arc: float = 0.0
    surface_path: np.ndarray | None = None  # (k, 3) points on the surface from t1 to t2 (ellipsoid only)
    sigma: int = 0  # cylinder: sense of travel round the axis (+1 counter-clockwise), for the AutoDiff copy

    def length(self, p, s) -> float:
        """Wrapped length P → t1 → (surface) → t2 → S."""
        return float(_norm(np.asarray(p, dtype=float) - self.t1) + self.arc
                     + _norm(np.asarray(s, dtype=float) - self.t2))


def _quadrant(quadrant: str) -> tuple[int, int]:
    """(axis index, sign) of an OpenSim quadrant; sign 0 = all."""
    q = quadrant.strip().lower()
    if q == "all":
        return 0, 0
    return "xyz".index(q[-1]), -1 if q.startswith("-") else 1


def _dsign(x: float) -> int:
    return 1 if x >= 0 else -1


def _circle_wrap(p2, s2, r: float, sigma: int):
    """Tangent-arc-tangent path round the circle |x| = r from 2D point p2 to s2 travelling in direction sigma
    (+1 counter-clockwise). Returns (angle of T1, angle of T2, arc angle θ ∈ [0, 2π), t_P, t_S)."""
    rp, rs = np.hypot(*p2), np.hypot(*s2)
    ap, as_ = np.arccos(min(r / rp, 1.0)), np.arccos(min(r / rs, 1.0))
    f1 = np.arctan2(p2[1], p2[0]) + sigma * ap
    f2 = np.arctan2(s2[1], s2[0]) - sigma * as_
    theta = np.mod(sigma * (f2 - f1), 2 * np.pi)
    return f1, f2, theta, np.sqrt(max(rp * rp - r * r, 0.0)), np.sqrt(max(rs * rs - r * r, 0.0))


def wrap_cylinder(p, s, radius: float, length: float = np.inf, quadrant: str = "all") -> SegmentWrap:
    """Shortest path from p to s (surface frame) over the cylinder x² + y² = radius², axis z.

    Written on Python floats (issue #3: 2× faster per call than on small numpy arrays, 23 → 11 µs wrapped) with the
    same operations in the same order as ``_circle_wrap`` (computed once for both senses); acos, atan2, hypot and mod
    stay numpy's, whose scalar results differ from ``math``'s in the last bit in 1–9 % of arguments (sqrt, sin, cos
    agree), so the result is bitwise the numpy-array version's (checked on 2·10⁵ random segments, all quadrants)."""
    p0, p1, p2 = float(p[0]), float(p[1]), float(p[2])
    s0, s1, s2 = float(s[0]), float(s[1]), float(s[2])
    r2 = radius * radius
    if p0 ** 2 + p1 ** 2 < r2 or s0 ** 2 + s1 ** 2 < r2:
        return SegmentWrap(INSIDE)
    axis, sign = _quadrant_of(quadrant)
    d0, d1, d2 = s0 - p0, s1 - p1, s2 - p2
    dxy = d0 ** 2 + d1 ** 2
    if dxy < 1e-20:
        return SegmentWrap(NO_WRAP)
    t12 = -(p0 * d0 + p1 * d1) / dxy  # closest approach of the line to the axis
    near = (p0 + t12 * d0, p1 + t12 * d1, p2 + t12 * d2)
    intersects = near[0] ** 2 + near[1] ** 2 < r2 and 0.0 < t12 < 1.0
    if sign == 0:
        if not intersects:
            return SegmentWrap(NO_WRAP)
        status = MANDATORY
    else:
        status = WRAPPED
        pa, sa = (p0, p1, p2)[axis], (s0, s1, s2)[axis]
        if _dsign(pa) == sign or _dsign(sa) == sign:
            if intersects:
                status = MANDATORY
            elif not (_dsign(pa) != _dsign(sa) and _dsign(near[axis]) != sign):
                return SegmentWrap(NO_WRAP)
    # _circle_wrap(p[:2], s[:2], radius, ±1), its sense-independent part once
    rp, rs = np.hypot(p0, p1), np.hypot(s0, s1)
    ap, as_ = np.arccos(min(radius / rp, 1.0)), np.arccos(min(radius / rs, 1.0))
    gp, gs = np.arctan2(p1, p0), np.arctan2(s1, s0)
    tp, ts = math.sqrt(max(rp * rp - radius * radius, 0.0)), math.sqrt(max(rs * rs - radius * radius, 0.0))
    cands = []
    for sigma in (1, -1):
        f1, f2 = gp + sigma * ap, gs - sigma * as_
        cands.append((f1, f2, np.mod(sigma * (f2 - f1), 2 * np.pi), sigma))
    if sign != 0 and axis < 2:
        def toward(c):  # component of the arc's mid-direction along the active half-axis
            mid = c[0] + c[3] * c[2] / 2
            return sign * (math.cos(mid) if axis == 0 else math.sin(mid))
        f1, f2, theta, sigma = max(cands, key=lambda c: (toward(c), -c[2]))
    else:
        f1, f2, theta, sigma = min(cands, key=lambda c: c[2])
    l2 = tp + radius * theta + ts
    dz = s2 - p2
    z1 = p2 + dz * tp / l2
    z2 = p2 + dz * (tp + radius * theta) / l2
    half = length / 2
    if abs(z1) > half and abs(z2) > half:
        return SegmentWrap(NO_WRAP)
    t1 = np.array([radius * math.cos(f1), radius * math.sin(f1), z1])
    t2 = np.array([radius * math.cos(f2), radius * math.sin(f2), z2])
    return SegmentWrap(status, t1, t2, float(np.hypot(radius * theta, z2 - z1)), sigma=sigma)


def _norm(d) -> float:
    """|d| of a real 1-D array, bitwise ``np.linalg.norm(d)`` (which is sqrt(d·d); both square roots are IEEE
    correctly rounded) without its Python overhead (issue #3: ~50 calls per step in the wrapped paths)."""
    return math.sqrt(d.dot(d))


@functools.lru_cache(maxsize=None)
def _quadrant_of(quadrant: str) -> tuple[int, int]:
    """``_quadrant``, cached (called per segment and step by ``wrap_cylinder``)."""
    return _quadrant(quadrant)


def cylinder_wrap_autodiff(p, s, radius: float, sigma: int):
    """Tangent points t1, t2 (surface frame) and surface length of the cylinder wrap from p to s (AutoDiffXd
    3-vectors) travelling in the sense ``sigma`` that ``wrap_cylinder`` chose on the values: the same formulas as
    ``wrap_cylinder``/``_circle_wrap``, with θ's 2π branch fixed by the values, so the derivatives are those of
    the exact shortest path (its tangent points move with p and s)."""
    import pydrake.math as dm

    r = float(radius)
    rp, rs = dm.sqrt(p[0] * p[0] + p[1] * p[1]), dm.sqrt(s[0] * s[0] + s[1] * s[1])
    f1 = dm.atan2(p[1], p[0]) + sigma * dm.acos(r / rp)
    f2 = dm.atan2(s[1], s[0]) - sigma * dm.acos(r / rs)
    raw = sigma * (f2 - f1)
    theta = raw - 2 * np.pi * np.floor(raw.value() / (2 * np.pi))  # np.mod(raw, 2π) with the value's branch
    tp, ts = dm.sqrt(rp * rp - r * r), dm.sqrt(rs * rs - r * r)
    l2 = tp + r * theta + ts
    dz = s[2] - p[2]
    z1 = p[2] + dz * tp / l2
    z2 = p[2] + dz * (tp + r * theta) / l2
    t1 = np.array([r * dm.cos(f1), r * dm.sin(f1), z1], dtype=object)
    t2 = np.array([r * dm.cos(f2), r * dm.sin(f2), z2], dtype=object)
    return t1, t2, dm.sqrt(r * theta * r * theta + (z2 - z1) * (z2 - z1))


def _plane_basis(p, s, hint=None):
    """Orthonormal e1 ∥ p, e2 in the plane of p and s (or of p and ``hint`` when p, s are near-collinear with 0)."""
    e1 = p / np.linalg.norm(p)
    for v in (s, hint, np.eye(3)[np.argmin(np.abs(e1))]):
        if v is None:
            continue
        w = v - (v @ e1) * e1
        n = np.linalg.norm(w)
        if n > 1e-9 * np.linalg.norm(v):
            return e1, w / n
    raise AssertionError("unreachable")


def _sphere_candidates(p, s, r, hint=None):
    """Both great-circle wraps from p to s round the sphere |x| = r: [(T1, T2, θ)] for the two senses."""
    e1, e2 = _plane_basis(p, s, hint)
    p2, s2 = np.array([p @ e1, p @ e2]), np.array([s @ e1, s @ e2])
    out = []
    for sigma in (1, -1):
        f1, f2, theta, _, _ = _circle_wrap(p2, s2, r, sigma)
        out.append((r * (np.cos(f1) * e1 + np.sin(f1) * e2), r * (np.cos(f2) * e1 + np.sin(f2) * e2), theta,
                    sigma, f1, e1, e2))
    return out


def _crosses(p, s, scale) -> bool:
    """Whether the segment p→s crosses the ellipsoid |x/scale| = 1 (both intersections strictly inside)."""
    a, b = p / scale, (s - p) / scale
    A, B, C = b @ b, 2 * a @ b, a @ a - 1
    disc = B * B - 4 * A * C
    if disc < 0 or A == 0:
        return False
    l1, l2 = (-B - np.sqrt(disc)) / (2 * A), (-B + np.sqrt(disc)) / (2 * A)
    return 0 < l1 < 1 and 0 < l2 < 1


def wrap_sphere(p, s, radius: float, quadrant: str = "all") -> SegmentWrap:
    """Shortest path from p to s (surface frame) over the sphere |x| = radius centred at the origin."""
    p, s = np.asarray(p, dtype=float), np.asarray(s, dtype=float)
    if np.linalg.norm(p) < radius or np.linalg.norm(s) < radius:
        return SegmentWrap(INSIDE)
    if not _crosses(p, s, radius):
        return SegmentWrap(NO_WRAP)
    axis, sign = _quadrant(quadrant)
    hint = None if sign == 0 else sign * np.eye(3)[axis]
    cands = _sphere_candidates(p, s, radius, hint)
    status = WRAPPED
    best = min(cands, key=lambda c: c[2])
    if sign != 0:
        if _dsign(p[axis]) == sign or _dsign(s[axis]) == sign:
            status = MANDATORY
        if _dsign(p[axis]) != sign or _dsign(s[axis]) != sign:
            best = max(cands, key=lambda c: (sign * ((c[0] - p) + (c[1] - s))[axis], -c[2]))
    t1, t2, theta = best[:3]
    return SegmentWrap(status, t1, t2, float(radius * theta), sigma=best[3])


def sphere_wrap_autodiff(p, s, radius: float, sigma: int, hint=None):
    """Tangent points t1, t2 (surface frame) and surface length of the sphere wrap from p to s (AutoDiffXd
    3-vectors) travelling in the sense ``sigma`` that ``wrap_sphere`` chose on the values (its ``SegmentWrap.sigma``),
    in closed form: the great circle in the plane of p, s and the centre, e₁ = p/|p|, e₂ = (s − (s·e₁)e₁)/|·|
    (``_plane_basis``; the plane is held at the values' e₂ from ``hint`` when p, s and the centre are collinear,
    where it is undetermined), then ``_circle_wrap`` in (e₁, e₂): with p₂ = (|p|, 0), s₂ = (s·e₁, s·e₂),

        f₁ = σ acos(r/|p|),  f₂ = atan2(s·e₂, s·e₁) − σ acos(r/|s|),  θ = σ(f₂ − f₁) mod 2π (branch of the values),
        t₁ = r (cos f₁ e₁ + sin f₁ e₂),  t₂ = r (cos f₂ e₁ + sin f₂ e₂),  arc = r θ,

    so the derivatives are those of the exact shortest path."""
    import pydrake.math as dm

    r = float(radius)
    rp, rs = dm.sqrt(p @ p), dm.sqrt(s @ s)
    e1 = p / rp
    w = s - (s @ e1) * e1
    wn = dm.sqrt(w @ w)
    if wn.value() > 1e-9 * rs.value():
        e2 = w / wn
    else:  # collinear with the centre: the float plane (from the hint), held fixed
        e2 = _plane_basis(_values(p), _values(s), hint)[1].astype(object)
    f1 = sigma * dm.acos(r / rp)
    f2 = dm.atan2(s @ e2, s @ e1) - sigma * dm.acos(r / rs)
    raw = sigma * (f2 - f1)
    theta = raw - 2 * np.pi * np.floor(raw.value() / (2 * np.pi))  # np.mod(raw, 2π) with the value's branch
    return r * (dm.cos(f1) * e1 + dm.sin(f1) * e2), r * (dm.cos(f2) * e1 + dm.sin(f2) * e2), r * theta


def _on_horizon(A, h, phi):
    """Point of the horizon circle h = (centre, radius, h1, h2) (unit-sphere coordinates) at angle phi, mapped to
    the ellipsoid x = A·y, with its first and second derivatives in phi."""
    c, rho, h1, h2 = h
    cs, sn = np.cos(phi), np.sin(phi)
    return A * (c + rho * (cs * h1 + sn * h2)), A * rho * (cs * h2 - sn * h1), -A * rho * (cs * h1 + sn * h2)


def _cross(a, b):
    """Row-wise cross product of (k, 3) arrays (np.cross without its axis handling, which dominates here)."""
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], axis=1)


def _tangent_basis(Y):
    """Orthonormal bases (k, 3, 2) of the tangent planes of the unit sphere at the rows of Y (k, 3)."""
    e = np.zeros_like(Y)
    e[np.arange(len(Y)), np.argmin(np.abs(Y), axis=1)] = 1.0
    b1 = _cross(Y, e)
    b1 /= np.sqrt(np.einsum("ij,ij->i", b1, b1))[:, None]
    return np.stack([b1, _cross(Y, b1)], axis=2)


def _geodesic_objective(phi, Y, P, S, A, hp, hs, m, order: int, tol: float = -1.0):
    """The polyline objective of ``_geodesic_newton`` at (phi, Y): f (order 0); f, gradient (2(m+1),) and the
    tangent bases (order 1); and the Hessian (2(m+1), 2(m+1)) (order 2; None when |gradient|_∞ < tol, i.e. at a
    converged point). Parameters per node k = 0 … m: the horizon angle (and a dummy) at the end nodes, the
    tangent-plane coordinates α_k of y_k at the inner ones."""
    x1, dx1, ddx1 = _on_horizon(A, hp, phi[0])
    x2, dx2, ddx2 = _on_horizon(A, hs, phi[1])
    X = np.vstack([x1, A * Y, x2])
    D = X[1:] - X[:-1]
    L = np.sqrt(m * np.einsum("ij,ij->", D, D))
    a1, a2 = x1 - P, x2 - S
    la, lb = np.sqrt(a1 @ a1), np.sqrt(a2 @ a2)
    f = la + L + lb
    if order == 0:
        return f
    n = m + 1
    v = np.zeros_like(X)  # ½ ∂E/∂X = (Lap ⊗ I₃) X
    v[:-1] -= D
    v[1:] += D
    u1, u2 = a1 / la, a2 / lb
    gX = (m / L) * v
    gX[0] += u1
    gX[-1] += u2
    B = _tangent_basis(Y)
    G = np.zeros((n, 3, 2))  # ∂X_k/∂θ_k
    G[0, :, 0], G[-1, :, 0] = dx1, dx2
    G[1:-1] = A[None, :, None] * B
    g = np.einsum("kai,ka->ki", G, gX).ravel()
    if order == 1:
        return f, g, B
    if np.max(np.abs(g)) < tol:
        return f, g, B, None
    ar = np.arange(n)
    H4 = np.zeros((n, 2, n, 2))
    lap_diag = np.full(n, 2.0)
    lap_diag[[0, -1]] = 1.0
    H4[ar, :, ar, :] = (m / L) * lap_diag[:, None, None] * np.einsum("kai,kaj->kij", G, G)
    off = -(m / L) * np.einsum("kai,kaj->kij", G[:-1], G[1:])
    H4[ar[:-1], :, ar[1:], :] = off
    H4[ar[1:], :, ar[:-1], :] = off.transpose(0, 2, 1)
    H4[0, 0, 0, 0] += (dx1 @ dx1 - (u1 @ dx1) ** 2) / la + gX[0] @ ddx1
    H4[-1, 0, -1, 0] += (dx2 @ dx2 - (u2 @ dx2) ** 2) / lb + gX[-1] @ ddx2
    inner = ar[1:-1]
    curv = -np.einsum("ka,ka->k", gX[1:-1], A * Y)  # (∂f/∂X_k)·∂²X_k/∂α², ∂²y/∂α_i∂α_j = −δ_ij y
    H4[inner, 0, inner, 0] += curv
    H4[inner, 1, inner, 1] += curv
    H4[0, 1, 0, 1] = H4[-1, 1, -1, 1] = 1.0  # dummy parameters of the end nodes
    w = np.einsum("kai,ka->ki", G, v).ravel()
    return f, g, B, H4.reshape(2 * n, 2 * n) - (m * m / L ** 3) * np.outer(w, w)


def _geodesic_step(phi, Y, B, d):
    """(phi, Y) moved by the parameter step d (2(m+1),): angles added, y_k ← (y_k + B_k α_k)/|y_k + B_k α_k|."""
    d = d.reshape(-1, 2)
    Yn = Y + np.einsum("kai,ki->ka", B, d[1:-1])
    return phi + d[[0, -1], 0], Yn / np.sqrt(np.einsum("ij,ij->i", Yn, Yn))[:, None]


def _geodesic_newton(P, S, A, hp, hs, phi1, phi2, Y, m, tol, step_tol=1e-10, max_iter=100):
    """Minimize f = |x₁ − P| + √(m Σ_k |X_{k+1} − X_k|²) + |x₂ − S| over the polyline X = (x₁, A·y_1 … A·y_{m−1},
    x₂): x₁, x₂ on the horizon circles hp, hs (angles phi1, phi2), y_k on the unit sphere (the objective of the
    module docstring). Newton's method with the analytic Hessian (``_geodesic_objective``): each y_k moves in its
    tangent plane, y_k ← (y_k + B_k α_k)/|·| (B_k a tangent basis; ∂y/∂α = B_k, ∂²y/∂α_i∂α_j = −δ_ij y_k at
    α = 0), and

        ∇²f = Gᵀ (∇²_X f) G + Σ_k (∂f/∂X_k)·(∂²X_k/∂θ_k²),
        ∇²_X √(mE) = (m/L)(Lap ⊗ I₃) − (m²/L³) v vᵀ,   v = ½ ∂E/∂X = (Lap ⊗ I₃) X,   L = √(mE),
        ∇²_x |x − P| = (I − u uᵀ)/|x − P|,

    (G = ∂X/∂θ, block-diagonal with 3×2 blocks; the end nodes' second parameter is a dummy with unit Hessian).
    Levenberg–Marquardt damping where ∇²f is not positive definite, backtracking on f. Converged when
    |∇f|_∞ < tol, or after an undamped full Newton step shorter than step_tol (|Δθ|_∞; the remaining error is then
    far smaller, the convergence being quadratic; needed where round-off in ∇f exceeds tol — nearly collapsed
    surface paths, whose Hessian grows as m/L). Units of the mean semi-axis. Returns (phi (2,), Y (m−1, 3),
    iterations)."""
    phi = np.array([phi1, phi2], dtype=float)
    Y = Y / np.linalg.norm(Y, axis=1)[:, None]
    args = (P, S, A, hp, hs, m)
    lam = 0.0
    for it in range(max_iter):
        f, g, B, H = _geodesic_objective(phi, Y, *args, order=2, tol=tol)
        if H is None:
            return phi, Y, it
        scale = np.max(np.abs(np.diag(H)))
        while True:  # the smallest damping (none first) that makes the matrix positive definite
            C, info = _dpotrf(H + (lam * scale) * np.eye(len(g)) if lam else H, lower=1)
            if info == 0:
                break
            lam = max(10 * lam, 1e-10)
        d = -_dpotrs(C, g, lower=1)[0]
        t, slope = 1.0, g @ d
        # Full step without a line search when the predicted decrease is within the round-off of f, or when an
        # undamped step is short (≤ 1e-4 mean semi-axes: the quadratic region of a warm start).
        noise = -slope < 1e-13 * max(1.0, f) or (lam == 0.0 and np.max(np.abs(d)) < 1e-4)
        while True:  # backtracking (Armijo)
            phi_n, Y_n = _geodesic_step(phi, Y, B, t * d)
            if noise:
                break
            f_n = _geodesic_objective(phi_n, Y_n, *args, order=0)
            if f_n <= f + 1e-4 * t * slope or t < 1e-10:
                break
            t *= 0.5
        phi, Y = phi_n, Y_n
        if t == 1.0 and lam == 0.0 and np.max(np.abs(d)) < step_tol:
            return phi, Y, it + 1
        lam = 0.0 if t == 1.0 else max(10 * lam, 1e-10)
    return phi, Y, max_iter


def _great_circle_start(yp, ys, A, quadrant: str, m: int):
    """Starting path of a cold ellipsoid solve, in unit-sphere coordinates: the great-circle wrap from yp to ys
    round the side of OpenSim's c₁ (midpoint method, radially projected; flipped into the active half for a
    quadrant). Returns (T1, T2, the m − 1 inner points (m−1, 3))."""
    a_, b_ = yp, ys - yp
    qa, qb, qc = b_ @ b_, 2 * a_ @ b_, a_ @ a_ - 1
    root = np.sqrt(qb * qb - 4 * qa * qc)
    mid = a_ + b_ * ((-qb - root) + (-qb + root)) / (4 * qa)
    c1 = mid * A
    if np.linalg.norm(mid) < 1e-9:
        c1 = A * _plane_basis(b_, np.eye(3)[np.argmin(np.abs(b_))])[1]
    axis, sign = _quadrant(quadrant)
    if sign != 0 and _dsign(c1[axis]) != sign:
        c1[axis] = -c1[axis]
    c1_y = c1 / A
    c1_y /= np.linalg.norm(c1_y)
    cands = _sphere_candidates(yp, ys, 1.0, hint=c1_y)

    def mid_dir(c):
        f = c[4] + c[3] * c[2] / 2
        return np.cos(f) * c[5] + np.sin(f) * c[6]
    t1y, t2y, theta, sigma, f1, e1, e2 = max(cands, key=lambda c: mid_dir(c) @ c1_y)
    angles = f1 + sigma * theta * np.arange(1, m) / m
    return t1y, t2y, np.cos(angles)[:, None] * e1 + np.sin(angles)[:, None] * e2


def wrap_ellipsoid(p, s, radii, quadrant: str = "all", chords: int = ELLIPSOID_CHORDS,
                   tol: float = 1e-11, init: np.ndarray | None = None) -> SegmentWrap:
    """Geodesic wrapping path from p to s (surface frame) over the ellipsoid Σ (x_i/radii_i)² = 1 (module docstring).

    ``init``: a previous ``SegmentWrap.surface_path`` to start from (same side of the surface; a nearby
    configuration's path converges in 2–5 Newton iterations). ``tol``: on |∇f|_∞ of the polyline objective
    (``_geodesic_newton``), in units of the mean semi-axis."""
    p, s = np.asarray(p, dtype=float), np.asarray(s, dtype=float)
    k = 3.0 / float(np.sum(radii))  # work in units of the mean semi-axis, as OpenSim does
    A = np.asarray(radii, dtype=float) * k
    P, S = p * k, s * k
    yp, ys = P / A, S / A
    if yp @ yp - 1 < -1e-4 or ys @ ys - 1 < -1e-4:
        return SegmentWrap(INSIDE)
    if not _crosses(P, S, A):
        return SegmentWrap(NO_WRAP)
    # Horizon circles of P and S on the unit sphere: centre y/|y|², radius √(1 − 1/|y|²), plane ⟂ y.
    def horizon(y):
        n2 = y @ y
        u = y / np.sqrt(n2)
        h1 = _cross(u[None], np.eye(3)[np.argmin(np.abs(u))][None])[0]
        h1 /= np.sqrt(h1 @ h1)
        return y / n2, np.sqrt(max(1 - 1 / n2, 0.0)), h1, _cross(u[None], h1[None])[0]

    hp, hs = horizon(yp), horizon(ys)
    m = chords
    if init is not None and len(init) == m + 1:  # warm start: the previous surface path (its side)
        Y0 = init * k / A
        t1y, t2y, inner = Y0[0], Y0[-1], Y0[1:-1]
    else:
        t1y, t2y, inner = _great_circle_start(yp, ys, A, quadrant, m)

    def angle_on(h, y):
        c, _, h1, h2 = h
        return np.arctan2((y - c) @ h2, (y - c) @ h1)

    phi, Y, _ = _geodesic_newton(P, S, A, hp, hs, angle_on(hp, t1y), angle_on(hs, t2y), inner, m, tol)
    x1, x2 = _on_horizon(A, hp, phi[0])[0], _on_horizon(A, hs, phi[1])[0]
    X = np.vstack([x1, A * Y, x2])
    D = np.diff(X, axis=0)
    chord = np.linalg.norm(D, axis=1)
    # Chord → arc: arc ≈ chord + (8/3) sagitta²/chord, the sagitta measured from the chord midpoint to the surface
    # (radially in unit-sphere coordinates); leaves an O(h⁴) error.
    mid = X[:-1] + D / 2
    ym = mid / A
    sag = np.linalg.norm(A * ym / np.linalg.norm(ym, axis=1)[:, None] - mid, axis=1)
    arc = float(np.sum(chord + 8 / 3 * sag ** 2 / np.maximum(chord, 1e-300)))
    return SegmentWrap(MANDATORY, x1 / k, x2 / k, arc / k, X / k)


def _horizon_any(y):
    """``wrap_ellipsoid``'s horizon circle (centre y/|y|², radius √(1 − 1/|y|²), in-plane unit vectors h₁, h₂) of
    a float or AutoDiffXd point y (unit-sphere coordinates); h₁'s helper axis is picked on the values."""
    n2 = y @ y
    u = y / np.sqrt(n2)
    h1 = _cross(u[None], np.eye(3)[np.argmin(np.abs(_values(u)))][None])[0]
    h1 = h1 / np.sqrt(h1 @ h1)
    return y / n2, np.sqrt(1 - 1 / n2), h1, _cross(u[None], h1[None])[0]


def ellipsoid_wrap_jacobian(p, s, radii, surface_path) -> np.ndarray:
    """∂(t1, t2, arc)/∂(p, s) (7, 6) of the converged ellipsoid wrap whose ``SegmentWrap.surface_path`` is
    ``surface_path`` (from ``wrap_ellipsoid(p, s, radii)``; float p, s in the surface frame), by the
    implicit-function theorem — no differentiation through the Newton iterations.

    At the optimum θ* of the polyline objective f(θ; z) (``_geodesic_objective``, z = (P, S) scaled, θ the local
    parameters of ``_geodesic_newton`` at θ*: horizon angles and tangent-plane steps α_k), ∇_θ f(θ*(z); z) = 0, so

        dθ*/dz = −(∇²_θθ f)⁻¹ ∂(∇_θ f)/∂z,

    with ∇²_θθ f the analytic Hessian (``_geodesic_objective`` order 2) and ∂(∇_θ f)/∂z by forward AutoDiff of the
    gradient at fixed θ (z enters through the ends' segments x − P, x − S and the horizon circles of P and S).
    The tangent points x₁(θ*; z), x₂ and the chord→arc surface length are then differentiated as functions of
    (θ*(z), z) — the arc's chord correction is not stationary in θ, so the full dθ*/dz is needed, not only the
    envelope theorem (which still gives the length's first derivative: ∂f/∂θ = 0 at θ*)."""
    from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, InitializeAutoDiff

    p, s = np.asarray(p, dtype=float), np.asarray(s, dtype=float)
    k = 3.0 / float(np.sum(radii))
    A = np.asarray(radii, dtype=float) * k
    m = len(surface_path) - 1
    Xs = np.asarray(surface_path, dtype=float) * k
    Y = Xs[1:-1] / A
    Y = Y / np.linalg.norm(Y, axis=1)[:, None]
    P, S = p * k, s * k
    hp, hs = _horizon_any(P / A), _horizon_any(S / A)

    def angle_on(h, y):
        c, _, h1, h2 = h
        return np.arctan2((y - c) @ h2, (y - c) @ h1)

    phi = np.array([angle_on(hp, Xs[0] / A), angle_on(hs, Xs[-1] / A)])
    _, _, B, H = _geodesic_objective(phi, Y, P, S, A, hp, hs, m, order=2, tol=-1.0)
    # ∂(∇_θ f)/∂z at fixed θ*: the gradient of _geodesic_objective, written for AutoDiff z (6 derivatives).
    z = InitializeAutoDiff(np.concatenate([P, S])).ravel()
    Pz, Sz = z[:3], z[3:]
    hpz, hsz = _horizon_any(Pz / A), _horizon_any(Sz / A)
    x1, dx1, _ = _on_horizon(A, hpz, phi[0])
    x2, dx2, _ = _on_horizon(A, hsz, phi[1])
    X = np.vstack([x1[None], (A * Y).astype(object), x2[None]])
    D = X[1:] - X[:-1]
    L = np.sqrt(m * np.sum(D * D))
    a1, a2 = x1 - Pz, x2 - Sz
    v = np.zeros_like(X)
    v[:-1] -= D
    v[1:] += D
    gX = (m / L) * v
    gX[0] += a1 / np.sqrt(a1 @ a1)
    gX[-1] += a2 / np.sqrt(a2 @ a2)
    g = np.zeros((m + 1, 2), dtype=object)
    g[0, 0], g[0, 1], g[-1, 0], g[-1, 1] = dx1 @ gX[0], AutoDiffXd(0.0), dx2 @ gX[-1], AutoDiffXd(0.0)
    for j in range(1, m):
        g[j] = (A[:, None] * B[j - 1]).T @ gX[j]
    dg_dz = ExtractGradient(g.ravel())
    if dg_dz.shape[1] == 0:
        dg_dz = np.zeros((len(g.ravel()), 6))
    dtheta = -np.linalg.solve(H, dg_dz).reshape(m + 1, 2, 6)  # (node, parameter, z)
    # Tangent points and surface length as functions of (θ*(z), z), in AutoDiff over z.
    ph = [AutoDiffXd(phi[0], dtheta[0, 0]), AutoDiffXd(phi[1], dtheta[-1, 0])]
    alpha = np.array([[AutoDiffXd(0.0, dtheta[j, i]) for i in range(2)] for j in range(1, m)], dtype=object)
    Yn = Y + np.einsum("kai,ki->ka", B, alpha)
    Yn = Yn / np.sqrt(np.sum(Yn * Yn, axis=1))[:, None]
    t1 = _on_horizon(A, hpz, ph[0])[0]
    t2 = _on_horizon(A, hsz, ph[1])[0]
    X = np.vstack([t1[None], A * Yn, t2[None]])
    D = X[1:] - X[:-1]
    chord = np.sqrt(np.sum(D * D, axis=1))
    mid = X[:-1] + D / 2
    ym = mid / A
    e = A * ym / np.sqrt(np.sum(ym * ym, axis=1))[:, None] - mid
    arc = np.sum(chord + 8 / 3 * np.sum(e * e, axis=1) / chord)
    out = np.concatenate([t1 / k, t2 / k, [arc / k]])
    return ExtractGradient(out) * k  # ∂/∂p = k ∂/∂P


def ellipsoid_wrap_autodiff(p, s, radii, wrap: SegmentWrap):
    """Tangent points t1, t2 (surface frame) and surface length of the ellipsoid wrap ``wrap`` (the float
    ``wrap_ellipsoid`` result at the values of the AutoDiffXd 3-vectors p, s): values exactly the float ones,
    derivatives by the chain rule through ``ellipsoid_wrap_jacobian`` (implicit-function theorem)."""
    pv, sv = _values(p), _values(s)
    J = ellipsoid_wrap_jacobian(pv, sv, radii, wrap.surface_path)
    dz = np.concatenate([p - pv, s - sv])  # value 0, the derivatives of p and s
    d = J @ dz
    return wrap.t1 + d[:3], wrap.t2 + d[3:6], wrap.arc + d[6]


def wrap_autodiff(surface: WrapSurface, p, s, wrap: SegmentWrap):
    """AutoDiffXd tangent points and surface length of ``surface``'s wrap from p to s (AutoDiffXd 3-vectors, surface
    frame) on the side, sense and solution ``wrap_line`` found on the values (``wrap``)."""
    if surface.kind == "cylinder":
        return cylinder_wrap_autodiff(p, s, surface.dimensions[0], wrap.sigma)
    if surface.kind == "sphere":
        axis, sign = _quadrant(surface.quadrant)
        return sphere_wrap_autodiff(p, s, surface.dimensions[0], wrap.sigma,
                                    None if sign == 0 else sign * np.eye(3)[axis])
    return ellipsoid_wrap_autodiff(p, s, surface.dimensions, wrap)


def wrap_line(surface: WrapSurface, p, s, init=None) -> SegmentWrap:
    """Wrap the segment p → s (both in the surface frame) over ``surface`` (``init``: see ``wrap_ellipsoid``)."""
    if surface.kind == "cylinder":
        return wrap_cylinder(p, s, surface.dimensions[0], surface.dimensions[1], surface.quadrant)
    if surface.kind == "sphere":
        return wrap_sphere(p, s, surface.dimensions[0], surface.quadrant)
    return wrap_ellipsoid(p, s, surface.dimensions, surface.quadrant, init=init)


def surface_pose(surface: WrapSurface) -> RigidTransform:
    """X_BS: the surface frame in its body frame (OpenSim: body-fixed x-y-z rotation, then translation)."""
    a, b, c = surface.rotation
    R = RotationMatrix.MakeXRotation(a).multiply(RotationMatrix.MakeYRotation(b)).multiply(
        RotationMatrix.MakeZRotation(c))
    return RigidTransform(R, np.asarray(surface.translation, dtype=float))


def wrap_path(points, wraps, to_frame, n_points: int | None = None, cache: dict | None = None,
              used: dict | None = None):
    """OpenSim's GeometryPath::applyWrapObjects on one muscle.

    Args:
        points: [(path point index, position)] of the active path points, in order; positions in a common frame.
        wraps: the muscle's WrapSurfaces.
        to_frame: to_frame(j) → (R, o) of wrap j's surface frame in the common frame.
        n_points: number of path points (conditional included), for ``range``.
        cache: optional dict kept between calls: last ellipsoid surface path per wrap, used as the starting guess.
        used: optional dict filled with the ``SegmentWrap`` of every wrap j in the returned path.
    Returns:
        the wrapped path as a list of entries ("p", index, position) / ("w", j, 1|2, position in surface j) and, per
        wrap j, its arc length (0 if not wrapping).
    """
    n_points = n_points if n_points is not None else (points[-1][0] + 1 if points else 0)
    path = [("p", k, x) for k, x in points]
    arcs = [0.0] * len(wraps)
    frames = [to_frame(j) for j in range(len(wraps))]

    def position(e):
        if e[0] == "p":
            return e[2]
        R, o = frames[e[1]]
        return o + R @ e[3]

    def total():
        return sum(arcs[a[1]] if (a[0] == b[0] == "w" and a[1] == b[1]) else _norm(position(b) - position(a))
                   for a, b in zip(path[:-1], path[1:]))

    order = list(range(len(wraps)))
    results = [NO_WRAP] * len(wraps)
    last = np.inf
    for kk in range(1 if len(wraps) < 2 else 8):
        for i in range(len(wraps)):
            j = order[i]
            w = wraps[j]
            path = [e for e in path if not (e[0] == "w" and e[1] == j)]
            arcs[j] = 0.0
            results[i] = NO_WRAP
            lo = 0 if w.range[0] < 1 else w.range[0] - 1
            hi = n_points - 1 if w.range[1] < 1 else w.range[1] - 1
            active = [k for k, _ in points if lo <= k <= hi]
            if not active:
                continue
            pos = [n for n, e in enumerate(path) if e[0] == "p" and e[1] in (active[0], active[-1])]
            start, end = pos[0], pos[-1]
            R, o = frames[j]
            best, best_change = None, np.inf
            for a in range(start, end):
                e1, e2 = path[a], path[a + 1]
                if e1[0] == e2[0] == "w" and e1[1] == e2[1]:
                    continue
                x1, x2 = (R.T @ (position(e) - o) for e in (e1, e2))
                res = wrap_line(w, x1, x2, None if cache is None else cache.get(j))
                results[i] = res.status
                if res.status == MANDATORY:
                    best = (a, res)
                    break
                if res.status == WRAPPED:
                    change = res.length(x1, x2) - _norm(x2 - x1)
                    if change < best_change:
                        best, best_change = (a, res), change
            if best is not None:
                a, res = best
                path[a + 1:a + 1] = [("w", j, 1, res.t1), ("w", j, 2, res.t2)]
                arcs[j] = res.arc
                if used is not None:
                    used[j] = res
                if cache is not None and res.surface_path is not None:
                    cache[j] = res.surface_path
        if len(wraps) < 2:  # one pass only: the length is not needed
            break
        length = total()
        if abs(length - last) < 0.0005:
            break
        last = length
        if kk == 0 and len(wraps) > 1 and results[0] == NO_WRAP and results[1] == INSIDE:
            order[0], order[1] = 1, 0
            path = [e for e in path if not (e[0] == "w" and e[1] == 0)]
            arcs[0] = 0.0
    return path, arcs


class PathWrapping:
    """The wrapping part of ``MusclePaths.evaluate``: replaces the straight-polyline length and dl/dv of every
    muscle that has wraps by the wrapped ones (module docstring).

    Each surface frame S is carried by four points fixed in its body (origin and origin + unit axes), evaluated by
    ``BodyPoints`` — so a surface on a body below a coupled joint gets the same coupled-joint correction as the
    path points (pass the plant's ``coupled_offsets``). The correction is a rigid map, so a surface-fixed point
    x_S is at o + Σ x_S,i (e_i − o) with Jacobian J_o + Σ x_S,i (J_e,i − J_o), exactly."""

    def __init__(self, plant, muscles, muscle_of_point: np.ndarray, coupled_offsets: dict | None = None,
                 context=None):
        from drake_limb.model.description import PathPoint
        from drake_limb.muscles.paths import BodyPoints

        self.muscles = [(i, m) for i, m in enumerate(muscles) if getattr(m, "wraps", ())]
        self.active = bool(self.muscles)
        self._first = {i: int(np.flatnonzero(muscle_of_point == i)[0]) for i, _ in self.muscles}
        self._n_points = {i: len(m.path) for i, m in self.muscles}
        self._surface_index = {}
        self._cache = {i: {} for i, _ in self.muscles}
        frame_points = []
        for i, m in self.muscles:
            for j, w in enumerate(m.wraps):
                if not plant.HasBodyNamed(w.body):
                    raise InputError(f"muscle {m.name!r}: wrap surface {w.name!r} on unknown body {w.body!r}")
                X = surface_pose(w)
                o, R = X.translation(), X.rotation().matrix()
                self._surface_index[(i, j)] = len(frame_points)
                frame_points += [PathPoint(w.body, o)] + [PathPoint(w.body, o + R[:, a]) for a in range(3)]
        self._points = BodyPoints(plant, frame_points, coupled_offsets, context=context) if self.active else None

    def _surfaces(self, q, with_jacobian: bool):
        x, J = self._points.evaluate(q, with_jacobian)
        return x, J

    def _frame(self, x, i, j):
        k = self._surface_index[(i, j)]
        o = x[k]
        return (x[k + 1:k + 4] - o).T, o  # R_WS (columns: unit axes), origin

    def muscle_path(self, i: int, m, point_idx, p_W, x_frames):
        """Wrapped path of muscle i from its active points (global indices ``point_idx``); world frame."""
        first = self._first[i]
        points = [(int(k) - first, p_W[k]) for k in point_idx]
        return wrap_path(points, m.wraps, lambda j: self._frame(x_frames, i, j), n_points=self._n_points[i],
                         cache=self._cache[i])

    def apply(self, q, p_W, J, starts, ends, owner, length, dl_dv):
        """Overwrite ``length`` (n,) and ``dl_dv`` (n, nv) of the wrapped muscles in place."""
        xf, Jf = self._surfaces(q, with_jacobian=True)
        for i, m in self.muscles:
            sel = owner == i
            if not sel.any():
                continue
            idx = np.concatenate((starts[sel], ends[sel][-1:]))
            path, arcs = self.muscle_path(i, m, idx, p_W, xf)
            length[i], dl_dv[i] = self._wrapped_length(i, path, p_W, J, xf, Jf, lambda e: e[3], arcs.__getitem__)

    def _wrapped_length(self, i, path, p_W, J, xf, Jf, surface_point, arc, autodiff: bool = False):
        """Length and dl/dv of muscle i's wrapped ``path`` (module docstring): straight segments between
        consecutive entries, and the surface length ``arc(j)`` between wrap j's two tangent points, whose
        positions in the surface frame are ``surface_point(entry)``."""
        first = self._first[i]
        pos, jac = [], []
        for e in path:
            if e[0] == "p":
                pos.append(p_W[e[1] + first])
                jac.append(J[e[1] + first])
            else:
                k = self._surface_index[(i, e[1])]
                R, o = self._frame(xf, i, e[1])
                x_S = surface_point(e)
                pos.append(o + R @ x_S)
                jac.append(Jf[k] + np.einsum("a,aiv->iv", x_S, Jf[k + 1:k + 4] - Jf[k][None]))
        total, grad = 0.0, np.zeros(J.shape[-1], dtype=object if autodiff else float)
        for a in range(len(path) - 1):
            e1, e2 = path[a], path[a + 1]
            if e1[0] == e2[0] == "w" and e1[1] == e2[1]:
                total = total + arc(e1[1])
                continue
            d = pos[a + 1] - pos[a]
            n = np.sqrt(np.sum(d * d)) if autodiff else _norm(d)
            total = total + n
            grad = grad + (d / n) @ (jac[a + 1] - jac[a])
        return total, grad

    def apply_autodiff(self, q, p_W, J, starts, ends, owner, length, dl_dv):
        """``apply`` with AutoDiffXd q, p_W, J (object arrays; this PathWrapping built on the AutoDiff plant).

        Which segments wrap, and round which side, is decided on the values (``wrap_path``, as in ``apply``). The
        tangent points are then recomputed in AutoDiff from the AutoDiff path points (``wrap_autodiff``),
        so ∂l/∂v = Σ u_kᵀ (J_{k+1} − J_k) (module docstring) is differentiated with the tangent points moving:
        exact second derivatives for one wrap per segment. Several wraps on one path see each other's tangent
        points: their derivatives come from repeating the recomputation (fixed-point passes, as ``wrap_path``
        iterates). Values are kept exactly the float ones. Cylinders, spheres and ellipsoids
        (``wrap_autodiff``)."""
        xf, Jf = self._surfaces(q, with_jacobian=True)
        xf_val, p_val = _values(xf), _values(p_W)
        for i, m in self.muscles:
            sel = owner == i
            if not sel.any():
                continue
            idx = np.append(starts[sel], ends[sel][-1])
            first = self._first[i]
            used = {}
            path, arcs = wrap_path([(int(k) - first, p_val[k]) for k in idx], m.wraps,
                                   lambda j: self._frame(xf_val, i, j), n_points=self._n_points[i],
                                   cache=self._cache[i], used=used)
            wrapped = [(a, e[1]) for a, e in enumerate(path) if e[0] == "w" and e[2] == 1]
            frames = {j: self._frame(xf, i, j) for _, j in wrapped}
            tangent = {j: [path[a][3], path[a + 1][3], arcs[j]] for a, j in wrapped}  # float start

            def position(e):
                if e[0] == "p":
                    return p_W[e[1] + first]
                R, o = frames[e[1]]
                return o + R @ tangent[e[1]][e[2] - 1]

            for _ in range(1 if len(wrapped) < 2 else 8):
                for a, j in wrapped:
                    R, o = frames[j]
                    P, S = R.T @ (position(path[a - 1]) - o), R.T @ (position(path[a + 2]) - o)
                    tangent[j] = list(wrap_autodiff(m.wraps[j], P, S, used[j]))
            for a, j in wrapped:  # values exactly the float ones, derivatives from the AutoDiff recomputation
                floats = (path[a][3], path[a + 1][3], arcs[j])
                tangent[j] = [f + (t - _values(t)) for f, t in zip(floats, tangent[j])]
            length[i], dl_dv[i] = self._wrapped_length(i, path, p_W, J, xf, Jf,
                                                       lambda e: tangent[e[1]][e[2] - 1],
                                                       lambda j: tangent[j][2], autodiff=True)

    def path_in_world(self, q, muscle_index: int, point_idx, p_W) -> np.ndarray:
        """World points of one wrapped muscle's path (path points, then tangent points in path order)."""
        xf, _ = self._surfaces(q, with_jacobian=False)
        m = dict(self.muscles)[muscle_index]
        path, _ = self.muscle_path(muscle_index, m, point_idx, p_W, xf)
        out = []
        for e in path:
            if e[0] == "p":
                out.append(e[2])
            else:
                R, o = self._frame(xf, muscle_index, e[1])
                out.append(o + R @ e[3])
        return np.array(out)
