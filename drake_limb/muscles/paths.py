"""Musculotendon path geometry from the plant's kinematics.

A path is the polyline origin → via points → insertion, each point fixed in a body frame (METHODS §1):

    l_MT(q) = Σ_k |p_{k+1} − p_k|,      dl_MT/dv = Σ_k u_kᵀ (J_{k+1} − J_k),   u_k = (p_{k+1} − p_k)/|p_{k+1} − p_k|

with J_k the translational Jacobian of point k (Drake ``CalcJacobianTranslationalVelocity`` w.r.t. v; every joint
here is single-axis, so v = q̇). Moment arm r = −∂l_MT/∂q; lengthening speed l̇_MT = (dl_MT/dv)·v; generalized force
of tendon forces F: τ = −(dl_MT/dv)ᵀ F.

OpenSim's ConditionalPathPoints (active inside a coordinate range) and MovingPathPoints (location as functions of
a coordinate; their derivative enters the Jacobian) are supported, and so are coupled-translation offsets of the
child body of a hinge-approximated joint (``drake_limb.plant.limb_plant.CoupledOffset``).
Wrapping surfaces (cylinders, spheres, ellipsoids; OpenSim semantics) are applied by
``drake_limb.muscles.wrapping`` to the muscles that have them.

Scalar types: ``evaluate`` takes float q, v (the simulation's hot path, cached) or numpy object arrays of
``AutoDiffXd`` (for ``ToAutoDiffXd()`` of the systems that own paths). The AutoDiff evaluation runs the same
kinematics on the plant's ``ToAutoDiffXd()`` copy (``MusclePaths.for_scalar``), so l_MT, ∂l_MT/∂v and l̇_MT carry
exact derivatives, second derivatives of the path included (∂(∂l_MT/∂v)/∂q). The tabulated moving points and
coupled-joint corrections are cubic splines s(θ) of one coordinate; AutoDiff gets them through the chain rule,
s(θ) ≈ s(θ₀) + s'(θ₀)(θ − θ₀) and s'(θ) ≈ s'(θ₀) + s''(θ₀)(θ − θ₀) (value exact, first derivative exact).
Conditional points switch on the value of their coordinate (piecewise derivative). Wrapping: cylinders, spheres and
ellipsoids (``PathWrapping.apply_autodiff``; the ellipsoid by the implicit-function theorem at its converged geodesic).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable
from scipy.interpolate import CubicSpline

from drake_limb.errors import InputError
from drake_limb.model.description import Muscle
from drake_limb.muscles.autodiff import is_autodiff as _is_object
from drake_limb.muscles.autodiff import values as _values


def _spline_chain(table, theta):
    """Cubic-spline columns and their slope at an AutoDiffXd coordinate θ, by the chain rule at θ₀ = value(θ):
    s(θ₀) + s'(θ₀)(θ − θ₀), s'(θ₀) + s''(θ₀)(θ − θ₀) (exact value and first derivative)."""
    t0 = float(_values(theta))
    dt = theta - t0  # value 0, derivatives of θ
    return table(t0) + table(t0, 1) * dt, table(t0, 1) + table(t0, 2) * dt


@dataclass
class PathGeometry:
    """Path quantities of every muscle at one configuration.

    length (n,) [m]; dl_dv (n, nv) = −moment arms [m]; lengthening_speed (n,) [m/s] (set when v is given)."""

    length: np.ndarray
    dl_dv: np.ndarray
    lengthening_speed: np.ndarray | None = None

    @property
    def moment_arms(self) -> np.ndarray:
        """r = −∂l/∂q, (n, nv) [m]."""
        return -self.dl_dv


class BodyPoints:
    """World positions and translational Jacobians (w.r.t. v) of points fixed in bodies — with OpenSim's
    MovingPathPoints and the coupled-joint corrections of ``LimbPlant.coupled_offsets`` — at positions q.
    Shared by muscle and ligament paths and by marker IK (uses the given plant context; float, or AutoDiffXd on
    a ``for_plant`` copy over the plant's ``ToAutoDiffXd()``)."""

    def __init__(self, plant, points, coupled_offsets: dict | None = None, context=None):
        self._plant = plant
        self._context = context if context is not None else plant.CreateDefaultContext()
        self._world = plant.world_frame()
        coupled_offsets = coupled_offsets or {}
        points = [(None, p) for p in points]
        for _, p in points:
            if not plant.HasBodyNamed(p.body):
                raise InputError(f"point on unknown body {p.body!r}")
        self._n_points = len(points)
        self._loc = np.array([p.location for _, p in points], dtype=float).reshape(-1, 3)
        self._body_names = sorted({p.body for _, p in points})
        self._frames = [plant.GetBodyByName(b).body_frame() for b in self._body_names]
        self._by_body = [np.array([k for k, (_, p) in enumerate(points) if p.body == b])
                         for b in self._body_names]
        self._frame_of_point = np.empty(len(points), dtype=int)
        for f, idx in enumerate(self._by_body):
            self._frame_of_point[idx] = f

        def q_of(coordinate):
            return plant.GetJointByName(coordinate).position_start()

        # Moving points and coupled transforms are functions of one coordinate each: tabulate them together per
        # coordinate on a 0.25° grid and spline the table, so one evaluation serves all of them.
        self._tables = []  # (q index, CubicSpline of columns, moving point indices, [(point mask, child frame)])
        by_coord = {}
        for k, (_, p) in enumerate(points):
            if p.moving:
                by_coord.setdefault(p.coordinate, {"moving": [], "coupled": []})["moving"].append((k, p.moving))
        for c in coupled_offsets.values():
            mask = np.array([p.body in c.bodies for _, p in points])
            if mask.any():
                by_coord.setdefault(c.coordinate, {"moving": [], "coupled": []})["coupled"].append((mask, c))
        for coord, spec in by_coord.items():
            lo, hi = plant.GetJointByName(coord).position_lower_limits()[0], \
                plant.GetJointByName(coord).position_upper_limits()[0]
            lo, hi = (lo, hi) if np.isfinite(lo) and np.isfinite(hi) else (-np.pi, np.pi)
            grid = np.linspace(lo - 0.2, hi + 0.2, int(np.degrees(hi - lo + 0.4) / 0.25) + 1)
            cols = [np.stack([f(grid) for f in fns], axis=1) for _, fns in spec["moving"]]
            for _, c in spec["coupled"]:  # R_c (9, row-major) then δ (3) per coupled transform
                cols.append(np.stack([np.concatenate([R.ravel(), d]) for R, d in map(c.correction, grid)]))
            table = CubicSpline(grid, np.concatenate(cols, axis=1), axis=0)
            self._tables.append((q_of(coord), table, np.array([k for k, _ in spec["moving"]], dtype=int),
                                 [(mask, plant.GetBodyByName(c.body).body_frame(), len(c.bodies))
                                  for mask, c in spec["coupled"]]))

    def for_plant(self, plant, context=None) -> "BodyPoints":
        """The same points on another scalar type's copy of the plant (e.g. ``plant.ToAutoDiffXd()``); the
        tabulated moving points and coupled corrections are shared."""
        other = object.__new__(BodyPoints)
        other.__dict__.update(self.__dict__)
        other._plant = plant
        other._context = context if context is not None else plant.CreateDefaultContext()
        other._world = plant.world_frame()
        other._frames = [plant.GetBodyByName(b).body_frame() for b in self._body_names]
        other._tables = [(qi, table, moving, [(mask, plant.GetBodyByName(frame.body().name()).body_frame(), size)
                                              for mask, frame, size in coupled])
                         for qi, table, moving, coupled in self._tables]
        return other

    def evaluate(self, q, with_jacobian: bool = True):
        """World positions (N, 3) and, if asked, translational Jacobians (N, 3, nv) of every path point.

        q: floats, or AutoDiffXd (object array) on a ``for_plant(plant.ToAutoDiffXd())`` copy."""
        plant, ctx = self._plant, self._context
        plant.SetPositions(ctx, q)
        ad = _is_object(q)
        loc = self._loc.astype(object) if ad else self._loc.copy()
        derivs = []  # (q index, point indices, d location/dq in body frame)
        shifts = []  # coupled offsets: (mask, q index, δ_C, dδ_C/dq, child frame)
        for qi, table, moving, coupled in self._tables:
            value, slope = _spline_chain(table, q[qi]) if ad else (table(q[qi]), table(q[qi], 1))
            m = 3 * len(moving)
            if len(moving):
                loc[moving] = value[:m].reshape(-1, 3)
                derivs.append((qi, moving, slope[:m].reshape(-1, 3)))
            for j, (mask, frame, size) in enumerate(coupled):
                c = slice(m + 12 * j, m + 12 * (j + 1))
                shifts.append((mask, qi, value[c], slope[c], frame, size))
        nv = plant.num_velocities()
        dtype = object if ad else float
        p_W = np.empty((self._n_points, 3), dtype=dtype)
        J = np.empty((self._n_points, 3, nv), dtype=dtype) if with_jacobian else None
        for frame, idx in zip(self._frames, self._by_body):
            P = loc[idx].T
            p_W[idx] = plant.CalcPointsPositions(ctx, frame, P, self._world).T
            if with_jacobian:
                J[idx] = plant.CalcJacobianTranslationalVelocity(
                    ctx, JacobianWrtVariable.kV, frame, P, self._world, self._world).reshape(len(idx), 3, nv)
        if with_jacobian and derivs:
            R = {}
            for qi, idx, d in derivs:
                for k, dk in zip(idx, d):
                    frame = self._frame_of_point[k]
                    if frame not in R:
                        R[frame] = self._frames[frame].CalcPoseInWorld(ctx).rotation().matrix()
                    J[k, :, qi] += R[frame] @ dk
        # Nested coupled joints (a coupled patella below a coupled knee): the deepest correction first, so that the
        # outer one then moves the already corrected points with its whole subtree.
        for mask, qi, C, dC, frame, _ in sorted(shifts, key=lambda s: s[5]):
            # Points below a coupled joint: p_true = o + R (R_c y + δ), y = Rᵀ(p − o), with (o, R) the pose of the
            # child frame C; differentiating (ω: C's angular velocity, θ the independent coordinate):
            # J_true = J_o − [R z]× J_ω + R R_c Rᵀ (J_p − J_o + [p − o]× J_ω) + R (R_c' y + δ') e_θ,  z = R_c y + δ.
            X_WC = frame.CalcPoseInWorld(ctx)
            o, R = X_WC.translation(), X_WC.rotation().matrix()
            Rc, d, dRc, dd = C[:9].reshape(3, 3), C[9:], dC[:9].reshape(3, 3), dC[9:]
            y = (p_W[mask] - o) @ R
            z = y @ Rc.T + d
            p_true = o + z @ R.T
            if with_jacobian:
                Jo = plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, frame,
                                                             np.zeros(3, dtype=dtype), self._world, self._world)
                Jw = plant.CalcJacobianAngularVelocity(ctx, JacobianWrtVariable.kV, frame, self._world,
                                                       self._world)
                M = R @ Rc @ R.T
                rel = J[mask] - Jo[None] + _skew_batch(p_W[mask] - o) @ Jw
                J[mask] = Jo[None] - _skew_batch(p_true - o) @ Jw + np.einsum("ij,pjv->piv", M, rel)
                J[mask, :, qi] += (y @ dRc.T + dd) @ R.T
            p_W[mask] = p_true
        return p_W, J


