"""The contact-mesh option of issue #3 (``knee.contact_mesh_dir``, ``drake_limb.knee.plant.with_contact_meshes``):
routing (same files → the same contact forces, left-limb meshes mirrored outside the shipped folder) and what a
coarser implant mesh does at a loaded pose (fewer contact polygons, tibiofemoral forces close)."""

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from drake_limb.contact.meshes import read_obj, read_vtk_tets
from drake_limb.errors import InputError
from drake_limb.knee.limb_knee import SEATED_POSE_DM
from drake_limb.knee.plant import AddKneePlant, with_contact_meshes
from drake_limb.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
IMPLANT = ROOT / "models" / "knee_dm_implant"
CONTACT_SCENARIO = ROOT / "diagrams" / "gait_ps_ss1_contact.yaml"
GC5 = ROOT.parent / "shared" / "data" / "grand_challenge_PS_fifth_modenese"
MESH_FILES = ("femoral_condyle_medial.obj", "femoral_condyle_lateral.obj", "tibial_insert_medial.vtk",
              "tibial_insert_lateral.vtk", "patellar_button.vtk")


def _copy_shipped(dst: Path) -> Path:
    dst.mkdir(parents=True, exist_ok=True)
    for name in MESH_FILES:
        shutil.copy2(IMPLANT / name, dst / name)
    return dst


def _contact(model, knee_ty_shift: float = 0.0) -> dict:
    """(geometry M, geometry N) → (|F| [N], polygons) of the knee-only plant at DM's seated pose, the tibia moved
    ``knee_ty_shift`` [m] along knee_ty_r (positive: deeper into the femoral component), at rest."""
    builder = DiagramBuilder()
    kp = AddKneePlant(builder, model)
    diagram = builder.Build()
    plant = kp.plant
    pc = plant.GetMyMutableContextFromRoot(diagram.CreateDefaultContext())
    pose = {**SEATED_POSE_DM, "knee_ty_r": SEATED_POSE_DM["knee_ty_r"] + knee_ty_shift}
    for name, value in pose.items():
        joint = plant.GetJointByName(name)
        joint.set_translation(pc, value) if name.split("_")[1] in ("tx", "ty", "tz") else joint.set_angle(pc, value)
    results = plant.get_contact_results_output_port().Eval(pc)
    names = {v: k for k, v in kp.geometry_ids.items()}
    out = {}
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        s = info.contact_surface()
        out[(names[s.id_M()], names[s.id_N()])] = (float(np.linalg.norm(info.F_Ac_W().translational())),
                                                   s.num_faces())
    return out


def test_same_files_elsewhere_give_the_same_contact(knee_model, tmp_path):
    moved = with_contact_meshes(knee_model, _copy_shipped(tmp_path / "set"))
    assert {Path(g.mesh).parent for g in moved.geometries} == {tmp_path / "set"}
    assert [(g.name, g.translation, g.orientation, g.compliant) for g in moved.geometries] == \
        [(g.name, g.translation, g.orientation, g.compliant) for g in knee_model.geometries]
    a, b = _contact(knee_model, 0.001), _contact(moved, 0.001)
    assert set(a) == set(b) and len(a) == 4
    for k in a:
        assert b[k] == a[k]


def test_missing_file_or_folder_is_an_input_error(knee_model, tmp_path):
    d = _copy_shipped(tmp_path / "set")
    (d / "patellar_button.vtk").unlink()
    with pytest.raises(InputError, match="patellar_button.vtk"):
        with_contact_meshes(knee_model, d)
    with pytest.raises(InputError, match="not a directory"):
        with_contact_meshes(knee_model, tmp_path / "nowhere")


def test_scenario_field(tmp_path):
    if not (GC5 / "GC5.osim").is_file():
        pytest.skip(f"GC5 data not found in {GC5}")
    s = load_scenario(CONTACT_SCENARIO, {"knee.contact_mesh_dir": str(_copy_shipped(tmp_path / "set"))})
    assert s.path("knee.contact_mesh_dir") == tmp_path / "set"
    assert load_scenario(CONTACT_SCENARIO).get("knee.contact_mesh_dir") is None  # default: the shipped meshes
    with pytest.raises(InputError, match="knee.contact_mesh_dir"):
        load_scenario(CONTACT_SCENARIO, {"knee.contact_mesh_dir": str(tmp_path / "nowhere")})


