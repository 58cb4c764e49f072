"""The two knee parameter sets on the same trial (Navacchia's S1/S2 comparison): the Grand Challenge DM implant knee
(``diagrams/gait_ps_ss1_contact.yaml``) and the Lenhart 2015 native knee (``diagrams/gait_ps_ss1_contact_native.yaml``,
identical scenario but the model file), strategy A on Grand Challenge patient PS, trial ss1 (left leg).

    python benchmarks/knee_sets_ps.py --out results/knee_sets_ps        (≈ 3–5 min on 2 shared cores)

Runs the two scenarios one after the other (each into OUT/<set>/, the ordinary run results; ``--reuse`` reads a
summary.json already there instead of running) and writes OUT/table.md: tracking RMSE, peak vasti (vasmed + vasint +
vaslat, summed per sample), hamstrings (semimem + semiten + bflh + bfsh), gastrocnemius (gasmed + gaslat) and soleus
forces, peak medial / lateral / total tibiofemoral and patellofemoral force, and the RMSE vs the measured eTibia
curves, per set, with the % difference (native − DM) / DM.

Why PS ss1 and not the default subject01 trial: both knee sets are registered into PS's GC5 left limb only
(``models/gc5_ps_left_contact*/``); the subject01 model (Rajagopal, right leg, different geometry) would need its
own registration, and only PS has a measured knee force to compare with.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SETS = {"DM implant": ROOT / "diagrams/gait_ps_ss1_contact.yaml",
        "native (Lenhart 2015)": ROOT / "diagrams/gait_ps_ss1_contact_native.yaml"}
GROUPS = {"vasti": ("vasmed_l", "vasint_l", "vaslat_l"),
          "hamstrings": ("semimem_l", "semiten_l", "bflh_l", "bfsh_l"),
          "gastrocnemius": ("gasmed_l", "gaslat_l"),
          "soleus": ("soleus_l",)}


def _read_csv(path: Path) -> dict[str, np.ndarray]:
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    data = np.array([[float(x) for x in row.split(",")] for row in lines[1:]])
    return {name: data[:, i] for i, name in enumerate(header)}


def set_numbers(folder: Path) -> dict:
    """Peak group forces [N] (sum of the group's muscles per sample, then the peak), knee forces and errors of one
    run folder (its summary.json, muscle_forces.csv, knee_contact.csv)."""
    summary = json.loads((folder / "summary.json").read_text())
    forces = _read_csv(folder / "muscle_forces.csv")
    knee = _read_csv(folder / "knee_contact.csv")
    out = {f"peak {g} [N]": float(np.max(sum(forces[m] for m in ms))) for g, ms in GROUPS.items()}
    for c in ("medial", "lateral", "total", "patellofemoral"):
        out[f"peak {c} [N]"] = float(np.max(knee[f"{c}_N"]))
    vs = summary.get("knee_forces_vs_measured", {})
    for c in ("medial", "lateral", "total"):
        if c in vs:
            out[f"{c} RMSE vs eTibia [BW]"] = float(vs[c]["rmse_BW"])
            out[f"{c} rho^2 vs eTibia"] = float(vs[c]["pearson_rho2"])
    for k, v in summary["tracking_rmse_deg"].items():
        out[f"tracking RMSE {k} [deg]"] = float(v)
    out["wall time [s]"] = float(summary["wall_time_s"])
    return out


def markdown_table(numbers: dict) -> str:
    names = list(numbers)
    rows = [k for k in numbers[names[0]] if all(k in numbers[n] for n in names)]
    lines = [f"| quantity | {' | '.join(names)} | % difference (2nd − 1st) / 1st |",
             "|---|" + "---|" * (len(names) + 1)]
    for k in rows:
        a, b = numbers[names[0]][k], numbers[names[1]][k]
        diff = "" if k.startswith("wall") else f"{100.0 * (b - a) / a:+.1f} %" if a != 0 else "—"
        fmt = "{:.0f}" if "[N]" in k else "{:.3g}" if "wall" not in k else "{:.0f}"
        lines.append(f"| {k} | {fmt.format(a)} | {fmt.format(b)} | {diff} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "results" / "knee_sets_ps"))
    parser.add_argument("--reuse", action="store_true", help="read OUT/<set>/summary.json if present")
    args = parser.parse_args(argv)
    from drake_limb.cli import run

    out = Path(args.out)
    numbers = {}
    for name, scenario in SETS.items():  # one simulation at a time
        folder = out / ("dm" if name.startswith("DM") else "native")
        if not (args.reuse and (folder / "summary.json").is_file()):
            run(str(scenario), str(folder), quiet=True)
        numbers[name] = set_numbers(folder)
    table = markdown_table(numbers)
    (out / "table.md").write_text(
        "# Knee parameter sets on PS ss1 (strategy A): DM implant vs native (Lenhart 2015)\n\n" + table)
    (out / "numbers.json").write_text(json.dumps(numbers, indent=1))
    print(table)
    return numbers


if __name__ == "__main__":
    main()
