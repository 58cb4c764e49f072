"""Marker sets: which model body each experimental marker is fixed to, where (body frame [m]) and its IK weight.

``read_osim_markers`` reads an OpenSim ``<MarkerSet>``; ``write_marker_set`` / ``load_marker_set`` store it as YAML
(``models/markers/*.yaml``)::

    source: <where the locations came from>
    markers:
      R.ASIS: {body: pelvis, location: [x, y, z], weight: 1.0}

``generate_subject01_marker_set`` writes ``models/markers/subject01_gait2392.yaml`` from the scaled subject01 model;
``generate_generic_marker_set`` maps the same markers into the generic gait2392 (for scaling, see
``drake_limb.kinematics.scaling``); ``generate_dm_marker_set`` / ``generate_ps_marker_set`` the Grand Challenge
patients DM (right limb) and PS (left limb).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from drake_limb.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
MARKER_DIR = ROOT / "models" / "markers"
RIGHT_LIMB = {"pelvis": "pelvis", "femur_r": "femur", "tibia_r": "tibia", "talus_r": "talus", "calcn_r": "calcn",
              "toes_r": "toes"}


@dataclass(frozen=True)
class Marker:
    name: str
    body: str
    location: tuple[float, float, float]
    weight: float = 1.0
    fixed: bool = False      # OpenSim's <fixed>: marker placement leaves it where it is

    def __post_init__(self):
        loc = tuple(float(x) for x in self.location)
        if len(loc) != 3 or not all(np.isfinite(loc)):
            raise InputError(f"marker {self.name!r}: location must be three finite numbers, got {self.location!r}")
        if not np.isfinite(self.weight) or self.weight < 0:
            raise InputError(f"marker {self.name!r}: weight must be >= 0, got {self.weight}")
        object.__setattr__(self, "location", loc)


@dataclass(frozen=True)
class MarkerSet:
    markers: tuple[Marker, ...]
    source: str = ""

    @property
    def names(self) -> list[str]:
        return [m.name for m in self.markers]

    def __getitem__(self, name: str) -> Marker:
        for m in self.markers:
            if m.name == name:
                return m
        raise InputError(f"no marker {name!r} in the marker set (markers: {self.names})", self.source)

    def on(self, bodies) -> MarkerSet:
        bodies = set(bodies)
        return MarkerSet(tuple(m for m in self.markers if m.body in bodies), self.source)


def _body_of(ref: str) -> str:
    parts = [p for p in (ref or "").strip().split("/") if p and p != ".."]
    if "bodyset" in parts:
        return parts[parts.index("bodyset") + 1]
    return parts[-1] if parts else ""


def read_osim_markers(path, body_map: dict[str, str] | None = None, *, weights: dict[str, float] | None = None,
                      include=None) -> MarkerSet:
    """Markers of the ``<MarkerSet>`` of an OpenSim model, or of a stand-alone marker-set file (4.x
    ``socket_parent_frame`` or 3.x ``body``).

    Args:
        body_map: OpenSim body -> our name; markers on other bodies are left out (None: all, own names).
        weights: marker -> weight (default 1).
        include: optional predicate on the marker name (e.g. right limb only).

    Raises InputError: missing file, malformed XML, no MarkerSet, a marker without body or location.
    """
    src = str(path)
    if not Path(src).is_file():
        raise InputError("OpenSim model file not found", src)
    try:
        root = ET.parse(src).getroot()
    except ET.ParseError as e:
        raise InputError(f"malformed XML: {e}", src) from None
    els = root.findall(".//MarkerSet/objects/Marker")
    if not els and root.tag == "MarkerSet":  # a stand-alone marker-set file (<MarkerSet> at the root)
        els = root.findall("./objects/Marker")
    if not els:
        raise InputError("the model has no <MarkerSet> with markers; use a model with a marker set.", src)
    out = []
    for el in els:
        name = el.get("name")
        ref = el.findtext("socket_parent_frame") or el.findtext("body")
        body = _body_of(ref)
        if not body:
            raise InputError(f"marker {name!r} names no body", src)
        if body_map is not None and body not in body_map:
            continue
        if include is not None and not include(name):
            continue
        try:
            loc = tuple(float(v) for v in (el.findtext("location") or "").split())
        except ValueError:
            raise InputError(f"marker {name!r}: <location> is not numeric", src) from None
        if len(loc) != 3:
            raise InputError(f"marker {name!r}: <location> needs three numbers", src)
        out.append(Marker(name, body if body_map is None else body_map[body], loc,
                          float((weights or {}).get(name, 1.0)),
                          (el.findtext("fixed") or "false").strip().lower() == "true"))
    return MarkerSet(tuple(out), src)


def write_marker_set(path, marker_set: MarkerSet, *, comment: str = "") -> None:
    """Write a marker set as YAML (locations to 1e-8 m)."""
    body = {"source": marker_set.source,
            "markers": {m.name: {"body": m.body, "location": [round(x, 8) for x in m.location], "weight": m.weight,
                                 **({"fixed": True} if m.fixed else {})}
                        for m in marker_set.markers}}
    text = yaml.safe_dump(body, sort_keys=False, default_flow_style=None, width=120)
    head = "".join(f"# {line}\n" for line in comment.splitlines())
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(head + text)


def load_marker_set(path) -> MarkerSet:
    """Read a marker-set YAML; InputError naming the file and the marker for anything malformed."""
    src = str(path)
    if not Path(src).is_file():
        raise InputError("marker-set file not found", src)
    try:
        spec = yaml.safe_load(Path(src).read_text())
    except yaml.YAMLError as e:
        raise InputError(f"not valid YAML: {e}", src) from None
    if not isinstance(spec, dict) or not isinstance(spec.get("markers"), dict) or not spec["markers"]:
        raise InputError("a marker-set file needs a non-empty 'markers' mapping", src)
    out = []
    for name, m in spec["markers"].items():
        if not isinstance(m, dict) or "body" not in m or "location" not in m:
            raise InputError(f"marker {name!r} needs 'body' and 'location'", src)
        try:
            out.append(Marker(str(name), str(m["body"]), m["location"], float(m.get("weight", 1.0)),
                              bool(m.get("fixed", False))))
        except (InputError, TypeError, ValueError) as e:
            raise InputError(str(e), src) from None
    return MarkerSet(tuple(out), src)


def _right_or_pelvis(name: str) -> bool:
    return name.startswith("R.") or name in ("L.ASIS", "V.Sacral")


def generate_subject01_marker_set(out=MARKER_DIR / "subject01_gait2392.yaml",
                                  osim=ROOT / "models/gait2392_subject01/subject01_simbody.osim") -> MarkerSet:
    """Write the right-limb + pelvis markers of OpenSim's scaled subject01 gait2392 model to ``out``."""
    ms = read_osim_markers(osim, RIGHT_LIMB, include=_right_or_pelvis)
    ms = MarkerSet(ms.markers, f"{Path(osim).name} <MarkerSet> (OpenSim Scale-tool marker placement)")
    write_marker_set(out, ms, comment="Generated by drake_limb.kinematics.markers.generate_subject01_marker_set"
                     "; do not edit by hand.\nRight-limb + pelvis markers of gait2392 scaled to subject01; "
                     "bodies are ours, locations in the body frame [m].")
    return ms


