"""Strategy A with the contact knee in PS's limb: the knee's 11 secondary DOFs free, contact + ligaments."""

import json
from pathlib import Path

import pytest

from drake_limb.cli import run

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "diagrams/gait_ps_ss1_contact.yaml"
SHARED = ROOT.parent / "shared/data/grand_challenge_PS_fifth_modenese"


@pytest.mark.skipif(not SHARED.exists(), reason="shared Grand Challenge data not beside the repo")
@pytest.mark.filterwarnings("ignore")
def test_contact_knee_gait_reports_tibiofemoral_loads(tmp_path):
    summary = run(str(SCENARIO), str(tmp_path / "out"), end=0.06, quiet=True)
    assert all(v < 2.0 for v in summary["tracking_rmse_deg"].values()), summary["tracking_rmse_deg"]
    knee = summary["knee_contact"]
    assert knee["peak_medial_N"] > 0 and knee["peak_lateral_N"] > 0
    assert 0 < knee["peak_contact_area_mm2"]["medial"] < 2000
    # a run over part of the cycle is not compared with the measured cycle
    assert "skipped" in summary["knee_forces_vs_measured"]
    header = (tmp_path / "out/knee_contact.csv").read_text().splitlines()[0]
    assert header == "time,medial_N,lateral_N,total_N,patellofemoral_N"
    assert json.loads((tmp_path / "out/summary.json").read_text())["knee_contact"] == knee
    # The free patella stays in the groove from the settled start (the registration pose at the trial's 14.5°
    # threw it 47 mm distally within 50 ms, models/gc5_ps_left_contact/README.md).
    rows = (tmp_path / "out/coordinates.csv").read_text().splitlines()
    names = rows[0].split(",")
    values = [[float(x) for x in r.split(",")] for r in rows[1:]]
    pf_ty = [v[names.index("pf_ty_l")] for v in values]
    pf_tx = [v[names.index("pf_tx_l")] for v in values]
    assert max(pf_ty) - min(pf_ty) < 0.010 and max(pf_tx) - min(pf_tx) < 0.010
