"""Load a limb model file (``models/*/limb.yaml``) and scale it to a subject.

The YAML names the OpenSim source, maps its bodies to ours, selects the muscles, groups them per tracked
coordinate and lists the prescribed coordinates with their PD gains. Parameters come from the ``.osim`` file.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_limb.errors import InputError
from drake_limb.io.osim import read_osim
from drake_limb.io.yaml_file import read_yaml_mapping
from drake_limb.model.description import Body, Joint, LimbDescription, PathPoint


@dataclass(frozen=True)
class LimbModel:
    description: LimbDescription
    tracked: dict          # coordinate -> {"positive": [...], "negative": [...]}
    prescribed: dict       # coordinate -> (kp, kd)
    specific_tension: float
    mass: float            # whole-body mass [kg] for %BW
    height: float          # stature [m]
    coupled_reference: float  # rad
    source: str
    contact_knee: object = None  # drake_limb.knee.limb_knee.ContactKnee when the knee is a contact knee

    @property
    def tracked_coordinates(self) -> list[str]:
        return list(self.tracked)

    def pcsa(self) -> np.ndarray:
        return np.array([m.pcsa(self.specific_tension) for m in self.description.muscles])


def _require(d: dict, key: str, where: str):
    if key not in d:
        raise InputError(f"missing field {key!r}", where)
    return d[key]


def load_limb_model(path, *, mass: float | None = None, height: float | None = None) -> LimbModel:
    """Read ``path`` (limb.yaml) and, when ``mass``/``height`` differ from the model's, scale it (``scale``)."""
    path = Path(path)
    src = str(path)
    spec = read_yaml_mapping(path, "model file")
    osim = path.parent / _require(spec, "osim", src)
    tracked = _require(spec, "tracked", src)
    prescribed = {k: tuple(float(x) for x in v) for k, v in _require(spec, "prescribed", src).items()}
    description = read_osim(osim, body_map=_require(spec, "bodies", src), muscles=_require(spec, "muscles", src))
    known = {c.name for c in description.independent_coordinates}
    for coord in list(tracked) + list(prescribed):
        if coord not in known:
            raise InputError(f"coordinate {coord!r} is not in {osim.name} (known: {sorted(known)})", src)
    missing = known - set(tracked) - set(prescribed)
    if missing:
        raise InputError(f"coordinates {sorted(missing)} are neither tracked nor prescribed", src)
    for key in ("specific_tension", "mass", "height"):
        value = float(_require(spec, key, src))
        if not np.isfinite(value) or value <= 0:
            raise InputError(f"{key} must be positive, got {value}", src)
    model = LimbModel(description=description, tracked=dict(tracked), prescribed=prescribed,
                      specific_tension=float(spec["specific_tension"]), mass=float(spec["mass"]),
                      height=float(spec["height"]),
                      coupled_reference=np.deg2rad(float(spec.get("knee", {}).get("coupled_reference_deg", -20))),
                      source=src)
    model = _adjust(model, spec, src)
    mass_ratio = 1.0 if mass is None else float(mass) / model.mass
    length_ratio = 1.0 if height is None else float(height) / model.height
    if mass_ratio != 1.0 or length_ratio != 1.0:
        model = scale(model, mass_ratio=mass_ratio, length_ratio=length_ratio)
    return model


_MUSCLE_FIELDS = ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length", "max_contraction_velocity",
                  "tendon_strain_at_one_norm_force", "passive_fiber_strain_at_one_norm_force",
                  "passive_fiber_zero_length", "fiber_damping")