# Thigh-cluster markers carry the largest soft-tissue artefact of the lower limb (Leardini et al. 2005, Gait Posture
# 21:212-225; Peters et al. 2010, Gait Posture 31:1-8): weighted 0.1 in the both-legs IK set (see benchmarks/RESULTS.md).
THIGH_CLUSTER_WEIGHT = 0.1


def generate_subject01_both_legs_marker_set(out=MARKER_DIR / "subject01_gait2392_both_legs.yaml",
                                            osim=ROOT / "models/gait2392_subject01/subject01_simbody.osim"
                                            ) -> MarkerSet:
    """Write the pelvis + both-leg markers of OpenSim's scaled subject01 gait2392 model (right-leg bodies under our
    names, left-leg bodies under OpenSim's), thigh-cluster markers weighted ``THIGH_CLUSTER_WEIGHT``: the set for
    IK on the pelvis and both legs (``drake-limb ik --both-legs``)."""
    body_map = dict(RIGHT_LIMB, **{b: b for b in ("femur_l", "tibia_l", "talus_l", "calcn_l", "toes_l")})
    ms = read_osim_markers(osim, body_map, include=lambda n: n[:2] in ("R.", "L.") or n == "V.Sacral")
    ms = MarkerSet(tuple(Marker(m.name, m.body, m.location, THIGH_CLUSTER_WEIGHT if ".Thigh." in m.name else 1.0)
                         for m in ms.markers), f"{Path(osim).name} <MarkerSet> (OpenSim Scale-tool marker placement)")
    write_marker_set(out, ms, comment="Generated by drake_limb.kinematics.markers."
                     "generate_subject01_both_legs_marker_set; do not edit by hand.\nPelvis + both-leg markers of "
                     "gait2392 scaled to subject01; right-leg bodies are ours, left-leg bodies OpenSim's; body frame "
                     f"[m].\nThigh-cluster markers weighted {THIGH_CLUSTER_WEIGHT} (soft-tissue artefact).")
    return ms


