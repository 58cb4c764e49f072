"""Bad input → one-line error naming the file and field, exit status 2, and no result files."""

import re
import shutil
import subprocess
import sys


from drake_limb.cli import main
from tests.simulation.helpers import ROOT, scenario_file

IK = ROOT / "data/subject01_walk/subject01_walk1_ik.mot"


def _run(capsys, scenario, out):
    code = main(["run", str(scenario), "--out", str(out), "--end", "0.65"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and err.startswith("drake-limb: error:"), err
    assert not out.exists(), "no partial results"
    return err


def _ik_variant(tmp_path, edit):
    text = IK.read_text()
    path = tmp_path / "ik.mot"
    path.write_text(edit(text))
    return path


def test_truncated_mot(tmp_path, capsys):
    ik = _ik_variant(tmp_path, lambda t: t[: len(t) // 2].rsplit("\t", 3)[0])
    err = _run(capsys, scenario_file(tmp_path, **{"trial.coordinates": str(ik)}), tmp_path / "out")
    assert "ik.mot" in err and re.search(r"row|nRows|truncated", err)


def test_missing_coordinate_column(tmp_path, capsys):
    ik = _ik_variant(tmp_path, lambda t: t.replace("knee_angle_r", "knee_angle_x"))
    err = _run(capsys, scenario_file(tmp_path, **{"trial.coordinates": str(ik)}), tmp_path / "out")
    assert "ik.mot" in err and "knee_angle_r" in err


def test_wrong_angle_unit_flag(tmp_path, capsys):
    ik = _ik_variant(tmp_path, lambda t: t.replace("inDegrees=yes", "inDegrees=no"))
    err = _run(capsys, scenario_file(tmp_path, **{"trial.coordinates": str(ik)}), tmp_path / "out")
    assert "ik.mot" in err and "degree" in err.lower()


def test_time_ranges_that_do_not_overlap(tmp_path, capsys):
    err = _run(capsys, scenario_file(tmp_path, **{"trial.start": 3.0, "trial.end": 3.5}), tmp_path / "out")
    assert "subject01_walk_grf.mot" in err


def _model_variant(tmp_path, edit):
    folder = tmp_path / "model"
    folder.mkdir()
    shutil.copy(ROOT / "models/gait2392_subject01/limb.yaml", folder / "limb.yaml")
    src = (ROOT / "models/gait2392_subject01/subject01_simbody.osim").read_text()
    (folder / "subject01_simbody.osim").write_text(edit(src))
    return folder / "limb.yaml"


def test_non_positive_muscle_parameter(tmp_path, capsys):
    def edit(text):
        i = text.index('name="soleus_r"')
        j = text.index("<optimal_fiber_length>", i)
        k = text.index("</optimal_fiber_length>", j)
        return text[:j] + "<optimal_fiber_length>-0.05" + text[k:]
    model = _model_variant(tmp_path, edit)
    err = _run(capsys, scenario_file(tmp_path, model=str(model)), tmp_path / "out")
    assert "subject01_simbody.osim" in err and "soleus_r" in err and "optimal_fiber_length" in err


def test_unknown_body_in_osim(tmp_path, capsys):
    def edit(text):
        i = text.index('name="tib_ant_r"')
        j = text.index("/bodyset/tibia_r", i)
        return text[:j] + "/bodyset/tibia_q" + text[j + len("/bodyset/tibia_r"):]
    model = _model_variant(tmp_path, edit)
    err = _run(capsys, scenario_file(tmp_path, model=str(model)), tmp_path / "out")
    assert "subject01_simbody.osim" in err and "tibia_q" in err


def test_bad_scenario_field(tmp_path, capsys):
    err = _run(capsys, scenario_file(tmp_path, **{"controller.gains.knee_angle_r": [1, 2]}), tmp_path / "out")
    assert "controller.gains.knee_angle_r" in err


def test_settling_before_time_zero_is_refused(tmp_path, capsys):
    """Drake's periodic plant updates start at t = 0: a settling phase before it would silently not settle."""
    err = _run(capsys, scenario_file(tmp_path, **{"simulation.settle_s": 0.7}), tmp_path / "out")  # start 0.618 s
    assert "simulation.settle_s" in err and "before t = 0" in err


def test_diverging_simulation_names_time_and_quantity(tmp_path, capsys):
    zero = [0.0, 0.0, 0.0]
    path = scenario_file(tmp_path, **{"controller.gains": {"hip_flexion_r": zero, "knee_angle_r": zero,
                                                           "ankle_angle_r": zero},
                                      "controller.feedforward": "none", "controller.reserve_limit": 0.0,
                                      "simulation.divergence_deg": 5.0})
    err = _run(capsys, path, tmp_path / "out")
    assert "diverged at t =" in err and re.search(r"(hip_flexion|knee_angle|ankle_angle)_r", err)


def test_cli_prints_no_traceback(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "drake_limb.cli", "run", str(tmp_path / "missing.yaml"), "--out",
                           str(tmp_path / "out")], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "missing.yaml" in proc.stderr