def _adjust(model: LimbModel, spec: dict, src: str) -> LimbModel:
    """The limb file's stated departures from the .osim: ``body_mass_scale`` (body → factor on mass and inertia,
    e.g. one side of a symmetric two-legged task carries half the pelvis and trunk) and ``muscle_overrides``
    (muscle → {parameter: value}, Muscle field names)."""
    d = model.description
    scales = spec.get("body_mass_scale") or {}
    overrides = spec.get("muscle_overrides") or {}
    if not isinstance(scales, dict) or not isinstance(overrides, dict):
        raise InputError("body_mass_scale and muscle_overrides must be mappings", src)
    unknown = set(scales) - {b.name for b in d.bodies}
    if unknown:
        raise InputError(f"body_mass_scale names bodies {sorted(unknown)} that are not in the model", src)
    for name, s in scales.items():
        if not isinstance(s, (int, float)) or not np.isfinite(s) or s <= 0:
            raise InputError(f"body_mass_scale.{name} must be a positive number, got {s!r}", src)
    unknown = set(overrides) - {m.name for m in d.muscles}
    if unknown:
        raise InputError(f"muscle_overrides names muscles {sorted(unknown)} that are not in the model", src)
    for name, fields in overrides.items():
        bad = set(fields or {}) - set(_MUSCLE_FIELDS)
        if not isinstance(fields, dict) or bad:
            raise InputError(f"muscle_overrides.{name}: unknown fields {sorted(bad)} (allowed: {_MUSCLE_FIELDS})", src)
    if not scales and not overrides:
        return model
    bodies = tuple(dataclasses.replace(b, mass=b.mass * scales[b.name], inertia=tuple(scales[b.name] * i
                                                                                      for i in b.inertia))
                   if b.name in scales else b for b in d.bodies)
    try:  # (Muscle validates the values)
        muscles = tuple(dataclasses.replace(m, **{k: float(v) for k, v in overrides[m.name].items()})
                        if m.name in overrides else m for m in d.muscles)
    except (TypeError, ValueError) as exc:
        raise InputError(f"muscle_overrides: {exc}", src) from None
    return dataclasses.replace(model, description=dataclasses.replace(d, bodies=bodies, muscles=muscles))


def _scale_point(p: PathPoint, s: float) -> PathPoint:
    moving = None
    if p.moving:
        moving = tuple(dataclasses.replace(f, y=tuple(s * y for y in f.y)) if f.kind != "linear" else
                       dataclasses.replace(f, y=(s * f.y[0], s * f.y[1])) for f in p.moving)
    return dataclasses.replace(p, location=tuple(s * x for x in p.location), moving=moving)


def scale(model: LimbModel, *, mass_ratio: float, length_ratio: float) -> LimbModel:
    """Uniform scaling to a subject (stated simplification of OpenSim's marker-based Scale tool).

    Lengths (joint offsets, centres of mass, path points, l_opt, l_TS, coupled translations) × L; masses × M;
    inertias × M L²; F_max × M^(2/3) (force ∝ cross-section ∝ mass^(2/3) under geometric similarity).
    """
    for name, r in (("mass ratio", mass_ratio), ("length ratio", length_ratio)):
        if not np.isfinite(r) or r <= 0:
            raise InputError(f"subject {name} must be positive, got {r}", "subject")
    L, M = length_ratio, mass_ratio
    d = model.description
    bodies = tuple(Body(b.name, b.mass * M, tuple(L * c for c in b.com), tuple(M * L * L * i for i in b.inertia))
                   for b in d.bodies)

    def scale_offset(o):
        return (tuple(L * x for x in o[0]), o[1])

    joints = []
    for j in d.joints:
        axes = tuple(dataclasses.replace(ax, function=dataclasses.replace(
            ax.function, y=tuple(L * y for y in ax.function.y))) if ax.kind == "translation" else ax
            for ax in j.axes)
        joints.append(Joint(j.name, j.parent, j.child, scale_offset(j.parent_offset), scale_offset(j.child_offset),
                            axes))
    muscles = tuple(dataclasses.replace(m, max_isometric_force=m.max_isometric_force * M ** (2 / 3),
                                        optimal_fiber_length=m.optimal_fiber_length * L,
                                        tendon_slack_length=m.tendon_slack_length * L,
                                        path=tuple(_scale_point(p, L) for p in m.path)) for m in d.muscles)
    desc = dataclasses.replace(d, bodies=bodies, joints=tuple(joints), muscles=muscles)
    return dataclasses.replace(model, description=desc, mass=model.mass * M, height=model.height * L)