def generic_scale_factors(generic_osim, scaled_osim) -> dict[str, float]:
    """Per-body scale factors OpenSim applied to get ``scaled_osim`` from ``generic_osim`` (our body names),
    recovered from the joint geometry: pelvis from the hip centre, femur from the knee translation, tibia from
    the ankle, talus from the subtalar joint, calcn/toes from the mtp joint."""
    from drake_limb.io.osim import read_osim

    g = read_osim(generic_osim, body_map=RIGHT_LIMB, muscles=[])
    s = read_osim(scaled_osim, body_map=RIGHT_LIMB, muscles=[])

    def ratio(joint, body):
        return float(np.linalg.norm(joint_vector(s, joint)) / np.linalg.norm(joint_vector(g, joint)))

    f = {"pelvis": ratio("hip_r", "pelvis"), "femur": ratio("knee_r", "femur"), "tibia": ratio("ankle_r", "tibia"),
         "talus": ratio("subtalar_r", "talus"), "calcn": ratio("mtp_r", "calcn")}
    f["toes"] = f["calcn"]
    return f


def joint_vector(description, joint: str, q: float = 0.0) -> np.ndarray:
    """Location of joint ``joint``'s child frame origin in its parent body [m] at coordinate value ``q``
    (parent offset + translation functions): the segment vector of the parent body."""
    j = description.joint(joint)
    t = np.asarray(j.parent_offset[0], dtype=float).copy()
    for ax in j.axes:
        if ax.kind == "translation" and ax.function.kind != "linear":
            t = t + np.asarray(ax.axis) * float(ax.function(q))
    return t


def generate_generic_marker_set(out=MARKER_DIR / "gait2392_generic.yaml",
                                generic_osim=ROOT.parent / "shared/data/opensim_subject01_walk/gait2392/"
                                "gait2392_thelen2003muscle.osim",
                                scaled_osim=ROOT / "models/gait2392_subject01/subject01_simbody.osim") -> MarkerSet:
    """Write the subject01 markers mapped into the generic gait2392 body frames (location / OpenSim's factor).

    The generic ``gait2392_thelen2003muscle.osim`` carries no marker set; dividing the scaled model's (placed)
    marker locations by the per-body factors OpenSim used puts the same anatomical landmarks on the generic
    model. Scaling the generic model from a static trial (``scaling.scale_from_static``) then uses only the
    static trial's marker distances.
    """
    f = generic_scale_factors(generic_osim, scaled_osim)
    ms = read_osim_markers(scaled_osim, RIGHT_LIMB, include=_right_or_pelvis)
    generic = MarkerSet(tuple(Marker(m.name, m.body, tuple(np.asarray(m.location) / f[m.body]), m.weight)
                              for m in ms.markers),
                        f"{Path(scaled_osim).name} <MarkerSet> / OpenSim scale factors "
                        + ", ".join(f"{b} {v:.5f}" for b, v in f.items()))
    write_marker_set(out, generic, comment="Generated by drake_limb.kinematics.markers.generate_generic_marker_set"
                     "; do not edit by hand.\nsubject01 markers mapped into the generic gait2392 body frames [m].")
    return generic


DM_MARKERS_XML = ROOT.parent / "shared/data/grand_challenge_DM_sixth_jam/DM_markers.xml"
DM_BODIES = {"pelvis": "pelvis", "femur_r": "femur", "tibia_r": "tibia", "calcn_r": "calcn", "toes_r": "toes"}
# Left out of the DM right-limb set, with the reason.
DM_EXCLUDED = {
    "R.Knee.Medial": "its DM_markers.xml location (-0.58, -0.96, 0.33) m lies ~1 m from the femur: a placement error",
    "R_HJC": "a virtual hip-centre marker, not in the trials",
    "R.Patella": "on the patella, which the hinge model welds to the tibia (it slides over the femur in vivo)",
    "R.Thigh.Lateral": "71 mm residual RMS in both DM_smooth1 and DM_bouncy5 (every other marker <= 21 mm): the "
                       "placed location disagrees with these sessions and no static trial exists to re-place it",
}


