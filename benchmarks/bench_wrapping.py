"""Cost of one MusclePaths.evaluate with and without wrapping surfaces (Rajagopal 2016 cylinders, Lenhart 2015
ellipsoids; hip muscles on pelvis + femur), and on the DM hinge limb (19 muscles, 7 wrapping ellipsoids, 4
cylinders) along consecutive IK poses of DM smooth1. Run: python benchmarks/bench_wrapping.py"""

import dataclasses
import time

import numpy as np

from pathlib import Path

from drake_limb.io.osim import read_osim
from drake_limb.io.storage import read_storage
from drake_limb.model.limb_model import load_limb_model
from drake_limb.muscles.paths import MusclePaths
from drake_limb.plant.inverse_dynamics import storage_positions
from drake_limb.plant.limb_plant import AddLimbPlant

CASES = {
    "rajagopal2016 (9 cylinder-wrapped)": ("/work/shared/data/rajagopal2016_walk_emg/models/Rajagopal2016.osim",
                                           ["glmax1_r", "glmax2_r", "glmax3_r", "psoas_r", "iliacus_r", "addlong_r",
                                            "addbrev_r", "addmagProx_r", "addmagDist_r"]),
    "lenhart2015 (6 ellipsoid-wrapped)": ("/work/shared/data/opensim_jam_lenhart2015_knee/lenhart2015.osim",
                                          ["glmax1_r", "glmax2_r", "glmax3_r", "iliacus_r", "pect_r", "psoas_r"]),
}


def bench(paths, poses, repeat=3):
    best = np.inf
    for _ in range(repeat):
        paths._last = None
        t = time.perf_counter()
        for q in poses:
            paths.evaluate(q)
        best = min(best, (time.perf_counter() - t) / len(poses))
    return best


ROOT = Path(__file__).resolve().parents[1]


def dm_case(n_poses=120):
    """DM hinge limb along the first ``n_poses`` frames of the smooth1 IK (120 Hz): all 19 muscles."""
    limb = load_limb_model(ROOT / "models/dm_right_hinge/limb.yaml")
    d = limb.description
    lp = AddLimbPlant(None, d, time_step=0.0, coupled_reference=limb.coupled_reference, position_limits=False)
    st = read_storage(ROOT / "models/dm_right_hinge/ik/DM_smooth1_ik.mot")
    poses = list(storage_positions(lp, d, st)[:n_poses])
    wrapped = MusclePaths(lp.plant, d.muscles, lp.coupled_offsets)
    cylinders = MusclePaths(lp.plant, tuple(dataclasses.replace(m, wraps=tuple(w for w in m.wraps
                                                                               if w.kind == "cylinder"))
                                            for m in d.muscles), lp.coupled_offsets)
    wrapped.evaluate(poses[0]), cylinders.evaluate(poses[0])  # set-up on first use
    t_w = bench(wrapped, poses[1:], repeat=1)
    t_c = bench(cylinders, poses[1:], repeat=1)
    print(f"dm_right_hinge (7 ellipsoid + 4 cylinder wraps, {n_poses - 1} consecutive IK poses of smooth1): "
          f"cylinders only {t_c * 1e3:.3f} ms, all wraps {t_w * 1e3:.3f} ms per evaluate")


def main():
    import argparse

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--dm-poses", type=int, default=120, help="consecutive DM IK frames (default 120)")
    dm_case(parser.parse_args().dm_poses)
    for label, (path, muscles) in CASES.items():
        d = read_osim(path, body_map={"pelvis": "pelvis", "femur_r": "femur_r"}, muscles=muscles)
        lp = AddLimbPlant(None, d, time_step=0.0)
        hip = [lp.q_index(c.name) for c in d.coordinates if c.name.startswith("hip")]
        t = np.linspace(0, 1, 200)
        poses = []
        for s in t:  # a smooth gait-like hip motion (successive poses close, as in a simulation or a time series)
            q = np.zeros(lp.plant.num_positions())
            q[hip] = [0.6 * np.sin(2 * np.pi * s) + 0.3, 0.15 * np.sin(4 * np.pi * s), 0.2 * np.cos(2 * np.pi * s)]
            poses.append(q)
        wrapped = MusclePaths(lp.plant, d.muscles, lp.coupled_offsets)
        straight = MusclePaths(lp.plant, tuple(dataclasses.replace(m, wraps=()) for m in d.muscles))
        t_w, t_s = bench(wrapped, poses), bench(straight, poses)
        rng = np.random.default_rng(0)
        scattered = [p + np.r_[np.zeros(len(p))] for p in poses]
        for p in scattered:
            p[hip] = rng.uniform([-0.4, -0.5, -0.5], [1.6, 0.3, 0.5])
        t_r = bench(wrapped, scattered, repeat=1)
        print(f"{label}: straight {t_s * 1e3:.3f} ms, wrapped {t_w * 1e3:.3f} ms per evaluate (smooth motion), "
              f"{t_r * 1e3:.3f} ms (random poses)")


if __name__ == "__main__":
    main()
