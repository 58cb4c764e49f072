"""Strategy D: per-frame EMG-assisted static optimization, and the muscle-force-driven mode it feeds (METHODS §5;
"EMG-Assisted Muscle Force Driven Finite Element Model of the Knee Joint…", Sci Rep 2020).

Step 1, ``emg_assisted_forces``: at every frame of the trial, moment arms R and rigid-tendon forces from the muscle
paths at the trial's kinematics, and the activations

    minimize Σ a_m²   subject to   Rᵀ (F_active ⊙ a + F_passive) + r = τ_ID,
    a_m ∈ [EMG_m − w, EMG_m + w] ∩ [0.02, 1] (muscles with EMG),  [0.02, 1] otherwise   (w = 0.1)

(the bounds [a_min, a_max] = ``controller.activation_bounds``, default [0.02, 1]; the cost Σ a_m^p with
``controller.so.exponent`` p, default 2; without ``controller.emg`` no EMG bands: plain minimum-effort SO).
``controller.so.passive: exclude`` sets F_passive = 0 in the SO and in the applied forces, F = F_active ⊙ a: the
fibers' passive elastic force left out, as OpenSim's (3.x) static optimization does (opensim-core issues #439,
#3910) and with it the OpenSim SO + JointReaction result for this trial (Modenese et al. 2021); a stated
modelling choice for models whose passive curves exceed in vivo passive joint moments (Silder et al. 2007;
Uhlrich et al. 2022 recalibrated the Rajagopal model's for that reason).

(``drake_limb.optimization.static_optimization``; r: heavily weighted reserves). Muscle force F = F_active ⊙ a +
F_passive.

EMG normalisation (``controller.emg.normalization``): ``trial_peak`` — each envelope divided by its own peak in the
trial (every muscle fully active at its EMG peak); ``calibrated`` — no MVC trial exists, so per channel a gain
scales the trial-peak envelope to agree best with an unconstrained minimum-effort SO (same Σa², bounds [0.02, 1],
no EMG) on the frames of a calibration window (``controller.emg.calibration_window``), then the ±w bands use the
scaled envelopes on the whole trial (``drake_limb.emg.calibration``; Lloyd & Besier 2003, Sartori et al. 2012).

Step 2, ``MuscleForceTable``: those forces F(t) drive the plant along the muscles' real paths,

    τ = Σ_m r_m(q) F_m(t),   r = −∂l_MT/∂q   (the ``MuscleSystem``'s ``moment_arms`` at the plant's state),

while the knee flexion (and hip and ankle) follow the trial through PD actuators and the other knee DOFs are free,
held by contact and ligaments (the paper's muscle-force-driven knee). On the contact knee the quadriceps end on
the free patella: their force reaches the tibia through the patellar tendon bundles, as in the paper's FE knee.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_limb.emg.calibration import ChannelEnvelopes, EmgCalibration, calibrate_gains
from drake_limb.errors import InputError
from drake_limb.muscles.contraction import MuscleArrays, rigid_tendon_force, rigid_tendon_state
from drake_limb.optimization.static_optimization import (A_MAX, A_MIN, EMG_BOUND_WIDTH, StaticOptimizationResult,
                                                         emg_bounds, static_optimization)


@dataclass(frozen=True)
class EmgAssistedForces:
    """Per frame (T rows): ``activations`` and ``muscle_forces`` [N] (T, n), ``norm_fiber_length`` (T, n),
    ``result`` (the static optimization: reserves, residuals, success per frame); ``excitations`` (T, n) the EMG
    the bounds were built from (NaN: no EMG; None without EMG); ``calibration`` (normalization="calibrated": the
    channel gains and the fit on the calibration / held-out frames; else None)."""

    activations: np.ndarray
    muscle_forces: np.ndarray
    norm_fiber_length: np.ndarray
    result: StaticOptimizationResult
    excitations: np.ndarray | None = None
    calibration: EmgCalibration | None = None


def emg_assisted_forces(paths, arrays: MuscleArrays, q: np.ndarray, v: np.ndarray, tau: np.ndarray, v_indices,
                        *, excitations: np.ndarray | None = None, bound_width: float = EMG_BOUND_WIDTH,
                        reserve_weight: float = 1.0e3, moment_arms=None, time=None, muscles=None,
                        coordinates=None, emg: ChannelEnvelopes | None = None, normalization: str = "trial_peak",
                        calibration_window=None, activation_bounds=(A_MIN, A_MAX),
                        exponent: float = 2.0, passive: bool = True,
                        activation_dynamics: bool = False) -> EmgAssistedForces:
    """Step 1 (module docstring) along rows q, v (T, nq), (T, nv) of plant positions/velocities with τ_ID (T, k)
    of the coordinates ``v_indices`` (k). ``excitations`` (T, n): the EMG envelopes, NaN columns for muscles
    without EMG (None: [0.02, 1] for all). ``moment_arms(R, q_row) -> R`` (n, nv) replaces the paths' moment arms
    with the controller's (e.g. a contact knee's through the patella track, ``knee_moment_arms``).
    ``emg`` (channel envelopes on the frames, ``emg_channel_envelopes``) replaces ``excitations``: with
    ``normalization`` "trial_peak" its trial-peak excitations; "calibrated" the gains fitted on the frames of
    ``time`` within ``calibration_window`` [t0, t1] (module docstring). ``activation_bounds`` [a_min, a_max] and
    ``exponent`` p (cost Σ a^p) apply to the SO and to the calibration's reference SO alike; ``passive`` False:
    no passive fiber force (F_passive = 0, module docstring); ``activation_dynamics``: each frame's activations
    reachable from the previous frame's under the muscles' τ_act, τ_deact (``static_optimization``; needs ``time``)."""
    a_min, a_max = (float(x) for x in activation_bounds)
    dynamics = (arrays.tau_act, arrays.tau_deact) if activation_dynamics else None
    vi = np.asarray(v_indices, dtype=int)
    R, Fa, Fp, norm_l = [], [], [], []
    for qk, vk in zip(q, v):
        geom = paths.evaluate(qk, vk)
        state = rigid_tendon_state(geom.length, geom.lengthening_speed, arrays)
        f = rigid_tendon_force(0.0, state, arrays)
        Rk = geom.moment_arms if moment_arms is None else moment_arms(geom.moment_arms, qk)
        R.append(Rk[:, vi])
        Fa.append(f.active_per_activation)
        Fp.append(f.passive if passive else np.zeros_like(f.passive))
        norm_l.append(state.norm_fiber_length)
    R, Fa, Fp = np.array(R), np.array(Fa), np.array(Fp)
    if normalization not in ("trial_peak", "calibrated"):
        raise InputError(f"controller.emg.normalization must be 'trial_peak' or 'calibrated', got {normalization!r}.")
    cal = None
    if emg is not None:
        if excitations is not None:
            raise InputError("emg_assisted_forces: pass the EMG as `excitations` or as `emg`, not both.")
        if normalization == "calibrated":
            if calibration_window is None or time is None:
                raise InputError("normalization 'calibrated' needs controller.emg.calibration_window [t0, t1] "
                                 "and the frames' times.")
            t = np.asarray(time, dtype=float)
            rows = (t >= float(calibration_window[0]) - 1e-9) & (t <= float(calibration_window[1]) + 1e-9)
            ref = static_optimization(R[rows], Fa[rows], Fp[rows], np.asarray(tau)[rows], a_min, a_max,
                                      reserve_weight=reserve_weight, time=t[rows], muscles=muscles,
                                      coordinates=coordinates, exponent=exponent,
                                      activation_dynamics=dynamics) if rows.any() else None
            cal = calibrate_gains(emg, ref.activations if ref is not None else np.zeros((0, len(emg.muscles))),
                                  calibration_window, reference_time=t[rows])
            excitations = emg.excitations(cal.gains)
        else:
            excitations = emg.excitations()
    elif normalization == "calibrated":
        raise InputError("normalization 'calibrated' needs the EMG channel envelopes (`emg`).")
    lower, upper = a_min, a_max
    if excitations is not None:
        lower, upper = emg_bounds(excitations, width=bound_width, a_min=a_min, a_max=a_max, muscles=muscles)
    so = static_optimization(R, Fa, Fp, tau, lower, upper, reserve_weight=reserve_weight, time=time,
                             muscles=muscles, coordinates=coordinates, exponent=exponent,
                             activation_dynamics=dynamics)
    return EmgAssistedForces(activations=so.activations, muscle_forces=so.muscle_forces,
                             norm_fiber_length=np.array(norm_l), result=so, excitations=excitations,
                             calibration=cal)


@TemplateSystem.define("MuscleForceTable_", T_list=(float, AutoDiffXd))
def MuscleForceTable_(T):

    class Impl(LeafSystem_[T]):
        """Inputs ``muscle_force`` F (n) [N] (e.g. a TrajectorySource of step 1's forces) and ``moment_arms``
        (n·nv, row-major, r = −∂l/∂q, the MuscleSystem's). Output ``generalized_force`` τ = Rᵀ F (nv), into the
        plant's applied generalized force. Scalar-convertible (float, AutoDiffXd)."""

        def _construct(self, *, n: int, nv: int, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._init_args = dict(n=n, nv=nv)
            self.set_name("muscle_force_table")
            self._n, self._nv = n, nv
            self._f = self.DeclareVectorInputPort("muscle_force", n)
            self._r = self.DeclareVectorInputPort("moment_arms", n * nv)
            self.DeclareVectorOutputPort("generalized_force", nv, self._calc)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, **other._init_args, converter=converter)

        def _calc(self, context, output: BasicVector):
            R = self._r.Eval(context).reshape(self._n, self._nv)
            output.SetFromVector(R.T @ self._f.Eval(context))

    return Impl


MuscleForceTable = MuscleForceTable_[None]
