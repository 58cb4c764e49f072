"""Tibiofemoral and patellofemoral loads of a contact-knee run, and their comparison with measured knee forces.

The contact reporter gives, per compartment, the contact force on the tibial insert (patellar button) in world.
Expressed in the tibia frame, the compressive component is −F · y_T (y_T: the tibia's long axis, pointing up); the
total tibiofemoral force is the magnitude of the medial + lateral vector sum, as the instrumented tibial implant
(eTibia) reports it, and medial/lateral are their compressive components (the eTibia's medial and lateral forces).
"""

from __future__ import annotations

import numpy as np

from drake_limb.errors import InputError
from drake_limb.simulation.metrics import pearson, r_squared, rmse, time_normalize


def tibiofemoral_loads(limb, log, *, tibia_body: str = "tibia", long_axis=(0.0, 1.0, 0.0)) -> dict:
    """Time series [N]: medial, lateral (compressive), total (|F_m + F_l|), patellofemoral (|F|); tibia frame."""
    plant = limb.plant
    ctx = plant.CreateDefaultContext()
    tibia = plant.GetBodyByName(tibia_body)
    axis = np.asarray(long_axis, dtype=float)
    med, lat = np.nan_to_num(log.knee["medial_force"]), np.nan_to_num(log.knee["lateral_force"])
    out = {k: np.zeros(len(log.time)) for k in ("medial", "lateral", "total")}
    # Positions by coordinate name: the run's plant may hold more bodies than ``limb`` (a shoe's, a belt: Drake
    # orders positions by tree level, so the extra coordinates interleave with the limb's; x[:nq] would be wrong).
    q = np.tile(plant.GetPositions(ctx), (len(log.time), 1))
    for i, c in enumerate(log.coordinates):
        q[:, limb.q_index(c)] = log.q[:, i]
    for k in range(len(log.time)):
        plant.SetPositions(ctx, q[k])
        y_W = tibia.EvalPoseInWorld(ctx).rotation().matrix() @ axis
        out["medial"][k], out["lateral"][k] = -med[k] @ y_W, -lat[k] @ y_W
        out["total"][k] = np.linalg.norm(med[k] + lat[k])
    out["patellofemoral"] = np.linalg.norm(np.nan_to_num(log.knee["patellofemoral_force"]), axis=1)
    return out


def read_measured_knee_forces(path, trial: str | None = None) -> dict:
    """The Grand Challenge eTibia CSV layout (``trial, sample, F_medial_N, F_lateral_N, F_total_magnitude_N``,
    101 samples over a gait cycle); rows of ``trial`` (all rows when None)."""
    rows = [ln.split(",") for ln in open(path).read().splitlines() if ln.strip() and not ln.startswith("#")]
    header, rows = rows[0], [r for r in rows[1:] if trial is None or r[0] == trial]
    if not rows:
        raise InputError(f"no rows for trial {trial!r}", str(path))
    col = {name: i for i, name in enumerate(header)}
    for name in ("F_medial_N", "F_lateral_N", "F_total_magnitude_N"):
        if name not in col:
            raise InputError(f"missing column {name!r} (columns: {header})", str(path))
    get = lambda name: np.array([float(r[col[name]]) for r in rows])  # noqa: E731
    return {"medial": get("F_medial_N"), "lateral": get("F_lateral_N"), "total": get("F_total_magnitude_N")}


