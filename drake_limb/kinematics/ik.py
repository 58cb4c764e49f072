"""Marker-based inverse kinematics on the continuous limb plant.

Per frame k, weighted least squares over the model coordinates q (OpenSim's IK objective)::

    min_q  Σ_i w_i |p_i(q) − x_i,k|²      subject to  q_lo ≤ q ≤ q_hi (joint ranges of the plant)

p_i(q): model marker i (fixed in its body) in the world, from Drake kinematics of the continuous plant
(``AddLimbPlant(..., time_step=0)``); x_i,k: measured marker. Markers missing in a frame (NaN) are left out of
that frame's sum. Solved with scipy's bounded trust-region least squares (``least_squares(method="trf")``) and the
exact Jacobian (Drake ``CalcJacobianTranslationalVelocity`` w.r.t. q̇; every joint is single-axis), warm-started
from the previous frame's solution. The first frame starts from the model's default pose with the pelvis
translated onto the pelvis markers, solving the pelvis alone first.

The knee hinge's coupled translation (see ``drake_limb.plant.limb_plant``) is applied exactly to markers on the
tibia and the bodies below it, as ``drake_limb.muscles.paths`` does for path points: p += R_W,tibia δ(θ).
Coordinates can be locked (``locked``: coordinate → value [rad or m]), like OpenSim IK's locked coordinates.
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from drake_limb.errors import InputError
from drake_limb.model.description import PathPoint
from drake_limb.muscles.paths import BodyPoints
from drake_limb.io.storage import write_storage
from drake_limb.kinematics.markers import MarkerSet
from drake_limb.kinematics.trc import MarkerData


@dataclass
class IKResult:
    """IK solution: ``q`` (n, nq) [rad, m] over ``coordinates`` at ``time`` [s]; per-frame marker residual RMS and
    max [m] over the markers used, the number of markers used, and per-marker errors (n, m) [m] (NaN: missing)."""

    time: np.ndarray
    coordinates: tuple[str, ...]
    rotational: tuple[bool, ...]
    q: np.ndarray
    residual_rms: np.ndarray
    residual_max: np.ndarray
    markers_used: np.ndarray
    marker_names: tuple[str, ...]
    marker_errors: np.ndarray
    missing: dict = field(default_factory=dict)   # marker -> frames it was missing in
    wall_time: float = 0.0
    iterations: np.ndarray | None = None
    weighted: int | None = None                   # markers with weight > 0 (weight-0 markers are never used)

    def column(self, name: str) -> np.ndarray:
        if name not in self.coordinates:
            raise InputError(f"no coordinate {name!r} in the IK result ({list(self.coordinates)})")
        return self.q[:, self.coordinates.index(name)]

    def degrees(self) -> np.ndarray:
        """q with rotational coordinates in degrees."""
        out = self.q.copy()
        rot = np.array(self.rotational)
        out[:, rot] = np.rad2deg(out[:, rot])
        return out

    def summary(self) -> dict:
        n_weighted = len(self.marker_names) if self.weighted is None else self.weighted
        return {"frames": int(len(self.time)), "marker_rms_mean_m": float(np.mean(self.residual_rms)),
                "marker_rms_max_m": float(np.max(self.residual_rms)),
                "marker_error_max_m": float(np.max(self.residual_max)),
                "frames_with_missing_markers": int(np.sum(self.markers_used < n_weighted)),
                "missing_marker_frames": {k: v for k, v in self.missing.items() if v},
                "wall_time_s": self.wall_time,
                "frames_per_second": float(len(self.time) / self.wall_time) if self.wall_time else None}

    def write_mot(self, path, *, name: str = "Coordinates") -> None:
        """OpenSim coordinates file: rotational coordinates in degrees (``inDegrees=yes``), translations in m,
        columns named after the OpenSim coordinates; readable as a scenario's ``trial.coordinates``."""
        deg = self.degrees()
        write_storage(path, self.time, {c: deg[:, j] for j, c in enumerate(self.coordinates)}, name=name,
                      in_degrees=True)


