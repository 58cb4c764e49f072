"""Scenario files: what to simulate, from which model and trial, with which controller and outputs.

A scenario is YAML; paths in it are relative to the scenario file. ``load_scenario`` checks every field and
raises an ``InputError`` naming the dotted field path (``controller.gains.knee_angle_r``) and the file.
``override`` sets any field by its dotted path (for studies).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drake_limb.errors import InputError
from drake_limb.io.yaml_file import read_yaml_mapping

# Scenario fields that are file paths (relative to the scenario file).
PATH_FIELDS = ("model", "trial.coordinates", "trial.grf", "validation.muscle_forces", "validation.emg",
               "controller.predefined.file", "controller.emg.file", "validation.knee_forces", "ground.shoe",
               "knee.contact_mesh_dir")

DEFAULTS = {
    "name": "scenario",
    "subject": {"mass": None, "height": None},
    "trial": {"start": None, "end": None, "filter_hz": 6.0, "grf_body": "calcn", "events": {}, "hold": [],
              "grf_columns": {"force": "ground_force_v", "point": "ground_force_p", "torque": "ground_torque_"}},
    "controller": {"kind": "pid_recruitment", "mode": "moment", "recruitment": "pcsa",
                   "feedforward": "inverse_dynamics", "activation_bounds": [0.02, 1.0], "gains": {},
                   "reserve_limit": 0.0, "baseline": "initial_hold",
                   # strategy C (kind: predefined_pid). coordinate: the PID-controlled coordinate (a list: one PID
                   # each, a stated extension); the model's other tracked coordinates are PD-prescribed to the trial
                   # (prescribe_gains [kp, kd]) except free_coordinates, which get no actuator and move under the
                   # muscles (predefined activations), passive forces and gravity ([]: all prescribed)
                   "coordinate": None, "prescribe_gains": [2.0e4, 2.0e2], "neural_delay_s": 0.020,
                   "free_coordinates": [],
                   "predefined": {"source": "none", "file": None, "map": None, "time_offset": 0.0,
                                  "rms_window_s": 0.1, "delay_s": 0.020},
                   # strategy B (kind: emg_trim)
                   # strategy D: normalization trial_peak | calibrated (gains fitted to a minimum-effort SO on
                   # calibration_window [t0, t1] s; drake_limb/emg/calibration.py). delay_s: electromechanical
                   # delay [s] shifting the envelopes of B and D later (0: as recorded; 0.01-0.1 s in the literature)
                   "emg": {"file": None, "map": None, "time_offset": 0.0, "normalization": "trial_peak",
                           "calibration_window": None, "delay_s": 0.0},
                   # trim integration explicit | implicit (linearly implicit, through the plant's mass matrix);
                   # bound none (no push) | activation (a + Δa in [0, 1]). controllers/emg_trim.py
                   "trim": {"stiffness": 1.0e8, "damping": 1.0e6, "integration": "explicit", "bound": "none"},
                   # strategy D (kind: emg_assisted_so; force_driven also uses prescribe_gains)
                   # exponent: p of the SO cost Σ a^p (2: minimum effort; 3: Crowninshield & Brand 1981); passive:
                   # include | exclude the fibers' passive force (controllers/force_table.py); D's SO also takes
                   # controller.activation_bounds. residual_iterations (force_driven): rerun N times with the SO's
                   # target moments raised by the PD residual the previous run needed (simulation/simulate.py), on
                   # residual_coordinates only (null: every tracked coordinate), a fraction residual_relaxation
                   # (0, 1] of it per rerun (1: the whole residual). activation_dynamics: each frame's activations
                   # within reach of the previous frame's under the muscles' time constants (Happee 1994)
                   "so": {"bound_width": 0.1, "reserve_weight": 1.0e3, "exponent": 2.0, "passive": "include",
                          "residual_iterations": 0, "residual_coordinates": None, "residual_relaxation": 1.0,
                          "activation_dynamics": False}},
    "muscles": {"activation_time_constant": 0.010, "deactivation_time_constant": 0.040, "tendon": "rigid"},
    "simulation": {"time_step": 1e-3, "log_period": 5e-3, "divergence_deg": 20.0, "settle_s": 0.0},
    "output": {"plots": True, "sto": True, "csv": True},
    # contact knee only: ligament pre-strain changes by group (e.g. {MCL: 0.05} = +5 strain points at the reference
    # pose, applied as l0 / (1 + Δ))
    # contact_mesh_dir: a folder with the knee's contact meshes at another resolution (knee.yaml's file names;
    # null: the shipped ones; drake_limb.knee.plant.with_contact_meshes, benchmarks/bench_knee_speed.py)
    # joint_damping: contact-knee coordinate -> viscous damping [N m s/rad or N s/m] replacing knee.yaml's
    # joint_damping for that coordinate ({}: the model's; benchmarks/knee_swing_event.py)
    "knee": {"prestrain_change": {}, "contact_mesh_dir": None, "joint_damping": {}},
    # ground reaction: "applied" (the measured GRF on trial.grf_body, strategy A's default) or "contact" (predicted
    # by shoe-floor contact: drake_limb/contact/shoe.py; shoe file, force plates and floor)
    # contact mode only: prescribed_gains_scale {coordinate: factor} on the model's prescribed PD gains;
    # prescribed_feedforward "none" | "inverse_dynamics" (the prescribed coordinates' ID moments fed forward)
    "ground": {"mode": "applied", "shoe": None, "plates": [], "floor": None, "friction": 0.8,
               "start_tolerance": 0.01, "prescribed_gains_scale": {}, "prescribed_feedforward": "none"},
    "validation": {"muscle_forces": None, "emg": None, "emg_map": None, "emg_time_offset": 0.0,
                   "knee_forces": None, "knee_forces_trial": None},
}


def _merge(base: dict, extra: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in (extra or {}).items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def override(spec: dict, path: str, value) -> dict:
    """Copy of ``spec`` with the field at dotted ``path`` set to ``value`` (the field must exist)."""
    spec = copy.deepcopy(spec)
    node = spec
    keys = path.split(".")
    for k in keys[:-1]:
        if not isinstance(node, dict) or k not in node:
            raise InputError(f"unknown scenario field {path!r} (no {k!r})")
        node = node[k]
    if not isinstance(node, dict) or keys[-1] not in node:
        raise InputError(f"unknown scenario field {path!r}")
    node[keys[-1]] = value
    return spec


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. ``spec`` is the full dict (defaults filled), ``base`` the scenario's folder."""

    spec: dict
    base: Path
    source: str

    def path(self, dotted: str) -> Path:
        value = self.get(dotted)
        if not isinstance(value, str):
            raise InputError(f"{dotted} must be a file path", self.source)
        p = Path(value)
        p = p if p.is_absolute() else self.base / p
        if not p.exists():
            raise InputError(f"{dotted}: file {p} not found", self.source)
        return p

    def get(self, dotted: str):
        node = self.spec
        for k in dotted.split("."):
            if not isinstance(node, dict) or k not in node:
                raise InputError(f"missing field {dotted!r}", self.source)
            node = node[k]
        return node

    def number(self, dotted: str, *, positive: bool = False, allow_none: bool = False):
        value = self.get(dotted)
        if value is None and allow_none:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            raise InputError(f"{dotted} must be a number, got {value!r}", self.source)
        if positive and value <= 0:
            raise InputError(f"{dotted} must be positive, got {value}", self.source)
        return float(value)

    def choice(self, dotted: str, options: tuple[str, ...]) -> str:
        value = self.get(dotted)
        if value not in options:
            raise InputError(f"{dotted} must be one of {options}, got {value!r}", self.source)
        return value

    @property
    def name(self) -> str:
        return str(self.spec["name"])


