"""Shoe–floor contact (METHODS §3, Razu & Guess 2018): the plant side.

Each shoe is three rigid bodies — heel + midfoot, metatarsals, toes — joined to one another and to the foot by
six-axis springs (force f_i = −k_i q_i − d_i q̇_i along and torque about the x, y, z axes of two frames that coincide
at rest). The heel segment is sprung to the foot (calcn), the metatarsals to the heel segment, the toe segment to the
model's toes body — so the shoe bends at the metatarsophalangeal hinge with the foot — and the metatarsals and toe
segment are joined by a further six-axis spring (Drake ``LinearBushingRollPitchYaw``).

Departure, stated and measured: the springs that hold the segments are chains of three slides and three hinges with
implicit PD actuators held at zero (the same linear six-axis law, in Cardan x-y-z angles), not
``LinearBushingRollPitchYaw`` with free joints. Drake's discrete SAP plant applies force elements explicitly: a
0.1 kg segment on a bushing at a 2 ms step diverged for k ≥ 1e5 N/m (and for any damping ≥ 20 N s/m at 1e5), i.e. a
shoe attached that way could be no stiffer than ~3e4 N/m (20 mm of give under body weight); SAP treats the PD
actuators implicitly, so the springs can be as stiff as a shoe is. The extra metatarsal–toe bushing stays an explicit
``LinearBushingRollPitchYaw``, soft enough to be stable. Each segment carries a compliant
hydroelastic sole block (``AddCompliantHydroelasticProperties``; Hunt–Crossley dissipation, Coulomb friction)
that touches rigid force-plate and floor boxes (``AddRigidHydroelasticProperties``).

The sole compliance is in the hydroelastic contact (implicit in SAP). A compliant box's pressure rises linearly
from 0 at its surface to E at half its smallest extent, so a sole block of thickness h pressed flat by δ carries
F ≈ E A δ / (h/2) (A: sole area).

Geometry frames: every segment's rest pose is given in the frame of the limb body it is attached to (``attach``:
the foot, e.g. ``calcn``, or ``toes``); the segment body frame is at the block's centre, aligned with that body.

Ground: ``plates`` are rigid boxes whose top face is the force-plate surface; the ``floor`` around them is tiled
with rigid boxes (cells of the grid of plate edges not covered by a plate), so that the shoe touches each surface
once. A plate may move at a constant ``velocity`` (a treadmill belt: a heavy body on a prismatic joint started at
that speed).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.geometry import (AddCompliantHydroelasticProperties, AddContactMaterial, AddRigidHydroelasticProperties,
                              Box, CollisionFilterDeclaration, GeometrySet, ProximityProperties)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction
from pydrake.multibody.tree import (FixedOffsetFrame, JointIndex, LinearBushingRollPitchYaw, PdControllerGains,
                                    PrismaticJoint, RevoluteJoint, SpatialInertia, UnitInertia)

from drake_limb.errors import InputError
from drake_limb.io.yaml_file import read_yaml_mapping

SHOE_INSTANCE = "shoe"
GROUND_INSTANCE = "ground"
LINK_MASS = 1e-5   # kg, the spring chains' intermediate links (as the limb's multi-axis joints)
BELT_MASS = 1.0e5  # kg: a belt this heavy keeps its speed within 1e-3 m/s under 100 N of friction for 1 s


# ---------------------------------------------------------------------------------------------------------------
# description (pure data, checked at load)
# ---------------------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ShoeSegment:
    """One rigid shoe body. center/size [m] of its sole block in the ``attach`` body's frame; mass [kg]; held by
    ``spring`` (a ShoeBushing whose second frame is this segment) to a limb body or an earlier segment."""

    name: str
    attach: str
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    mass: float
    spring: "ShoeBushing"


@dataclass(frozen=True)
class ShoeBushing:
    """A six-axis spring between ``frames`` (limb body names or shoe segment names), both at ``point`` [m] (in the
    frame of the limb body ``point_in``) at rest. Stiffness/damping: rotational [N m/rad, N m s/rad] about x, y, z,
    translational [N/m, N s/m] along x, y, z (of the first frame, aligned with ``point_in``)."""

    frames: tuple[str, str]
    point_in: str
    point: tuple[float, float, float]
    torque_stiffness: tuple[float, float, float]
    torque_damping: tuple[float, float, float]
    force_stiffness: tuple[float, float, float]
    force_damping: tuple[float, float, float]


@dataclass(frozen=True)
class SoleMaterial:
    hydroelastic_modulus: float          # Pa (effective; see module docstring)
    hunt_crossley_dissipation: float     # s/m
    static_friction: float
    dynamic_friction: float
    resolution_hint: float               # m (compliant box meshes ignore it; kept for other shapes)
    relaxation_time: float = 0.0         # s (used by the "sap" approximation only)


@dataclass(frozen=True)
class Shoe:
    name: str
    source: str
    segments: tuple[ShoeSegment, ...]
    bushings: tuple[ShoeBushing, ...]
    sole: SoleMaterial

    def segment(self, name: str) -> ShoeSegment:
        return next(s for s in self.segments if s.name == name)

    def body_name(self, segment: str) -> str:
        return f"shoe_{segment}"


@dataclass(frozen=True)
class Plate:
    """A rigid force-plate box: surface centre [m] (top face centre), size [m] (x, thickness, z: the box extends
    ``size[1]`` below the surface), velocity [m/s] (0: fixed)."""

    name: str
    surface_center: tuple[float, float, float]
    size: tuple[float, float, float]
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def height(self) -> float:
        return float(self.surface_center[1])

    def contains(self, x: float, z: float) -> bool:
        cx, _, cz = self.surface_center
        return abs(x - cx) <= 0.5 * self.size[0] and abs(z - cz) <= 0.5 * self.size[2]


@dataclass(frozen=True)
class Ground:
    """Plates plus an optional floor (height [m], extent [x_min, x_max, z_min, z_max] [m]); friction of the rigid
    side (Drake combines the two materials' friction as 2 μ_a μ_b / (μ_a + μ_b))."""

    plates: tuple[Plate, ...]
    floor_height: float | None = None
    floor_extent: tuple[float, float, float, float] | None = None
    static_friction: float = 0.8
    dynamic_friction: float = 0.8
    start_tolerance: float = 0.01
    source: str = "<ground>"
    floor_tiles: tuple[Plate, ...] = field(default=(), compare=False)

    @property
    def surfaces(self) -> tuple[Plate, ...]:
        """Plates then floor tiles."""
        return self.plates + self.floor_tiles

    def height_under(self, x: float, z: float) -> float | None:
        """Surface height [m] at (x, z), None off every plate and tile."""
        for p in self.surfaces:
            if p.contains(x, z):
                return p.height
        return None


def _vec(d: dict, key: str, n: int, where: str, *, positive=False, nonneg=False, default=None):
    value = d.get(key, default)
    if value is None:
        raise InputError(f"{where}.{key} is missing", None)
    if isinstance(value, str):  # YAML 1.1 reads 2.0e5 (no exponent sign) as a string
        try:
            value = float(value)
        except ValueError:
            raise InputError(f"{where}.{key} must be {n} numbers, got {value!r}") from None
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value] * n
    elif isinstance(value, (list, tuple)):
        value = [float(x) if isinstance(x, str) and x.replace(".", "", 1).replace("e", "", 1).replace("-", "")
                 .replace("+", "").isdigit() else x for x in value]
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{where}.{key} must be {n} numbers, got {value!r}") from None
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{where}.{key} must be {n} finite numbers, got {value!r}")
    if positive and np.any(arr <= 0):
        raise InputError(f"{where}.{key} must be > 0, got {value!r}")
    if nonneg and np.any(arr < 0):
        raise InputError(f"{where}.{key} must be >= 0, got {value!r}")
    return tuple(float(x) for x in arr)