class MusclePaths:
    """Evaluates l_MT, dl_MT/dv and l̇_MT of a set of muscles on a plant (owns a plant context); float, or
    AutoDiffXd on the copy ``for_scalar(AutoDiffXd)`` returns."""

    def __init__(self, plant, muscles: tuple[Muscle, ...], coupled_offsets: dict | None = None,
                 model_instance=None):
        self._plant = plant
        self._context = plant.CreateDefaultContext()
        self._world = plant.world_frame()
        self.muscles = tuple(muscles)
        points = []  # (muscle index, point)
        for i, m in enumerate(self.muscles):
            for p in m.path:
                if not plant.HasBodyNamed(p.body):
                    raise InputError(f"muscle {m.name!r}: path point on unknown body {p.body!r}")
                points.append((i, p))
        self._n_points = len(points)
        self._muscle_of_point = np.array([i for i, _ in points])
        self._body_points = BodyPoints(plant, [p for _, p in points], coupled_offsets, context=self._context)
        self._coupled_offsets = coupled_offsets

        def q_of(coordinate):
            return plant.GetJointByName(coordinate).position_start()

        self._conditional = [(k, q_of(p.coordinate), p.active_range) for k, (_, p) in enumerate(points)
                             if p.active_range is not None]
        self._segment_cache = {}
        self._static_segments = self._segments(np.ones(self._n_points, dtype=bool))
        self._last = None

    @property
    def num_muscles(self) -> int:
        return len(self.muscles)

    def _segments(self, active: np.ndarray):
        """Index arrays (start point, end point, muscle) of consecutive active points of each muscle."""
        key = active.tobytes()
        seg = self._segment_cache.get(key)
        if seg is None:
            starts, ends, owner = [], [], []
            idx = np.flatnonzero(active)
            for a, b in zip(idx[:-1], idx[1:]):
                if self._muscle_of_point[a] == self._muscle_of_point[b]:
                    starts.append(a), ends.append(b), owner.append(self._muscle_of_point[a])
            seg = (np.array(starts), np.array(ends), np.array(owner))
            self._segment_cache[key] = seg
        return seg

    def _points(self, q, with_jacobian: bool):
        return self._body_points.evaluate(q, with_jacobian)

    def for_scalar(self, T) -> "MusclePaths":
        """These paths on the plant of scalar type ``T`` (float or AutoDiffXd): ``self`` when the scalar matches,
        else a copy on ``plant.ToAutoDiffXd()`` (made once and kept) or back on the original float plant."""
        from pydrake.autodiffutils import AutoDiffXd

        origin = self.__dict__.get("_float_paths", self)
        if T is float:
            return origin
        if T is not AutoDiffXd:
            raise NotImplementedError(f"MusclePaths: scalar type {T} is not supported (float, AutoDiffXd)")
        ad = origin.__dict__.get("_autodiff_paths")
        if ad is None:
            plant = origin._plant.ToAutoDiffXd()
            ad = object.__new__(MusclePaths)
            ad.__dict__.update(origin.__dict__)
            ad._plant = plant
            ad._context = plant.CreateDefaultContext()
            ad._world = plant.world_frame()
            ad._body_points = origin._body_points.for_plant(plant, ad._context)
            ad._last = None
            ad._float_paths = origin
            ad.__dict__.pop("_wrapping", None)
            origin._autodiff_paths = ad
        return ad

    def evaluate(self, q: np.ndarray, v: np.ndarray | None = None) -> PathGeometry:
        """Path geometry at positions ``q`` (and speeds ``v`` for lengthening speeds).

        Float q, v: cached on the last configuration. AutoDiffXd q or v (object arrays): on the
        ``for_scalar(AutoDiffXd)`` copy (module docstring), not cached."""
        if _is_object(q) or _is_object(v):
            from pydrake.autodiffutils import AutoDiffXd

            if "_float_paths" not in self.__dict__:
                return self.for_scalar(AutoDiffXd).evaluate(q, v)
            q = np.asarray(q) if _is_object(q) else np.array([AutoDiffXd(float(x)) for x in q], dtype=object)
            return self._geometry(q, None if v is None else np.asarray(v), autodiff=True)
        q = np.asarray(q, dtype=float)
        if self._last is not None and np.array_equal(self._last[0], q) and (
                v is None or (self._last[1] is not None and np.array_equal(self._last[1], v))):
            return self._last[2]
        geom = self._geometry(q, v, autodiff=False)
        self._last = (q.copy(), None if v is None else np.array(v, dtype=float), geom)
        return geom

    def _geometry(self, q, v, autodiff: bool) -> PathGeometry:
        nv = self._plant.num_velocities()
        p_W, J = self._points(q, with_jacobian=True)
        if self._conditional:
            active = np.ones(self._n_points, dtype=bool)
            for k, qi, (lo, hi) in self._conditional:
                active[k] = lo <= q[qi] <= hi
            starts, ends, owner = self._segments(active)
        else:
            starts, ends, owner = self._static_segments
        d = p_W[ends] - p_W[starts]
        seg_len = np.sqrt(np.sum(d * d, axis=1)) if autodiff else np.linalg.norm(d, axis=1)
        u = d / seg_len[:, None]
        seg_dl = np.einsum("si,siv->sv", u, J[ends] - J[starts])
        n = self.num_muscles
        if autodiff:
            length = np.zeros(n, dtype=object)
            np.add.at(length, owner, seg_len)
        else:
            length = np.bincount(owner, weights=seg_len, minlength=n)
        dl_dv = np.zeros((n, nv), dtype=object if autodiff else float)
        np.add.at(dl_dv, owner, seg_dl)
        wrapping = self.__dict__.get("_wrapping")
        if wrapping is None:  # wrapping surfaces of the muscles (drake_limb.muscles.wrapping), set up on first use
            from drake_limb.muscles.wrapping import PathWrapping
            wrapping = self._wrapping = PathWrapping(self._plant, self.muscles, self._muscle_of_point,
                                                     getattr(self, "_coupled_offsets", None), self._context)
        if wrapping.active:  # wrapped muscles: length and dl/dv of the wrapped path replace the polyline's
            (wrapping.apply_autodiff if autodiff else wrapping.apply)(q, p_W, J, starts, ends, owner, length, dl_dv)
        speed = None if v is None else dl_dv @ (v if autodiff else np.asarray(v, dtype=float))
        return PathGeometry(length=length, dl_dv=dl_dv, lengthening_speed=speed)

    def points_in_world(self, q: np.ndarray) -> list[np.ndarray]:
        """Path points of each muscle in world [m] (conditional points included), for drawing."""
        p_W, _ = self._points(np.asarray(q, dtype=float), with_jacobian=False)
        return [p_W[self._muscle_of_point == i] for i in range(self.num_muscles)]


def _skew_batch(w: np.ndarray) -> np.ndarray:
    """[w]× for each row of w (n, 3) → (n, 3, 3)."""
    out = np.zeros((len(w), 3, 3), dtype=w.dtype)
    out[:, 0, 1], out[:, 0, 2], out[:, 1, 2] = -w[:, 2], w[:, 1], -w[:, 0]
    out[:, 1, 0], out[:, 2, 0], out[:, 2, 1] = w[:, 2], -w[:, 1], w[:, 0]
    return out
