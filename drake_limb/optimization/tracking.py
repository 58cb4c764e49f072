"""The gait tracking problem of a scenario, by direct collocation over the continuous plant (METHODS §6).

The scenario is a ``run`` scenario plus an ``optimization:`` block (defaults in ``OPTIMIZATION_DEFAULTS``):

    optimization:
      window: [0.75, 1.10]   # s, part of the trial solved (default: mid-stance, see below)
      knots: 21              # trapezoidal knots over the window
      weights: {activation: 1.0, tracking: 1000.0, reserve: 1.0, excitation: 0.001}
                             # a², (q − q_ref)² [1/rad²], r² [1/(N m)²], (u − a)² (see CollocationWeights);
                             # also tendon_force_rate (elastic tendon: (dF̃ᵀ/10)², default 0.01)
      reserve_limit: 200.0   # N m, |r| bound; null disables the reserves
      solver: snopt          # or ipopt
      tolerance: 1.0e-4      # optimality and feasibility (dynamics residual scaled by torque_scale)
      max_iterations: 1000
      torque_scale: 10.0     # N m
      warm_start: strategy_a # strategy-A simulation of the same scenario ("reference": trial + a = 0.05)
      prescribe_tracked: false  # true: tracked q, v follow the filtered trial exactly (muscle redundancy problem)
      tendon: null           # null: the scenario's muscles.tendon (the simulation's); or rigid | elastic

Model: the SAME description as the simulation, built as the continuous plant ``ContinuousLimbPlant(model)``
(time_step 0); the same muscles with the same tendon model as the simulation (``muscles.tendon``: rigid, or
elastic = De Groote 2016's implicit formulation with the normalized tendon force as a state, on the curves the
simulation uses; ``optimization.tendon`` overrides it, e.g. ``rigid`` beside an elastic strategy A, a stated
simplification), the same activation time constants
(``muscles:`` of the scenario), the same measured ground force on the same body, the same prescribed
coordinates (pelvis, hip ad/rotation, subtalar, mtp: known functions of time from the filtered trial, eliminated).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_limb.errors import InputError
from drake_limb.io.yaml_file import read_yaml_mapping
from drake_limb.diagrams import load_model_and_trial
from drake_limb.model.limb_model import LimbModel
from drake_limb.model.trial import Trial
from drake_limb.muscles.contraction import MuscleArrays
from drake_limb.muscles.paths import MusclePaths
from drake_limb.optimization.knot_dynamics import KnotDynamics
from drake_limb.optimization.transcription import SOLVERS, CollocationWeights, TrapezoidalTracking
from drake_limb.plant.inverse_dynamics import plant_positions, plant_velocities
from drake_limb.plant.limb_plant import ContinuousLimbPlant, LimbPlant
from drake_limb.scenario import Scenario, _merge, scenario_from_dict

# Default window: 0.75–1.10 s of the right stance (0.618–1.410 s), i.e. after the loading response and before
# push-off: 0.35 s (about 28 % of the cycle) keeps the problem at 21 knots (1050 variables, 41 s with SNOPT) and stays where the
# 19 muscles can meet the inverse-dynamics moments (strategy A needs reserves only around toe-off).
OPTIMIZATION_DEFAULTS = {
    "window": [0.75, 1.10], "knots": 21,
    "weights": {"activation": 1.0, "tracking": 1.0e3, "reserve": 1.0, "excitation": 1.0e-3},
    "reserve_limit": 200.0, "solver": "snopt", "tolerance": 1.0e-4, "max_iterations": 1000,
    "torque_scale": 10.0, "warm_start": "strategy_a", "activation_bounds": [0.02, 1.0],
    "prescribe_tracked": False, "tendon": None,
}


@dataclass(frozen=True)
class OptimizationSpec:
    window: tuple[float, float]
    knots: int
    weights: CollocationWeights
    reserve_limit: float | None
    solver: str
    tolerance: float
    max_iterations: int
    torque_scale: float
    warm_start: str
    activation_bounds: tuple[float, float]
    prescribe_tracked: bool = False
    tendon: str | None = None   # None: the scenario's muscles.tendon

    @classmethod
    def from_dict(cls, d: dict, source: str = "optimization") -> "OptimizationSpec":
        unknown = set(d) - set(OPTIMIZATION_DEFAULTS)
        if unknown:
            raise InputError(f"unknown optimization fields {sorted(unknown)} (known: {sorted(OPTIMIZATION_DEFAULTS)})",
                             source)
        d = _merge(OPTIMIZATION_DEFAULTS, d)

        def num(key, value, positive=False):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
                raise InputError(f"optimization.{key} must be a number, got {value!r}", source)
            if positive and value <= 0:
                raise InputError(f"optimization.{key} must be positive, got {value}", source)
            return float(value)

        w = d["window"]
        if not (isinstance(w, (list, tuple)) and len(w) == 2) or num("window", w[0]) >= num("window", w[1]):
            raise InputError(f"optimization.window must be [start, end] with start < end [s], got {w!r}", source)
        knots = d["knots"]
        if isinstance(knots, bool) or not isinstance(knots, int) or knots < 3:
            raise InputError(f"optimization.knots must be an integer >= 3, got {knots!r}", source)
        weights = d["weights"]
        if not isinstance(weights, dict) or set(weights) - {"activation", "tracking", "reserve", "excitation",
                                                            "tendon_force_rate"}:
            raise InputError("optimization.weights must map activation/tracking/reserve/excitation/tendon_force_rate "
                             "to numbers", source)
        for key, value in weights.items():
            if num(f"weights.{key}", value) < 0:
                raise InputError(f"optimization.weights.{key} must be >= 0, got {value}", source)
        if d["solver"] not in SOLVERS:
            raise InputError(f"optimization.solver must be one of {SOLVERS}, got {d['solver']!r}", source)
        if d["warm_start"] not in ("strategy_a", "reference"):
            raise InputError("optimization.warm_start must be 'strategy_a' or 'reference'", source)
        rl = d["reserve_limit"]
        if rl is not None and num("reserve_limit", rl) < 0:
            raise InputError("optimization.reserve_limit must be >= 0 [N m] or null (no reserves)", source)
        lo, hi = (num("activation_bounds", b) for b in d["activation_bounds"])
        if not 0 <= lo < hi <= 1:
            raise InputError(f"optimization.activation_bounds must satisfy 0 <= low < high <= 1, got {[lo, hi]}",
                             source)
        if d["tendon"] not in (None, "rigid", "elastic"):
            raise InputError(f"optimization.tendon must be null (the scenario's muscles.tendon), 'rigid' or "
                             f"'elastic', got {d['tendon']!r}", source)
        mi = d["max_iterations"]
        if isinstance(mi, bool) or not isinstance(mi, int) or mi < 1:
            raise InputError(f"optimization.max_iterations must be a positive integer, got {mi!r}", source)
        return cls(window=(float(w[0]), float(w[1])), knots=knots,
                   weights=CollocationWeights(**{k: float(v) for k, v in weights.items()}),
                   reserve_limit=None if rl is None else float(rl), solver=d["solver"],
                   tolerance=num("tolerance", d["tolerance"], positive=True), max_iterations=mi,
                   torque_scale=num("torque_scale", d["torque_scale"], positive=True), warm_start=d["warm_start"],
                   activation_bounds=(lo, hi), prescribe_tracked=bool(d["prescribe_tracked"]), tendon=d["tendon"])

    def replace(self, **changes) -> "OptimizationSpec":
        return dataclasses.replace(self, **changes)


def load_optimization_scenario(path, overrides: dict | None = None) -> tuple[Scenario, OptimizationSpec]:
    """Read a scenario with an ``optimization:`` block: (the run scenario, validated; the optimization spec).
    ``overrides`` maps dotted paths (``optimization.knots``, ``trial.end``…) to values."""
    path = Path(path)
    spec = read_yaml_mapping(path, "scenario file")
    opt = spec.pop("optimization", None) or {}
    if not isinstance(opt, dict):
        raise InputError("optimization must be a mapping", str(path))
    for dotted, value in (overrides or {}).items():
        keys = dotted.split(".")
        node = opt if keys[0] == "optimization" else spec
        keys = keys[1:] if keys[0] == "optimization" else keys
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        node[keys[-1]] = value
    scenario = scenario_from_dict(spec, path.parent, str(path))
    return scenario, OptimizationSpec.from_dict(opt, f"{path}: optimization")


@dataclass
class GaitProblem:
    """Everything built for one scenario's collocation: the program and the model pieces it was made from."""

    problem: TrapezoidalTracking
    limb: LimbPlant
    model: LimbModel
    trial: Trial
    times: np.ndarray
    dynamics: KnotDynamics
    spec: OptimizationSpec
    scenario: Scenario

    @property
    def tracked(self) -> list[str]:
        return self.dynamics.tracked


