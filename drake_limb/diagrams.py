"""MakeLimbDiagram: wire plant + muscles + controller + measured ground force with DiagramBuilder.

    trial references ──► controller ──excitation──► muscles ──generalized_force──┐
          ▲               ▲  ▲ moment arms, forces, activation   ▲ plant_state   ▼
          │ desired state └──┴───────────────────────────────────┴────────── Σ ──► limb_plant
          └──────────────────────────────────────────────────────────► desired_state (PD)   │
    measured GRF ──► applied_grf ──spatial_forces──► limb_plant ◄──body_poses──────────────────┘

The controller is strategy A (``pid_recruitment``: PID + ID feedforward + group recruitment, reserves into Σ),
C (``predefined_pid``), B (``emg_trim``: EMG excitations, the length trim into Σ) or D's muscle-force-driven mode
(``force_driven``: the EMG-assisted static-optimization forces applied along the muscle paths into Σ in place of
the muscles' own force, the tracked coordinates prescribed by PD). A contact knee adds the ligament forces into Σ
and a contact reporter on the plant's contact results. Strategy D's step 1 alone is an analysis without a diagram
(``drake_limb.simulation.emg_assisted_so``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial
from scipy.optimize import lsq_linear

from drake_limb.contact.ground_reaction import AddGroundReactionReporter
from drake_limb.contact.metrics import AddKneeContactReporter
from drake_limb.contact.shoe import (SHOE_INSTANCE, ShoeBeforeFinalize, ShoeIds, check_initial_contact,
                                     ground_from_dict, load_shoe)
from drake_limb.knee.limb_knee_gait import AddKneeMomentArms, knee_moment_arms, knee_start_positions, on_patella_track
from drake_limb.controllers.emg_trim import LengthTrimController
from drake_limb.controllers.force_table import MuscleForceTable, emg_assisted_forces
from drake_limb.controllers.pid_tracking import PidRecruitmentController
from drake_limb.controllers.predefined import cmc_activations
from drake_limb.controllers.predefined_pid import PredefinedPidController
from drake_limb.controllers.recruitment import recruitment_weights
from drake_limb.emg.muscle_signals import emg_channel_envelopes, emg_excitations, emg_rms_activations
from drake_limb.errors import InputError
from drake_limb.io.yaml_file import read_yaml_mapping
from drake_limb.ligaments.description import ligament_groups
from drake_limb.ligaments.system import LigamentSystem
from drake_limb.model.limb_model import LimbModel, load_limb_model
from drake_limb.model.trial import GroundForceColumns, Trial, load_trial
from drake_limb.muscles.contraction import (MuscleArrays, elastic_tendon_equilibrium, rigid_tendon_force,
                                            rigid_tendon_state)
from drake_limb.muscles.elastic_tendon import initial_fiber_length
from drake_limb.muscles.paths import MusclePaths
from drake_limb.muscles.system import MuscleSystem
from drake_limb.plant.applied_ground_force import AppliedGroundForce
from drake_limb.plant.inverse_dynamics import inverse_dynamics, plant_positions, plant_velocities
from drake_limb.plant.limb_plant import AddLimbPlant, LimbPlant
from drake_limb.scenario import Scenario


@dataclass
class LimbDiagram:
    diagram: object
    limb: LimbPlant
    model: LimbModel
    trial: Trial
    muscles: MuscleSystem
    controller: PidRecruitmentController
    loggers: dict
    times: np.ndarray
    q0: np.ndarray
    v0: np.ndarray
    initial_activation: np.ndarray
    tau_id: np.ndarray
    tracked: list[str] = field(default_factory=list)


def _vector_source(builder, times, values, name):
    """A TrajectorySource of a (len(times), m) table, linearly interpolated."""
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(times, values.T)))
    src.set_name(name)
    return src


def initial_hold(R: np.ndarray, F_active: np.ndarray, F_passive: np.ndarray, tau: np.ndarray,
                 lower: float, upper: float, effort_weight: float = 0.1) -> np.ndarray:
    """Step 1 of Navacchia 2019: activations a(t0) whose muscle moments hold the initial posture.

    min ‖Rᵀ(F_active ⊙ a + F_passive) − τ_ID(t0)‖² + w² ‖a‖²,  lower ≤ a ≤ upper  (bounded least squares),
    with τ_ID the inverse-dynamics moments at t0 (gravity, inertia and measured ground force) [N·m].
    """
    A = np.vstack([R.T * F_active, effort_weight * np.eye(len(F_active))])
    b = np.concatenate([tau - R.T @ F_passive, np.zeros(len(F_active))])
    return lsq_linear(A, b, bounds=(lower, upper)).x


def baseline_activations(paths, arrays, q_ref, v_ref, tau_id, vi, times, lower, upper, *, elastic: bool,
                         every: float = 0.01, knee=None, limb=None):
    """A time-varying recruitment baseline: the minimum-effort activations that balance the inverse-dynamics
    moments along the reference (``initial_hold`` at every ``every`` seconds), in place of the constant
    a_m(t0) of Navacchia 2019 (stated extension; ``controller.baseline: initial_hold`` is the paper's form).
    Muscle forces per unit activation come from the rigid tendon, or for the elastic tendon from its static
    equilibrium at a = 0 and a = 1 (force-velocity left out: the feedback corrects the difference).
    """
    step = max(1, int(round(every / (times[1] - times[0]))))
    idx = np.unique(np.append(np.arange(0, len(times), step), len(times) - 1))
    q_ref, v_ref = on_patella_track(knee, limb, q_ref, v_ref)  # contact knee: patella on the controller's track
    out = []
    for k in idx:
        q = q_ref[k]
        geom = paths.evaluate(q, v_ref[k])
        if elastic:
            passive = elastic_tendon_equilibrium(0.0, geom.length, arrays).tendon_force
            active = elastic_tendon_equilibrium(1.0, geom.length, arrays).tendon_force - passive
            passive, active = np.nan_to_num(passive), np.nan_to_num(active)
        else:
            f = rigid_tendon_force(0.0, rigid_tendon_state(geom.length, geom.lengthening_speed, arrays), arrays)
            passive, active = f.passive, f.active_per_activation
        R = knee_moment_arms(knee, limb, geom.moment_arms, q)  # contact knee: through the patella track
        out.append(initial_hold(R[:, vi], active, passive, tau_id[k, vi], lower, upper))
    return times[idx], np.array(out)


def load_model_and_trial(scenario: Scenario) -> tuple[LimbModel, Trial]:
    """The scenario's limb model (scaled to the subject, muscles' activation time constants set) and trial.
    A model file with ``knee: {kind: contact}`` loads the contact knee (its secondary coordinates are free: not in
    the trial, starting at the registration pose)."""
    path = scenario.path("model")
    mass, height = scenario.number("subject.mass", allow_none=True), scenario.number("subject.height", allow_none=True)
    if (read_yaml_mapping(path, "model file").get("knee") or {}).get("kind") == "contact":
        from drake_limb.knee.limb_knee import load_contact_knee_limb
        from drake_limb.knee.plant import with_contact_meshes

        model, knee = load_contact_knee_limb(path, mass=mass, height=height)
        knee = _change_prestrain(knee, scenario.get("knee.prestrain_change"), scenario.source)
        knee = _change_joint_damping(knee, scenario.get("knee.joint_damping"), scenario.source)
        if scenario.get("knee.contact_mesh_dir") is not None:  # the implant at another mesh resolution
            knee = with_contact_meshes(knee, scenario.path("knee.contact_mesh_dir"))
        model = dataclasses.replace(model, contact_knee=knee)
        free = knee.secondary_coordinates
    else:
        model, free = load_limb_model(path, mass=mass, height=height), ()
    cols = scenario.get("trial.grf_columns")
    trial = load_trial(model.description, scenario.path("trial.coordinates"), scenario.path("trial.grf"), optional=free,
                       start=scenario.number("trial.start", allow_none=True),
                       end=scenario.number("trial.end", allow_none=True),
                       filter_hz=scenario.number("trial.filter_hz", allow_none=True),
                       grf_columns=GroundForceColumns.with_prefix(cols["force"], cols["point"], cols["torque"]))
    tau_act = scenario.number("muscles.activation_time_constant", positive=True)
    tau_deact = scenario.number("muscles.deactivation_time_constant", positive=True)
    description = dataclasses.replace(model.description, muscles=tuple(
        dataclasses.replace(m, activation_time_constant=tau_act, deactivation_time_constant=tau_deact)
        for m in model.description.muscles))
    return dataclasses.replace(model, description=description), trial


def _change_prestrain(knee, changes: dict, source: str):
    """Ligament pre-strain change Δ per group (the EMG-assisted knee paper's sensitivity study, METHODS §5): the
    strain at the reference pose l_ref/l0 − 1 becomes (1 + ε_r)(1 + Δ) − 1 ≈ ε_r + Δ with l0 → l0 / (1 + Δ)."""
    if not changes:
        return knee
    groups = ligament_groups(knee.ligaments)
    unknown = sorted(set(changes) - set(groups))
    if unknown:
        raise InputError(f"knee.prestrain_change: unknown ligament groups {unknown} (groups: {sorted(groups)})",
                         source)
    of = {name: g for g, names in groups.items() for name in names}
    ligaments = tuple(dataclasses.replace(lig, slack_length=lig.slack_length / (1.0 + changes.get(of[lig.name], 0.0)))
                      for lig in knee.ligaments)
    return dataclasses.replace(knee, ligaments=ligaments)


def _change_joint_damping(knee, damping: dict, source: str):
    """The contact knee's joint damping with ``damping`` (coordinate → N m s/rad or N s/m) replacing the model's
    values of those coordinates (knee.joint_damping; benchmarks/knee_swing_event.py)."""
    if not damping:
        return knee
    unknown = sorted(set(damping) - set(knee.joint_damping))
    if unknown:
        raise InputError(f"knee.joint_damping: unknown knee coordinates {unknown} (coordinates: "
                         f"{sorted(knee.joint_damping)})", source)
    return dataclasses.replace(knee, joint_damping={**knee.joint_damping, **{c: float(v) for c, v in damping.items()}})


def _emg_trim(builder, scenario, muscles, paths, limb, times, q_ref, v_ref, model, k):
    """Strategy B: EMG excitations feed the muscles; the length trim closes the loop (controllers/emg_trim.py).
    Returns (the trim system, the excitation port, a zero moment-command/reserve port, the total-force port)."""
    plant = limb.plant
    names = [m.name for m in model.description.muscles]
    excitation = np.nan_to_num(emg_excitations(
        times, names, scenario.path("controller.emg.file"), scenario.get("controller.emg.map"),
        time_offset=scenario.number("controller.emg.time_offset"),
        delay=scenario.number("controller.emg.delay_s")), nan=0.0)  # no EMG: passive only
    source = _vector_source(builder, times, excitation, "emg_excitation")
    builder.Connect(source.get_output_port(), muscles.GetInputPort("excitation"))
    lengths, speeds = [], []
    for qk, vk in zip(*on_patella_track(model.contact_knee, limb, q_ref, v_ref)):
        geom = paths.evaluate(qk, vk)
        lengths.append(geom.length)
        speeds.append(geom.lengthening_speed)
    reference = _vector_source(builder, times, np.hstack([lengths, speeds]), "ik_musculotendon_lengths")
    nv = plant.num_velocities()
    trim = builder.AddSystem(LengthTrimController(
        n=len(names), nv=nv, pcsa=model.pcsa(), stiffness=scenario.number("controller.trim.stiffness"),
        damping=scenario.number("controller.trim.damping"),
        integration=scenario.choice("controller.trim.integration", ("explicit", "implicit")),
        bound=scenario.choice("controller.trim.bound", ("none", "activation")),
        time_step=scenario.number("simulation.time_step", positive=True), plant=plant))
    for port in ("musculotendon_length", "musculotendon_speed", "tendon_force", "moment_arms",
                 "active_force_per_activation", "passive_force"):
        if trim.HasInputPort(port):  # (the last two: bound activation only)
            builder.Connect(muscles.GetOutputPort(port), trim.GetInputPort(port))
    if trim.HasInputPort("plant_state"):  # implicit: the mass matrix at the step's state
        builder.Connect(plant.get_state_output_port(), trim.GetInputPort("plant_state"))
    builder.Connect(reference.get_output_port(), trim.GetInputPort("reference_length"))
    zeros = builder.AddSystem(ConstantVectorSource(np.zeros(k)))
    zeros.set_name("no_joint_moment_command")
    return trim, source.get_output_port(), zeros.get_output_port(), trim.GetOutputPort("total_force")


def emg_so_inputs(scenario: Scenario, times, names) -> dict:
    """Strategy D's EMG arguments of ``emg_assisted_forces`` from ``controller.emg`` (file, map, time_offset,
    normalization trial_peak | calibrated, calibration_window), and its SO's ``controller.activation_bounds``,
    cost exponent ``controller.so.exponent``, passive fiber force ``controller.so.passive`` (include | exclude) and
    ``controller.so.activation_dynamics`` (frames bounded by the muscles' activation dynamics)."""
    so = {"activation_bounds": scenario.get("controller.activation_bounds"),
          "exponent": scenario.number("controller.so.exponent", positive=True),
          "passive": scenario.choice("controller.so.passive", ("include", "exclude")) == "include",
          "activation_dynamics": scenario.get("controller.so.activation_dynamics")}
    if scenario.get("controller.emg.file") is None:
        return so
    return {**so, "emg": emg_channel_envelopes(times, names, scenario.path("controller.emg.file"),
                                         scenario.get("controller.emg.map"),
                                         time_offset=scenario.number("controller.emg.time_offset"),
                                         delay=scenario.number("controller.emg.delay_s")),
            "normalization": scenario.get("controller.emg.normalization"),
            "calibration_window": scenario.get("controller.emg.calibration_window")}


def _force_driven(builder, scenario, muscles, paths, limb, model, times, q_ref, v_ref, tau_id, vi,
                  moment_correction=None):
    """Strategy D, step 2 (controllers/force_table.py): the EMG-assisted static optimization on this limb at the
    trial's frames (every ``simulation.log_period``; a contact knee's patella on its track and the controller's
    moment arms through it, τ_ID from this plant), its forces as a table driving ``MuscleForceTable`` along the
    muscles' real paths. ``moment_correction`` (times, (T, n_tracked)): added to τ_ID as the SO's target
    (``simulate``'s residual iterations). Returns (the force system, activation port, force port, target moment
    port, reserve port)."""
    knee = model.contact_knee
    names = [m.name for m in model.description.muscles]
    tracked = model.tracked_coordinates
    step = max(1, int(round(scenario.number("simulation.log_period", positive=True) / (times[1] - times[0]))))
    idx = np.unique(np.append(np.arange(0, len(times), step), len(times) - 1))
    q_so, v_so = on_patella_track(knee, limb, q_ref[idx], v_ref[idx])
    target = tau_id[idx][:, vi]
    if moment_correction is not None:
        t_c, correction = moment_correction
        target = target + np.column_stack([np.interp(times[idx], t_c, correction[:, j])
                                           for j in range(len(vi))])
    so = emg_assisted_forces(paths, MuscleArrays.from_muscles(model.description.muscles), q_so, v_so,
                             target, vi, **emg_so_inputs(scenario, times[idx], names),
                             bound_width=scenario.number("controller.so.bound_width"),
                             reserve_weight=scenario.number("controller.so.reserve_weight", positive=True),
                             moment_arms=lambda R, q: knee_moment_arms(knee, limb, R, q), time=times[idx],
                             muscles=names, coordinates=tracked)
    t = times[idx]
    forces = _vector_source(builder, t, so.muscle_forces, "so_muscle_force")
    activation = _vector_source(builder, t, so.activations, "so_activation")
    table = builder.AddSystem(MuscleForceTable(n=len(names), nv=limb.plant.num_velocities()))
    builder.Connect(forces.get_output_port(), table.GetInputPort("muscle_force"))
    builder.Connect(muscles.GetOutputPort("moment_arms"), table.GetInputPort("moment_arms"))  # the real paths
    builder.Connect(activation.get_output_port(), muscles.GetInputPort("excitation"))  # (fiber lengths for the log)
    moments = _vector_source(builder, t, target, "inverse_dynamics_moments")
    reserves = _vector_source(builder, t, so.result.reserves, "so_reserve_moments")
    return (table, activation.get_output_port(), forces.get_output_port(), moments.get_output_port(),
            reserves.get_output_port())


def _predefined_activations(scenario: Scenario, muscles, times, arrays, a_min) -> np.ndarray:
    """A0(t) of strategy C from ``controller.predefined`` (source: none | emg_rms | cmc)."""
    source = scenario.choice("controller.predefined.source", ("none", "emg_rms", "cmc"))
    if source == "none":
        return np.full((len(times), len(muscles)), a_min)
    file = scenario.path("controller.predefined.file")
    table = scenario.get("controller.predefined.map")
    if source == "emg_rms":
        return emg_rms_activations(times, muscles, file, table,
                                   time_offset=scenario.number("controller.predefined.time_offset"),
                                   window=scenario.number("controller.predefined.rms_window_s", positive=True),
                                   delay=scenario.number("controller.predefined.delay_s"), a_min=a_min)
    return cmc_activations(times, muscles, file, scenario.path("controller.predefined.map"), arrays.tau_act,
                           arrays.tau_deact, a_min=a_min)


def _single_coordinate_model(model: LimbModel, scenario: Scenario) -> LimbModel:
    """Strategy C controls one coordinate (``controller.coordinate``; a list of them is a stated extension); the
    model's other tracked coordinates follow the trial through PD actuators (``controller.prescribe_gains``), as in
    our swing model, except those in ``controller.free_coordinates``: neither controlled nor prescribed, they get no
    actuator (a free DOF of the plant within its range limits, not locked) and move under the muscles (their
    predefined activations), the passive forces and gravity, as in the paper's model with only the pelvis fixed."""
    coord = scenario.get("controller.coordinate")
    coords = [coord] if isinstance(coord, str) else list(coord)
    for c in coords:
        if c not in model.tracked:
            raise InputError(f"controller.coordinate {c!r} is not a tracked coordinate of the model "
                             f"({list(model.tracked)})", scenario.source)
    free = list(scenario.get("controller.free_coordinates"))
    allowed = [c for c in model.tracked if c not in coords]
    bad = [c for c in free if c not in allowed]
    if bad or len(set(free)) != len(free):
        raise InputError(f"controller.free_coordinates: {bad or free} must be distinct tracked coordinates of the "
                         f"model that strategy C does not control (allowed: {allowed})", scenario.source)
    kp, kd = scenario.get("controller.prescribe_gains")
    prescribed = {**model.prescribed, **{c: (float(kp), float(kd)) for c in allowed if c not in free}}
    return dataclasses.replace(model, tracked={c: model.tracked[c] for c in coords}, prescribed=prescribed)


def scaled_prescribed_gains(prescribed: dict, scale: dict, source: str) -> dict:
    """The prescribed coordinates' PD gains (kp, kd) times ``scale[coordinate]`` (``ground.prescribed_gains_scale``;
    contact mode only). With the ground force predicted the leg is a closed chain: a stiff PD on a coordinate that the
    trial's kinematics cannot make consistent with the floor (hip rotation/adduction, subtalar) fights the sole's grip
    and turns sub-degree inconsistencies into shear and free moment; a softer one lets the coordinate yield."""
    unknown = sorted(set(scale or {}) - set(prescribed))
    if unknown:
        raise InputError(f"ground.prescribed_gains_scale: {unknown} are not prescribed coordinates of the model "
                         f"({sorted(prescribed)})", source)
    bad = {c: f for c, f in (scale or {}).items()
           if isinstance(f, bool) or not isinstance(f, (int, float)) or not f > 0}
    if bad:
        raise InputError(f"ground.prescribed_gains_scale: factors must be numbers > 0, got {bad}", source)
    return {c: (kp * (scale or {}).get(c, 1.0), kd * (scale or {}).get(c, 1.0)) for c, (kp, kd) in prescribed.items()}


def prescribed_feedforward(plant, instance, tau_id: np.ndarray, coordinates=None) -> np.ndarray:
    """(T, n_actuators) of ``instance``: the inverse-dynamics generalized force of each PD-actuated (prescribed)
    coordinate, the feed-forward term of Drake's PD actuator u = −K_p (q − q_d) − K_d (v − v_d) + u_ff
    (``ground.prescribed_feedforward: inverse_dynamics``, contact mode). Without it a prescribed coordinate carries
    its joint moment only through a tracking error (e.g. 70 N m of hip abduction is 2° at K_p = 2e3 N m/rad); with
    the foot on the floor the leg is a closed chain whose joint moments fix the ground wrench, so a moment missing at
    hip adduction/rotation or subtalar shows up as vertical force, shear and free moment instead. ``coordinates``:
    only these joints get it (others 0), e.g. the model's prescribed ones and not strategy D's PD-held tracked ones."""
    joints = [plant.get_joint_actuator(a).joint() for a in plant.GetJointActuatorIndices(instance)]
    tau = np.asarray(tau_id, dtype=float)[:, [j.velocity_start() for j in joints]]
    if coordinates is not None:
        tau[:, [k for k, j in enumerate(joints) if j.name() not in set(coordinates)]] = 0.0
    return tau


def MakeLimbDiagram(scenario: Scenario, *, so_moment_correction=None) -> LimbDiagram:
    """Build the tracking diagram the scenario describes (strategy A, or strategy C with ``predefined_pid``).
    ``so_moment_correction``: (times, (T, n_tracked)) added to the force-driven SO's target moments."""
    model, trial = load_model_and_trial(scenario)
    dt = scenario.number("simulation.time_step", positive=True)
    kind = scenario.choice("controller.kind", ("pid_recruitment", "predefined_pid", "emg_trim", "force_driven"))
    if kind == "predefined_pid":
        model = _single_coordinate_model(model, scenario)
    tracked = model.tracked_coordinates
    gains = scenario.get("controller.gains")
    missing = [c for c in tracked if c not in gains]
    plant_prescribed = model.prescribed
    if kind == "force_driven":  # D: the tracked coordinates (knee flexion, hip, ankle) follow the trial by PD
        kp, kd = scenario.get("controller.prescribe_gains")
        plant_prescribed = {**model.prescribed, **{c: (float(kp), float(kd)) for c in tracked}}
    if missing and kind not in ("emg_trim", "force_driven"):
        raise InputError(f"controller.gains has no entry for tracked coordinates {missing}", scenario.source)
    description = model.description

    builder = DiagramBuilder()
    knee = model.contact_knee
    geometry_ids = {}
    before_finalize = knee.before_finalize(geometry_ids) if knee is not None else None
    contact = scenario.choice("ground.mode", ("applied", "contact")) == "contact"
    if contact:  # shoe-floor contact predicts the ground force (METHODS §3); the measured one is only compared
        shoe, ground, shoe_ids = load_shoe(scenario.path("ground.shoe")), ground_from_dict(
            scenario.get("ground"), scenario.source), ShoeIds()
        before_finalize = ShoeBeforeFinalize(shoe, ground, shoe_ids, then=before_finalize)
        # (the plant's gains only: the contact knee's static settle at the first frame keeps the model's)
        plant_prescribed = scaled_prescribed_gains(plant_prescribed, scenario.get("ground.prescribed_gains_scale"),
                                                   scenario.source)
    limb = AddLimbPlant(builder, description, time_step=dt, prescribed=plant_prescribed,
                        before_finalize=before_finalize, coupled_reference=model.coupled_reference)
    if contact:  # the shoe's PD-held springs are actuated joints of the shoe's model instance, not prescribed ones
        limb = dataclasses.replace(limb, prescribed=tuple(c for c in limb.prescribed
                                                          if c not in shoe_ids.spring_joints))
    plant = limb.plant
    nq, nv = plant.num_positions(), plant.num_velocities()
    paths = MusclePaths(plant, description.muscles, limb.coupled_offsets)

    times = np.arange(trial.start, trial.end + 0.5 * dt, dt)
    q_ref = plant_positions(limb, trial, trial.q(times))
    v_ref = plant_velocities(limb, trial, trial.q(times, 1))
    for c in scenario.get("trial.hold"):  # coordinates held at their value at the window's start
        q_ref[:, limb.q_index(c)] = q_ref[0, limb.q_index(c)]
        v_ref[:, limb.v_index(c)] = 0.0
    if contact:  # the shoe springs start at rest (q = 0); belts at their speed; the shoe must touch the ground
        for joint_name, speed in shoe_ids.belts.values():
            v_ref[:, limb.v_index(joint_name)] = speed
        ctx = plant.CreateDefaultContext()
        plant.SetPositions(ctx, q_ref[0])
        check_initial_contact(plant, ctx, shoe, ground, time=trial.start,
                              in_stance=bool(trial.grf_at([trial.start])[0, 1] > 1.0))
    if knee is not None:  # contact knee: the free coordinates start at their static equilibrium (knee/limb_knee_gait)
        q_ref = knee_start_positions(knee, limb, q_ref, {**model.prescribed, **{c: (2e4, 2e2) for c in tracked}})
    grf_body = scenario.get("trial.grf_body")
    if not plant.HasBodyNamed(grf_body):
        raise InputError(f"trial.grf_body {grf_body!r} is not a body of the model", scenario.source)
    tau_id = inverse_dynamics(limb, trial, times, grf_body)
    settle = scenario.number("simulation.settle_s")
    if settle > 0 and trial.start - settle < -1e-9:  # Drake's periodic (plant) updates start at t = 0
        raise InputError(f"simulation.settle_s = {settle} s would start before t = 0 (trial.start = {trial.start} s), "
                         "where the discrete plant does not step: shorten the settling phase or start the window "
                         "later", scenario.source)
    if settle > 0:
        # A settling phase before the window: every reference held at its first value (zero speed), the ground
        # force and feedforward too, so that free coordinates (a contact knee's) find their equilibrium first.
        lead = np.arange(trial.start - settle, trial.start - 0.5 * dt, dt)
        times = np.concatenate([lead, times])
        q_ref = np.vstack([np.tile(q_ref[0], (len(lead), 1)), q_ref])
        v_ref = np.vstack([np.zeros((len(lead), nv)), v_ref])
        tau_id = np.vstack([np.tile(tau_id[0], (len(lead), 1)), tau_id])
    qi = np.array([limb.q_index(c) for c in tracked])
    vi = np.array([limb.v_index(c) for c in tracked])

    # Step 1: the initial hold (rigid-tendon forces also for the elastic tendon: a stated approximation at t0).
    lo, hi = scenario.get("controller.activation_bounds")
    arrays = MuscleArrays.from_muscles(description.muscles)
    geom = paths.evaluate(q_ref[0], v_ref[0])
    state = rigid_tendon_state(geom.length, geom.lengthening_speed, arrays)
    forces = rigid_tendon_force(0.0, state, arrays)
    R0 = knee_moment_arms(knee, limb, geom.moment_arms, q_ref[0])  # contact knee: through the patella track
    a0 = initial_hold(R0[:, vi], forces.active_per_activation, forces.passive, tau_id[0, vi], lo, hi)
    tendon = scenario.choice("muscles.tendon", ("rigid", "elastic"))
    if scenario.choice("controller.baseline", ("initial_hold", "static_optimization")) == "initial_hold":
        base_times, baseline = times[[0, -1]], np.vstack([a0, a0])  # Navacchia 2019: a_m(t0) throughout
    else:
        base_times, baseline = baseline_activations(paths, arrays, q_ref, v_ref, tau_id, vi, times, lo, hi,
                                                    elastic=tendon == "elastic", knee=knee, limb=limb)
        a0 = baseline[0]
    geom = paths.evaluate(q_ref[0], v_ref[0])  # (the baseline loop moved the paths' configuration)
    fiber0 = initial_fiber_length(a0, geom.length, arrays) if tendon == "elastic" else None
    muscles = builder.AddSystem(MuscleSystem(paths, nq=nq, nv=nv, time_step=dt, initial_activation=a0,
                                             tendon=tendon, initial_fiber_length=fiber0))
    W = recruitment_weights([m.name for m in description.muscles], tracked, model.tracked, model.pcsa(),
                            scenario.choice("controller.recruitment", ("pcsa", "equal")))
    state_port = plant.get_state_output_port()
    builder.Connect(state_port, muscles.GetInputPort("plant_state"))
    generalized = [muscles.GetOutputPort("generalized_force")]  # summed into the plant's applied generalized force
    desired = _vector_source(builder, times, np.hstack([q_ref[:, qi], v_ref[:, vi]]), "tracked_reference")
    if kind == "pid_recruitment":
        controller = builder.AddSystem(PidRecruitmentController(
            nq=nq, nv=nv, q_indices=qi, v_indices=vi, gains=np.array([gains[c] for c in tracked], dtype=float),
            W=W, time_step=dt, tau_act=arrays.tau_act, tau_deact=arrays.tau_deact,
            mode=scenario.get("controller.mode"), a_min=lo, a_max=hi,
            reserve_limit=scenario.number("controller.reserve_limit")))
        feedforward = tau_id[:, vi] if scenario.get("controller.feedforward") == "inverse_dynamics" else \
            np.zeros((len(times), len(vi)))
        ff = _vector_source(builder, times, feedforward, "feedforward_moments")
        builder.Connect(ff.get_output_port(), controller.GetInputPort("feedforward"))
        base = _vector_source(builder, base_times, baseline, "baseline_activation")
        builder.Connect(base.get_output_port(), controller.GetInputPort("baseline_activation"))
        for name in ("active_force_per_activation", "passive_force"):
            builder.Connect(muscles.GetOutputPort(name), controller.GetInputPort(name))
        builder.Connect(AddKneeMomentArms(builder, knee, limb, muscles.GetOutputPort("moment_arms"), state_port),
                        controller.GetInputPort("moment_arms"))  # through the patella track (contact knee)
        generalized.append(controller.GetOutputPort("reserve_generalized_force"))
        moment_port = controller.GetOutputPort("moment_command")
        reserve_port = controller.GetOutputPort("reserve_moment")
    elif kind == "emg_trim":
        controller, excitation_port, moment_port, force_port = _emg_trim(
            builder, scenario, muscles, paths, limb, times, q_ref, v_ref, model, len(tracked))
        reserve_port = moment_port
        generalized.append(controller.GetOutputPort("generalized_force"))
    elif kind == "force_driven":
        controller, excitation_port, force_port, moment_port, reserve_port = _force_driven(
            builder, scenario, muscles, paths, limb, model, times, q_ref, v_ref, tau_id, vi, so_moment_correction)
        generalized = [controller.GetOutputPort("generalized_force")]  # in place of the muscles' own force
    else:
        controller = builder.AddSystem(PredefinedPidController(
            nq=nq, nv=nv, q_index=qi, gains=[gains[c] for c in tracked], W_column=W, time_step=dt,
            tau_act=arrays.tau_act, tau_deact=arrays.tau_deact,
            neural_delay=scenario.number("controller.neural_delay_s"), a_min=lo))
        predefined = _predefined_activations(scenario, [m.name for m in description.muscles], times, arrays, lo)
        builder.Connect(_vector_source(builder, times, predefined, "predefined_activation").get_output_port(),
                        controller.GetInputPort("predefined_activation"))
        zeros = builder.AddSystem(ConstantVectorSource(np.zeros(len(tracked))))
        zeros.set_name("no_joint_moment_command")
        moment_port = reserve_port = zeros.get_output_port()
    activation_port = excitation_port if kind == "force_driven" else muscles.GetOutputPort("activation")
    if kind not in ("emg_trim", "force_driven"):
        force_port = muscles.GetOutputPort("tendon_force")
        excitation_port = controller.GetOutputPort("excitation")
        builder.Connect(state_port, controller.GetInputPort("plant_state"))
        builder.Connect(desired.get_output_port(), controller.GetInputPort("desired_state"))
        builder.Connect(controller.GetOutputPort("excitation"), muscles.GetInputPort("excitation"))
        builder.Connect(muscles.GetOutputPort("activation"), controller.GetInputPort("activation"))

    knee_ports = {}
    if knee is not None:
        ligaments = builder.AddSystem(LigamentSystem(plant, knee.ligaments))
        builder.Connect(state_port, ligaments.get_plant_state_input_port())
        generalized.append(ligaments.GetOutputPort("generalized_force"))
        reporter = AddKneeContactReporter(builder, plant, knee.compartments, geometry_ids)
        knee_ports = {name: reporter.GetOutputPort(name) for name in
                      ("medial_force", "lateral_force", "patellofemoral_force", "contact_area", "peak_pressure")}
        knee_ports["ligament_force"] = ligaments.GetOutputPort("force")
    total = builder.AddSystem(Adder(len(generalized), nv))
    total.set_name("applied_generalized_forces")
    for i, port in enumerate(generalized):
        builder.Connect(port, total.get_input_port(i))
    builder.Connect(total.get_output_port(), plant.get_applied_generalized_force_input_port())
    pq = np.array([limb.q_index(c) for c in limb.prescribed], dtype=int)
    pv = np.array([limb.v_index(c) for c in limb.prescribed], dtype=int)
    if len(pq):  # (a model may prescribe nothing: the squat-to-stand model is rooted at a welded foot)
        prescribed = _vector_source(builder, times, np.hstack([q_ref[:, pq], v_ref[:, pv]]), "prescribed_reference")
        builder.Connect(prescribed.get_output_port(), plant.get_desired_state_input_port(limb.model_instance))
    in_window = (trial.grf_time > trial.start) & (trial.grf_time <= trial.end + 0.05)
    grf_t = np.concatenate([[times[0]], trial.grf_time[in_window]])
    grf_v = np.vstack([trial.grf_at(trial.start), trial.grf[in_window]])  # held before the window (settling)
    grf = _vector_source(builder, grf_t, grf_v, "measured_grf")
    ground_ports = {}
    if contact:
        shoe_instance = plant.GetModelInstanceByName(SHOE_INSTANCE)
        springs = builder.AddSystem(ConstantVectorSource(np.zeros(2 * plant.num_actuated_dofs(shoe_instance))))
        springs.set_name("shoe_springs_at_rest")
        builder.Connect(springs.get_output_port(), plant.get_desired_state_input_port(shoe_instance))
        reporter = AddGroundReactionReporter(builder, plant, ground, shoe_ids)
        ground_ports = {name: reporter.GetOutputPort(f"grf_{name}") for name in reporter.plates + ["total"]}
        if scenario.choice("ground.prescribed_feedforward", ("none", "inverse_dynamics")) == "inverse_dynamics":
            ff_table = prescribed_feedforward(plant, limb.model_instance, tau_id, model.prescribed)
            ff = _vector_source(builder, times, ff_table, "prescribed_feedforward")
            builder.Connect(ff.get_output_port(), plant.get_actuation_input_port(limb.model_instance))
    else:
        applied = builder.AddSystem(AppliedGroundForce(plant, grf_body))
        builder.Connect(grf.get_output_port(), applied.GetInputPort("grf"))
        builder.Connect(plant.get_body_poses_output_port(), applied.GetInputPort("body_poses"))
        builder.Connect(applied.GetOutputPort("spatial_forces"), plant.get_applied_spatial_force_input_port())

    # Logging at every step would make every system evaluate twice per step (publish after the update).
    log_period = scenario.number("simulation.log_period", positive=True)
    loggers = {
        "state": LogVectorOutput(state_port, builder, log_period),
        "activation": LogVectorOutput(activation_port, builder, log_period),
        "tendon_force": LogVectorOutput(force_port, builder, log_period),
        "norm_fiber_length": LogVectorOutput(muscles.GetOutputPort("norm_fiber_length"), builder, log_period),
        "excitation": LogVectorOutput(excitation_port, builder, log_period),
        "moment_command": LogVectorOutput(moment_port, builder, log_period),
        "reserve_moment": LogVectorOutput(reserve_port, builder, log_period),
        "prescribed_actuation": LogVectorOutput(plant.get_net_actuation_output_port(limb.model_instance),
                                                builder, log_period),
        "grf": LogVectorOutput(grf.get_output_port(), builder, log_period),
        **{f"knee_{name}": LogVectorOutput(port, builder, log_period) for name, port in knee_ports.items()},
        **{f"ground_{name}": LogVectorOutput(port, builder, log_period) for name, port in ground_ports.items()},
    }
    diagram = builder.Build()
    diagram.set_name(f"limb_diagram_{scenario.name}")
    return LimbDiagram(diagram=diagram, limb=limb, model=model, trial=trial, muscles=muscles,
                       controller=controller, loggers=loggers, times=times, q0=q_ref[0], v0=v_ref[0],
                       initial_activation=a0, tau_id=tau_id, tracked=tracked)