def _num(d: dict, key: str, where: str, *, positive=False, nonneg=False, default=None) -> float:
    return _vec(d, key, 1, where, positive=positive, nonneg=nonneg, default=default)[0]


def shoe_from_dict(doc: dict, source: str = "<shoe>") -> Shoe:
    """A checked ``Shoe``. Bad values (mass, sizes, stiffness, modulus ≤ 0, friction ≤ 0) raise an InputError
    naming the file and field."""
    try:
        def bushing(b, w, child=None):
            frames = (str(b.get("to")), child) if child else tuple(b.get("frames") or ())
            if len(frames) != 2:
                raise InputError(f"{w}.frames must name two frames (limb bodies or shoe segments)")
            return ShoeBushing(
                (str(frames[0]), str(frames[1])), str(b.get("point_in")), _vec(b, "point", 3, w),
                _vec(b, "torque_stiffness", 3, w, positive=True), _vec(b, "torque_damping", 3, w, nonneg=True),
                _vec(b, "force_stiffness", 3, w, positive=True), _vec(b, "force_damping", 3, w, nonneg=True))

        segments = []
        for i, s in enumerate(doc.get("segments") or []):
            w = f"segments[{i}]"
            if not isinstance(s.get("spring"), dict):
                raise InputError(f"{w}.spring (the six-axis spring holding the segment) is missing")
            name = str(s.get("name"))
            segments.append(ShoeSegment(name, str(s.get("attach")), _vec(s, "center", 3, w),
                                        _vec(s, "size", 3, w, positive=True), _num(s, "mass", w, positive=True),
                                        bushing(s["spring"], f"{w}.spring", child=name)))
        if len(segments) != 3:
            raise InputError(f"segments: the shoe has three bodies (heel + midfoot, metatarsals, toes), got "
                             f"{len(segments)}")
        names = [s.name for s in segments]
        for k, seg in enumerate(segments):
            parent = seg.spring.frames[0]
            if parent in names and names.index(parent) >= k:
                raise InputError(f"segment {seg.name!r}: spring.to {parent!r} must be a limb body or an earlier "
                                 "segment")
        bushings = tuple(bushing(b, f"bushings[{i}]") for i, b in enumerate(doc.get("bushings") or []))
        for b in bushings:
            if not any(f in names for f in b.frames):
                raise InputError(f"bushing {b.frames}: at least one frame must be a shoe segment ({names})")
        m = doc.get("sole") or {}
        w = "sole"
        sole = SoleMaterial(_num(m, "hydroelastic_modulus", w, positive=True),
                            _num(m, "hunt_crossley_dissipation", w, nonneg=True),
                            _num(m, "static_friction", w, positive=True),
                            _num(m, "dynamic_friction", w, positive=True),
                            _num(m, "resolution_hint", w, positive=True, default=0.01),
                            _num(m, "relaxation_time", w, nonneg=True, default=0.0))
        if sole.dynamic_friction > sole.static_friction:
            raise InputError("sole.dynamic_friction must not exceed sole.static_friction")
    except InputError as exc:
        raise InputError(str(exc), source) from None
    return Shoe(str(doc.get("name", Path(source).stem)), source, tuple(segments), tuple(bushings), sole)