def build_gait_problem(scenario: Scenario, spec: OptimizationSpec) -> GaitProblem:
    model, trial = load_model_and_trial(scenario)
    w0, w1 = spec.window
    if w0 < trial.start - 1e-9 or w1 > trial.end + 1e-9:
        raise InputError(f"optimization.window {list(spec.window)} is outside the trial "
                         f"[{trial.start:.3f}, {trial.end:.3f}] s", scenario.source)
    description = model.description
    limb = ContinuousLimbPlant(model)
    plant = limb.plant
    grf_body = scenario.get("trial.grf_body")
    if not plant.HasBodyNamed(grf_body):
        raise InputError(f"trial.grf_body {grf_body!r} is not a body of the model", scenario.source)
    paths = MusclePaths(plant, description.muscles, limb.coupled_offsets)
    arrays = MuscleArrays.from_muscles(description.muscles)
    tracked = model.tracked_coordinates
    dyn = KnotDynamics(plant, tracked, paths=paths, arrays=arrays, grf_body=grf_body,
                       tendon=collocation_tendon(scenario, spec))
    times = np.linspace(w0, w1, spec.knots)
    q_full = plant_positions(limb, trial, trial.q(times))
    v_full = plant_velocities(limb, trial, trial.q(times, 1))
    vdot_full = plant_velocities(limb, trial, trial.q(times, 2))
    ranges = {c.name: c.range for c in description.coordinates}
    q_bounds = (np.array([ranges[c][0] for c in tracked]), np.array([ranges[c][1] for c in tracked]))
    problem = TrapezoidalTracking(
        dyn, times, q_full, v_full, vdot_full, q_full[:, dyn.qi], grf=trial.grf_at(times),
        tau_act=arrays.tau_act, tau_deact=arrays.tau_deact, weights=spec.weights,
        activation_bounds=spec.activation_bounds, reserve_bound=spec.reserve_limit, q_bounds=q_bounds,
        torque_scale=spec.torque_scale, muscles=[m.name for m in description.muscles])
    if spec.prescribe_tracked:
        problem.fix_kinematics(q_full[:, dyn.qi], v_full[:, dyn.vi], vdot_full[:, dyn.vi])
    return GaitProblem(problem=problem, limb=limb, model=model, trial=trial, times=times, dynamics=dyn, spec=spec,
                       scenario=scenario)


