"""Stored wrapped-path geometry along two gait trials, for regression tests of the wrapping solvers.

``data/wrapping_reference.npz`` holds ``MusclePaths.evaluate`` of the wrapped muscles (lengths, dl/dv) along the IK
of DM smooth1 (DM hinge model: 7 ellipsoid + 4 cylinder wraps) and of PS ss1 (GC5 model), every second frame,
evaluated in order on one ``MusclePaths`` (each ellipsoid solve warm-started from the previous frame, as in a
simulation). All of it was computed with the L-BFGS-B ellipsoid solver of commit 743fa18, before the Newton solver
replaced it:

* ``{trial}_length_shipped``, ``{trial}_dl_dv_shipped``: that code as it was (``minimize(..., ftol=1e-11,
  gtol=1e-9)``); its tangent points stop up to a few µm short of the optimum, so its dl/dv is off by up to
  2.6e-5 m (measured against central differences of the length: the Newton solver's dl/dv agrees with those to
  < 6e-7 m at the worst frames, the shipped one differs by the 2.6e-5 m);
* ``{trial}_length``, ``{trial}_dl_dv``: the same code and objective with L-BFGS-B run to convergence (ftol 1e-16,
  gtol 1e-13, maxcor 30, maxiter 20000): the reference for the same geometry. In PS ss1 no ellipsoid wrap is
  active (the segments never cross them), so both sets there are the shipped run.

``python tests/muscles/wrapping_reference.py`` rewrites the file with the CURRENT code (both sets equal); do that only
to change the reference deliberately."""

from __future__ import annotations

from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(__file__).with_name("data") / "wrapping_reference.npz"
TRIALS = {
    "dm_smooth1": (ROOT / "models/dm_right_hinge/limb.yaml", ROOT / "models/dm_right_hinge/ik/DM_smooth1_ik.mot"),
    "ps_ss1": (ROOT / "models/gc5_ps_left/limb.yaml",
               ROOT.parent / "shared/data/grand_challenge_PS_fifth_modenese/IK/PS_ngait_og_ss1_kinematics.mot"),
}
STRIDE = 2


def trial_paths(trial: str):
    """(MusclePaths, poses (k, nq), indices of the wrapped muscles) for one of ``TRIALS``."""
    from drake_limb.io.storage import read_storage
    from drake_limb.model.limb_model import load_limb_model
    from drake_limb.muscles.paths import MusclePaths
    from drake_limb.plant.inverse_dynamics import storage_positions
    from drake_limb.plant.limb_plant import AddLimbPlant

    model, mot = TRIALS[trial]
    limb = load_limb_model(model)
    d = limb.description
    lp = AddLimbPlant(None, d, time_step=0.0, coupled_reference=limb.coupled_reference, position_limits=False)
    paths = MusclePaths(lp.plant, d.muscles, lp.coupled_offsets)
    st = read_storage(mot)
    poses = storage_positions(lp, d, st)[::STRIDE]
    wrapped = np.array([i for i, m in enumerate(d.muscles) if m.wraps])
    return paths, poses, wrapped


def evaluate_sequence(paths, poses, wrapped):
    """Lengths (k, w) and dl/dv (k, w, nv) of the wrapped muscles along ``poses``, in order."""
    out_l, out_d = [], []
    for q in poses:
        g = paths.evaluate(q)
        out_l.append(g.length[wrapped])
        out_d.append(g.dl_dv[wrapped])
    return np.array(out_l), np.array(out_d)


def main():
    arrays = {}
    for trial in TRIALS:
        paths, poses, wrapped = trial_paths(trial)
        length, dl_dv = evaluate_sequence(paths, poses, wrapped)
        arrays.update({f"{trial}_poses": poses, f"{trial}_wrapped": wrapped, f"{trial}_length": length,
                       f"{trial}_dl_dv": dl_dv, f"{trial}_length_shipped": length, f"{trial}_dl_dv_shipped": dl_dv})
        print(trial, poses.shape, length.shape)
    DATA.parent.mkdir(exist_ok=True)
    np.savez_compressed(DATA, **arrays)


if __name__ == "__main__":
    main()