def scenario_from_dict(spec: dict, base: Path, source: str = "<scenario>") -> Scenario:
    if not isinstance(spec, dict):
        raise InputError("a scenario must be a mapping", source)
    unknown = set(spec) - set(DEFAULTS) - {"model"}
    if unknown:
        raise InputError(f"unknown top-level fields {sorted(unknown)} (known: {sorted(DEFAULTS) + ['model']})",
                         source)
    s = Scenario(spec=_merge(DEFAULTS, spec), base=Path(base), source=source)
    s.path("model"), s.path("trial.coordinates"), s.path("trial.grf")
    for field in ("validation.muscle_forces", "validation.emg", "validation.knee_forces"):
        if s.get(field) is not None:
            s.path(field)
    if (s.get("validation.emg") is None) != (s.get("validation.emg_map") is None):
        raise InputError("validation.emg and validation.emg_map go together", source)
    s.number("validation.emg_time_offset")
    events = s.get("trial.events")
    if not isinstance(events, dict) or not all(isinstance(v, (int, float)) for v in events.values()):
        raise InputError("trial.events must map event names to times [s]", source)
    s.number("simulation.time_step", positive=True)
    s.number("simulation.divergence_deg", positive=True)
    if s.number("simulation.settle_s") < 0:
        raise InputError("simulation.settle_s must be >= 0", source)
    if s.number("simulation.log_period", positive=True) < s.number("simulation.time_step", positive=True):
        raise InputError("simulation.log_period must be >= simulation.time_step", source)
    s.number("trial.start", allow_none=True), s.number("trial.end", allow_none=True)
    s.number("subject.mass", positive=True, allow_none=True)
    s.number("subject.height", positive=True, allow_none=True)
    if s.number("controller.reserve_limit") < 0:
        raise InputError("controller.reserve_limit must be >= 0 [N m]", source)
    s.number("muscles.activation_time_constant", positive=True)
    s.number("muscles.deactivation_time_constant", positive=True)
    s.choice("controller.kind", ("pid_recruitment", "predefined_pid", "emg_trim", "emg_assisted_so", "force_driven"))
    if s.get("controller.kind") == "emg_trim":
        s.path("controller.emg.file")
        for f in ("controller.trim.stiffness", "controller.trim.damping"):
            if s.number(f) < 0:
                raise InputError(f"{f} must be >= 0", source)
        s.choice("controller.trim.integration", ("explicit", "implicit"))
        s.choice("controller.trim.bound", ("none", "activation"))
    if s.get("controller.free_coordinates") and s.get("controller.kind") != "predefined_pid":
        raise InputError("controller.free_coordinates is a strategy-C option (kind: predefined_pid); the other "
                         "controllers track or prescribe every tracked coordinate", source)
    if s.get("controller.kind") == "predefined_pid":
        coord = s.get("controller.coordinate")
        if not (isinstance(coord, str) or (isinstance(coord, list) and coord and all(isinstance(c, str)
                                                                                  for c in coord))):
            raise InputError("controller.coordinate must name the coordinate strategy C controls (or list the "
                             "coordinates, one PID each)", source)
        free = s.get("controller.free_coordinates")
        if not (isinstance(free, list) and all(isinstance(c, str) for c in free)):
            raise InputError(f"controller.free_coordinates must be a list of tracked coordinates left free "
                             f"(e.g. [hip_flexion_r, ankle_angle_r]; [] = all prescribed), got {free!r}", source)
        if s.number("controller.neural_delay_s") < 0:
            raise InputError("controller.neural_delay_s must be >= 0", source)
        if s.choice("controller.predefined.source", ("none", "emg_rms", "cmc")) != "none":
            s.path("controller.predefined.file")
    s.choice("controller.so.passive", ("include", "exclude"))
    n_iter = s.get("controller.so.residual_iterations")
    if isinstance(n_iter, bool) or not isinstance(n_iter, int) or n_iter < 0:
        raise InputError(f"controller.so.residual_iterations must be an integer >= 0, got {n_iter!r}", source)
    chosen = s.get("controller.so.residual_coordinates")
    if chosen is not None and not (isinstance(chosen, list) and all(isinstance(c, str) for c in chosen)):
        raise InputError(f"controller.so.residual_coordinates must be a list of tracked coordinates or null, got "
                         f"{chosen!r}", source)
    if not isinstance(s.get("controller.so.activation_dynamics"), bool):
        raise InputError("controller.so.activation_dynamics must be true or false, got "
                         f"{s.get('controller.so.activation_dynamics')!r}", source)
    relax = s.number("controller.so.residual_relaxation")
    if not 0 < relax <= 1:
        raise InputError(f"controller.so.residual_relaxation must be in (0, 1] (the fraction of the PD residual added "
                         f"to the SO's target per rerun), got {relax}", source)
    if n_iter and s.get("controller.kind") != "force_driven":
        raise InputError("controller.so.residual_iterations needs controller.kind: force_driven (the SO forces "
                         "driving the limb with its tracked coordinates PD-held)", source)
    if not s.number("controller.so.exponent") > 1:
        raise InputError("controller.so.exponent (p of the static optimization's cost Σ a^p) must be > 1, e.g. 2 "
                         "(minimum effort) or 3 (Crowninshield & Brand 1981)", source)
    if s.number("controller.emg.delay_s") < 0:
        raise InputError("controller.emg.delay_s (electromechanical delay) must be >= 0 s: it shifts the EMG "
                         "envelopes later in time", source)
    if s.choice("controller.emg.normalization", ("trial_peak", "calibrated")) == "calibrated":
        if s.get("controller.kind") not in ("emg_assisted_so", "force_driven"):
            raise InputError("controller.emg.normalization: calibrated is implemented for strategy D only (kind "
                             "emg_assisted_so or force_driven)", source)
        w = s.get("controller.emg.calibration_window")
        if not (isinstance(w, list) and len(w) == 2 and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                            for x in w) and w[1] > w[0]):
            raise InputError(f"controller.emg.calibration_window must be [t0, t1] in seconds with t1 > t0 "
                             f"(normalization: calibrated), got {w!r}", source)
    changes = s.get("knee.prestrain_change")
    if not isinstance(changes, dict) or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and v > -1
                                                for v in changes.values()):
        raise InputError("knee.prestrain_change must map ligament groups to strain changes > -1", source)
    if s.get("knee.contact_mesh_dir") is not None:
        s.path("knee.contact_mesh_dir")
    damping = s.get("knee.joint_damping")
    if not isinstance(damping, dict) or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and v >= 0
                                                for v in damping.values()):
        raise InputError("knee.joint_damping must map knee coordinates to viscous damping >= 0 "
                         "(N m s/rad or N s/m)", source)
    if s.choice("ground.mode", ("applied", "contact")) == "contact":
        s.path("ground.shoe")  # the shoe file and the plates are checked where they are loaded (contact/shoe.py)
        s.choice("ground.prescribed_feedforward", ("none", "inverse_dynamics"))
        if not isinstance(s.get("ground.prescribed_gains_scale"), dict):
            raise InputError("ground.prescribed_gains_scale must map prescribed coordinates to factors > 0", source)
    if not isinstance(s.get("trial.hold"), list):
        raise InputError("trial.hold must be a list of coordinates", source)
    s.choice("muscles.tendon", ("rigid", "elastic"))
    s.choice("controller.mode", ("moment", "activation"))
    s.choice("controller.recruitment", ("pcsa", "equal"))
    s.choice("controller.feedforward", ("inverse_dynamics", "none"))
    s.choice("controller.baseline", ("initial_hold", "static_optimization"))
    gains = s.get("controller.gains")
    if s.get("controller.kind") in ("emg_trim", "emg_assisted_so", "force_driven") and gains == {}:
        gains = {"(none)": [0, 0, 0]}  # strategy B has no joint PID
    if not isinstance(gains, dict) or not gains:
        raise InputError("controller.gains must map each tracked coordinate to [kp, ki, kd]", source)
    for coord, g in gains.items():
        if not (isinstance(g, (list, tuple)) and len(g) == 3 and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and x >= 0 for x in g)):
            raise InputError(f"controller.gains.{coord} must be three non-negative numbers [kp, ki, kd], "
                             f"got {g!r}", source)
    lo, hi = s.get("controller.activation_bounds")
    if not 0 <= lo < hi <= 1:
        raise InputError(f"controller.activation_bounds must satisfy 0 <= low < high <= 1, got {[lo, hi]}", source)
    return s


def load_scenario(path, overrides: dict | None = None) -> Scenario:
    """Read and validate a scenario file; ``overrides`` maps dotted field paths to values."""
    path = Path(path)
    spec = read_yaml_mapping(path, "scenario file")
    for dotted, value in (overrides or {}).items():
        spec = override(_merge(DEFAULTS, spec), dotted, value)
    return scenario_from_dict(spec, path.parent, str(path))
