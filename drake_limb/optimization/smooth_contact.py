"""OpenSim's ``SmoothSphereHalfSpaceForce`` (Serrancolí et al. 2019, IEEE TNSRE 27:2168; Simbody
``SmoothSphereHalfSpaceForceImpl::calcForce``) as a pure function of the sphere's state, and its use on a Drake plant.

Force law (sphere of radius R, centre c, half-space with unit normal n pointing INTO it and surface point p0):

    δ = R − (c − p0)·(−n)                                   indentation
    x_P = c + R n − ½ δ n                                   contact point (midway between the surfaces)
    v = v_P (velocity of the sphere's body at x_P),  v_n = v·n,  v_t = v − v_n n
    k = ½ E^(2/3),  f_H = 4/3 k sqrt(R k) (sqrt(δ² + c_f))^(3/2) · (½ + ½ tanh(b_d δ))          smoothed Hertz
    f = f_H (1 + 3/2 c v_n) · (½ + ½ tanh(b_v (v_n + 2/(3c))))                                 Hunt–Crossley
    v_s = sqrt(|v_t|² + c_f),  v_r = v_s / v_tr
    f_f = f (min(v_r, 1) (μ_d + 2 (μ_s − μ_d)/(1 + v_r²)) + μ_v v_s)                            friction
    F_half-space = f n + f_f v_t / v_s,   F_sphere = −F_half-space      (applied at x_P)

Parameters (``<SmoothSphereHalfSpaceForce>`` of the .osim): E = stiffness, c = dissipation, μ_s, μ_d, μ_v,
v_tr = transition_velocity, c_f = derivative_smoothing, b_d = hertz_smoothing, b_v = hunt_crossley_smoothing.
``contact_force`` is tested against OpenSim's ``getRecordValues`` on the same states (tests/optimization/
test_moco_tracking.py).

``contact_forces_batch`` is the same law vectorized over many spheres / states (numpy; equal to ``contact_force`` to
round-off), with the analytic velocity partial ∂F/∂v_P (3×3) that the collocation Jacobians use (test_smooth_contact.py
checks it against central differences). With v_P the velocity of the contact point:

    ∂v_n/∂v_P = nᵀ,  ∂v_t/∂v_P = I − n nᵀ,  ∂v_s/∂v_P = v_tᵀ/v_s
    ∂f/∂v_n = f_H [3/2 c σ_v + (1 + 3/2 c v_n) ½ b_v (1 − tanh²)],  σ_v = ½ + ½ tanh(b_v (v_n + 2/(3c)))
    μ(v_s) = min(v_r, 1) (μ_d + 2 (μ_s − μ_d)/(1 + v_r²)) + μ_v v_s,  g = f μ / v_s
    ∂g/∂v_P = (μ/v_s) ∂f/∂v_n nᵀ + f (μ' v_s − μ)/v_s² · v_tᵀ/v_s
    ∂F_sphere/∂v_P = −(n ∂f/∂v_n nᵀ + v_t ∂g/∂v_P + g (I − n nᵀ))

``PlantContacts.evaluate`` gives, at full plant vectors q, v, the generalized force of all contacts
τ_c = Σ_s J_Pᵀ F_s = Σ_s (J_cᵀ F_s + J_ωᵀ ((x_P − c) × F_s)) (J_c, J_ω: translational / angular Jacobians of the sphere
centre's body-fixed point; J_P = J_c − [x_P − c]× J_ω, v_P = J_P v) and, on request, its partials w.r.t. chosen
coordinates: ∂/∂v exact, ∂τ_c/∂v = Σ J_Pᵀ (∂F/∂v_P) J_P (x_P − c = (R − δ/2) n depends on q only); ∂/∂q by central
differences of the kinematics (Jacobians at q ± h e_j, step 1e-6) through the batched force law, perturbing only
coordinates whose joint moves the sphere's body (``GetBodiesKinematicallyAffectedBy``; the others give exactly 0).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.tree import JacobianWrtVariable

from drake_limb.errors import InputError


class ContactParameters(NamedTuple):
    stiffness: float
    dissipation: float
    static_friction: float
    dynamic_friction: float
    viscous_friction: float
    transition_velocity: float
    derivative_smoothing: float
    hertz_smoothing: float
    hunt_crossley_smoothing: float


@dataclass(frozen=True)
class SmoothSphereContact:
    name: str
    body: str                 # OpenSim body name of the sphere's frame
    location: np.ndarray      # sphere centre in the body frame [m]
    radius: float
    normal: np.ndarray        # half-space normal (into the half-space) in ground
    plane_point: np.ndarray   # a point of the half-space surface in ground
    parameters: ContactParameters


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def contact_force(center, velocity_center, angular_velocity, radius, normal, plane_point, p: ContactParameters):
    """Force on the sphere (3,) [N] and its point of application (3,) in ground, for the sphere centre position,
    the centre's velocity and the body's angular velocity (all in ground). Equations: module docstring.
    (Scalar arithmetic on 3-tuples: numpy's per-call overhead made this 5x slower; it runs ~10^5 times a solve.)"""
    cx, cy, cz = (float(x) for x in center)
    nx, ny, nz = (float(x) for x in normal)
    px, py, pz = (float(x) for x in plane_point)
    delta = radius + ((cx - px) * nx + (cy - py) * ny + (cz - pz) * nz)   # R − (c − p0)·(−n)
    s = radius - 0.5 * delta
    point = (cx + s * nx, cy + s * ny, cz + s * nz)
    w = (float(angular_velocity[0]), float(angular_velocity[1]), float(angular_velocity[2]))
    rx = _cross(w, (point[0] - cx, point[1] - cy, point[2] - cz))
    vx, vy, vz = (float(velocity_center[0]) + rx[0], float(velocity_center[1]) + rx[1],
                  float(velocity_center[2]) + rx[2])
    vn = vx * nx + vy * ny + vz * nz
    tx, ty, tz = vx - vn * nx, vy - vn * ny, vz - vn * nz
    k = 0.5 * p.stiffness ** (2.0 / 3.0)
    fh = 4.0 / 3.0 * k * math.sqrt(radius * k) * math.sqrt(delta * delta + p.derivative_smoothing) ** 1.5
    fh *= 0.5 + 0.5 * math.tanh(p.hertz_smoothing * delta)
    f = fh * (1.0 + 1.5 * p.dissipation * vn)
    f *= 0.5 + 0.5 * math.tanh(p.hunt_crossley_smoothing * (vn + 2.0 / (3.0 * p.dissipation)))
    vs = math.sqrt(tx * tx + ty * ty + tz * tz + p.derivative_smoothing)
    vr = vs / p.transition_velocity
    ff = f * (min(vr, 1.0) * (p.dynamic_friction + 2 * (p.static_friction - p.dynamic_friction) / (1 + vr * vr))
              + p.viscous_friction * vs)
    g = ff / vs
    # force on the half space: f n + f_f v_t / v_s; on the sphere: its negative
    return (np.array([-(f * nx + g * tx), -(f * ny + g * ty), -(f * nz + g * tz)]), np.array(point))


class ContactArrays(NamedTuple):
    """``ContactParameters`` (and radius, normal, plane point) of m spheres as arrays, for ``contact_forces_batch``."""

    radius: np.ndarray        # (m,)
    normal: np.ndarray        # (m, 3)
    plane_point: np.ndarray   # (m, 3)
    stiffness: np.ndarray
    dissipation: np.ndarray
    static_friction: np.ndarray
    dynamic_friction: np.ndarray
    viscous_friction: np.ndarray
    transition_velocity: np.ndarray
    derivative_smoothing: np.ndarray
    hertz_smoothing: np.ndarray
    hunt_crossley_smoothing: np.ndarray

    @classmethod
    def from_contacts(cls, contacts) -> "ContactArrays":
        par = lambda name: np.array([getattr(c.parameters, name) for c in contacts], dtype=float)  # noqa: E731
        return cls(np.array([c.radius for c in contacts], dtype=float),
                   np.array([c.normal for c in contacts], dtype=float).reshape(-1, 3),
                   np.array([c.plane_point for c in contacts], dtype=float).reshape(-1, 3),
                   *(par(f) for f in ContactParameters._fields))

    def take(self, index) -> "ContactArrays":
        return ContactArrays(*(np.asarray(x)[index] for x in self))


class BatchContactForces(NamedTuple):
    force: np.ndarray         # (m, 3) force on each sphere [N]
    point: np.ndarray         # (m, 3) application point x_P
    offset: np.ndarray        # (m,) s = R − δ/2: x_P = c + s n
    d_velocity: np.ndarray | None  # (m, 3, 3) ∂F/∂v_P [N s/m]


def contact_point_offset(center, p: ContactArrays) -> np.ndarray:
    """s = R − δ/2 with δ = R + (c − p0)·n (module docstring): x_P = c + s n, per row of center (m, 3)."""
    delta = p.radius + np.einsum("mi,mi->m", center - p.plane_point, p.normal)
    return p.radius - 0.5 * delta


def contact_forces_batch(center, point_velocity, p: ContactArrays, *, velocity_partials: bool = False
                         ) -> BatchContactForces:
    """``contact_force`` for m spheres at once: sphere centres (m, 3) and contact-point velocities v_P (m, 3) in
    ground (v_P = v_c + ω × (x_P − c), which ``contact_force`` forms from v_c and ω); optionally ∂F/∂v_P
    (module docstring)."""
    c = np.asarray(center, dtype=float)
    v = np.asarray(point_velocity, dtype=float)
    n = p.normal
    R = p.radius
    delta = R + np.einsum("mi,mi->m", c - p.plane_point, n)
    s = R - 0.5 * delta
    point = c + s[:, None] * n
    vn = np.einsum("mi,mi->m", v, n)
    vt = v - vn[:, None] * n
    k = 0.5 * p.stiffness ** (2.0 / 3.0)
    fh = 4.0 / 3.0 * k * np.sqrt(R * k) * np.sqrt(delta * delta + p.derivative_smoothing) ** 1.5
    fh = fh * (0.5 + 0.5 * np.tanh(p.hertz_smoothing * delta))
    th_v = np.tanh(p.hunt_crossley_smoothing * (vn + 2.0 / (3.0 * p.dissipation)))
    hc = 1.0 + 1.5 * p.dissipation * vn
    sig_v = 0.5 + 0.5 * th_v
    f = fh * hc * sig_v
    vs = np.sqrt(np.einsum("mi,mi->m", vt, vt) + p.derivative_smoothing)
    vr = vs / p.transition_velocity
    dmu = p.static_friction - p.dynamic_friction
    h = p.dynamic_friction + 2 * dmu / (1 + vr * vr)
    mu = np.minimum(vr, 1.0) * h + p.viscous_friction * vs
    g = f * mu / vs
    force = -(f[:, None] * n + g[:, None] * vt)
    dF = None
    if velocity_partials:
        df_dvn = fh * (1.5 * p.dissipation * sig_v + hc * 0.5 * p.hunt_crossley_smoothing * (1.0 - th_v * th_v))
        dh = -4 * dmu * vr / (1 + vr * vr) ** 2
        dmu_dvs = np.where(vr < 1.0, h + vr * dh, dh) / p.transition_velocity + p.viscous_friction
        dg_dvn = mu / vs * df_dvn
        dg_dvs = f * (dmu_dvs * vs - mu) / (vs * vs)
        # ∂g/∂v_P = dg_dvn nᵀ + dg_dvs v_tᵀ/v_s;  ∂v_t/∂v_P = I − n nᵀ
        dg = dg_dvn[:, None] * n + (dg_dvs / vs)[:, None] * vt
        Pt = np.eye(3)[None] - n[:, :, None] * n[:, None, :]
        dF = -(df_dvn[:, None, None] * n[:, :, None] * n[:, None, :] + vt[:, :, None] * dg[:, None, :]
               + g[:, None, None] * Pt)
    return BatchContactForces(force, point, s, dF)


def _rotation_body_xyz(angles) -> np.ndarray:
    """OpenSim's frame orientation: body-fixed X-Y-Z rotation sequence, R = Rx(a) Ry(b) Rz(c)."""
    a, b, c = angles
    rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    rz = np.array([[np.cos(c), -np.sin(c), 0], [np.sin(c), np.cos(c), 0], [0, 0, 1]])
    return rx @ ry @ rz


def read_smooth_sphere_contacts(osim) -> list[SmoothSphereContact]:
    """The ``SmoothSphereHalfSpaceForce`` components of an .osim file (half space on ground only)."""
    osim = Path(osim)
    try:
        root = ET.parse(osim).getroot()
    except (OSError, ET.ParseError) as err:
        raise InputError(f"cannot read the model: {err}", str(osim)) from err
    geometry = {}
    for el in root.iter():
        if el.tag in ("ContactSphere", "ContactHalfSpace"):
            vec = lambda tag: np.array([float(x) for x in (el.findtext(tag) or "0 0 0").split()])  # noqa: E731
            geometry[el.get("name")] = (el.tag, (el.findtext("socket_frame") or "").strip(), vec("location"),
                                        vec("orientation"), float(el.findtext("radius") or 0.0))
    out = []
    for el in root.iter("SmoothSphereHalfSpaceForce"):
        name = el.get("name")
        sphere = (el.findtext("socket_sphere") or "").strip().split("/")[-1]
        half = (el.findtext("socket_half_space") or "").strip().split("/")[-1]
        if geometry.get(sphere, ("",))[0] != "ContactSphere" or geometry.get(half, ("",))[0] != "ContactHalfSpace":
            raise InputError(f"SmoothSphereHalfSpaceForce {name!r}: sphere {sphere!r} / half space {half!r} not "
                             "found in the ContactGeometrySet", str(osim))
        _, frame_s, loc_s, _, radius = geometry[sphere]
        _, frame_h, loc_h, orient_h, _ = geometry[half]
        if frame_h.split("/")[-1] != "ground":
            raise InputError(f"{name}: only a half space fixed to ground is supported (got {frame_h!r})", str(osim))
        num = lambda tag: float(el.findtext(tag))  # noqa: E731
        try:
            params = ContactParameters(num("stiffness"), num("dissipation"), num("static_friction"),
                                       num("dynamic_friction"), num("viscous_friction"), num("transition_velocity"),
                                       num("derivative_smoothing"), num("hertz_smoothing"),
                                       num("hunt_crossley_smoothing"))
        except (TypeError, ValueError) as err:
            raise InputError(f"SmoothSphereHalfSpaceForce {name!r}: missing or bad parameter ({err})",
                             str(osim)) from err
        out.append(SmoothSphereContact(name=name, body=frame_s.split("/")[-1], location=loc_s, radius=radius,
                                       normal=_rotation_body_xyz(orient_h) @ np.array([1.0, 0.0, 0.0]),
                                       plane_point=loc_h, parameters=params))
    return out


class ContactState(NamedTuple):
    """``PlantContacts.evaluate``: per-sphere forces (m, 3) on the spheres and application points, the generalized
    force of all contacts τ_c (nv,), and on request ∂F/∂q, ∂F/∂v (m, 3, k) and ∂τ_c/∂q, ∂τ_c/∂v (nv, k)."""

    force: np.ndarray
    point: np.ndarray
    tau: np.ndarray
    active: np.ndarray        # indices of the evaluated spheres (the others are > 0.1 m off: zero force)
    d_force_dq: np.ndarray | None = None
    d_force_dv: np.ndarray | None = None
    d_tau_dq: np.ndarray | None = None
    d_tau_dv: np.ndarray | None = None


class PlantContacts:
    """The contacts on a Drake plant: per-sphere forces at a context, added to ``MultibodyForces``.

    Args:
        plant: the float ``MultibodyPlant``; contacts: from ``read_smooth_sphere_contacts``;
        body_map: OpenSim body name -> plant body name (identity when None).
    """

    def __init__(self, plant, contacts, body_map: dict | None = None):
        self.plant, self.contacts = plant, list(contacts)
        body_map = body_map or {}
        self.bodies = [plant.GetBodyByName(body_map.get(c.body, c.body)) for c in self.contacts]
        self.arrays = ContactArrays.from_contacts(self.contacts)
        self._locations = [np.asarray(c.location, dtype=float).reshape(3, 1) for c in self.contacts]
        self._context = plant.CreateDefaultContext()
        self._cache: dict = {}
        self._affected: dict = {}
        self._taken: dict = {}

    # ``evaluate`` keeps this many states (one per knot and solver pass: costs and constraints are evaluated
    # separately, knot by knot, at the same decision vector).
    CACHE_SIZE = 512

    def _take(self, index) -> ContactArrays:
        key = np.asarray(index, dtype=int).tobytes()
        hit = self._taken.get(key)
        if hit is None:
            hit = self._taken[key] = self.arrays.take(np.asarray(index, dtype=int))
        return hit

    def spheres_moved_by(self, position_index: int) -> np.ndarray:
        """Indices of the spheres whose body moves with the (single-dof) joint of position ``position_index``."""
        hit = self._affected.get(position_index)
        if hit is None:
            plant = self.plant
            joint = next((plant.get_joint(j) for j in plant.GetJointIndices()
                          if plant.get_joint(j).position_start() <= position_index
                          < plant.get_joint(j).position_start() + plant.get_joint(j).num_positions()), None)
            if joint is None:   # not a joint coordinate: assume every sphere moves (conservative)
                hit = np.arange(len(self.bodies))
            else:
                moved = {int(b) for b in plant.GetBodiesKinematicallyAffectedBy([joint.index()])}
                hit = np.array([s for s, b in enumerate(self.bodies) if int(b.index()) in moved], dtype=int)
            self._affected[position_index] = hit
        return hit

    def _kinematics(self, index):
        """Centres (m, 3) and [J_ω; J_c] (m, 6, nv) of spheres ``index`` at the positions set in the context."""
        plant, ctx, world = self.plant, self._context, self.plant.world_frame()
        centers = np.empty((len(index), 3))
        J = np.empty((len(index), 6, plant.num_velocities()))
        for row, s in enumerate(index):
            frame, loc = self.bodies[s].body_frame(), self._locations[s]
            centers[row] = plant.CalcPointsPositions(ctx, frame, loc, world)[:, 0]
            J[row] = plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, frame, loc, world, world)
        return centers, J

    def _generalized(self, centers, J, v, arrays, velocity_partials=False):
        """Forces, generalized forces per sphere (m, nv) and J_P (m, 3, nv) (and ∂F/∂v_P on request)."""
        s = contact_point_offset(centers, arrays)
        r = s[:, None] * arrays.normal                         # x_P − c
        w, Jc = J[:, :3], J[:, 3:]
        # J_P = J_c − [r]× J_ω  (v_P = v_c + ω × r)
        rx, ry, rz = (r[:, i, None] for i in range(3))
        JP = Jc - np.stack([ry * w[:, 2] - rz * w[:, 1], rz * w[:, 0] - rx * w[:, 2], rx * w[:, 1] - ry * w[:, 0]],
                           axis=1)
        vP = JP @ v
        out = contact_forces_batch(centers, vP, arrays, velocity_partials=velocity_partials)
        tau = np.einsum("mi,miv->mv", out.force, JP)          # J_Pᵀ F per sphere
        return out, tau, JP

    def evaluate(self, q, v, coordinates=None, *, derivatives: bool = False, step: float = 1e-6) -> "ContactState":
        """Contact forces and their generalized force at full plant vectors q, v (cached per state); with
        ``derivatives``, partials w.r.t. the positions / velocities ``coordinates`` = (q indices, v indices)
        (module docstring). Spheres more than 0.1 m off the half space are skipped (force below 1e-20 N)."""
        q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
        qi, vi = (np.zeros(0, dtype=int), np.zeros(0, dtype=int)) if coordinates is None else \
            (np.asarray(coordinates[0], dtype=int), np.asarray(coordinates[1], dtype=int))
        key = (q.tobytes(), v.tobytes(), qi.tobytes(), vi.tobytes(), step)
        hit = self._cache.get(key)
        if hit is not None and (hit.d_tau_dq is not None or not derivatives):
            return hit
        plant, m, nv = self.plant, len(self.contacts), self.plant.num_velocities()
        plant.SetPositions(self._context, q)
        allc = np.arange(m)
        centers, J = self._kinematics(allc)
        depth = self.arrays.radius + np.einsum("mi,mi->m", centers - self.arrays.plane_point, self.arrays.normal)
        active = np.flatnonzero(depth >= self.SKIP_INDENTATION)
        arr = self._take(active)
        out, tau_s, JP = self._generalized(centers[active], J[active], v, arr, velocity_partials=derivatives)
        force, point = np.zeros((m, 3)), np.zeros((m, 3))
        force[active], point[active] = out.force, out.point
        tau = tau_s.sum(axis=0) if len(active) else np.zeros(nv)
        state = ContactState(force=force, point=point, tau=tau, active=active)
        if derivatives:
            k = len(qi)
            dF_dv = np.zeros((m, 3, k))
            dF_dv[active] = out.d_velocity @ JP[:, :, vi]
            d_tau_dv = np.einsum("miv,mij->vj", JP, dF_dv[active]) if len(active) else np.zeros((nv, k))
            dF_dq = np.zeros((m, 3, k))
            d_tau_dq = np.zeros((nv, k))
            # All perturbed states' kinematics first, then one batched force evaluation.
            blocks, centers_p, J_p = [], [], []
            for j in range(k):
                moved = np.intersect1d(self.spheres_moved_by(int(qi[j])), active)
                if not len(moved):
                    continue
                for sign in (1.0, -1.0):
                    qp = q.copy()
                    qp[qi[j]] += sign * step
                    plant.SetPositions(self._context, qp)
                    c, Jp = self._kinematics(moved)
                    centers_p.append(c)
                    J_p.append(Jp)
                blocks.append((j, moved))
            if blocks:
                spheres = np.concatenate([np.concatenate([mv, mv]) for _, mv in blocks])
                o, t, _ = self._generalized(np.concatenate(centers_p), np.concatenate(J_p), v, self._take(spheres))
                at = 0
                for j, moved in blocks:
                    mm = len(moved)
                    plus, minus = slice(at, at + mm), slice(at + mm, at + 2 * mm)
                    dF_dq[moved, :, j] = (o.force[plus] - o.force[minus]) / (2 * step)
                    d_tau_dq[:, j] = (t[plus].sum(axis=0) - t[minus].sum(axis=0)) / (2 * step)
                    at += 2 * mm
            state = state._replace(d_force_dq=dF_dq, d_force_dv=dF_dv, d_tau_dq=d_tau_dq, d_tau_dv=d_tau_dv)
        if len(self._cache) >= self.CACHE_SIZE:
            self._cache.pop(next(iter(self._cache)))
        self._cache[key] = state
        return state

    # A sphere whose indentation δ is below −0.1 m gets f_H < 1e-20 N (the tanh factor is < 1e-26): skipped.
    SKIP_INDENTATION = -0.1

    def forces(self, context):
        """[(force on sphere (3,), application point (3,))] in ground, per contact (None for a sphere more than
        0.1 m off the half space: its force is below 1e-20 N)."""
        out = []
        for c, body in zip(self.contacts, self.bodies):
            X = body.EvalPoseInWorld(context)
            center = X.multiply(c.location)
            if c.radius + float((center - c.plane_point) @ c.normal) < self.SKIP_INDENTATION:
                out.append(None)
                continue
            V = body.EvalSpatialVelocityInWorld(context)
            w = V.rotational()
            r = center - X.translation()
            v_center = V.translational() + np.array(_cross(w, r))
            out.append(contact_force(center, v_center, w, c.radius, c.normal, c.plane_point, c.parameters))
        return out

    def add_in_forces(self, context, forces) -> None:
        for fp, body in zip(self.forces(context), self.bodies):
            if fp is None:
                continue
            f, point = fp
            p_BoP_W = point - body.EvalPoseInWorld(context).translation()
            body.AddInForce(context, p_BoP_W, SpatialForce(np.zeros(3), f), self.plant.world_frame(), forces)
