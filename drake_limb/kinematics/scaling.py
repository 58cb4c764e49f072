"""Subject scaling from a static trial (OpenSim Scale-tool rules, measurement-based, one factor per segment).

1. Segment factors s_b = mean over the segment's marker pairs of  d_exp / d_model, d_exp the pair's distance
   averaged over the static trial, d_model the same pair on the generic model in its default pose
   (``DEFAULT_PAIRS``: pelvis ASIS–ASIS; femur ASIS → lateral/medial knee; tibia knee → ankle (lateral, medial);
   foot (talus, calcn, toes) heel → toe tip).
2. Applied per body (``apply_scale``) to a copy of the ``.osim`` XML: joint frame offsets by the factor of the
   body they are attached to, coupled joint translations (knee splines) by the parent's factor, centres of mass,
   path points (fixed, conditional, moving), markers and wrap objects by the body's factor; masses ×
   subject mass / model mass (the model's mass distribution is kept), inertias × mass ratio × s_b².
   Optimal fiber and tendon slack lengths × l_MT(scaled) / l_MT(generic) at the default pose (OpenSim's rule;
   our path lengths have no wrapping surfaces). Left-side bodies and muscles take their right-side factors,
   the torso the pelvis factor; muscles whose length we cannot evaluate (trunk) are left unchanged.
3. Written out as ``<name>.osim`` plus a ``limb.yaml`` beside it (the template's selections, new mass), which
   ``load_limb_model`` reads back.
"""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from drake_limb.errors import InputError
from drake_limb.kinematics.markers import RIGHT_LIMB, MarkerSet
from drake_limb.kinematics.trc import MarkerData

DEFAULT_PAIRS = {
    "pelvis": [("R.ASIS", "L.ASIS")],
    "femur": [("R.ASIS", "R.Knee.Lat"), ("R.ASIS", "R.Knee.Med")],
    "tibia": [("R.Knee.Lat", "R.Ankle.Lat"), ("R.Knee.Med", "R.Ankle.Med")],
    "foot": [("R.Heel", "R.Toe.Tip")],
}
# The same segments measured with the landmarks of the generic Rajagopal 2016 marker set under subject01's names
# (models/markers/rajagopal2016_generic_subject01.yaml): the foot from the heel to the first metatarsal head.
RAJAGOPAL_SUBJECT01_PAIRS = dict(DEFAULT_PAIRS, foot=[("R.Heel", "R.Toe.Med")])
SEGMENT_BODIES = {"pelvis": ["pelvis"], "femur": ["femur"], "tibia": ["tibia"], "foot": ["talus", "calcn", "toes"]}
# OpenSim body -> the segment whose factor scales it.
OSIM_SEGMENT = {"pelvis": "pelvis", "torso": "pelvis", "femur_r": "femur", "femur_l": "femur", "tibia_r": "tibia",
                "tibia_l": "tibia", "talus_r": "foot", "talus_l": "foot", "calcn_r": "foot", "calcn_l": "foot",
                "toes_r": "foot", "toes_l": "foot", "patella_r": "femur", "patella_l": "femur"}


@dataclass
class ScaleResult:
    factors: dict            # segment -> factor
    body_factors: dict       # OpenSim body -> factor
    distances: dict          # segment -> [(pair, d_exp, d_model)]
    mass_ratio: float
    fiber_ratios: dict       # muscle -> l_MT ratio applied to l_opt and l_TS
    osim: Path | None = None
    limb_yaml: Path | None = None


def _limb_plant(description, coupled_reference=np.deg2rad(-20.0)):
    from drake_limb.plant.limb_plant import AddLimbPlant

    return AddLimbPlant(None, description, time_step=0.0, prescribed=None, coupled_reference=coupled_reference,
                        position_limits=False)


def segment_factors(generic_osim, markers: MarkerSet, static: MarkerData, pairs=None,
                    static_window: tuple[float, float] | None = None):
    """Per-segment factors (and the distances used) from a static trial; see the module docstring."""
    from drake_limb.io.osim import read_osim
    from drake_limb.kinematics.ik import MarkerIK

    pairs = pairs or DEFAULT_PAIRS
    needed = sorted({n for ps in pairs.values() for p in ps for n in p})
    missing = [n for n in needed if n not in markers.names]
    if missing:
        raise InputError(f"scaling pairs use markers {missing} that the marker set lacks", markers.source)
    static.select(needed)  # InputError naming markers the static trial lacks
    desc = read_osim(generic_osim, body_map=RIGHT_LIMB, muscles=[])
    ms = MarkerSet(tuple(markers[n] for n in needed), markers.source)
    ik = MarkerIK(_limb_plant(desc), ms, limits=False)
    model = dict(zip(needed, ik.marker_positions(ik.q0)))
    exp = static.mean(*(static_window or (None, None)))
    factors, dists = {}, {}
    for seg, ps in pairs.items():
        ratios = []
        for a, b in ps:
            if a not in exp or b not in exp:
                raise InputError(f"marker {a if a not in exp else b!r} is never seen in the static trial",
                                 static.path)
            de, dm = float(np.linalg.norm(exp[a] - exp[b])), float(np.linalg.norm(model[a] - model[b]))
            ratios.append(de / dm)
            dists.setdefault(seg, []).append(((a, b), de, dm))
        factors[seg] = float(np.mean(ratios))
    return factors, dists


