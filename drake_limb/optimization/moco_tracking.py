"""The tracking problem of OpenSim Moco's example2DWalking on our trapezoidal collocation (``TrapezoidalTracking``).

Problem (example2DWalking.py, "gaitTracking"; weights as there):

    half a gait cycle, t ∈ [0, T], N knots; every coordinate of the 2-D model free (10: planar pelvis, both legs,
    lumbar) and 18 DeGrooteFregly2016 muscles (rigid tendon, fiber damping β and activation smoothing b of the .osim), the four
    SmoothSphereHalfSpaceForce contacts (``smooth_contact``) in the multibody residual, the lumbar
    CoordinateActuator (optimal force 1, control ±150) as the lumbar "reserve" r_lumbar = u_lumbar; no other
    reserve (the pelvis is unactuated: its residual is 0)
    min  w_u ∫ (Σ_m u_m² + u_lumbar²) dt                        control effort, w_u = 10 (MocoControlGoal)
       + w_s ∫ Σ_j [(q_j − q_ref,j)² + (v_j − v_ref,j)²] dt      state tracking, w_s = 1 (MocoStateTrackingGoal)
       + w_F ∫ Σ_(r, l) |P_xy (F_foot − F_ref)|² dt / (m g)      GRF tracking, w_F = 1 (MocoContactTrackingGoal,
                                                                  projection "plane" normal z)
    s.t. q_r(0) = q_l(T), q_l(0) = q_r(T) (hip, knee, ankle; values and speeds; MocoPeriodicityGoal pairs),
         q(0) = q(T) for pelvis_tilt, pelvis_ty, lumbar; v(0) = v(T) for the pelvis and lumbar speeds (also
         pelvis_tx: only its value is not periodic); a_r(0) = a_l(T), a_l(0) = a_r(T); u_lumbar(0) = u_lumbar(T)
         bounds of example2DWalking's setStateInfo; 0.01 ≤ u, a ≤ 1 (the muscles' min_control)

The references (q_ref, v_ref, F_ref at the knot times) are inputs: the benchmark builds them with OpenSim exactly
as MocoTrack does (6 Hz low-pass, GCV splines), so both solvers track the same numbers.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_limb.errors import InputError
from drake_limb.model.limb_model import load_limb_model
from drake_limb.muscles.contraction import MuscleArrays
from drake_limb.muscles.paths import MusclePaths
from drake_limb.optimization.knot_dynamics import KnotDynamics
from drake_limb.optimization.smooth_contact import PlantContacts, read_smooth_sphere_contacts
from drake_limb.optimization.transcription import CollocationWeights, TrapezoidalTracking
from drake_limb.plant.limb_plant import AddLimbPlant

MODEL = Path(__file__).resolve().parents[2] / "models" / "moco_2d_walking" / "full_body.yaml"

# example2DWalking.py's setStateInfo bounds [rad, m].
STATE_BOUNDS = {
    "pelvis_tilt": (np.radians(-20), np.radians(-10)), "pelvis_tx": (0.0, 1.0), "pelvis_ty": (0.75, 1.25),
    "hip_flexion_l": (np.radians(-10), np.radians(60)), "hip_flexion_r": (np.radians(-10), np.radians(60)),
    "knee_angle_l": (np.radians(-50), 0.0), "knee_angle_r": (np.radians(-50), 0.0),
    "ankle_angle_l": (np.radians(-15), np.radians(25)), "ankle_angle_r": (np.radians(-15), np.radians(25)),
    "lumbar": (0.0, np.radians(20)),
}
CONTACT_GROUPS = {"Right_GRF": ("contactHeel_r", "contactFront_r"), "Left_GRF": ("contactHeel_l", "contactFront_l")}


@dataclass(frozen=True)
class MocoTrackingWeights:
    control_effort: float = 10.0
    state_tracking: float = 1.0
    grf_tracking: float = 1.0


def _mirror(name: str) -> str | None:
    if re.search(r"_r$", name):
        return name[:-2] + "_l"
    if re.search(r"_l$", name):
        return name[:-2] + "_r"
    return None


def symmetry_pairs(coordinates, muscles, actuated=("lumbar",)) -> list[tuple[str, str, str]]:
    """The endpoint pairs of example2DWalking's symmetry goal (module docstring)."""
    pairs = []
    for c in coordinates:
        m = _mirror(c)
        if m is not None:
            pairs += [("q", c, m), ("v", c, m)]
        else:
            if c != "pelvis_tx":
                pairs.append(("q", c, c))
            pairs.append(("v", c, c))
    pairs += [("a", mu, _mirror(mu)) for mu in muscles if _mirror(mu) is not None]
    pairs += [("r", c, c) for c in actuated]
    return pairs