def load_shoe(path) -> Shoe:
    return shoe_from_dict(read_yaml_mapping(path, "shoe file"), str(path))


def _tiles(plates, height, extent) -> tuple[Plate, ...]:
    """Floor boxes covering ``extent`` outside the plates: the cells of the grid of all plate edges."""
    x0, x1, z0, z1 = extent
    xs, zs = {x0, x1}, {z0, z1}
    for p in plates:
        cx, _, cz = p.surface_center
        xs |= {min(max(cx + s * 0.5 * p.size[0], x0), x1) for s in (-1, 1)}
        zs |= {min(max(cz + s * 0.5 * p.size[2], z0), z1) for s in (-1, 1)}
    xs, zs = sorted(xs), sorted(zs)
    tiles = []
    for a, b in zip(xs[:-1], xs[1:]):
        for c, d in zip(zs[:-1], zs[1:]):
            if b - a < 1e-9 or d - c < 1e-9:
                continue
            mx, mz = 0.5 * (a + b), 0.5 * (c + d)
            if any(p.contains(mx, mz) and abs(p.height - height) < 1e-9 for p in plates if not any(p.velocity)):
                continue
            tiles.append(Plate(f"floor_{len(tiles)}", (mx, height, mz), (b - a, 0.05, d - c)))
    return tuple(tiles)


