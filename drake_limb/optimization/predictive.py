"""Predictive sit-to-stand (chair rise) by trapezoidal direct collocation, on a model whose foot is welded to ground.

Problem (``diagrams/chair_rise_predict.yaml``; the same transcription as ``TrapezoidalTracking``, reused as is):

    fixed final time T (OpenSim Moco's exampleSquatToStand: ``setTimeBounds(0, 1)``), N knots, h = T/(N − 1)
    q(0) = squat pose, v(0) = 0;   q(T) = standing pose, v(T) = 0        (bounds, ``boundary=``)
    q within the model's coordinate ranges;  0.02 ≤ a, u ≤ 1;  |r| ≤ reserve_limit
    min ∫ Σ a² dt + w_r ∫ Σ r² dt + w_u ∫ Σ (u − a)² dt          (tracking weight 0: no reference motion)

The foot is the root of the plant (welded to ground), so there is no ground force: the weld carries the floor
reaction, and the knot residual is the inverse dynamics of the three coordinates minus the muscle moments (rigid
tendon). The initial guess is the straight-line (smoothstep in time) interpolation of the two poses with
a = u = 0.1; it is a guess only (no tracking term).

Outputs: an IK-style ``.mot`` (degrees, resampled at ``output_rate`` from the knots with the cubic Hermite
interpolant of the collocation's q and v) and a zero ground-force ``.mot``, which a strategy-A scenario
(``diagrams/chair_rise.yaml``) tracks.

Knee reaction (``knee_reaction``): the force the tibia exerts on everything above the knee (femur, patella, pelvis,
torso = the subtree S of the knee's child here), by Newton–Euler on S:
    R = Σ_S m_b a_b − Σ_S m_b g − Σ_(muscles crossing the knee) F_m û_m
with û_m the unit vector, at the last path point of muscle m on S, toward its next path point off S (straight
polyline segment: a wrap surface on that segment is ignored, stated). It is a joint reaction (bone-on-bone +
ligament), not a contact-knee tibiofemoral force.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_limb.errors import InputError
from drake_limb.io.storage import write_storage
from drake_limb.io.yaml_file import read_yaml_mapping
from drake_limb.model.limb_model import LimbModel, load_limb_model
from drake_limb.muscles.contraction import MuscleArrays
from drake_limb.muscles.paths import MusclePaths
from drake_limb.optimization.knot_dynamics import KnotDynamics
from drake_limb.optimization.transcription import CollocationSolution, CollocationWeights, TrapezoidalTracking
from drake_limb.plant.limb_plant import AddLimbPlant, LimbPlant

DEFAULTS = {
    "name": "chair_rise_predict",
    "model": None,
    "duration": 1.0,
    "knots": 51,
    "initial_deg": None,       # {coordinate: deg}
    "final_deg": None,
    "weights": {"activation": 1.0, "tracking": 0.0, "reserve": 1.0, "excitation": 1.0e-3},
    "reserve_limit": 100.0,
    "activation_bounds": [0.02, 1.0],
    "activation_time_constant": 0.010,
    "deactivation_time_constant": 0.040,
    "solver": "snopt",
    "tolerance": 1.0e-4,
    "max_iterations": 2000,
    "torque_scale": 10.0,
    "output": {"coordinates": None, "grf": None, "rate_hz": 200.0, "grf_body": "calcn_r"},
    "quadriceps": [],
    "knee_joint": None,
    "static_ends": False,
}


@dataclass(frozen=True)
class PredictiveSpec:
    name: str
    model: Path
    duration: float
    knots: int
    initial_deg: dict
    final_deg: dict
    weights: CollocationWeights
    reserve_limit: float | None
    activation_bounds: tuple[float, float]
    tau_act: float
    tau_deact: float
    solver: str
    tolerance: float
    max_iterations: int
    torque_scale: float
    coordinates_out: Path | None
    grf_out: Path | None
    rate_hz: float
    grf_body: str
    quadriceps: tuple[str, ...]
    knee_joint: str | None
    static_ends: bool = False   # also zero acceleration at both ends: the motion starts and ends from a hold

    def replace(self, **kw) -> "PredictiveSpec":
        return dataclasses.replace(self, **kw)


def load_predictive_spec(path) -> PredictiveSpec:
    path = Path(path)
    raw = read_yaml_mapping(path, "predictive scenario")
    unknown = set(raw) - set(DEFAULTS)
    if unknown:
        raise InputError(f"unknown fields {sorted(unknown)} (known: {sorted(DEFAULTS)})", str(path))
    d = {**DEFAULTS, **raw}
    d["weights"] = {**DEFAULTS["weights"], **(raw.get("weights") or {})}
    d["output"] = {**DEFAULTS["output"], **(raw.get("output") or {})}
    for key in ("model", "initial_deg", "final_deg"):
        if d[key] is None:
            raise InputError(f"missing field {key!r}", str(path))
    if not (isinstance(d["knots"], int) and d["knots"] >= 3) or not d["duration"] > 0:
        raise InputError("knots must be an integer >= 3 and duration > 0", str(path))
    rel = lambda p: None if p is None else (Path(p) if Path(p).is_absolute() else path.parent / p)  # noqa: E731
    return PredictiveSpec(
        name=str(d["name"]), model=rel(d["model"]), duration=float(d["duration"]), knots=int(d["knots"]),
        initial_deg={k: float(v) for k, v in d["initial_deg"].items()},
        final_deg={k: float(v) for k, v in d["final_deg"].items()},
        weights=CollocationWeights(**{k: float(v) for k, v in d["weights"].items()}),
        reserve_limit=None if d["reserve_limit"] is None else float(d["reserve_limit"]),
        activation_bounds=tuple(float(b) for b in d["activation_bounds"]),
        tau_act=float(d["activation_time_constant"]), tau_deact=float(d["deactivation_time_constant"]),
        solver=str(d["solver"]), tolerance=float(d["tolerance"]), max_iterations=int(d["max_iterations"]),
        torque_scale=float(d["torque_scale"]), coordinates_out=rel(d["output"]["coordinates"]),
        grf_out=rel(d["output"]["grf"]), rate_hz=float(d["output"]["rate_hz"]),
        grf_body=str(d["output"]["grf_body"]), quadriceps=tuple(d["quadriceps"]), knee_joint=d["knee_joint"],
        static_ends=bool(d["static_ends"]))


@dataclass
class PredictiveProblem:
    problem: TrapezoidalTracking
    limb: LimbPlant
    model: LimbModel
    paths: MusclePaths
    dynamics: KnotDynamics
    times: np.ndarray
    q0: np.ndarray    # (k,) rad, tracked order
    q1: np.ndarray
    spec: PredictiveSpec


def build_predictive_problem(spec: PredictiveSpec) -> PredictiveProblem:
    model = load_limb_model(spec.model)
    desc = model.description
    if model.prescribed:
        raise InputError("the predictive chair rise expects no prescribed coordinates", str(spec.model))
    limb = AddLimbPlant(None, desc, time_step=0.0, coupled_reference=model.coupled_reference)
    plant = limb.plant
    paths = MusclePaths(plant, desc.muscles, limb.coupled_offsets)
    arrays = MuscleArrays.from_muscles(desc.muscles)
    n = len(desc.muscles)
    tracked = model.tracked_coordinates
    for where, pose in (("initial_deg", spec.initial_deg), ("final_deg", spec.final_deg)):
        if set(pose) != set(tracked):
            raise InputError(f"{where} must give every coordinate {tracked}, got {sorted(pose)}")
    dyn = KnotDynamics(plant, tracked, paths=paths, arrays=arrays, grf_body=None)
    q0 = np.deg2rad([spec.initial_deg[c] for c in tracked])
    q1 = np.deg2rad([spec.final_deg[c] for c in tracked])
    times = np.linspace(0.0, spec.duration, spec.knots)
    s = times / spec.duration
    blend = 3 * s**2 - 2 * s**3           # smoothstep: zero end speeds in the guess
    dblend = (6 * s - 6 * s**2) / spec.duration
    ddblend = (6 - 12 * s) / spec.duration**2
    nq = plant.num_positions()
    q_full = np.zeros((len(times), nq))
    v_full, vd_full = np.zeros_like(q_full), np.zeros_like(q_full)
    q_full[:, dyn.qi] = q0 + np.outer(blend, q1 - q0)
    v_full[:, dyn.vi] = np.outer(dblend, q1 - q0)
    vd_full[:, dyn.vi] = np.outer(ddblend, q1 - q0)
    ranges = {c.name: c.range for c in desc.coordinates}
    q_bounds = (np.array([ranges[c][0] for c in tracked]), np.array([ranges[c][1] for c in tracked]))
    zeros = np.zeros(len(tracked))
    problem = TrapezoidalTracking(
        dyn, times, q_full, v_full, vd_full, q_full[:, dyn.qi], grf=None,
        tau_act=np.full(n, spec.tau_act), tau_deact=np.full(n, spec.tau_deact), weights=spec.weights,
        activation_bounds=spec.activation_bounds, reserve_bound=spec.reserve_limit, q_bounds=q_bounds,
        boundary={"initial": {"q": q0, "v": zeros, "vdot": zeros if spec.static_ends else None},
                  "final": {"q": q1, "v": zeros, "vdot": zeros if spec.static_ends else None}},
        torque_scale=spec.torque_scale, muscles=[m.name for m in desc.muscles])
    N = len(times)
    problem.set_initial_guess(a=np.full((N, n), 0.1), u=np.full((N, n), 0.1))
    return PredictiveProblem(problem=problem, limb=limb, model=model, paths=paths, dynamics=dyn, times=times,
                             q0=q0, q1=q1, spec=spec)


def hermite_resample(times, q, v, t_out) -> tuple[np.ndarray, np.ndarray]:
    """Cubic Hermite interpolation of knot values q, v (N, k) at t_out: (q(t_out), v(t_out))."""
    from scipy.interpolate import CubicHermiteSpline

    spline = CubicHermiteSpline(times, q, v, axis=0)
    return spline(t_out), spline(t_out, 1)


def write_motion(pp: PredictiveProblem, sol: CollocationSolution, coordinates_path, grf_path,
                 rate_hz: float | None = None) -> np.ndarray:
    """The optimal motion as an IK-style .mot (degrees; every independent coordinate of the model) and a zero
    ground-force .mot (columns ``ground_force_v*``, ``ground_force_p*``, ``ground_torque_*``). Returns t."""
    rate = rate_hz or pp.spec.rate_hz
    T = pp.times[-1]
    t = np.linspace(0.0, T, int(round(T * rate)) + 1)
    q, _ = hermite_resample(pp.times, sol.q, sol.v, t)
    cols = {}
    for c in pp.limb.coordinates:
        j = sol.tracked.index(c)
        cols[c] = np.degrees(q[:, j])
    write_storage(coordinates_path, t, cols, name=f"{pp.spec.name} (predicted, collocation)", in_degrees=True)
    zero = np.zeros_like(t)
    grf = {f"ground_force_v{a}": zero for a in "xyz"} | {f"ground_force_p{a}": zero for a in "xyz"} | \
        {f"ground_torque_{a}": zero for a in "xyz"}
    write_storage(grf_path, t, grf, name="zero ground force (the foot is welded to ground)")
    return t


def _subtree(description, joint_name: str) -> set[str]:
    joint = next((j for j in description.joints if j.name == joint_name), None)
    if joint is None:
        raise InputError(f"no joint {joint_name!r} in {description.name}")
    out, frontier = {joint.child}, [joint.child]
    while frontier:
        kids = [j.child for j in description.joints if j.parent in frontier]
        out |= set(kids)
        frontier = kids
    return out


def knee_reaction(limb: LimbPlant, paths: MusclePaths, knee_joint: str, q, v, vdot, muscle_force) -> np.ndarray:
    """Force [N] (world, (T, 3)) the tibia exerts on the subtree above the knee: module docstring."""
    plant = limb.plant
    desc = limb.description
    S = _subtree(desc, knee_joint)
    ctx = plant.CreateDefaultContext()
    g = plant.gravity_field().gravity_vector()
    bodies = [plant.GetBodyByName(b) for b in S]
    out = np.zeros((len(q), 3))
    for i in range(len(q)):
        plant.SetPositions(ctx, q[i])
        plant.SetVelocities(ctx, v[i])
        total = np.zeros(3)
        for b in bodies:
            m = b.default_mass()
            if m <= 0:
                continue
            # acceleration of the body's centre of mass: J v̇ + J̇ v
            p_com = b.default_com()
            J = plant.CalcJacobianTranslationalVelocity(ctx, _kv(), b.body_frame(), p_com, plant.world_frame(),
                                                        plant.world_frame())
            Jdv = plant.CalcBiasTranslationalAcceleration(ctx, _kv(), b.body_frame(), p_com, plant.world_frame(),
                                                          plant.world_frame()).ravel()
            total += m * (J @ vdot[i] + Jdv) - m * g
        pts = paths.points_in_world(q[i])
        for k, mus in enumerate(desc.muscles):
            on = [p.body in S for p in mus.path if p.active_range is None or
                  p.active_range[0] <= q[i][plant.GetJointByName(p.coordinate).position_start()] <= p.active_range[1]]
            P = pts[k]
            for a in range(len(on) - 1):
                if on[a] != on[a + 1]:
                    s_pt, o_pt = (P[a], P[a + 1]) if on[a] else (P[a + 1], P[a])
                    u = (o_pt - s_pt) / np.linalg.norm(o_pt - s_pt)
                    total -= muscle_force[i, k] * u
        out[i] = total
    return out


def _kv():
    from pydrake.multibody.tree import JacobianWrtVariable

    return JacobianWrtVariable.kV


def analyse(pp: PredictiveProblem, sol: CollocationSolution) -> dict:
    """Peaks of the quadriceps force sum and of the knee reaction (N and %BW) along the collocation solution."""
    names = list(sol.muscles)
    quad = [names.index(m) for m in pp.spec.quadriceps]
    bw = pp.model.mass * float(np.linalg.norm(pp.limb.plant.gravity_field().gravity_vector()))
    out = {"body_weight_N": bw}
    F_quad = sol.muscle_force[:, quad].sum(axis=1) if quad else np.zeros(len(sol.times))
    out["peak_quadriceps_N"] = float(F_quad.max())
    out["peak_quadriceps_time_s"] = float(sol.times[int(np.argmax(F_quad))])
    if pp.spec.knee_joint:
        vd_full = np.zeros_like(sol.v_full)
        vd_full[:, pp.dynamics.vi] = sol.vdot
        R = knee_reaction(pp.limb, pp.paths, pp.spec.knee_joint, sol.q_full, sol.v_full, vd_full, sol.muscle_force)
        mag = np.linalg.norm(R, axis=1)
        out["peak_knee_reaction_N"] = float(mag.max())
        out["peak_knee_reaction_BW_pct"] = float(100 * mag.max() / bw)
        out["peak_knee_reaction_time_s"] = float(sol.times[int(np.argmax(mag))])
    return out


def predict(spec_path, *, spec: PredictiveSpec | None = None, write: bool = True):
    """Build, solve and (optionally) write the motion files. Returns (problem, solution, analysis)."""
    spec = spec or load_predictive_spec(spec_path)
    pp = build_predictive_problem(spec)
    sol = pp.problem.solve(spec.solver, tolerance=spec.tolerance, max_iterations=spec.max_iterations)
    if write and spec.coordinates_out and spec.grf_out:
        write_motion(pp, sol, spec.coordinates_out, spec.grf_out)
    return pp, sol, analyse(pp, sol)