def _scale_text(el, tag: str, s: float):
    hit = el.find(tag)
    if hit is not None and hit.text and hit.text.strip():
        hit.text = " ".join(repr(float(float(v) * s)) for v in hit.text.split())


def _body(ref: str | None) -> str:
    parts = [p for p in (ref or "").strip().split("/") if p and p != ".."]
    if "bodyset" in parts:
        return parts[parts.index("bodyset") + 1]
    return parts[-1] if parts else ""


def _scale_function(holder, s: float):
    """Scale the function inside ``holder`` (a TransformAxis or an x_location element) by s."""
    for f in holder.iter():
        if f.tag in ("SimmSpline", "NaturalCubicSpline", "PiecewiseLinearFunction"):
            _scale_text(f, "y", s)
            return
        if f.tag == "Constant":
            _scale_text(f, "value", s)
            return
        if f.tag == "MultiplierFunction":
            _scale_text(f, "scale", s)
            return
        if f.tag == "LinearFunction":
            _scale_text(f, "coefficients", s)
            return


def _geometry_scaled_tree(tree: ET.ElementTree, body_factor, mass_ratio: float) -> ET.ElementTree:
    tree = copy.deepcopy(tree)
    model = tree.getroot().find("Model")
    for b in model.iterfind("BodySet/objects/Body"):
        s = body_factor(b.get("name"))
        if b.get("name") == "ground":
            continue
        _scale_text(b, "mass", mass_ratio)
        _scale_text(b, "mass_center", s)
        if b.find("inertia") is not None:
            _scale_text(b, "inertia", mass_ratio * s * s)
        for a in ("xx", "yy", "zz", "xy", "xz", "yz"):
            _scale_text(b, f"inertia_{a}", mass_ratio * s * s)
        for g in b.iter("Mesh"):
            _scale_text(g, "scale_factors", s)
        for w in b.iterfind("WrapObjectSet/objects/*"):
            for tag in ("translation", "radius", "dimensions", "length"):
                _scale_text(w, tag, s)
    for j in model.iterfind("JointSet/objects/*"):
        for f in j.iterfind("frames/PhysicalOffsetFrame"):
            _scale_text(f, "translation", body_factor(_body(f.findtext("socket_parent"))))
        parent_ref = j.findtext("socket_parent_frame")
        parent = next((_body(f.findtext("socket_parent")) for f in j.iterfind("frames/PhysicalOffsetFrame")
                       if f.get("name") == _body(parent_ref)), _body(parent_ref))
        for ax in j.iterfind("SpatialTransform/TransformAxis"):
            if not ax.get("name", "").startswith("translation"):
                continue
            coords = (ax.findtext("coordinates") or "").split()
            is_identity = any(f.tag == "LinearFunction" and (f.findtext("coefficients") or "").split() in
                              (["1", "0"], ["1.0", "0.0"]) for f in ax.iter())
            if parent != "ground" and not (coords and is_identity):
                _scale_function(ax, body_factor(parent))
    for p in model.iter():
        if p.tag in ("PathPoint", "ConditionalPathPoint", "MovingPathPoint"):
            s = body_factor(_body(p.findtext("socket_parent_frame") or p.findtext("body")))
            _scale_text(p, "location", s)
            if p.tag == "MovingPathPoint":
                for a in "xyz":
                    holder = p.find(f"{a}_location")
                    if holder is not None:
                        _scale_function(holder, s)
    for m in model.iterfind(".//MarkerSet/objects/Marker"):
        _scale_text(m, "location", body_factor(_body(m.findtext("socket_parent_frame") or m.findtext("body"))))
    return tree


def _mt_lengths(osim_path) -> dict:
    """Musculotendon lengths [m] at the default pose of every right-limb muscle of ``osim_path``."""
    from drake_limb.io.osim import read_osim
    from drake_limb.muscles.paths import MusclePaths

    desc = read_osim(osim_path, body_map=RIGHT_LIMB, muscles=None)
    lp = _limb_plant(desc)
    paths = MusclePaths(lp.plant, desc.muscles, lp.coupled_offsets)
    q = lp.plant.GetPositions(lp.plant.CreateDefaultContext())
    return dict(zip([m.name for m in desc.muscles], paths.evaluate(q).length))


