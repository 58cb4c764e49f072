"""Prepare the Grand Challenge DM total-knee implant contact geometry for Drake hydroelastic contact.

From the three open articulating surfaces (``Femoral Component contact.stl``, ``Tibial Insert contact.stl``,
``Patellar Button contact.stl``, metres, implant frames: +x posterior, +y superior, +z medial) it writes into
``models/knee_dm_implant/``:

- ``femoral_condyle_medial.obj``, ``femoral_condyle_lateral.obj``: rigid, closed triangle surfaces;
- ``tibial_insert_medial.vtk``, ``tibial_insert_lateral.vtk``: compliant, tetrahedral;
- ``patellar_button.vtk``: compliant, tetrahedral;
- ``PROVENANCE.md``: sources, licence, the exact processing and the resulting sizes.

Usage: ``python tools/prepare_dm_implant.py [--edge-length 0.002] [--rigid-edge-length L] [--compliant-edge-length L]
[--out models/knee_dm_implant]`` (the two optional lengths re-mesh one side only: the rigid femoral condyles, or the
compliant insert halves and button; default both at ``--edge-length``).
"""

from __future__ import annotations

import argparse
import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_limb.contact import meshes as M
from drake_limb.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SOURCE = ROOT.parent / "shared/data/grand_challenge_DM_sixth_jam/Geometry"
DEFAULT_OUT = ROOT / "models/knee_dm_implant"

FEMUR_STL = "Femoral Component contact.stl"
TIBIA_STL = "Tibial Insert contact.stl"
PATELLA_STL = "Patellar Button contact.stl"


@dataclass(frozen=True)
class PreparedPart:
    file: str
    kind: str          # "rigid closed surface (.obj)" or "compliant tetrahedral mesh (.vtk)"
    faces: int         # articulating-surface triangles
    elements: int      # closed-surface triangles (.obj) or tetrahedra (.vtk)
    vertices: int
    volume_m3: float
    bytes: int


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def prepare_dm_implant(*, source_dir: Path = DEFAULT_SOURCE, out_dir: Path = DEFAULT_OUT,
                       edge_length: float = 0.002, insert_thickness: float = 0.005,
                       button_thickness: float = 0.005, femoral_thickness: float = 0.002, layers: int = 2,
                       write_provenance: bool = True, rigid_edge_length: float | None = None,
                       compliant_edge_length: float | None = None) -> dict[str, PreparedPart]:
    """Build the five contact-geometry files (see the module docstring) at resolution ``edge_length`` [m].

    Args:
        source_dir: folder holding the three ``*contact.stl`` files.
        out_dir: output folder (created).
        edge_length: target mean edge length [m] of the articulating surfaces (the resolution); default 2 mm.
        insert_thickness, button_thickness: depth [m] of the compliant layers (default 5 mm, the elastic-foundation
            layer thickness of DM.osim's Smith2018ContactMesh); the pressure field rises from 0 on the surface to
            E at mid-depth.
        femoral_thickness: thickness [m] of the rigid femoral shells (only closes the surface; default 2 mm).
        layers: tetrahedral layers through each compliant thickness (≥ 2 gives interior vertices).
        rigid_edge_length, compliant_edge_length: [m] override ``edge_length`` for the rigid femoral condyles /
            for the compliant tibial insert halves and patellar button (None: ``edge_length``; issue #3's
            one-side re-meshing study, ``benchmarks/bench_knee_speed.py --mixed``).

    Returns: the prepared parts by file name.
    """
    source_dir, out_dir = Path(source_dir), Path(out_dir)
    rigid_edge = edge_length if rigid_edge_length is None else rigid_edge_length
    compliant_edge = edge_length if compliant_edge_length is None else compliant_edge_length
    for name, value in (("edge_length", edge_length), ("rigid_edge_length", rigid_edge),
                        ("compliant_edge_length", compliant_edge)):
        if not (np.isfinite(value) and value > 0):
            raise InputError(f"prepare_dm_implant: {name} must be a positive length in metres, got {value!r}")
    out_dir.mkdir(parents=True, exist_ok=True)
    parts: dict[str, PreparedPart] = {}

    femur_path = source_dir / FEMUR_STL
    femur = M.read_stl(femur_path)
    femur_dec = M.decimate(femur, edge_length=rigid_edge, source=femur_path)
    f_med, f_lat, split_z = M.split_medial_lateral(femur_dec)
    for name, part in (("femoral_condyle_medial.obj", f_med), ("femoral_condyle_lateral.obj", f_lat)):
        solid = M.close_by_offset(part, femoral_thickness, source=femur_path)
        path = out_dir / name
        M.write_obj(path, solid, comment=f"DM femoral component, {name.split('_')[-1][:-4]} half, closed by a "
                                         f"{femoral_thickness * 1e3:g} mm inward offset; implant frame "
                                         "(+x posterior, +y superior, +z medial), metres")
        parts[name] = PreparedPart(name, "rigid closed surface (.obj)", part.num_faces, solid.num_faces,
                                   len(solid.vertices), solid.volume, path.stat().st_size)

    tibia_path = source_dir / TIBIA_STL
    tibia = M.read_stl(tibia_path)
    tibia_re = M.remesh_height_field(tibia, [0, 1, 0], compliant_edge, source=tibia_path)
    t_med, t_lat, _ = M.split_medial_lateral(tibia_re, centre=split_z)
    for name, part in (("tibial_insert_medial.vtk", t_med), ("tibial_insert_lateral.vtk", t_lat)):
        v, tets = M.tetrahedralize_offset(part, insert_thickness, layers=layers, direction=[0, 1, 0],
                                          source=tibia_path)
        path = out_dir / name
        M.write_vtk(path, v, tets, title=f"DM tibial insert {name.split('_')[-1][:-4]} half, compliant")
        parts[name] = PreparedPart(name, "compliant tetrahedral mesh (.vtk)", part.num_faces, len(tets), len(v),
                                   float(M.tet_volumes(v, tets).sum()), path.stat().st_size)

    patella_path = source_dir / PATELLA_STL
    patella = M.read_stl(patella_path)
    dome = M.trim_by_normal(patella, [1, 0, 0], 0.5)
    dome_re = M.remesh_height_field(dome, [1, 0, 0], compliant_edge, source=patella_path)
    v, tets = M.tetrahedralize_offset(dome_re, button_thickness, layers=layers, direction=[1, 0, 0],
                                      source=patella_path)
    name = "patellar_button.vtk"
    M.write_vtk(out_dir / name, v, tets, title="DM patellar button dome, compliant")
    parts[name] = PreparedPart(name, "compliant tetrahedral mesh (.vtk)", dome_re.num_faces, len(tets), len(v),
                               float(M.tet_volumes(v, tets).sum()), (out_dir / name).stat().st_size)

    if write_provenance:
        _write_provenance(out_dir, source_dir, parts, edge_length=edge_length, rigid_edge_length=rigid_edge,
                          compliant_edge_length=compliant_edge, insert_thickness=insert_thickness,
                          button_thickness=button_thickness, femoral_thickness=femoral_thickness, layers=layers,
                          split_z=split_z, n_in={FEMUR_STL: femur.num_faces, TIBIA_STL: tibia.num_faces,
                                                 PATELLA_STL: patella.num_faces})
    return parts