def collocation_tendon(scenario: Scenario, spec: OptimizationSpec) -> str:
    """The collocation's tendon model: ``optimization.tendon``, else the simulation's ``muscles.tendon``."""
    return spec.tendon or scenario.get("muscles.tendon")


def warm_start_from_log(gp: GaitProblem, log) -> None:
    """Initial guess from a strategy-A ``SimulationLog`` interpolated to the knots: q, v (plant state; the
    simulation plant is built from the same description, so its state ordering is the same), v̇ (gradient of the
    interpolated v), activations, excitations, reserve moments; for the elastic tendon F̃ᵀ = logged tendon
    force / F_max and dF̃ᵀ its gradient over the knots (the static equilibrium at the logged activations where the
    log's tendon was rigid: its force then is not an elastic tendon's)."""
    t = gp.times
    if log.time[0] > t[0] + 1e-9 or log.time[-1] < t[-1] - 1e-9:
        raise InputError(f"the strategy-A log [{log.time[0]:.3f}, {log.time[-1]:.3f}] s does not cover the window")
    interp = lambda Y: np.stack([np.interp(t, log.time, y) for y in np.asarray(Y).T], axis=1)  # noqa: E731
    nq = gp.limb.plant.num_positions()
    dyn = gp.dynamics
    q = interp(log.plant_state[:, dyn.qi])
    v = interp(log.plant_state[:, nq + dyn.vi])
    vdot = np.gradient(v, t, axis=0)
    lo, hi = gp.spec.activation_bounds
    a = np.clip(interp(log.activation), lo, hi)
    u = np.clip(interp(log.excitation), lo, hi)
    r = interp(log.reserve_moment) if gp.spec.reserve_limit is not None else np.zeros((len(t), dyn.k))
    if gp.spec.reserve_limit is not None:
        r = np.clip(r, -gp.spec.reserve_limit, gp.spec.reserve_limit)
    if gp.spec.prescribe_tracked:
        q, v, vdot = gp.problem.q_full[:, dyn.qi], gp.problem.v_full[:, dyn.vi], gp.problem.vdot_full[:, dyn.vi]
    gp.problem.set_initial_guess(q=q, v=v, vdot=vdot, a=a, u=u, r=r)
    if gp.problem.elastic:
        if gp.scenario.get("muscles.tendon") == "elastic":
            F = gp.dynamics.arrays.F_max
            order = [log.muscles.index(m) for m in gp.problem.muscles]
            ft = interp(np.asarray(log.tendon_force)[:, order]) / F[None, :]
        else:
            ft = gp.problem.equilibrium_tendon_force(a)
        gp.problem.set_initial_guess(ft=ft, dft=np.gradient(ft, t, axis=0))


def strategy_a_log(scenario: Scenario, spec: OptimizationSpec):
    """The strategy-A simulation of the same scenario, from trial start to the end of the window."""
    from drake_limb.simulation.simulate import simulate

    return simulate(scenario, end=min(spec.window[1] + 0.01, float("inf")))
