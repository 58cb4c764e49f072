"""The preparation tool writes all five files, closed and small, with provenance."""

import sys
from pathlib import Path

import numpy as np
import pytest

from drake_limb.contact import meshes as M

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
from prepare_dm_implant import DEFAULT_SOURCE, prepare_dm_implant  # noqa: E402


@pytest.mark.skipif(not DEFAULT_SOURCE.exists(), reason="shared DM implant geometry not present")
def test_prepare_writes_closed_small_files(tmp_path):
    parts = prepare_dm_implant(out_dir=tmp_path, edge_length=0.003)
    assert set(parts) == {"femoral_condyle_medial.obj", "femoral_condyle_lateral.obj", "tibial_insert_medial.vtk",
                          "tibial_insert_lateral.vtk", "patellar_button.vtk"}
    assert (tmp_path / "PROVENANCE.md").read_text().count("Apache-2.0") >= 1
    assert sum(p.bytes for p in parts.values()) < 2e6
    for name, p in parts.items():
        if name.endswith(".obj"):
            M.require_closed(M.read_obj(tmp_path / name), source=name)
        else:
            v, t = M.read_vtk_tets(tmp_path / name)
            assert np.all(M.tet_volumes(v, t) > 0) and p.volume_m3 > 0


@pytest.mark.skipif(not DEFAULT_SOURCE.exists(), reason="shared DM implant geometry not present")
def test_one_side_remeshing(tmp_path):
    """rigid_edge_length / compliant_edge_length re-mesh one side only: the femoral halves are those of a uniform
    run at the rigid length, byte for byte; the compliant parts have the compliant run's sizes (the inserts are
    split by the femur's sagittal plane, which moves by µm with the femoral resolution); bad lengths are refused."""
    from drake_limb.errors import InputError

    mixed = prepare_dm_implant(out_dir=tmp_path / "mixed", edge_length=0.004, rigid_edge_length=0.006)
    rigid = prepare_dm_implant(out_dir=tmp_path / "rigid", edge_length=0.006, write_provenance=False)
    compliant = prepare_dm_implant(out_dir=tmp_path / "compliant", edge_length=0.004, write_provenance=False)
    for name in ("femoral_condyle_medial.obj", "femoral_condyle_lateral.obj"):
        assert (tmp_path / "mixed" / name).read_bytes() == (tmp_path / "rigid" / name).read_bytes()
    assert (tmp_path / "mixed" / "patellar_button.vtk").read_bytes() == \
        (tmp_path / "compliant" / "patellar_button.vtk").read_bytes()
    for name in ("tibial_insert_medial.vtk", "tibial_insert_lateral.vtk"):
        assert mixed[name].faces == pytest.approx(compliant[name].faces, rel=0.02)
        assert mixed[name].faces > 1.5 * rigid[name].faces   # finer than the 6 mm insert
    text = (tmp_path / "mixed" / "PROVENANCE.md").read_text()
    assert "prepare_dm_implant(edge_length=0.004, rigid_edge_length=0.006)" in text
    assert "decimate(edge_length=0.006)" in text and "remesh along +y at 4 mm" in text
    with pytest.raises(InputError, match="compliant_edge_length"):
        prepare_dm_implant(out_dir=tmp_path / "bad", compliant_edge_length=-0.002)


@pytest.mark.skipif(not DEFAULT_SOURCE.exists(), reason="shared DM implant geometry not present")
def test_shipped_6mm_set_is_what_the_tool_writes(tmp_path):
    """models/knee_dm_implant/meshes_6mm (diagrams/gait_ps_ss1_contact_so_residual_6mm.yaml) is reproducible:
    ``prepare_dm_implant(edge_length=0.006)`` writes the same five files byte for byte."""
    shipped = ROOT / "models/knee_dm_implant/meshes_6mm"
    parts = prepare_dm_implant(out_dir=tmp_path, edge_length=0.006)
    for name in parts:
        assert (tmp_path / name).read_bytes() == (shipped / name).read_bytes(), name