def _write_provenance(out_dir: Path, source_dir: Path, parts: dict[str, PreparedPart], *, edge_length: float,
                      rigid_edge_length: float, compliant_edge_length: float, insert_thickness: float,
                      button_thickness: float, femoral_thickness: float, layers: int,
                      split_z: float, n_in: dict[str, int]) -> None:
    rows = "\n".join(f"| `{p.file}` | {p.kind} | {p.faces} | {p.elements} | {p.vertices} | "
                     f"{p.volume_m3 * 1e6:.3f} | {p.bytes} | `{_sha256(out_dir / p.file)[:16]}…` |"
                     for p in parts.values())
    src_rows = "\n".join(f"| `Geometry/{n}` | {n_in[n]} | `{_sha256(source_dir / n)}` |" for n in n_in)
    total = sum(p.bytes for p in parts.values())
    call = f"edge_length={edge_length:g}" + ("" if rigid_edge_length == edge_length else
                                             f", rigid_edge_length={rigid_edge_length:g}") + (
        "" if compliant_edge_length == edge_length else f", compliant_edge_length={compliant_edge_length:g}")
    text = f"""# knee_dm_implant — Drake hydroelastic contact geometry of the Grand Challenge DM total-knee implant

Generated by `tools/prepare_dm_implant.py` (`prepare_dm_implant({call})`); do not edit by hand,
re-run the tool. Frames: the implant frames of `DM.osim` (`femur_implant`, `tibia_implant`, `patella_implant`),
**+x posterior, +y superior, +z medial** (right knee), metres.

## Source
- `shared/data/grand_challenge_DM_sixth_jam/` = github.com/opensim-jam-org/jam-resources, commit
  `73306a0f8dce2e31fea2095a27dd449bcd14d9b7`, `models/knee_tka/grand_challenge/DM/Geometry/` (see its PROVENANCE.md).
- Licence: **Apache-2.0** (jam-resources `LICENSE`). The underlying data are from the *Grand Challenge Competition to
  Predict In Vivo Knee Loads* (SimTK, simtk.org/projects/kneeloads), distributed with the notice
  "Copyright (c) 2012, Stanford University. Permission is hereby granted, free of charge, … The above copyright
  notice and this permission notice shall be included in all copies…" (full text:
  `shared/data/GrandChallenge_Copyright_Stanford_University.pdf`). These derived files carry the same notice.
- Fregly BJ et al., J Orthop Res 30(4):503–513, 2012, doi:10.1002/jor.22023.

| source file | triangles | sha256 |
|---|---:|---|
{src_rows}

## Processing (drake_limb.contact.meshes)
1. `read_stl`; corners welded by exact coordinates. All three are open, manifold, consistently oriented sheets
   with one boundary loop each; normals point out of the implant material.
2. **Femoral component** (rigid): quadric edge-collapse decimation (`decimate(edge_length={rigid_edge_length:g})`, the
   `fast-simplification` package); split exactly by the sagittal plane z = {split_z * 1e3:.3f} mm (the bounding-box
   centre; +z = medial); each half closed by a {femoral_thickness * 1e3:g} mm inward offset along smoothed vertex
   normals, stitched along its boundary (`close_by_offset`); checked closed, manifold, outward-oriented. The
   trochlear flange is split with the condyles, so patellofemoral contact is the sum of the button's pairs with both
   halves.
3. **Tibial insert** (compliant): uniform height-field remesh along +y at {compliant_edge_length * 1e3:g} mm
   (`remesh_height_field`: outline kept, hexagonal interior lattice, 2-D Delaunay, heights interpolated from the
   original surface; triangles along the outline that would cross it are dropped: 2–4 % of the area at 2 mm); split by the same plane
   z = {split_z * 1e3:.3f} mm; each half extruded {insert_thickness * 1e3:g} mm along −y and tetrahedralized
   conformingly in {layers} prism layers (3 tets per prism; `tetrahedralize_offset`), so its interior vertices sit at
   mid-depth where Drake's pressure field reaches E.
4. **Patellar button** (compliant): the cylindrical side wall (faces with n·x < 0.5) removed, keeping the
   articulating dome (`trim_by_normal`); height-field remesh along +x at {compliant_edge_length * 1e3:g} mm; extruded
   {button_thickness * 1e3:g} mm along −x; {layers} prism layers of tetrahedra.
5. Written as Wavefront .obj (rigid) and legacy ASCII VTK UNSTRUCTURED_GRID tetrahedra (compliant), 9 significant
   digits.

## Files (total {total / 1e6:.2f} MB)
| file | kind | surface triangles | elements | vertices | volume [cm³] | bytes | sha256 |
|---|---|---:|---:|---:|---:|---:|---|
{rows}

## Use in Drake
Compliant: `AddCompliantHydroelasticProperties(resolution_hint (ignored for .vtk), hydroelastic_modulus, props)` on
`Mesh("tibial_insert_medial.vtk")` etc.; rigid: `AddRigidHydroelasticProperties(props)` on the .obj halves. The
effective modulus is a model parameter, not the polyethylene's: with a {insert_thickness * 1e3:g} mm layer the
pressure rises by E over {insert_thickness * 1e3 / 2:g} mm of penetration.
"""
    (out_dir / "PROVENANCE.md").write_text(text)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--source", type=Path, default=DEFAULT_SOURCE)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--edge-length", type=float, default=0.002, help="resolution [m] (default 0.002)")
    parser.add_argument("--rigid-edge-length", type=float, default=None,
                        help="resolution [m] of the rigid femoral condyles only (default: --edge-length)")
    parser.add_argument("--compliant-edge-length", type=float, default=None,
                        help="resolution [m] of the compliant insert halves and button only (default: --edge-length)")
    args = parser.parse_args(argv)
    parts = prepare_dm_implant(source_dir=args.source, out_dir=args.out, edge_length=args.edge_length,
                               rigid_edge_length=args.rigid_edge_length,
                               compliant_edge_length=args.compliant_edge_length)
    for p in parts.values():
        print(f"{p.file}: {p.faces} surface faces, {p.elements} elements, {p.bytes / 1e3:.0f} kB")


if __name__ == "__main__":
    main()