class MarkerIK:
    """Marker IK solver for one limb plant and marker set.

    Args:
        limb_plant: a ``LimbPlant`` (continuous, ``time_step=0``, position limits set).
        marker_set: the model markers (bodies are plant body names); markers on bodies the plant lacks are an
            InputError.
        locked: coordinate -> value [rad/m] held fixed.
        limits: bound the coordinates to their ranges (the plant's limits, or the description's ranges).
    """

    def __init__(self, limb_plant, marker_set: MarkerSet, *, locked: dict | None = None, limits: bool = True):
        self.lp = limb_plant
        plant = self.plant = limb_plant.plant
        self.context = plant.CreateDefaultContext()
        self.world = plant.world_frame()
        self.coordinates = tuple(limb_plant.coordinates)
        self.rotational = tuple(c.is_rotation for c in limb_plant.description.independent_coordinates)
        self.qi = np.array([limb_plant.q_index(c) for c in self.coordinates])
        self.nq = plant.num_positions()
        locked = dict(locked or {})
        unknown = set(locked) - set(self.coordinates)
        if unknown:
            raise InputError(f"locked coordinates {sorted(unknown)} are not in the model ({list(self.coordinates)})")
        self.locked = {limb_plant.q_index(c): float(v) for c, v in locked.items()}
        self.free = np.array([i for i in range(self.nq) if i not in self.locked])
        lo, hi = np.full(self.nq, -np.inf), np.full(self.nq, np.inf)
        if limits:
            for c in limb_plant.description.independent_coordinates:
                lo[limb_plant.q_index(c.name)], hi[limb_plant.q_index(c.name)] = c.range
        self.lo, self.hi = lo[self.free], hi[self.free]
        self.q0 = plant.GetPositions(plant.CreateDefaultContext()).copy()
        for i, v in self.locked.items():
            self.q0[i] = v
        self.marker_set = marker_set
        self.names = tuple(marker_set.names)
        if not self.names:
            raise InputError("the marker set is empty")
        bodies = []
        for m in marker_set.markers:
            if not plant.HasBodyNamed(m.body):
                raise InputError(f"marker {m.name!r} is on body {m.body!r}, which the model does not have "
                                 f"(bodies: {[plant.get_body(b).name() for b in plant.GetBodyIndices(limb_plant.model_instance)]})",
                                 marker_set.source)
            if m.body not in bodies:
                bodies.append(m.body)
        self.w = np.sqrt(np.array([m.weight for m in marker_set.markers]))
        # Marker kinematics with the same coupled-joint corrections as the muscle paths.
        self._points = BodyPoints(plant, [PathPoint(m.body, m.location) for m in marker_set.markers],
                                  limb_plant.coupled_offsets, context=self.context)
        self._cache = (None, None, None)

    # -- kinematics ---------------------------------------------------------------------------------------------
    def _full(self, x: np.ndarray) -> np.ndarray:
        q = self.q0.copy()
        q[self.free] = x
        return q

    def _kinematics(self, q: np.ndarray):
        """World positions (m, 3) and Jacobians (m, 3, nq) of all model markers at q."""
        if self._cache[0] is not None and np.array_equal(self._cache[0], q):
            return self._cache[1], self._cache[2]
        # Every coordinate here is a single-axis joint, so v = q̇ and the v-Jacobian is the q̇-Jacobian.
        p, J = self._points.evaluate(q, with_jacobian=True)
        self._cache = (q.copy(), p, J)
        return p, J

    def marker_positions(self, q: np.ndarray) -> np.ndarray:
        """(m, 3) world positions [m] of the model markers at plant positions q."""
        return self._kinematics(np.asarray(q, dtype=float))[0].copy()

    # -- solve --------------------------------------------------------------------------------------------------
    def _solve(self, x0, target, present, free_mask=None):
        w = self.w[present][:, None]
        cols = slice(None) if free_mask is None else free_mask

        def fun(x):
            xx = x0.copy()
            xx[cols] = x
            p, _ = self._kinematics(self._full(xx))
            return (w * (p[present] - target[present])).ravel()

        def jac(x):
            xx = x0.copy()
            xx[cols] = x
            _, J = self._kinematics(self._full(xx))
            return (w[:, :, None] * J[present][:, :, self.free]).reshape(-1, len(self.free))[:, cols]

        lo, hi = self.lo[cols], self.hi[cols]
        start = np.clip(x0[cols], lo + 1e-9 * (hi - lo), hi - 1e-9 * (hi - lo))
        sol = least_squares(fun, start, jac=jac, bounds=(lo, hi), method="trf", x_scale=1.0,
                            ftol=1e-10, xtol=1e-10, gtol=1e-10, max_nfev=200)
        x = x0.copy()
        x[cols] = sol.x
        return x, sol.nfev

    def _initial(self, target, present) -> np.ndarray:
        """Default pose with the pelvis translated (and then posed) onto the pelvis markers."""
        x = self.q0[self.free].copy()
        pelvis = [k for k, m in enumerate(self.marker_set.markers) if m.body == "pelvis" and present[k]]
        names = {"pelvis_tx": 0, "pelvis_ty": 1, "pelvis_tz": 2}
        if pelvis and all(n in self.coordinates for n in names):
            p = self.marker_positions(self._full(x))
            shift = np.mean(target[pelvis] - p[pelvis], axis=0)
            for n, a in names.items():
                qi = self.lp.q_index(n)
                if qi in self.locked:
                    continue
                x[list(self.free).index(qi)] += shift[a]
            pel = [c for c in self.coordinates if c.startswith("pelvis_")]
            mask = np.isin(self.free, [self.lp.q_index(c) for c in pel])
            if len(pelvis) >= 3 and mask.any():
                only = present & np.isin(np.arange(len(self.names)), pelvis)
                x, _ = self._solve(x, target, only, mask)
        return x

    def solve(self, data: MarkerData, *, min_markers: int = 3, progress=None) -> IKResult:
        """IK of every frame of ``data`` (its markers are matched by name; model markers the file lacks are
        InputError). Frames with missing markers use those present; fewer than ``min_markers`` is an InputError
        naming the frame."""
        missing_names = [n for n in self.names if n not in data.markers]
        if missing_names:
            raise InputError(f"marker set names markers {missing_names} that the trial does not have "
                             f"(it has {list(data.markers)}); drop them from the marker set or use another trial.",
                             data.path)
        X = data.select(self.names).positions
        n, m = X.shape[:2]
        q_out = np.empty((n, len(self.coordinates)))
        rms, mx, used = np.empty(n), np.empty(n), np.empty(n, dtype=int)
        err = np.full((n, m), np.nan)
        nfev = np.empty(n, dtype=int)
        t_start = _time.perf_counter()
        x = None
        for k in range(n):
            present = ~np.isnan(X[k]).any(axis=1) & (self.w > 0)
            if present.sum() < min_markers:
                raise InputError(f"frame {int(data.frame[k])} (t = {data.time[k]:g} s) has only "
                                 f"{int(present.sum())} of the {m} weighted markers; at least {min_markers} needed.",
                                 data.path)
            if x is None:
                x = self._initial(X[k], present)
            x, nfev[k] = self._solve(x, X[k], present)
            q = self._full(x)
            p = self.marker_positions(q)
            e = np.linalg.norm(p - X[k], axis=1)
            err[k, present] = e[present]
            rms[k], mx[k], used[k] = np.sqrt(np.mean(e[present] ** 2)), np.max(e[present]), present.sum()
            q_out[k] = q[self.qi]
            if progress:
                progress(k, n)
        wall = _time.perf_counter() - t_start
        missing = {name: int(np.isnan(X[:, j]).any(axis=1).sum()) for j, name in enumerate(self.names)}
        return IKResult(time=np.array(data.time, dtype=float), coordinates=self.coordinates,
                        rotational=self.rotational, q=q_out, residual_rms=rms, residual_max=mx, markers_used=used,
                        marker_names=self.names, marker_errors=err, missing=missing, wall_time=wall,
                        iterations=nfev, weighted=int((self.w > 0).sum()))


