"""``AddKneePlant``: the discrete 12-DOF knee plant of a ``KneeModel`` with its hydroelastic contact geometry.

Bodies and joints come from ``drake_limb.plant.AddLimbPlant`` (one Drake single-axis joint per DM.osim coordinate:
translations along the femur_r offset-frame axes, then the flexion, adduction and rotation axes; CustomJoint
semantics); the geometry is registered in its ``before_finalize`` hook, which also switches Drake's adjacent-body
collision filter off (DESIGN.md: femur/tibia/patella contact is otherwise filtered; here the six-axis chains put
massless links between them, but the switch keeps it explicit).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from pydrake.geometry import (AddCompliantHydroelasticProperties, AddContactMaterial,
                              AddRigidHydroelasticProperties, CollisionFilterDeclaration, GeometrySet, Mesh,
                              ProximityProperties)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import CoulombFriction

from drake_limb.errors import InputError
from drake_limb.knee.model import KneeModel
from drake_limb.plant.limb_plant import AddLimbPlant, LimbPlant


def implant_pose(translation, orientation) -> RigidTransform:
    """X_BG of an OpenSim PhysicalOffsetFrame: translation, body-fixed x-y-z angles (R = Rx Ry Rz)."""
    a, b, c = orientation
    R = (RotationMatrix.MakeXRotation(a).multiply(RotationMatrix.MakeYRotation(b))
         .multiply(RotationMatrix.MakeZRotation(c)))
    return RigidTransform(R, np.asarray(translation, dtype=float))


@dataclass
class KneePlant:
    limb: LimbPlant
    geometry_ids: dict  # geometry name -> GeometryId

    @property
    def plant(self):
        return self.limb.plant

    @property
    def scene_graph(self):
        return self.limb.scene_graph


def register_contact(plant, scene_graph, geometries, excluded_pairs, joint_damping: dict, ids: dict) -> None:
    """Register hydroelastic ``geometries`` (``ContactGeometry``: body, mesh, X_BG, material) on ``plant`` before
    ``Finalize``, apply ``joint_damping`` (Drake joint name → viscous damping), filter ``excluded_pairs`` (names) and
    switch off the adjacent-body collision filter. Fills ``ids`` (geometry name → GeometryId)."""
    plant.set_adjacent_bodies_collision_filters(False)
    for coord, d in joint_damping.items():
        if d > 0:
            plant.GetJointByName(coord).set_default_damping(d)
    for g in geometries:
        props = ProximityProperties()
        if g.compliant:
            AddCompliantHydroelasticProperties(0.002, g.hydroelastic_modulus, props)
        else:
            AddRigidHydroelasticProperties(0.002, props)
        AddContactMaterial(g.dissipation, None, CoulombFriction(g.friction, g.friction), props)
        props.AddProperty("material", "relaxation_time", g.relaxation_time)
        ids[g.name] = plant.RegisterCollisionGeometry(
            plant.GetBodyByName(g.body), implant_pose(g.translation, g.orientation), Mesh(str(g.mesh)),
            g.name, props)
    if scene_graph is not None:
        for a, b in excluded_pairs:
            scene_graph.collision_filter_manager().Apply(
                CollisionFilterDeclaration().ExcludeBetween(GeometrySet(ids[a]), GeometrySet(ids[b])))


def with_contact_meshes(knee, mesh_dir):
    """Copy of ``knee`` (a ``KneeModel`` or a limb's ``ContactKnee``) whose contact geometries use the mesh files of
    the same names in ``mesh_dir`` (scenario field ``knee.contact_mesh_dir``: e.g. the implant re-meshed at another
    resolution by ``tools/prepare_dm_implant.py --edge-length``; poses, materials and compartments unchanged).

    A left limb's ``ContactKnee`` holds mirrored meshes (``limb_knee.write_mirrored_meshes``, ``<stem>_left``): the
    files of ``mesh_dir`` are the unmirrored sources, mirrored here into ``mesh_dir/left`` (never into the shipped
    ``models/.../meshes``). Changing the mesh changes the contact physics: ``benchmarks/bench_knee_speed.py``
    measures the force differences and the speed per resolution."""
    from drake_limb.knee.limb_knee import write_mirrored_meshes  # (limb_knee imports this module)

    mesh_dir = Path(mesh_dir)
    if not mesh_dir.is_dir():
        raise InputError(f"knee.contact_mesh_dir: {mesh_dir} is not a directory of contact meshes")
    mirrored = (getattr(knee, "extra", None) or {}).get("side") == "left"
    geometries = []
    for g in knee.geometries:
        mesh = Path(g.mesh)
        name = mesh.name
        if mirrored:
            if not mesh.stem.endswith("_left"):
                raise InputError(f"contact geometry {g.name!r}: mirrored mesh {name} does not end in _left")
            name = mesh.stem[: -len("_left")] + mesh.suffix
        source = mesh_dir / name
        if not source.is_file():
            raise InputError(f"knee.contact_mesh_dir: {mesh_dir} has no {name} (contact geometry {g.name!r}); it "
                             "must hold the knee's five mesh files under the knee.yaml names")
        if mirrored:
            source = write_mirrored_meshes([SimpleNamespace(mesh=source)], mesh_dir / "left")[str(source)]
        geometries.append(dataclasses.replace(g, mesh=source))
    return dataclasses.replace(knee, geometries=tuple(geometries))


def _register(model: KneeModel, ids: dict):
    def before_finalize(plant, scene_graph):
        register_contact(plant, scene_graph, model.geometries, model.excluded_pairs, model.joint_damping, ids)
    return before_finalize


def AddKneePlant(builder, model: KneeModel, *, time_step: float = 1e-3,
                 prescribed: dict[str, tuple[float, float]] | None = None) -> KneePlant:
    """Add the knee plant (discrete, SAP "lagged", hydroelastic_with_fallback) to ``builder``.

    ``prescribed``: coordinate → (kp, kd) implicit PD actuators (e.g. the flexion); other coordinates are free.
    Joint position limits are DM.osim's coordinate ranges (wide, never reached in these tests)."""
    description = model.description
    import dataclasses
    description = dataclasses.replace(description, extra={**description.extra, "gravity": model.gravity})
    ids: dict = {}
    limb = AddLimbPlant(builder, description, time_step=time_step, prescribed=prescribed,
                        before_finalize=_register(model, ids))
    return KneePlant(limb=limb, geometry_ids=ids)