def _osim_muscle_property(osim: Path, muscles, tag: str, default: float) -> np.ndarray:
    root = ET.parse(osim).getroot()
    found = {el.get("name"): el.findtext(tag) for el in root.iter("DeGrooteFregly2016Muscle")}
    return np.array([float(found.get(m) or default) for m in muscles])


@dataclass
class MocoTrackingProblem:
    problem: TrapezoidalTracking
    dynamics: KnotDynamics
    coordinates: list[str]
    muscles: list[str]
    contacts: PlantContacts
    body_weight: float


def build_moco_tracking(times, q_ref, v_ref, grf_ref, *, vdot_guess=None, model=MODEL,
                        weights: MocoTrackingWeights = MocoTrackingWeights(), lumbar_limit: float = 150.0,
                        torque_scale: float = 10.0, symmetric: bool = True) -> MocoTrackingProblem:
    """The problem of the module docstring at knot ``times`` (N,) with references q_ref, v_ref (N, 10) in the
    model's tracked-coordinate order (``full_body.yaml``) and grf_ref (N, 2, 3) [N] (right, left foot)."""
    lm = load_limb_model(model)
    desc = lm.description
    osim = Path(lm.source).parent / "2D_gait.osim"
    limb = AddLimbPlant(None, desc, time_step=0.0, coupled_reference=lm.coupled_reference)
    plant = limb.plant
    coords = lm.tracked_coordinates
    muscles = [m.name for m in desc.muscles]
    contacts = read_smooth_sphere_contacts(osim)
    pc = PlantContacts(plant, contacts)
    names = [c.name for c in contacts]
    try:
        groups = [[names.index(c) for c in CONTACT_GROUPS[g]] for g in ("Right_GRF", "Left_GRF")]
    except ValueError as err:
        raise InputError(f"the model lacks a contact of {CONTACT_GROUPS}: {err}", str(osim)) from err
    arrays = MuscleArrays.from_muscles(desc.muscles)
    damping = _osim_muscle_property(osim, muscles, "fiber_damping", 0.0)
    # OpenSim 4.6's default activation_dynamics_smoothing (the .osim does not set it) is 0.1.
    smoothing = _osim_muscle_property(osim, muscles, "activation_dynamics_smoothing", 0.1)
    if np.ptp(smoothing) > 0:
        raise InputError("the muscles' activation_dynamics_smoothing differ; one value is supported", str(osim))
    paths = MusclePaths(plant, desc.muscles, limb.coupled_offsets)
    dyn = KnotDynamics(plant, coords, paths=paths, arrays=arrays, contacts=pc, fiber_damping=damping)
    times = np.asarray(times, dtype=float)
    N, k = len(times), len(coords)
    q_ref, v_ref = np.asarray(q_ref, dtype=float), np.asarray(v_ref, dtype=float)
    if q_ref.shape != (N, k) or v_ref.shape != (N, k) or np.shape(grf_ref) != (N, 2, 3):
        raise InputError(f"references must be (N={N}, {k}), (N, {k}), (N, 2, 3); got {q_ref.shape}, "
                         f"{v_ref.shape}, {np.shape(grf_ref)}")
    q_full = np.zeros((N, plant.num_positions()))
    v_full = np.zeros((N, plant.num_velocities()))
    vd_full = np.zeros_like(v_full)
    q_full[:, dyn.qi], v_full[:, dyn.vi] = q_ref, v_ref
    if vdot_guess is not None:
        vd_full[:, dyn.vi] = vdot_guess
    mass = sum(b.mass for b in desc.bodies)
    g = float(np.linalg.norm(plant.gravity_field().gravity_vector()))
    reserve = np.array([lumbar_limit if c == "lumbar" else 0.0 for c in coords])
    lo = np.array([STATE_BOUNDS.get(c, (-np.inf, np.inf))[0] for c in coords])
    hi = np.array([STATE_BOUNDS.get(c, (-np.inf, np.inf))[1] for c in coords])
    cw = CollocationWeights(activation=0.0, tracking=weights.state_tracking, reserve=weights.control_effort,
                            excitation=0.0, speed_tracking=weights.state_tracking,
                            excitation_effort=weights.control_effort, grf_tracking=weights.grf_tracking)
    prob = TrapezoidalTracking(
        dyn, times, q_full, v_full, vd_full, q_ref, tau_act=arrays.tau_act, tau_deact=arrays.tau_deact,
        weights=cw, activation_bounds=(0.01, 1.0), reserve_bound=reserve, q_bounds=(lo, hi),
        torque_scale=torque_scale, muscles=muscles, v_reference=v_ref, grf_reference=grf_ref, grf_groups=groups,
        grf_normalization=mass * g, grf_plane_normal=(0.0, 0.0, 1.0), activation_smoothing=float(smoothing[0]))
    if symmetric:
        prob.add_endpoint_equalities(symmetry_pairs(coords, muscles))
    # Guess (as MocoTrack's apply_tracked_states_to_guess): q, v from the reference; activations/excitations at
    # the midpoint of their bounds' lower half.
    q0 = np.clip(q_ref, lo, hi)
    prob.set_initial_guess(q=q0, v=v_ref, a=np.full((N, len(muscles)), 0.1), u=np.full((N, len(muscles)), 0.1))
    return MocoTrackingProblem(prob, dyn, coords, muscles, pc, mass * g)


