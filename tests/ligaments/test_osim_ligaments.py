"""read_ligaments on the two OpenSim-JAM models, and its errors on small hand-written files."""

import re
from pathlib import Path

import pytest

from drake_limb.errors import InputError
from drake_limb.io.osim_ligaments import ligament_groups, read_ligaments
from tests.paths import SHARED_DATA

DATA = SHARED_DATA
LENHART = DATA / "opensim_jam_lenhart2015_knee" / "lenhart2015.osim"
DM = DATA / "grand_challenge_DM_sixth_jam" / "DM.osim"
needs_data = pytest.mark.skipif(not (LENHART.is_file() and DM.is_file()), reason="OpenSim-JAM models not present")


def _xml_values(path: Path, name: str) -> tuple[float, float]:
    text = path.read_text()
    m = re.search(rf'<Blankevoort1991Ligament name="{name}">.*?<linear_stiffness>\s*([^<]+?)\s*</linear_stiffness>'
                  rf'.*?<slack_length>\s*([^<]+?)\s*</slack_length>.*?</Blankevoort1991Ligament>', text, re.S)
    assert m, name
    return float(m.group(1)), float(m.group(2))


@needs_data
def test_lenhart2015():
    ligs = read_ligaments(LENHART)
    assert len(ligs) == 76
    by_name = {l.name: l for l in ligs}
    for name in ("MCLd1", "PCLpm3", "ITB1"):
        k, l0 = _xml_values(LENHART, name)
        assert by_name[name].linear_stiffness == k and by_name[name].slack_length == l0
    assert by_name["MCLd1"].linear_stiffness == 500.0 and by_name["MCLd1"].slack_length == 0.03075
    mcl = by_name["MCLd1"]
    assert [p.body for p in mcl.path] == ["femur_distal_r", "tibia_proximal_r"]
    assert mcl.path[0].location == pytest.approx((-0.0017455, -0.00045737, -0.037269))
    assert mcl.wrap_objects == ("Med_Lig_r",)
    # neither transition_strain nor damping_coefficient is in the file: OpenSim defaults (ε_t = 0.06 → ε1 = 0.03)
    assert all(l.transition_strain == 0.03 and l.damping_coefficient == 0.003 for l in ligs)
    assert [p.body for p in by_name["ITB1"].path] == ["pelvis", "femur_r", "tibia_r"]
    assert {b for l in ligs for b in l.bodies} == {"femur_distal_r", "tibia_proximal_r", "patella_r", "pelvis",
                                                 "femur_r", "tibia_r"}
    groups = ligament_groups(ligs)
    assert {k: len(v) for k, v in groups.items()} == {"MCL": 16, "ACL": 12, "PCL": 10, "LCL": 4, "PT": 6,
                                                      "lPFL": 8, "mPFL": 6, "PFL": 5, "pCAP": 8, "ITB": 1}


@needs_data
def test_dm():
    ligs = read_ligaments(DM)
    assert len(ligs) == 149
    by_name = {l.name: l for l in ligs}
    for name in ("PT17", "MCLs1", "ITB_r"):
        k, l0 = _xml_values(DM, name)
        assert by_name[name].linear_stiffness == k and by_name[name].slack_length == l0
    assert {b for l in ligs for b in l.bodies} == {"femur_r", "tibia_r", "patella_r", "pelvis"}
    assert len(by_name["ITB_r"].path) == 4
    assert len(ligament_groups(ligs)["PT"]) == 30


@needs_data
def test_names_body_map_and_skip():
    knee = {"femur_distal_r": "femur", "tibia_proximal_r": "tibia", "patella_r": "patella"}
    two = read_ligaments(LENHART, body_map=knee, names=["PT2", "ACLam1"])
    assert [l.name for l in two] == ["PT2", "ACLam1"]
    assert [p.body for p in two[0].path] == ["patella", "tibia"]
    with pytest.raises(InputError, match=r"lenhart2015.osim: ligament 'ITB1' path point .*body 'pelvis' is not in "
                                         r"body_map"):
        read_ligaments(LENHART, body_map=knee)
    assert len(read_ligaments(LENHART, body_map=knee, skip_unmapped=True)) == 75
    with pytest.raises(InputError, match=r"no Blankevoort1991Ligament named 'ACLam9'.*close matches"):
        read_ligaments(LENHART, names=["ACLam9"])
    with pytest.raises(InputError, match="body_map names bodies"):
        read_ligaments(LENHART, body_map={"femoor": "femur"})