def generate_dm_marker_set(out=MARKER_DIR / "dm_right.yaml", source=DM_MARKERS_XML) -> MarkerSet:
    """Write the pelvis + right-limb markers of the Grand Challenge DM marker set (``DM_markers.xml`` of
    OpenSim-JAM's DM model, placed on DM.osim's own bodies) to ``out``, renamed to the trials' spelling
    (``R.Thigh.Superior`` → ``R_Thigh_Superior``: the ``.trc`` files use underscores) and without ``DM_EXCLUDED``."""
    ms = read_osim_markers(source, DM_BODIES)
    keep = tuple(Marker(m.name.replace(".", "_"), m.body, m.location, m.weight) for m in ms.markers
                 if m.name not in DM_EXCLUDED and m.name.replace(".", "_") not in DM_EXCLUDED)
    out_set = MarkerSet(keep, f"{Path(source).name} (opensim-jam-org/jam-resources 73306a0f, "
                              "models/knee_tka/grand_challenge/DM/), '.' -> '_' in names")
    left_out = "; ".join(f"{k}: {v}" for k, v in DM_EXCLUDED.items())
    write_marker_set(out, out_set, comment="Generated by drake_limb.kinematics.markers.generate_dm_marker_set; do "
                     "not edit by hand.\nPelvis + right-limb markers of Grand Challenge patient DM on DM.osim's "
                     "bodies (ours: femur_r -> femur, ...), body frame [m].\nDM.osim is subject-specific and there "
                     "is no DM static trial: the locations are used as placed, unscaled.\nLeft out: " + left_out
                     + "\nLicence: Apache-2.0 (jam-resources); Grand Challenge data (c) 2012 Stanford University, "
                     "MIT-style notice:\nsee models/knee_dm_implant/GrandChallenge_Copyright_Stanford_University.pdf")
    return out_set


RAJAGOPAL_GENERIC = ROOT.parent / "shared/data/rajagopal2016_walk_emg/models/Rajagopal2016.osim"
# subject01 (Motion Analysis, OpenSim example) marker -> the same landmark in Rajagopal 2016's generic marker set.
RAJAGOPAL_LANDMARKS = {"R.ASIS": "RASI", "L.ASIS": "LASI", "R.Knee.Lat": "RLFC", "R.Knee.Med": "RMFC",
                       "R.Ankle.Lat": "RLMAL", "R.Ankle.Med": "RMMAL", "R.Heel": "RCAL", "R.Toe.Med": "RTOE"}
# Technical (cluster) markers of subject01 with no landmark in the generic set: a start location (a generic thigh /
# shank cluster marker, or the calcaneus origin) only; weight 0 in the static pose, then placed from the static.
RAJAGOPAL_CLUSTER_START = {"R.Thigh.Upper": "RTH1", "R.Thigh.Front": "RTH2", "R.Thigh.Rear": "RTH3",
                           "R.Shank.Upper": "RTB1", "R.Shank.Front": "RTB2", "R.Shank.Rear": "RTB3",
                           "R.Midfoot.Sup": None, "R.Midfoot.Lat": None, "R.Toe.Lat": None, "R.Toe.Tip": None}
# Not mapped: RTOE (x = 0.205 m in calcn) is the first metatarsal head like subject01's R.Toe.Med (0.204 m in
# gait2392's calcn), not its R.Toe.Tip (0.264 m); RMT5 (0.145 m) is not subject01's R.Toe.Lat (0.203 m).