def ground_from_dict(doc: dict, source: str = "<ground>") -> Ground:
    """A checked ``Ground`` from ``{plates: [...], floor: {height, extent}, friction: μ}``."""
    try:
        plates = []
        for i, p in enumerate(doc.get("plates") or []):
            w = f"ground.plates[{i}]"
            plates.append(Plate(str(p.get("name", f"plate_{i + 1}")), _vec(p, "surface_center", 3, w),
                                _vec(p, "size", 3, w, positive=True),
                                _vec(p, "velocity", 3, w, default=[0.0, 0.0, 0.0])))
        if not plates:
            raise InputError("ground.plates must list at least one force plate")
        if len({p.name for p in plates}) != len(plates) or any(p.name == "floor" for p in plates):
            raise InputError("ground.plates: names must be unique and not 'floor'")
        friction = doc.get("friction", 0.8)
        mu = _num({"friction": friction}, "friction", "ground", positive=True)
        floor = doc.get("floor")
        height = extent = None
        if floor:
            height = _num(floor, "height", "ground.floor")
            extent = _vec(floor, "extent", 4, "ground.floor")
            if extent[1] <= extent[0] or extent[3] <= extent[2]:
                raise InputError(f"ground.floor.extent must be [x_min, x_max, z_min, z_max], got {list(extent)}")
        tol = _num(doc, "start_tolerance", "ground", positive=True, default=0.01)
    except InputError as exc:
        raise InputError(str(exc), source) from None
    tiles = _tiles(plates, height, extent) if floor else ()
    return Ground(tuple(plates), height, extent, mu, mu, tol, source, tiles)


# ---------------------------------------------------------------------------------------------------------------
# plant side
# ---------------------------------------------------------------------------------------------------------------

@dataclass
class ShoeIds:
    """What ``before_finalize`` registered: geometry ids of each sole and each ground surface, the shoe joints and
    the belt joints (filled when the hook runs)."""

    sole: dict = field(default_factory=dict)        # segment -> GeometryId
    surfaces: dict = field(default_factory=dict)    # plate or floor-tile name -> GeometryId
    spring_joints: list = field(default_factory=list)  # the PD-held joints of the six-axis springs
    belts: dict = field(default_factory=dict)       # plate name -> (joint name, speed [m/s])
    bushings: list = field(default_factory=list)


def _box_inertia(mass: float, size) -> SpatialInertia:
    return SpatialInertia(mass, np.zeros(3), UnitInertia.SolidBox(*size))


def rest_pose_in_attach(segment: ShoeSegment) -> RigidTransform:
    """X_AS: the segment body frame (block centre, aligned with A) in its attach body A."""
    return RigidTransform(np.asarray(segment.center, dtype=float))


def _rest_transform(plant, A: str, B: str, source: str) -> RigidTransform:
    """X_AB of limb bodies A and B at the joint's zero position (the shoe's rest shape: flat, MTP at 0): identity
    when A is B, else through the one joint between them (frame on parent X_PF, on child X_CM: X_PC = X_PF X_CM⁻¹)."""
    if A == B:
        return RigidTransform()
    for i in range(plant.num_joints()):
        j = plant.get_joint(JointIndex(i))
        P, C = j.parent_body().name(), j.child_body().name()
        if {P, C} == {A, B}:
            X_PC = j.frame_on_parent().GetFixedPoseInBodyFrame().multiply(
                j.frame_on_child().GetFixedPoseInBodyFrame().inverse())
            return X_PC if P == A else X_PC.inverse()
    raise InputError(f"no single joint joins bodies {A!r} and {B!r}: give the bushing point in one of the "
                     "bodies it joins", source)


