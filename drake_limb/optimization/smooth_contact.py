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
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
from pydrake.multibody.math import SpatialForce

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
