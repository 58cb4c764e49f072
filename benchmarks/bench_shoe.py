"""Cost of shoe–floor contact: wall seconds per simulated second with the measured GRF applied vs predicted by the
shoe (drake_limb/contact/shoe.py), the same scenario and window otherwise.

    python benchmarks/bench_shoe.py                       # subject01, the whole cycle
    python benchmarks/bench_shoe.py --trial ps_ss1        # PS ss1
    python benchmarks/bench_shoe.py --end 1.0 --repeats 2

``bench_shoe`` (keyword-only, returns a dict) runs ``simulate`` on the shoe scenario twice per repeat: once with
``ground.mode: applied`` (the measured GRF on the foot; the shoe bodies are not built) and once with
``ground.mode: contact``; both use the shoe scenario's gains, so only the ground differs. Wall time is the
simulation loop's (``SimulationLog.wall_time``: diagram build excluded).
"""

from __future__ import annotations

import argparse
import json
import statistics
import warnings
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCENARIOS = {"subject01": REPO / "diagrams/gait_subject01_shoe.yaml", "ps_ss1": REPO / "diagrams/gait_ps_ss1_shoe.yaml"}


def bench_shoe(*, trial: str = "subject01", end: float | None = None, repeats: int = 1) -> dict:
    from drake_limb.scenario import load_scenario
    from drake_limb.simulation.simulate import simulate

    out = {"scenario": str(SCENARIOS[trial].relative_to(REPO)), "end": end}
    for mode in ("applied", "contact"):
        runs = []
        for _ in range(repeats):
            log = simulate(load_scenario(SCENARIOS[trial], {"ground.mode": mode}), end=end)
            runs.append(log.wall_time / float(log.time[-1] - log.time[0]))
        out[f"wall_s_per_simulated_s_{mode}"] = statistics.median(runs)
        out[f"runs_{mode}"] = runs
    out["contact_cost_s_per_simulated_s"] = out["wall_s_per_simulated_s_contact"] - out["wall_s_per_simulated_s_applied"]
    out["ratio"] = out["wall_s_per_simulated_s_contact"] / out["wall_s_per_simulated_s_applied"]
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trial", choices=sorted(SCENARIOS), default="subject01")
    parser.add_argument("--end", type=float, default=None)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args(argv)
    warnings.filterwarnings("ignore", category=UserWarning)
    print(json.dumps(bench_shoe(trial=args.trial, end=args.end, repeats=args.repeats), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