def add_shoe_and_ground(plant, scene_graph, shoe: Shoe, ground: Ground, ids: ShoeIds) -> None:
    """Register the shoe bodies, bushings, sole and ground geometry on ``plant`` (before ``Finalize``) and filter
    every contact except sole vs ground (the shoe must not touch the knee's or other bodies' geometry)."""
    for s in shoe.segments:
        if not plant.HasBodyNamed(s.attach):
            raise InputError(f"segment {s.name!r}: attach body {s.attach!r} is not a body of the model", shoe.source)
    instance = plant.AddModelInstance(SHOE_INSTANCE)
    bodies = {}

    def frame_of(name: str, C: str, X_CP: RigidTransform, tag: str):
        """A frame at P on ``name`` (limb body or segment); P given by X_CP in limb body C."""
        if name in bodies:
            seg = shoe.segment(name)
            X_SP = rest_pose_in_attach(seg).inverse().multiply(_rest_transform(plant, seg.attach, C, shoe.source))\
                .multiply(X_CP)
            body = bodies[name]
        else:
            if not plant.HasBodyNamed(name):
                raise InputError(f"spring {tag}: {name!r} is neither a shoe segment nor a body of the model",
                                 shoe.source)
            body = plant.GetBodyByName(name)
            X_SP = _rest_transform(plant, name, C, shoe.source).multiply(X_CP)
        return plant.AddFrame(FixedOffsetFrame(f"spring_{tag}_{name}", body.body_frame(), X_SP))

    link_inertia = SpatialInertia(LINK_MASS, np.zeros(3), UnitInertia(1e-4, 1e-4, 1e-4))
    for s in shoe.segments:
        body = plant.AddRigidBody(shoe.body_name(s.name), instance, _box_inertia(s.mass, s.size))
        bodies[s.name] = body
        b = s.spring
        X_CP = RigidTransform(np.asarray(b.point, dtype=float))
        frame = frame_of(b.frames[0], b.point_in, X_CP, s.name)
        child = frame_of(s.name, b.point_in, X_CP, s.name)
        # The six-axis spring as a chain of x, y, z slides and x, y, z hinges with implicit PD actuators (held at 0):
        # f_i = −k_i q_i − d_i q̇_i per axis (module docstring: SAP treats these implicitly, force elements not).
        axes = [(PrismaticJoint, e, k, d) for e, k, d in zip(np.eye(3), b.force_stiffness, b.force_damping)] + \
               [(RevoluteJoint, e, k, d) for e, k, d in zip(np.eye(3), b.torque_stiffness, b.torque_damping)]
        for i, (kind, axis, kp, kd) in enumerate(axes):
            if i == len(axes) - 1:
                nxt = child
            else:
                nxt = plant.AddRigidBody(f"{shoe.body_name(s.name)}_spring_link{i}", instance, link_inertia).body_frame()
            name = f"{shoe.body_name(s.name)}_{('tx', 'ty', 'tz', 'rx', 'ry', 'rz')[i]}"
            joint = plant.AddJoint(kind(name, frame, nxt, axis))
            plant.AddJointActuator(f"{name}_spring", joint).set_controller_gains(PdControllerGains(p=kp, d=kd))
            ids.spring_joints.append(name)
            frame = nxt

    for k, b in enumerate(shoe.bushings):
        X_CP = RigidTransform(np.asarray(b.point, dtype=float))
        tag = f"{k}_{b.frames[0]}_{b.frames[1]}"
        fa, fc = frame_of(b.frames[0], b.point_in, X_CP, tag), frame_of(b.frames[1], b.point_in, X_CP, tag)
        ids.bushings.append(plant.AddForceElement(LinearBushingRollPitchYaw(
            fa, fc, b.torque_stiffness, b.torque_damping, b.force_stiffness, b.force_damping)))

    sole = ProximityProperties()
    AddCompliantHydroelasticProperties(shoe.sole.resolution_hint, shoe.sole.hydroelastic_modulus, sole)
    AddContactMaterial(shoe.sole.hunt_crossley_dissipation, None,
                       CoulombFriction(shoe.sole.static_friction, shoe.sole.dynamic_friction), sole)
    sole.AddProperty("material", "relaxation_time", shoe.sole.relaxation_time)
    existing = set(scene_graph.model_inspector().GetAllGeometryIds()) if scene_graph is not None else set()
    for s in shoe.segments:
        ids.sole[s.name] = plant.RegisterCollisionGeometry(bodies[s.name], RigidTransform(), Box(*s.size),
                                                           f"sole_{s.name}", sole)

    rigid = ProximityProperties()
    AddRigidHydroelasticProperties(rigid)
    AddContactMaterial(None, None, CoulombFriction(ground.static_friction, ground.dynamic_friction), rigid)
    rigid.AddProperty("material", "relaxation_time", shoe.sole.relaxation_time)
    ground_instance = plant.AddModelInstance(GROUND_INSTANCE)
    for p in ground.surfaces:
        X_WG = RigidTransform(np.asarray(p.surface_center, dtype=float) - np.array([0.0, 0.5 * p.size[1], 0.0]))
        if any(p.velocity):
            v = np.asarray(p.velocity, dtype=float)
            belt = plant.AddRigidBody(f"belt_{p.name}", ground_instance, _box_inertia(BELT_MASS, p.size))
            joint = plant.AddJoint(PrismaticJoint(f"belt_{p.name}_slide", plant.world_frame(), belt.body_frame(),
                                                  v / np.linalg.norm(v)))
            ids.belts[p.name] = (joint.name(), float(np.linalg.norm(v)))
            body, X_BG = belt, X_WG  # the belt body frame starts at the world origin
        else:
            body, X_BG = plant.world_body(), X_WG
        ids.surfaces[p.name] = plant.RegisterCollisionGeometry(body, X_BG, Box(*p.size), f"ground_{p.name}", rigid)

    if scene_graph is not None:
        manager = scene_graph.collision_filter_manager()
        soles = GeometrySet(list(ids.sole.values()))
        surfaces = GeometrySet(list(ids.surfaces.values()))
        manager.Apply(CollisionFilterDeclaration().ExcludeWithin(soles).ExcludeWithin(surfaces))
        if existing:
            others = GeometrySet(list(existing))
            manager.Apply(CollisionFilterDeclaration().ExcludeBetween(soles, others)
                          .ExcludeBetween(surfaces, others))