def _lig(name="LIG1", body1="femur", body2="tibia", params="<linear_stiffness>800</linear_stiffness>"
         "<slack_length>0.035</slack_length>", extra=""):
    return f"""
    <Blankevoort1991Ligament name="{name}">
      {extra}
      <GeometryPath name="geometrypath"><PathPointSet><objects>
        <PathPoint name="{name}-P1"><socket_parent_frame>/bodyset/{body1}</socket_parent_frame>
          <location>0 0.01 0</location></PathPoint>
        <PathPoint name="{name}-P2"><socket_parent_frame>/bodyset/{body2}</socket_parent_frame>
          <location>0 -0.02 0.001</location></PathPoint>
      </objects></PathPointSet></GeometryPath>
      {params}
    </Blankevoort1991Ligament>"""


def _write(tmp_path, ligaments, name="tiny.osim"):
    bodies = "".join(f'<Body name="{b}"><mass>1</mass><mass_center>0 0 0</mass_center>'
                     f'<inertia>1 1 1 0 0 0</inertia></Body>' for b in ("femur", "tibia"))
    text = (f'<?xml version="1.0"?><OpenSimDocument Version="40000"><Model name="tiny">'
            f'<BodySet><objects>{bodies}</objects></BodySet>'
            f'<ForceSet><objects>{"".join(ligaments)}</objects></ForceSet></Model></OpenSimDocument>')
    path = tmp_path / name
    path.write_text(text)
    return path


def test_tiny_file(tmp_path):
    path = _write(tmp_path, [_lig(), _lig("LIG2", params="<linear_stiffness>50</linear_stiffness>"
                                         "<transition_strain>0.08</transition_strain>"
                                         "<damping_coefficient>1.5</damping_coefficient>"
                                         "<slack_length>0.02</slack_length>"),
                             _lig("OFF", extra="<appliesForce>false</appliesForce>"),
                             _lig("GND", body1="ground")])
    ligs = read_ligaments(path)
    assert [l.name for l in ligs] == ["LIG1", "LIG2", "GND"]  # disabled one left out
    assert ligs[0].linear_stiffness == 800 and ligs[0].slack_length == 0.035
    assert ligs[1].transition_strain == pytest.approx(0.04)  # OpenSim ε_t = 0.08 is 2 ε1
    assert ligs[1].damping_coefficient == 1.5
    assert ligs[2].path[0].body == "world"
    assert [l.name for l in read_ligaments(path, names=["OFF"])] == ["OFF"]  # named: kept


@pytest.mark.parametrize("ligament, message", [
    (_lig(body2="fibula"), r"tiny.osim: ligament 'LIG1' path point 'LIG1-P2': body 'fibula' is not in the model"),
    (_lig(params="<linear_stiffness>-800</linear_stiffness><slack_length>0.035</slack_length>"),
     r"tiny.osim: ligament 'LIG1': linear_stiffness must be positive"),
    (_lig(params="<linear_stiffness>800</linear_stiffness><slack_length>0</slack_length>"),
     r"ligament 'LIG1': slack_length must be positive"),
    (_lig(params="<linear_stiffness>800</linear_stiffness>"), r"ligament 'LIG1': missing <slack_length>"),
    (_lig(params="<linear_stiffness>abc</linear_stiffness><slack_length>0.03</slack_length>"),
     r"<linear_stiffness> is not numeric"),
    (_lig(extra="<normalized_damping_coefficient>0.003</normalized_damping_coefficient>"),
     r"older OpenSim-JAM layout"),
])
def test_errors(tmp_path, ligament, message):
    with pytest.raises(InputError, match=message):
        read_ligaments(_write(tmp_path, [ligament]))


def test_unknown_body_with_skip_unmapped_still_errors(tmp_path):
    with pytest.raises(InputError, match=r"ligament 'LIG1' path point 'LIG1-P2': body 'fibula' is not in the model"):
        read_ligaments(_write(tmp_path, [_lig(body2="fibula")]), body_map={"femur": "femur"}, skip_unmapped=True)


def test_malformed_and_missing_files(tmp_path):
    bad = tmp_path / "broken.osim"
    bad.write_text("<OpenSimDocument><Model><ForceSet>")
    with pytest.raises(InputError, match=r"broken.osim: malformed XML at line 1"):
        read_ligaments(bad)
    with pytest.raises(InputError, match="not found"):
        read_ligaments(tmp_path / "nowhere.osim")
    other = tmp_path / "other.xml"
    other.write_text("<Model/>")
    with pytest.raises(InputError, match="not an OpenSim model"):
        read_ligaments(other)
    assert read_ligaments(_write(tmp_path, [])) == ()