def make_ik(model, marker_set: MarkerSet, *, locked: dict | None = None) -> MarkerIK:
    """A MarkerIK on the continuous plant of ``model`` (a LimbModel), all coordinates free unless ``locked``."""
    from drake_limb.plant.limb_plant import AddLimbPlant

    lp = AddLimbPlant(None, model.description, time_step=0.0, prescribed=None,
                      coupled_reference=model.coupled_reference)
    return MarkerIK(lp, marker_set.on({b.name for b in model.description.bodies}), locked=locked)


def both_legs(body_map: dict) -> dict:
    """A limb's OpenSim → ours body map plus the other leg under its OpenSim names (``femur_r`` → also ``femur_l``;
    ``femur_l`` → also ``femur_r``), for IK on the pelvis and both legs."""
    out = dict(body_map)
    for osim_name in body_map:
        for a, b in (("_r", "_l"), ("_l", "_r")):
            if osim_name.endswith(a):
                out.setdefault(osim_name[:-2] + b, osim_name[:-2] + b)
    return out


def make_osim_ik(description, marker_set: MarkerSet, *, locked: dict | None = None,
                 coupled_reference: float = np.deg2rad(-20.0)) -> MarkerIK:
    """A MarkerIK on a kinematic description (``read_osim(osim, body_map=both_legs(limb bodies), muscles=[])``):
    the other leg's markers then inform the pelvis pose through its hip, as in OpenSim's whole-model IK."""
    from drake_limb.plant.limb_plant import AddLimbPlant

    lp = AddLimbPlant(None, description, time_step=0.0, prescribed=None, coupled_reference=coupled_reference)
    return MarkerIK(lp, marker_set.on({b.name for b in description.bodies}), locked=locked)
