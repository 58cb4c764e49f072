"""simulate(scenario) -> SimulationLog: run the diagram, watch for divergence, collect named arrays."""

from __future__ import annotations

import time as wall
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.analysis import Simulator

from drake_limb.controllers.recruitment import muscle_stress_criterion
from drake_limb.diagrams import LimbDiagram, MakeLimbDiagram
from drake_limb.errors import InputError, SimulationDivergedError
from drake_limb.simulation.metrics import rmse
from drake_limb.scenario import Scenario


@dataclass
class SimulationLog:
    """Named time series of one run. Angles in rad inside; ``summary()`` reports degrees."""

    scenario: str
    time: np.ndarray
    coordinates: list[str]
    q: np.ndarray                # (T, n_coords) model coordinates, in ``coordinates`` order
    q_reference: np.ndarray      # (T, n_coords) filtered trial coordinates
    plant_state: np.ndarray      # (T, nq + nv) the plant's [q; v] (plant order), for analyses
    tracked: list[str]
    muscles: list[str]
    activation: np.ndarray       # (T, n_muscles)
    excitation: np.ndarray
    tendon_force: np.ndarray     # [N]
    norm_fiber_length: np.ndarray
    moment_command: np.ndarray   # (T, n_tracked) [N m]
    reserve_moment: np.ndarray   # (T, n_tracked) [N m] supplied by reserve actuators
    prescribed: list[str]
    prescribed_actuation: np.ndarray  # (T, n_prescribed): PD (residual) forces/moments [N, N m]
    grf: np.ndarray              # (T, 9) applied ground force, CoP, free moment
    pcsa: np.ndarray
    body_weight: float           # [N]
    wall_time: float
    extra: dict = field(default_factory=dict)
    knee: dict = field(default_factory=dict)  # contact knee: reporter outputs and ligament forces, by name
    ground: dict = field(default_factory=dict)  # shoe contact: predicted GRF (T, 9) per plate and "total"

    def column(self, name: str) -> np.ndarray:
        return self.q[:, self.coordinates.index(name)]

    @property
    def muscle_stress(self) -> np.ndarray:
        """U(t) [Pa] (Navacchia 2019)."""
        return muscle_stress_criterion(self.tendon_force, self.pcsa)

    def tracking_rmse_deg(self) -> dict[str, float]:
        return {c: float(np.degrees(rmse(self.column(c), self.q_reference[:, self.coordinates.index(c)])))
                for c in self.tracked}

    def summary(self) -> dict:
        simulated = float(self.time[-1] - self.time[0])
        U = self.muscle_stress
        return {
            "scenario": self.scenario,
            "tracking_rmse_deg": self.tracking_rmse_deg(),
            "tracking_max_error_deg": {
                c: float(np.degrees(np.max(np.abs(self.column(c) - self.q_reference[:, self.coordinates.index(c)]))))
                for c in self.tracked},
            "simulated_time_s": simulated,
            "wall_time_s": self.wall_time,
            "wall_s_per_simulated_s": self.wall_time / simulated if simulated > 0 else None,
            "window_s": [float(self.time[0]), float(self.time[-1])],
            "peak_muscle_force_N": {m: float(np.max(self.tendon_force[:, i])) for i, m in enumerate(self.muscles)},
            "peak_muscle_force_BW": {m: float(np.max(self.tendon_force[:, i]) / self.body_weight)
                                     for i, m in enumerate(self.muscles)},
            "muscle_stress_criterion_Pa": {"peak": float(np.max(U)), "mean": float(np.mean(U))},
            "reserve_moment_Nm": {c: {"rms": float(np.sqrt(np.mean(self.reserve_moment[:, i] ** 2))),
                                      "peak": float(np.max(np.abs(self.reserve_moment[:, i]))),
                                      "rms_fraction_of_command": float(
                                          np.sqrt(np.mean(self.reserve_moment[:, i] ** 2))
                                          / max(np.sqrt(np.mean(self.moment_command[:, i] ** 2)), 1e-9))}
                                  for i, c in enumerate(self.tracked)},
            "peak_prescribed_actuation": {c: float(np.max(np.abs(self.prescribed_actuation[:, i])))
                                          for i, c in enumerate(self.prescribed)},
            "body_weight_N": self.body_weight,
            **self.extra,
        }


def _check(d: LimbDiagram, context, limit_rad: float):
    plant = d.limb.plant
    x = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(context))
    t = context.get_time()
    if not np.all(np.isfinite(x)):
        bad = [c for c in d.limb.coordinates if not np.isfinite(x[d.limb.q_index(c)])]
        raise SimulationDivergedError(
            f"simulation diverged at t = {t:.3f} s: state is NaN ({', '.join(bad) or 'velocities'}); "
            "likely cause: too large controller gains for the time step — lower the kd gains or the time step")
    ref = d.trial.q([max(t, d.trial.start)])[0]  # held at the start during the settling phase
    for c in d.tracked:
        err = x[d.limb.q_index(c)] - ref[d.trial.index(c)]
        if abs(err) > limit_rad:
            raise SimulationDivergedError(
                f"simulation diverged at t = {t:.3f} s: {c} is {np.degrees(err):+.1f} deg from the target "
                f"(limit simulation.divergence_deg = {np.degrees(limit_rad):.0f}); likely cause: the muscles "
                "cannot produce the required moment (saturated activations) or the gains are too low/high")