def spline_references(times, coordinates, coordinates_sto, grf_sto):
    """q_ref, v_ref (N, k) and grf_ref (N, 2, 3) at ``times`` from the example's files by not-a-knot cubic splines
    (no 6 Hz filter: a simple stand-in for MocoTrack's processing, used by the tests; the benchmark takes
    OpenSim's own processed references). Columns: ``/jointset/<joint>/<coordinate>/value`` or the coordinate name;
    ``ground_force_{r,l}_v{x,y,z}``."""
    from scipy.interpolate import CubicSpline

    from drake_limb.io.storage import read_storage

    st = read_storage(coordinates_sto)
    short = [c.split("/")[-2] if c.endswith("/value") else c for c in st.columns]
    missing = [c for c in coordinates if c not in short]
    if missing:
        raise InputError(f"coordinates {missing} not in the file (columns: {short})", str(coordinates_sto))
    cols = [short.index(c) for c in coordinates]
    sp = CubicSpline(st.time, st.data[:, cols], axis=0)
    times = np.asarray(times, dtype=float)
    gr = read_storage(grf_sto)
    grf = np.zeros((len(times), 2, 3))
    for gi, side in enumerate("rl"):
        for ax, a in enumerate("xyz"):
            name = f"ground_force_{side}_v{a}"
            if name not in gr.columns:
                raise InputError(f"column {name!r} missing", str(grf_sto))
            grf[:, gi, ax] = CubicSpline(gr.time, gr.data[:, gr.columns.index(name)])(times)
    return sp(times), sp(times, 1), sp(times, 2), grf