def apply_scale(generic_osim, factors: dict, subject_mass: float, out_osim, *, name: str | None = None) -> ScaleResult:
    """Write ``out_osim``: ``generic_osim`` scaled per segment (``factors``: segment -> factor) to
    ``subject_mass`` [kg]; see the module docstring for what is scaled how."""
    src = str(generic_osim)
    if not np.isfinite(subject_mass) or subject_mass <= 0:
        raise InputError(f"subject mass must be positive, got {subject_mass}", "scaling")
    for seg, f in factors.items():
        if not np.isfinite(f) or f <= 0:
            raise InputError(f"scale factor of {seg!r} must be positive, got {f}", "scaling")
    try:
        tree = ET.parse(src)
    except (ET.ParseError, FileNotFoundError, OSError) as e:
        raise InputError(f"cannot read the OpenSim model: {e}", src) from None
    model = tree.getroot().find("Model")
    total = sum(float(b.findtext("mass") or 0) for b in model.iterfind("BodySet/objects/Body")
                if b.get("name") != "ground")
    mass_ratio = subject_mass / total
    body_factors = {}

    def body_factor(body: str) -> float:
        if body in ("ground", ""):
            return 1.0
        f = float(factors[OSIM_SEGMENT[body]]) if OSIM_SEGMENT.get(body) in factors else 1.0
        body_factors[body] = f
        return f

    scaled = _geometry_scaled_tree(tree, body_factor, mass_ratio)
    if name:
        scaled.getroot().find("Model").set("name", name)
    out_osim = Path(out_osim)
    out_osim.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_osim.with_suffix(".geometry.osim")
    scaled.write(tmp, encoding="UTF-8", xml_declaration=True)
    before, after = _mt_lengths(src), _mt_lengths(tmp)
    tmp.unlink()
    ratios = {m: after[m] / before[m] for m in before}
    for el in scaled.getroot().find("Model").iterfind("ForceSet/objects/*"):
        n = el.get("name", "")
        r = ratios.get(n, ratios.get(n[:-2] + "_r") if n.endswith("_l") else None)
        if r is None or el.find("optimal_fiber_length") is None:
            continue
        ratios[n] = r
        _scale_text(el, "optimal_fiber_length", r)
        _scale_text(el, "tendon_slack_length", r)
    scaled.write(out_osim, encoding="UTF-8", xml_declaration=True)
    return ScaleResult(dict(factors), body_factors, {}, mass_ratio, ratios, osim=out_osim)


def scale_from_static(generic_osim, markers: MarkerSet, static: MarkerData, subject_mass: float, out_dir, *,
                      limb_template=None, name: str = "scaled", pairs=None,
                      static_window: tuple[float, float] | None = None) -> ScaleResult:
    """Scale ``generic_osim`` to a subject: factors from ``static``, written to ``out_dir/<name>.osim`` and
    (when ``limb_template`` is given) ``out_dir/limb.yaml`` — the template's selections with this osim and mass."""
    factors, dists = segment_factors(generic_osim, markers, static, pairs, static_window)
    out_dir = Path(out_dir)
    res = apply_scale(generic_osim, factors, subject_mass, out_dir / f"{name}.osim", name=name)
    res.distances = dists
    if limb_template is not None:
        spec = yaml.safe_load(Path(limb_template).read_text())
        spec.update(name=f"{spec.get('name', 'limb')}_{name}", osim=f"{name}.osim", mass=float(subject_mass))
        head = (f"# Scaled by drake_limb.kinematics.scaling from {Path(generic_osim).name} with {Path(static.path).name}"
                f"\n# factors: " + ", ".join(f"{k} {v:.4f}" for k, v in factors.items()) + "\n")
        (out_dir / "limb.yaml").write_text(head + yaml.safe_dump(spec, sort_keys=False, default_flow_style=None))
        res.limb_yaml = out_dir / "limb.yaml"
    return res


def segment_lengths(description) -> dict:
    """Segment lengths [m] of a description: pelvis (hip centre from the pelvis origin), femur (knee at 0),
    tibia (ankle), talus (subtalar), calcn (mtp)."""
    from drake_limb.kinematics.markers import joint_vector

    joints = {"pelvis": "hip_r", "femur": "knee_r", "tibia": "ankle_r", "talus": "subtalar_r", "calcn": "mtp_r"}
    return {seg: float(np.linalg.norm(joint_vector(description, j))) for seg, j in joints.items()}