def ShoeBeforeFinalize(shoe: Shoe, ground: Ground, ids: ShoeIds, then=None):
    """A ``before_finalize(plant, scene_graph)`` hook for ``AddLimbPlant`` that first runs ``then`` (e.g. the
    contact knee's hook), then adds the shoe and the ground."""
    def before_finalize(plant, scene_graph):
        if then is not None:
            then(plant, scene_graph)
        add_shoe_and_ground(plant, scene_graph, shoe, ground, ids)
    return before_finalize


def set_belts(plant, context, ids: ShoeIds, *, time: float = 0.0) -> None:
    """Belts at their position after ``time`` [s] at their speed (the shoe springs start at rest: q = 0)."""
    for joint_name, speed in ids.belts.values():
        joint = plant.GetJointByName(joint_name)
        joint.set_translation(context, speed * time)
        joint.set_translation_rate(context, speed)


def sole_corners_W(plant, context, shoe: Shoe) -> dict[str, np.ndarray]:
    """The 8 corners (8, 3) [m] of each segment's sole block in world, at the shoe bodies' poses in ``context``."""
    out = {}
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    for s in shoe.segments:
        X_WS = plant.GetBodyByName(shoe.body_name(s.name)).EvalPoseInWorld(context)
        out[s.name] = np.array([X_WS.multiply(0.5 * sg * np.asarray(s.size)) for sg in signs])
    return out


def initial_gap(plant, context, shoe: Shoe, ground: Ground, *, vertical_axis: int = 1) -> float:
    """Smallest height [m] of a sole corner above the ground surface under it (negative: penetration); +inf when
    no corner is over a plate or floor tile."""
    gap = np.inf
    for corners in sole_corners_W(plant, context, shoe).values():
        for c in corners:
            h = ground.height_under(c[0], c[2])
            if h is not None:
                gap = min(gap, c[vertical_axis] - h)
    return float(gap)


def check_initial_contact(plant, context, shoe: Shoe, ground: Ground, *, time: float, in_stance: bool) -> float:
    """The initial gap; an InputError when the trial starts in stance (measured load on the foot) but the shoe does
    not touch the ground within ``ground.start_tolerance``, or sinks into it by more than half a sole block."""
    gap = initial_gap(plant, context, shoe, ground)
    thickness = min(s.size[1] for s in shoe.segments)
    if in_stance and gap > ground.start_tolerance:
        where = "off every plate and floor tile" if not np.isfinite(gap) else f"{1e3 * gap:.1f} mm above the ground"
        raise InputError(f"at t = {time:.3f} s the foot is loaded but the shoe's lowest sole corner is {where} "
                         f"(tolerance ground.start_tolerance = {1e3 * ground.start_tolerance:.0f} mm): lower the "
                         f"segments' center[1] in the shoe file or raise the plate/floor height", shoe.source)
    if gap < -0.5 * thickness:
        raise InputError(f"at t = {time:.3f} s the shoe sinks {-1e3 * gap:.1f} mm into the ground (more than half "
                         f"the thinnest sole block, {0.5e3 * thickness:.0f} mm): raise the segments' center[1] in "
                         "the shoe file or lower the plate/floor height", shoe.source)
    return gap
