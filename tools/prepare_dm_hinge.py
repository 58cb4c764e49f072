"""Derive a hinge-knee variant of the Grand Challenge DM model (OpenSim-JAM ``DM.osim``) for strategy A.

``DM.osim`` has a 6-DOF right tibiofemoral joint (``knee_r``) and a 6-DOF patellofemoral joint (``pf_r``) whose
secondary motion comes from contact and 149 ligament bundles. Strategy A tracks joint angles with a hinge knee, so
this writes ``models/dm_right_hinge/DM_right_hinge.osim`` with three stated departures:

1. ``knee_r``: the five secondary DOFs (``knee_add_r``, ``knee_rot_r``, ``knee_tx_r``, ``knee_ty_r``,
   ``knee_tz_r``) are fixed at their default values (the model's own standing pose) and their coordinates removed:
   a hinge about the femoral ``knee_flex_r`` axis. The fixed translation and rotations are moved into the joint's
   parent / child offset frames (their axes become zero constants), so the tibia is placed exactly as DM.osim's
   6-DOF knee with those values, at every flexion angle, and Drake models a plain revolute joint.
2. ``pf_r``: replaced by a ``WeldJoint`` tibia_r → patella_r holding the patella's pose relative to the tibia in
   the default pose (``knee_flex_r`` = default, pf_* = defaults): a rigid (inextensible) patellar tendon, so the
   quadriceps (inserting on the patella) act on the tibia; their paths still wrap over the femoral cylinders.
3. Ligaments (``Blankevoort1991Ligament``), articular contact (``Smith2018ArticularContactForce`` and
   ``Smith2018ContactMesh``) and the coordinate springs (``SpringGeneralizedForce``) are removed: strategy A has no
   knee contact or ligaments.

Everything else (bodies, other joints, the 44 muscles and their wrap objects, the marker set) is copied unchanged.
The patella pose is computed by OpenSim itself (``import opensim``) on the unmodified model.

Usage: ``python tools/prepare_dm_hinge.py [--source DM.osim] [--out models/dm_right_hinge/DM_right_hinge.osim]``
"""

from __future__ import annotations

import argparse
import hashlib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SOURCE = ROOT / "models/knee_dm_implant/DM.osim"
DEFAULT_OUT = ROOT / "models/dm_right_hinge/DM_right_hinge.osim"
SECONDARY = ("knee_add_r", "knee_rot_r", "knee_tx_r", "knee_ty_r", "knee_tz_r")
REMOVED_FORCES = ("Blankevoort1991Ligament", "Smith2018ArticularContactForce", "SpringGeneralizedForce")


def patella_in_tibia(pruned: Path) -> tuple[np.ndarray, np.ndarray]:
    """(translation [m], body-fixed x-y-z angles [rad]) of patella_r in tibia_r at the default pose of ``pruned``
    (DM.osim without the OpenSim-JAM plugin elements, which plain OpenSim cannot load)."""
    import opensim as osim

    model = osim.Model(str(pruned))
    state = model.initSystem()
    tibia, patella = model.getBodySet().get("tibia_r"), model.getBodySet().get("patella_r")
    X_GT, X_GP = tibia.getTransformInGround(state), patella.getTransformInGround(state)
    R_GT = np.array([[X_GT.R().get(i, j) for j in range(3)] for i in range(3)])
    R_GP = np.array([[X_GP.R().get(i, j) for j in range(3)] for i in range(3)])
    p_GT, p_GP = X_GT.p().to_numpy(), X_GP.p().to_numpy()
    R_TP = R_GT.T @ R_GP
    p_TP = R_GT.T @ (p_GP - p_GT)
    return p_TP, Rotation.from_matrix(R_TP).as_euler("XYZ")   # OpenSim orientation: body-fixed X-Y-Z


def _prune(model) -> None:
    """Remove the ligaments, articular contact and coordinate springs (departure 3 of the module docstring)."""
    forces = model.find("ForceSet/objects")
    for f in list(forces):
        if f.tag in REMOVED_FORCES:
            forces.remove(f)
    for parent in model.iter():
        for child in list(parent):
            if child.tag == "Smith2018ContactMesh":
                parent.remove(child)


def _fmt(v) -> str:
    return " ".join(repr(float(x)) for x in v)