@dataclass
class Placement:
    """Marker placement (OpenSim's MarkerPlacer): the static pose ``q`` (over ``coordinates``), the markers moved
    onto the static trial (``markers``; fixed ones and those the trial lacks unchanged), the static-pose residuals
    before placement (RMS / max over the weighted markers [m]) and each marker's move [m]."""

    markers: MarkerSet
    coordinates: tuple
    q: np.ndarray
    rms_before: float
    max_before: float
    moved: dict


def place_markers(osim, markers: MarkerSet, static: MarkerData, *, locked: dict | None = None,
                  static_window: tuple[float, float] | None = None, body_map=None) -> Placement:
    """Move model markers to the static trial in the static pose (OpenSim MarkerPlacer).

    1. Static pose: marker IK (``MarkerIK``; weights of ``markers``, weight-0 markers not fitted) of the static
       trial's mean marker positions over ``static_window`` on ``osim`` (``locked`` coordinates held).
    2. Every marker that is not ``fixed`` and is seen in the static trial gets the body-frame location of its
       measured mean position: p_W = R_WB(q) l + c(q) is affine in l (coupled-joint corrections included, as in
       IK), so l = R_WB⁻¹ (x − c), with R_WB, c from the same kinematics the IK uses.
    """
    import dataclasses

    from drake_limb.io.osim import read_osim
    from drake_limb.kinematics.ik import MarkerIK
    from drake_limb.kinematics.trc import MarkerData as _MD
    from drake_limb.model.description import PathPoint
    from drake_limb.muscles.paths import BodyPoints

    desc = read_osim(osim, body_map=body_map or RIGHT_LIMB, muscles=[])
    lp = _limb_plant(desc)
    exp = static.mean(*(static_window or (None, None)))
    fit = MarkerSet(tuple(m for m in markers.markers if m.name in exp and m.weight > 0), markers.source)
    ik = MarkerIK(lp, fit, locked=locked, limits=True)
    one = _MD(static.path, static.rate, static.units, tuple(fit.names), np.array([1]), np.array([0.0]),
              np.array([[exp[n] for n in fit.names]]))
    res = ik.solve(one)
    q = ik.q0.copy()
    for j, c in enumerate(res.coordinates):
        q[lp.q_index(c)] = res.q[0, j]
    out, moved = [], {}
    todo = [m for m in markers.markers if not m.fixed and m.name in exp]
    if todo:  # four probe points per marker: its body's origin and unit points
        unit = np.vstack([np.zeros(3), np.eye(3)])
        probe = BodyPoints(lp.plant, [PathPoint(m.body, tuple(v)) for m in todo for v in unit], lp.coupled_offsets)
        P = np.asarray(probe.evaluate(q, with_jacobian=False)[0], dtype=float).reshape(len(todo), 4, 3)
    placed = {}
    for k, m in enumerate(todo):
        c, R = P[k, 0], (P[k, 1:] - P[k, 0]).T
        placed[m.name] = np.linalg.solve(R, exp[m.name] - c)
    for m in markers.markers:
        if m.name not in placed:
            out.append(m)
            continue
        loc = placed[m.name]
        moved[m.name] = float(np.linalg.norm(loc - np.asarray(m.location)))
        out.append(dataclasses.replace(m, location=tuple(float(v) for v in loc)))
    return Placement(MarkerSet(tuple(out), f"{markers.source}, placed on {Path(static.path).name}"),
                     res.coordinates, res.q[0], float(res.residual_rms[0]), float(res.residual_max[0]), moved)


def write_osim_markers(osim_in, marker_set: MarkerSet, osim_out, *, body_map=None) -> None:
    """Copy ``osim_in`` to ``osim_out`` with its <MarkerSet> replaced by ``marker_set`` (bodies mapped back to the
    OpenSim names of ``body_map``, default the right limb), OpenSim 4 marker elements."""
    inverse = {ours: theirs for theirs, ours in (body_map or RIGHT_LIMB).items()}
    tree = ET.parse(str(osim_in))
    model = tree.getroot().find("Model")
    old = model.find("MarkerSet")
    if old is not None:
        model.remove(old)
    ms = ET.SubElement(model, "MarkerSet", name="markerset")
    objs = ET.SubElement(ms, "objects")
    for m in marker_set.markers:
        el = ET.SubElement(objs, "Marker", name=m.name)
        ET.SubElement(el, "socket_parent_frame").text = f"/bodyset/{inverse.get(m.body, m.body)}"
        ET.SubElement(el, "location").text = " ".join(repr(float(v)) for v in m.location)
        ET.SubElement(el, "fixed").text = "true" if m.fixed else "false"
    ET.SubElement(ms, "groups")
    Path(osim_out).parent.mkdir(parents=True, exist_ok=True)
    tree.write(str(osim_out), encoding="UTF-8", xml_declaration=True)