def generate_rajagopal_subject01_marker_set(out=MARKER_DIR / "rajagopal2016_generic_subject01.yaml",
                                            generic_osim=RAJAGOPAL_GENERIC) -> MarkerSet:
    """A generic (unplaced) marker set for scaling Rajagopal 2016 to subject01: the landmarks of the generic model's
    own <MarkerSet> under subject01's names (``RAJAGOPAL_LANDMARKS``), V.Sacral at the midpoint of the generic
    RPSI/LPSI, and subject01's cluster markers at start locations with weight 0 (``RAJAGOPAL_CLUSTER_START``).
    Nothing comes from a subject model: scaling + marker placement (``scaling.place_markers``) then put them on
    subject01 from the static trial alone."""
    g = read_osim_markers(generic_osim, RIGHT_LIMB)
    markers = [Marker(ours, g[theirs].body, g[theirs].location, 1.0) for ours, theirs in RAJAGOPAL_LANDMARKS.items()]
    sacral = 0.5 * (np.asarray(g["RPSI"].location) + np.asarray(g["LPSI"].location))
    markers.insert(2, Marker("V.Sacral", "pelvis", tuple(sacral), 1.0))
    for ours, theirs in RAJAGOPAL_CLUSTER_START.items():
        if theirs is None:
            markers.append(Marker(ours, "calcn", (0.0, 0.0, 0.0), 0.0))
        else:
            markers.append(Marker(ours, g[theirs].body, g[theirs].location, 0.0))
    ms = MarkerSet(tuple(markers), f"{Path(generic_osim).name} <MarkerSet> (generic, unplaced), renamed to subject01")
    write_marker_set(out, ms, comment="Generated by drake_limb.kinematics.markers."
                     "generate_rajagopal_subject01_marker_set; do not edit by hand.\nRajagopal 2016 generic landmarks "
                     "under subject01's names (R.ASIS <- RASI, R.Knee.Lat <- RLFC, R.Ankle.Lat <- RLMAL, R.Heel <- RCAL,"
                     " R.Toe.Med <- RTOE, ...),\nV.Sacral = midpoint of RPSI/LPSI; cluster markers "
                     "at start locations with weight 0 (placed from the static trial).\nSource: "
                     "/work/shared/data/rajagopal2016_walk_emg/models/Rajagopal2016.osim (opensim-models 20a888b9).")
    return ms


PS_OSIM = ROOT.parent / "shared/data/grand_challenge_PS_fifth_modenese/GC5.osim"
PS_LIMB = ROOT / "models/gc5_ps_left/limb.yaml"
# The authors' IK task weights (modenaxe/femoral-anteversion-paper 3a9b2936,
# 4_run_simulations/Common_inputs/database_IK_Tasks.xml), pelvis + left-leg tasks. Sacral is listed there with
# <apply>false</apply>; markers absent from the task set were ignored by OpenSim's IKTool. Both get weight 0 here.
PS_IK_WEIGHTS = {"RAsis": 10.0, "LAsis": 10.0, "RPsis": 10.0, "LPsis": 10.0, "LThighSuperior": 10.0,
                 "LThighInferior": 10.0, "LThighLateral": 10.0, "LShankSuperior": 10.0, "LShankInferior": 10.0,
                 "LShankLateral": 10.0, "LHeel": 5.0, "LMidfootMedial": 5.0, "LMidfootLateral": 5.0, "LToe": 3.0}


def generate_ps_marker_set(out=MARKER_DIR / "gc5_ps_left.yaml", osim=PS_OSIM, limb=PS_LIMB) -> MarkerSet:
    """Write the pelvis + left-limb markers of Grand Challenge patient PS (the <MarkerSet> of Modenese et al.'s
    GC5.osim, placed on that scaled model; names already spelled as in the trials) on the bodies of ``limb``
    (``models/gc5_ps_left/limb.yaml``, our names), weighted as the authors' IK (``PS_IK_WEIGHTS``, others 0)."""
    body_map = yaml.safe_load(Path(limb).read_text())["bodies"]
    every = read_osim_markers(osim).names
    ms = read_osim_markers(osim, body_map, weights={n: PS_IK_WEIGHTS.get(n, 0.0) for n in every})
    ms = MarkerSet(ms.markers, f"{Path(osim).name} <MarkerSet> (modenaxe/femoral-anteversion-paper ff2699b6, "
                               "2_make_knee_weaker/GC5.osim), weights of its database_IK_Tasks.xml")
    unused = [m.name for m in ms.markers if m.weight == 0]
    write_marker_set(out, ms, comment="Generated by drake_limb.kinematics.markers.generate_ps_marker_set; do not "
                     "edit by hand.\nPelvis + left-limb markers of Grand Challenge patient PS on GC5.osim's bodies "
                     "(ours: femur_l -> femur, ...), body frame [m], as placed on the scaled model.\nWeights: the "
                     "authors' IK task set (database_IK_Tasks.xml: pelvis, thigh, shank 10; heel, midfoot 5; toe 3)"
                     ".\nWeight 0 (not used by the authors' IK): " + ", ".join(unused)
                     + "\nLicence: GPL-3.0 (femoral-anteversion-paper); Grand Challenge data (c) 2012 Stanford "
                     "University, MIT-style notice.")
    return ms

