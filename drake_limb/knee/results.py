"""Run a ``KneeRig`` and collect its outputs as named arrays (``KneeFlexionResult``); the static force balance.

Sign conventions (DM.osim coordinates, right knee; world = femur_r frame: +x anterior, +y superior, +z lateral):

* tibia in femur (``knee_r``): flexion ``knee_flex_r`` (+ flexion); varus/valgus ``knee_add_r`` (+ adduction =
  varus); internal/external rotation ``knee_rot_r`` (+ internal: the tibia's anterior axis turns medially);
  translations of the tibia origin in the femur's knee frame: AP ``knee_tx_r`` (+ anterior), SI ``knee_ty_r``
  (+ superior), ML ``knee_tz_r`` (+ lateral);
* patella in femur (``pf_r``): flexion ``pf_flex_r``, rotation ``pf_rot_r`` (about the AP axis), tilt ``pf_tilt_r``
  (about the SI axis), shift ``pf_tz_r`` (+ lateral).

Contact centres of pressure are also given in the tibia frame (AP x: femoral rollback is a decrease).
Penetration is ESTIMATED from the peak pressure: the compliant layers are 5 mm thick with interior vertices at
mid-depth, so Drake's pressure reaches E at 2.5 mm: δ ≈ 2.5 mm · p_max / E (exact for a flat layer).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator

from drake_limb.contact.metrics import compartment_contact
from drake_limb.errors import SimulationDivergedError
from drake_limb.knee.rig import KneeRig
from drake_limb.ligaments.description import ligament_groups

COMPARTMENTS = ("medial", "lateral", "patellofemoral")
HALF_LAYER = 0.0025  # m, depth at which the pressure field reaches E (PROVENANCE.md)
SECONDARY = {  # output name -> (coordinate, scale, unit)
    "tibial_rotation_deg": ("knee_rot_r", np.degrees(1.0), "deg"),
    "varus_deg": ("knee_add_r", np.degrees(1.0), "deg"),
    "anterior_mm": ("knee_tx_r", 1e3, "mm"),
    "superior_mm": ("knee_ty_r", 1e3, "mm"),
    "lateral_mm": ("knee_tz_r", 1e3, "mm"),
    "patellar_flexion_deg": ("pf_flex_r", np.degrees(1.0), "deg"),
    "patellar_rotation_deg": ("pf_rot_r", np.degrees(1.0), "deg"),
    "patellar_tilt_deg": ("pf_tilt_r", np.degrees(1.0), "deg"),
    "patellar_shift_mm": ("pf_tz_r", 1e3, "mm"),
}


@dataclass
class KneeFlexionResult:
    """Samples of a rig run. Arrays have one row per sample time ``time`` [s].

    ``q`` (n, 12) coordinates [rad, m] in ``coordinates`` order; ``flexion_deg``; ``secondary`` (SECONDARY names →
    (n,)); ``contact_force`` compartment → (n, 3) force on the insert / button [N, world]; ``contact_cop``
    compartment → (n, 3) [m, world] (NaN out of contact); ``contact_cop_tibia`` medial/lateral → (n, 3) [m, tibia
    frame]; ``contact_area`` [m²], ``peak_pressure`` [Pa], ``penetration`` [m] (estimate) compartment → (n,);
    ``ligament_force`` (n, n_lig) [N], ``ligament_names``; ``wall_time`` [s] of the simulation loop."""

    time: np.ndarray
    coordinates: tuple[str, ...]
    q: np.ndarray
    flexion_deg: np.ndarray
    secondary: dict
    contact_force: dict
    contact_cop: dict
    contact_cop_tibia: dict
    contact_area: dict
    peak_pressure: dict
    penetration: dict
    ligament_force: np.ndarray
    ligament_names: tuple[str, ...]
    wall_time: float
    time_step: float
    extra: dict = field(default_factory=dict)

    def ligament_group_force(self, level: str = "ligament") -> dict[str, np.ndarray]:
        """Summed bundle tension per ligament group (``ligament_groups``) → (n,) [N]."""
        index = {n: i for i, n in enumerate(self.ligament_names)}
        return {g: self.ligament_force[:, [index[n] for n in names]].sum(axis=1)
                for g, names in ligament_groups(self.ligament_names, level).items()}

    def at_flexion(self, angles_deg) -> dict[str, np.ndarray]:
        """Secondary kinematics, compartment force magnitudes and peak pressures interpolated at ``angles_deg`` over
        the flexion ramp (samples from ``extra["ramp_start"]`` on: the end of the settle hold)."""
        angles = np.atleast_1d(np.asarray(angles_deg, dtype=float))
        keep = self.time >= self.extra.get("ramp_start", 0.0) - 1e-9
        f = self.flexion_deg[keep]
        order = np.flatnonzero(keep)[np.argsort(f, kind="stable")]
        f_sorted = self.flexion_deg[order]
        out = {"flexion_deg": angles}
        series = dict(self.secondary)
        for c in COMPARTMENTS:
            series[f"{c}_force_N"] = np.linalg.norm(self.contact_force[c], axis=1)
            series[f"{c}_peak_pressure_MPa"] = self.peak_pressure[c] / 1e6
        for c in ("medial", "lateral"):
            series[f"{c}_cop_ap_mm"] = self.contact_cop_tibia[c][:, 0] * 1e3
        for name, y in series.items():
            out[name] = np.interp(angles, f_sorted, np.asarray(y)[order])
        return out


def _penetration(peak, modulus):
    return HALF_LAYER * np.asarray(peak) / modulus


def simulate_knee(rig: KneeRig, *, duration: float | None = None, sample_period: float = 0.01,
                  realtime_check=True) -> KneeFlexionResult:
    """Simulate ``rig`` from DM.osim's default pose for ``duration`` (default: the whole schedule), sampling
    every ``sample_period``. Raises SimulationDivergedError on a non-finite state."""
    duration = rig.duration if duration is None else float(duration)
    plant = rig.plant
    simulator = Simulator(rig.diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyContextFromRoot(context)
    lig_context = rig.ligaments.GetMyContextFromRoot(context)
    simulator.Initialize()
    tibia = plant.GetBodyByName(rig.model.tibia_body)
    modulus = {c: min(rig.model.geometry(p[0]).hydroelastic_modulus for p in rig.model.compartments[c])
               for c in COMPARTMENTS}
    times = np.arange(0.0, duration + 0.5 * sample_period, sample_period)
    rows = {k: [] for k in ("q", "lig")}
    contact = {c: [] for c in COMPARTMENTS}
    cop_tibia = {"medial": [], "lateral": []}
    wall = 0.0
    for t in times:
        if t > 0:
            t0 = time.perf_counter()
            simulator.AdvanceTo(t)
            wall += time.perf_counter() - t0
        q = plant.GetPositions(plant_context)
        if not np.all(np.isfinite(q)):
            raise SimulationDivergedError(f"knee rig: non-finite coordinates at t = {t:.4f} s")
        rows["q"].append(q.copy())
        rows["lig"].append(np.asarray(rig.ligaments.GetOutputPort("force").Eval(lig_context)).copy())
        results = plant.get_contact_results_output_port().Eval(plant_context)
        X_TW = plant.EvalBodyPoseInWorld(plant_context, tibia).inverse()
        for c in COMPARTMENTS:
            m = compartment_contact(results, rig.pairs[c])
            contact[c].append(m)
            if c in cop_tibia:
                cop_tibia[c].append(X_TW.multiply(m.cop_W) if np.all(np.isfinite(m.cop_W)) else np.full(3, np.nan))
    q = np.array(rows["q"])
    coords = rig.model.coordinates
    idx = {c: rig.q_index(c) for c in coords}
    q_named = np.stack([q[:, idx[c]] for c in coords], axis=1)
    secondary = {name: q[:, idx[coord]] * scale for name, (coord, scale, _) in SECONDARY.items()}
    peak = {c: np.array([m.peak_pressure for m in contact[c]]) for c in COMPARTMENTS}
    return KneeFlexionResult(
        time=times, coordinates=coords, q=q_named, flexion_deg=np.degrees(q[:, idx[rig.model.flexion_coordinate]]),
        secondary=secondary,
        contact_force={c: np.array([m.force_W for m in contact[c]]) for c in COMPARTMENTS},
        contact_cop={c: np.array([m.cop_W for m in contact[c]]) for c in COMPARTMENTS},
        contact_cop_tibia={c: np.array(v) for c, v in cop_tibia.items()},
        contact_area={c: np.array([m.area for m in contact[c]]) for c in COMPARTMENTS},
        peak_pressure=peak, penetration={c: _penetration(peak[c], modulus[c]) for c in COMPARTMENTS},
        ligament_force=np.array(rows["lig"]), ligament_names=tuple(l.name for l in rig.model.ligaments),
        wall_time=wall, time_step=rig.time_step,
        extra={"simulator": simulator, "ramp_start": float(rig.schedule[0][1]) if len(rig.schedule[0]) > 2 else 0.0})


@dataclass
class ForceBalance:
    """Generalized forces (nv,) at one state, by source; ``residual`` = Σ sources (= M v̇ + C v ≈ 0 at rest)."""

    terms: dict
    coordinates: tuple[str, ...]  # velocity order

    @property
    def residual(self) -> np.ndarray:
        return sum(self.terms.values())

    def component(self, coordinate: str) -> dict:
        k = self.coordinates.index(coordinate)
        return {name: float(v[k]) for name, v in self.terms.items()}


def force_balance(rig: KneeRig, context) -> ForceBalance:
    """Every generalized force acting on the plant at the state in ``context`` (the rig's root context):

    gravity, ligaments (LigamentSystem output), external spatial forces (quadriceps, tibial load: Jᵀ F at their
    points), hydroelastic contact (F_Ac_W on geometry M's body at the contact-surface centroid, −F_Ac_W on N's:
    Jᵀ F), the PD actuator (B u, plant's net actuation) and joint damping (−d v). The sum is M v̇ + C(q, v) v,
    ≈ 0 at rest. The translational knee components (knee_tx/ty/tz_r) are the net force on the tibia (plus the
    1e-5 kg links) in the femur frame: no joint reaction enters them."""
    plant = rig.plant
    pc = plant.GetMyContextFromRoot(context)
    world = plant.world_frame()
    nv = plant.num_velocities()

    def jt(body, p_BoBq_B, F_W):
        J = plant.CalcJacobianTranslationalVelocity(pc, JacobianWrtVariable.kV, body.body_frame(),
                                                    np.asarray(p_BoBq_B, dtype=float), world, world)
        return J.T @ np.asarray(F_W, dtype=float)

    def jt_spatial(body, p_BoBq_B, spatial):
        J = plant.CalcJacobianSpatialVelocity(pc, JacobianWrtVariable.kV, body.body_frame(),
                                              np.asarray(p_BoBq_B, dtype=float), world, world)
        return J.T @ np.concatenate([spatial.rotational(), spatial.translational()])

    terms = {"gravity": plant.CalcGravityGeneralizedForces(pc)}
    terms["ligaments"] = np.asarray(rig.ligaments.GetOutputPort("generalized_force").Eval(
        rig.ligaments.GetMyContextFromRoot(context)))
    external = np.zeros(nv)
    for f in rig.loads.get_output_port(0).Eval(rig.loads.GetMyContextFromRoot(context)):
        external += jt_spatial(plant.get_body(f.body_index), f.p_BoBq_B, f.F_Bq_W)
    terms["external"] = external
    inspector = rig.knee.scene_graph.model_inspector()
    results = plant.get_contact_results_output_port().Eval(pc)
    contact = np.zeros(nv)
    for k in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(k)
        s = info.contact_surface()
        p_WC = s.centroid()
        F = info.F_Ac_W()
        for gid, sign in ((s.id_M(), 1.0), (s.id_N(), -1.0)):
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
            X_WB = plant.EvalBodyPoseInWorld(pc, body)
            p_BC = X_WB.inverse().multiply(p_WC)
            contact += sign * jt_spatial(body, p_BC, F)
    for k in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(k)
        for body_index, sign in ((info.bodyA_index(), -1.0), (info.bodyB_index(), 1.0)):
            body = plant.get_body(body_index)
            p_BC = plant.EvalBodyPoseInWorld(pc, body).inverse().multiply(info.contact_point())
            contact += sign * jt(body, p_BC, info.contact_force())
    terms["contact"] = contact
    u = plant.get_net_actuation_output_port().Eval(pc)
    terms["actuator"] = plant.MakeActuationMatrix() @ np.asarray(u)
    damping = np.zeros(nv)
    v = plant.GetVelocities(pc)
    for c in rig.model.coordinates:
        j = plant.GetJointByName(c)
        damping[j.velocity_start()] = -j.GetDampingVector(pc)[0] * v[j.velocity_start()] \
            if hasattr(j, "GetDampingVector") else -j.default_damping() * v[j.velocity_start()]
    terms["damping"] = damping
    names = [""] * nv
    for c in rig.model.coordinates:
        names[plant.GetJointByName(c).velocity_start()] = c
    for i in range(nv):
        names[i] = names[i] or f"v{i}"
    return ForceBalance(terms=terms, coordinates=tuple(names))