def prepare_dm_hinge(source=DEFAULT_SOURCE, out=DEFAULT_OUT) -> Path:
    source, out = Path(source), Path(out)
    tree = ET.parse(source)
    model = tree.getroot().find("Model")
    _prune(model)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".pruned.osim")
    tree.write(tmp, encoding="UTF-8", xml_declaration=True)
    try:
        p_TP, e_TP = patella_in_tibia(tmp)
    finally:
        tmp.unlink()
        (out.parent / "opensim.log").unlink(missing_ok=True)   # OpenSim's log, written beside the model
    joints = model.find("JointSet/objects")
    knee = next(j for j in joints if j.get("name") == "knee_r")
    coords = knee.find("coordinates")
    defaults = {}
    for c in list(coords):
        if c.get("name") in SECONDARY:
            defaults[c.get("name")] = float(c.findtext("default_value"))
            coords.remove(c)
    # X_FM(θ) = T(t) Rz(θ) Rx(add) Ry(rot) (CustomJoint: translations in F, then the rotations in order). The
    # constants go into the joint frames, so Drake gets an exact revolute (no coupled-joint correction):
    # F' = F T(t) (parent offset moved by R_PF t), M' = M R_c^-1 (child offset rotated), X_F'M' = Rz(θ).
    R_c, t = np.eye(3), np.zeros(3)
    for ax in knee.iter("TransformAxis"):
        name = (ax.findtext("coordinates") or "").strip()
        if name not in SECONDARY:
            continue
        axis = np.array([float(v) for v in ax.findtext("axis").split()])
        if ax.get("name").startswith("rotation"):
            R_c = R_c @ Rotation.from_rotvec(axis / np.linalg.norm(axis) * defaults[name]).as_matrix()
        else:
            t = t + axis * defaults[name]
        ax.find("coordinates").text = ""
        fn = next(c for c in ax if c.get("name") == "function" or c.tag == "function")
        position = list(ax).index(fn)
        ax.remove(fn)
        const = ET.Element("Constant", name="function")
        ET.SubElement(const, "value").text = "0"
        ax.insert(position, const)
    frames = {f.get("name"): f for f in knee.find("frames")}
    parent = frames[knee.findtext("socket_parent_frame").strip()]
    child = frames[knee.findtext("socket_child_frame").strip()]
    R_PF = Rotation.from_euler("XYZ", [float(v) for v in parent.findtext("orientation").split()]).as_matrix()
    p_PF = np.array([float(v) for v in parent.findtext("translation").split()])
    parent.find("translation").text = _fmt(p_PF + R_PF @ t)
    R_CM = Rotation.from_euler("XYZ", [float(v) for v in child.findtext("orientation").split()]).as_matrix()
    child.find("orientation").text = _fmt(Rotation.from_matrix(R_CM @ R_c.T).as_euler("XYZ"))
    # pf_r -> WeldJoint tibia_r -> patella_r at the default relative pose.
    pf = next(j for j in joints if j.get("name") == "pf_r")
    index = list(joints).index(pf)
    joints.remove(pf)
    weld = ET.Element("WeldJoint", name="pf_r")
    ET.SubElement(weld, "socket_parent_frame").text = "tibia_r_offset"
    ET.SubElement(weld, "socket_child_frame").text = "patella_r_offset"
    frames = ET.SubElement(weld, "frames")
    for name, parent, t, o in (("tibia_r_offset", "/bodyset/tibia_r", p_TP, e_TP),
                               ("patella_r_offset", "/bodyset/patella_r", (0, 0, 0), (0, 0, 0))):
        f = ET.SubElement(frames, "PhysicalOffsetFrame", name=name)
        ET.SubElement(f, "socket_parent").text = parent
        ET.SubElement(f, "translation").text = _fmt(t)
        ET.SubElement(f, "orientation").text = _fmt(o)
    joints.insert(index, weld)
    model.set("name", "DM_right_hinge")
    ET.indent(tree, space="\t")
    tree.write(out, encoding="UTF-8", xml_declaration=True)
    print(f"wrote {out} ({out.stat().st_size} bytes, sha256 {hashlib.sha256(out.read_bytes()).hexdigest()})")
    print("knee_r secondary constants:", {k: round(v, 6) for k, v in defaults.items()})
    print("patella in tibia: translation", np.round(p_TP, 6), "orientation (body XYZ, rad)", np.round(e_TP, 6))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--source", default=str(DEFAULT_SOURCE))
    ap.add_argument("--out", default=str(DEFAULT_OUT))
    a = ap.parse_args(argv)
    prepare_dm_hinge(a.source, a.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