def simulate(scenario: Scenario, *, end: float | None = None, check_every: float = 0.01,
             diagram: LimbDiagram | None = None) -> SimulationLog:
    """Run the scenario's tracking simulation from trial start to ``end`` (default: trial end).

    ``controller.so.residual_iterations`` N > 0 (force_driven only; ignored with ``diagram``): N + 1 runs. The SO
    balances the rigid-joint inverse dynamics τ_ID, but the limb it drives has its own mechanics (a contact knee's
    force has a moment about the implant's flexion axis); what is missing or too much is carried by the PD that
    holds the tracked coordinates, u_PD. Each rerun raises the SO's target by the previous run's PD moments,
    τ_target,k+1 = τ_target,k + u_PD,k (a fixed-point iteration towards u_PD = 0, the muscles carrying the
    motion, as COMAK's simultaneous solve of muscles and secondary kinematics does); the PD residual RMS of every run
    in ``extra["so_residual_rms_Nm"]``. ``controller.so.residual_coordinates``: only
    these coordinates' residuals are fed back (null: all tracked ones). ``controller.so.residual_relaxation`` α:
    τ_target,k+1 = τ_target,k + α u_PD,k (under-relaxed fixed-point iteration; α = 1 the plain one). The iteration
    stops early when the fed-back residual (RMS over those coordinates) stops falling; the run with the smallest
    one is returned (its index in ``extra["so_residual_run"]``), so N is an upper bound."""
    n = 0 if diagram is not None else scenario.get("controller.so.residual_iterations")
    chosen = scenario.get("controller.so.residual_coordinates")
    alpha = scenario.number("controller.so.residual_relaxation")
    correction, history, best = None, [], None
    for run in range(n + 1):
        d = diagram or MakeLimbDiagram(scenario, so_moment_correction=correction)
        unknown = sorted(set(chosen or ()) - set(d.tracked)) if n else []
        if unknown:  # before the first (long) run
            raise InputError(f"controller.so.residual_coordinates: {unknown} are not tracked coordinates "
                             f"({d.tracked})", scenario.source)
        log = _simulate_once(scenario, d, end, check_every)
        if not n:
            return log
        u_pd = log.prescribed_actuation[:, [log.prescribed.index(c) for c in log.tracked]]
        history.append({c: float(np.sqrt(np.mean(u_pd[:, j] ** 2))) for j, c in enumerate(log.tracked)})
        fed_back = np.array([chosen is None or c in chosen for c in log.tracked])
        u_pd[:, ~fed_back] = 0.0
        fed = float(np.sqrt(np.mean(u_pd[:, fed_back] ** 2)))
        if best is not None and fed >= best[0]:  # the residual stopped falling: keep the best run
            break
        best = (fed, run, log)
        # (every run logs the same window at the same times, so the corrections add sample by sample)
        correction = (log.time, alpha * u_pd if correction is None else correction[1] + alpha * u_pd)
    _, run, log = best
    log.extra["so_residual_rms_Nm"] = history
    log.extra["so_residual_run"] = run
    return log


def _simulate_once(scenario: Scenario, d: LimbDiagram, end: float | None, check_every: float) -> SimulationLog:
    plant = d.limb.plant
    simulator = Simulator(d.diagram)
    context = simulator.get_mutable_context()
    t = float(d.times[0])  # trial start, or earlier by simulation.settle_s
    context.SetTime(t)
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.SetPositions(plant_context, d.q0)
    plant.SetVelocities(plant_context, d.v0)
    end = d.trial.end if end is None else min(end, d.trial.end)
    limit = np.radians(scenario.number("simulation.divergence_deg", positive=True))
    start_wall = wall.perf_counter()
    simulator.Initialize()
    while t < end - 1e-9:
        t = min(t + check_every, end)
        try:
            simulator.AdvanceTo(t)
        except RuntimeError as exc:
            raise SimulationDivergedError(f"simulation failed at t = {context.get_time():.3f} s: "
                                          f"{str(exc).splitlines()[0]}") from None
        _check(d, context, limit)
    elapsed = wall.perf_counter() - start_wall
    logs = {k: v.FindLog(context) for k, v in d.loggers.items()}
    time = logs["state"].sample_times()
    keep = time >= d.trial.start - 1e-9  # the settling phase is not part of the results
    time = time[keep]
    data = {k: v.data().T[keep] for k, v in logs.items()}
    x = data["state"]
    limb = d.limb
    coords = limb.coordinates
    q = np.stack([x[:, limb.q_index(c)] for c in coords], axis=1)
    q_trial = d.trial.q(time)
    default = plant.GetDefaultPositions()
    q_reference = np.stack([q_trial[:, d.trial.index(c)] if c in d.trial.coordinates else
                            np.full(len(time), default[limb.q_index(c)]) for c in coords], axis=1)
    return SimulationLog(
        scenario=scenario.name, time=time, coordinates=coords, q=q, q_reference=q_reference, plant_state=x,
        tracked=d.tracked,
        muscles=[m.name for m in d.model.description.muscles], activation=data["activation"],
        excitation=data["excitation"], tendon_force=data["tendon_force"],
        norm_fiber_length=data["norm_fiber_length"], moment_command=data["moment_command"],
        reserve_moment=data["reserve_moment"],
        prescribed=list(limb.prescribed), prescribed_actuation=data["prescribed_actuation"],
        grf=data["grf"], pcsa=d.model.pcsa(), body_weight=d.model.mass * 9.80665, wall_time=elapsed,
        knee={k[len("knee_"):]: v for k, v in data.items() if k.startswith("knee_")},
        ground={k[len("ground_"):]: v for k, v in data.items() if k.startswith("ground_")},
        extra={"initial_activation": dict(zip([m.name for m in d.model.description.muscles],
                                              map(float, d.initial_activation)))})