def plot_knee_forces(time, loads: dict, folder, *, measured: dict | None = None, body_weight: float = 1.0):
    """knee_forces.png: medial, lateral, total tibiofemoral and patellofemoral force [BW] over the cycle."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pct = np.linspace(0, 100, len(time))
    fig, axes = plt.subplots(1, 4, figsize=(13, 3.2), sharey=True)
    for ax, name in zip(axes, ("medial", "lateral", "total", "patellofemoral")):
        ax.plot(pct, loads[name] / body_weight, "C0", label="predicted")
        if measured and name in measured:
            ax.plot(np.linspace(0, 100, len(measured[name])), measured[name] / body_weight, "k--", label="measured")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("% of window")
    axes[0].set_ylabel("force [BW]")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    path = folder / "knee_forces.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def compare_with_measured(time, predicted: dict, measured: dict, body_weight: float) -> dict:
    """RMSE [N and BW], Pearson ρ², R² per component, both time-normalized to the measured sample count."""
    out = {}
    for name, m in measured.items():
        p = time_normalize(time, predicted[name], n=len(m))
        out[name] = {"rmse_N": rmse(p, m), "rmse_BW": rmse(p, m) / body_weight, "pearson_rho2": pearson(p, m) ** 2,
                     "r_squared": r_squared(p, m), "peak_N": float(p.max()), "measured_peak_N": float(m.max())}
    return out


def distal_translation_basis(plant, context, body, translation_v: list[int]) -> np.ndarray:
    """A (3, 3): world velocity of ``body``'s origin per unit speed of each knee translation coordinate.

    A prismatic coordinate moves its whole outboard subtree (the tibia and everything distal) by a pure
    translation a_k, so any force system F acting on that subtree has generalized force Q_k = a_k · ΣF, and
    ΣF = A⁻ᵀ Q (``subtree_force``)."""
    from pydrake.multibody.tree import JacobianWrtVariable

    W = plant.world_frame()
    J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, body.body_frame(), np.zeros(3), W, W)
    return J[:, translation_v]


def subtree_force(A: np.ndarray, Q_translation: np.ndarray) -> np.ndarray:
    """Net force ΣF [N, world] on the subtree distal to the knee translations from its generalized forces Q on
    those coordinates (rows: coordinates; extra trailing dimensions are sources): ΣF = A⁻ᵀ Q."""
    return np.linalg.solve(A.T, Q_translation)


def tibial_axis_decomposition(plant, q, v, vdot, sources: dict, *, tibia_body: str = "tibia",
                              translations=("knee_tx_l", "knee_ty_l", "knee_tz_l"), long_axis=(0.0, 1.0, 0.0),
                              joint_damping: dict | None = None) -> dict:
    """Per-source share of the compressive tibiofemoral force along the tibial axis at one sample [N].

    Newton for the subtree distal to the knee translations (tibia, foot): F_contact + Σ_s F_s = ṗ, so the
    compressive component −F_contact · y_T = Σ_s F_s · y_T − ṗ · y_T: every source's force on the tibia-side
    subtree along the tibia's long axis y_T (positive = pulls the tibia into the femur = compresses). ``sources``:
    name → generalized force (nv,) [N, N m]; gravity, the subtree's inertia (``inertia`` = −ṗ · y_T, from
    M v̇ + C(q, v) v) and the knee translations' joint damping are added here."""
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    plant.SetVelocities(ctx, v)
    tv = [plant.GetJointByName(c).velocity_start() for c in translations]
    A = distal_translation_basis(plant, ctx, plant.GetBodyByName(tibia_body), tv)
    y = plant.GetBodyByName(tibia_body).EvalPoseInWorld(ctx).rotation().matrix() @ np.asarray(long_axis, float)
    Q = dict(sources)
    Q["gravity"] = plant.CalcGravityGeneralizedForces(ctx)
    damping = np.zeros(plant.num_velocities())
    for c, b in (joint_damping or {}).items():
        if c in translations:
            damping[plant.GetJointByName(c).velocity_start()] = -b * v[plant.GetJointByName(c).velocity_start()]
    Q["joint_damping"] = damping
    M_vdot_C = plant.CalcMassMatrix(ctx) @ vdot + plant.CalcBiasTerm(ctx)
    Q["inertia"] = -M_vdot_C
    return {name: float(subtree_force(A, np.asarray(g)[tv]) @ y) for name, g in Q.items()}