def test_left_limb_meshes_are_mirrored_into_the_set(knee_model, tmp_path):
    if not (GC5 / "GC5.osim").is_file():
        pytest.skip(f"GC5 data not found in {GC5}")
    from drake_limb.knee.limb_knee import load_contact_knee_limb

    _, ck = load_contact_knee_limb(knee_model=knee_model)
    shipped = {g.name: Path(g.mesh) for g in ck.geometries}
    stamps = {n: p.stat().st_mtime for n, p in shipped.items()}
    moved = with_contact_meshes(ck, _copy_shipped(tmp_path / "set"))
    for g in moved.geometries:
        new = Path(g.mesh)
        assert new.parent == tmp_path / "set" / "left" and new.name == shipped[g.name].name
        # mirrored exactly as the shipped left-knee file (same source, same mirror)
        read = read_obj if new.suffix == ".obj" else (lambda p: read_vtk_tets(p)[0])
        v_new, v_old = (read(new), read(shipped[g.name]))
        v_new, v_old = (getattr(v_new, "vertices", v_new), getattr(v_old, "vertices", v_old))
        np.testing.assert_allclose(v_new, v_old, atol=1e-9)
    assert {n: p.stat().st_mtime for n, p in shipped.items()} == stamps  # shipped files untouched


@pytest.mark.skipif(not (ROOT.parent / "shared/data/grand_challenge_DM_sixth_jam/Geometry").is_dir(),
                    reason="shared DM implant geometry not present")
def test_coarser_mesh_fewer_polygons_close_forces(knee_model, tmp_path):
    """4 mm vs the shipped 2 mm implant meshes, tibia 1 mm deeper than seated (≈ 750 N per compartment): ≥ 3×
    fewer contact polygons, each tibiofemoral compartment's force within 10 % (measured 2.4–4.9 %)."""
    sys.path.insert(0, str(ROOT / "tools"))
    from prepare_dm_implant import prepare_dm_implant

    prepare_dm_implant(out_dir=tmp_path / "edge_4mm", edge_length=0.004, write_provenance=False)
    fine, coarse = _contact(knee_model, 0.001), _contact(with_contact_meshes(knee_model, tmp_path / "edge_4mm"),
                                                          0.001)
    assert set(fine) == set(coarse)
    tf = [k for k in fine if k[1].startswith("tibial")]
    assert len(tf) == 2
    for k in tf:
        assert fine[k][0] > 500.0
        assert coarse[k][0] == pytest.approx(fine[k][0], rel=0.10)
        assert coarse[k][1] * 3 < fine[k][1]


def test_bench_per_polygon_fit_and_mixed_option():
    """benchmarks/bench_knee_speed.py: the per-polygon least-squares lines recover a known line (query 0.5 ms + 4 µs
    per polygon, contact results 1.0 ms + 12 µs: SAP 0.5 ms + 8 µs), and ``--mixed`` parses R:C or refuses."""
    import argparse

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_knee_speed import parse_mixed, per_polygon_cost

    n = np.array([600, 1800, 4100, 7100])
    samples = [[int(k), 0.5 + 4e-3 * k, 1.0 + 12e-3 * k] for k in n]
    fit = per_polygon_cost({"a": {"samples": samples[:2]}, "b": {"samples": samples[2:]}, "c": {"error": ["x"]}})
    assert fit["samples"] == 4 and (fit["polygons_min"], fit["polygons_max"]) == (600, 7100)
    for part, a, b in (("query", 0.5, 4.0), ("contact", 1.0, 12.0), ("sap", 0.5, 8.0)):
        assert fit[part]["intercept_ms"] == pytest.approx(a, abs=1e-9)
        assert fit[part]["us_per_polygon"] == pytest.approx(b, rel=1e-9)
    assert per_polygon_cost({"a": {"samples": samples[:2]}}) is None
    assert parse_mixed("6:1.5") == (6.0, 1.5)
    for bad in ("6", "6:x", "0:2"):
        with pytest.raises(argparse.ArgumentTypeError):
            parse_mixed(bad)


def test_shipped_6mm_left_set_is_the_mirror_of_its_sources(knee_model, tmp_path):
    """models/knee_dm_implant/meshes_6mm/left (used by diagrams/gait_ps_ss1_contact_so_residual_6mm.yaml) holds
    exactly the mirrors ``with_contact_meshes`` writes from the 6 mm sources."""
    if not (GC5 / "GC5.osim").is_file():
        pytest.skip(f"GC5 data not found in {GC5}")
    from drake_limb.knee.limb_knee import load_contact_knee_limb

    six = IMPLANT / "meshes_6mm"
    dst = tmp_path / "set"
    dst.mkdir()
    for name in MESH_FILES:
        shutil.copy2(six / name, dst / name)
    _, ck = load_contact_knee_limb(knee_model=knee_model)
    for g in with_contact_meshes(ck, dst).geometries:
        new = Path(g.mesh)
        assert (six / "left" / new.name).read_bytes() == new.read_bytes(), new.name


def test_step_benchmark_cases_parse():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import argparse

    from bench_knee_step import parse_case

    assert parse_case("6:5") == (6.0, 0.005, 0.005) and parse_case("10:5:10") == (10.0, 0.005, 0.01)
    for bad in ("6", "6:0", "a:5", "1:2:3:4"):
        with pytest.raises(argparse.ArgumentTypeError, match="EDGE_MM:STEP_MS"):
            parse_case(bad)
