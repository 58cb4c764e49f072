"""The knee contact metrics (``drake_limb.contact.metrics``) on a real Drake contact surface: the DM implant's rigid
femoral condyles placed 1 mm into its compliant tibial insert halves (the static rig of ``knee_rig``, one
discrete step). The array (map/numpy) evaluation must equal a plain per-face loop written here from the module
docstring's equations, and the area must equal Drake's own ``total_area()``."""

from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_limb.contact.metrics import _surface_sums, compartment_contact

from .knee_rig import build_rig, initial_gap

MODEL = Path(__file__).resolve().parents[2] / "models/knee_dm_implant"
REL = 1e-12


def faces_reference(surface):
    """Σ A_i, Σ p_i A_i, Σ p_i A_i c_i, max p_i over the faces, one face at a time (p_i = e_MN at c_i)."""
    field = surface.poly_e_MN()
    area = pa = peak = 0.0
    pac = np.zeros(3)
    for i in range(surface.num_faces()):
        c = np.asarray(surface.centroid(i))
        p = field.EvaluateCartesian(i, c)
        a = surface.area(i)
        area += a
        pa += p * a
        pac += p * a * c
        peak = max(peak, p)
    return area, pa, pac, peak


@pytest.fixture(scope="module")
def pressed():
    rig = build_rig(MODEL)
    simulator = Simulator(rig.diagram)
    context = simulator.get_mutable_context()
    plant_context = rig.plant.GetMyMutableContextFromRoot(context)
    rig.joint.set_translation(plant_context, -initial_gap(MODEL) - 1e-3)  # 1 mm into the inserts
    rig.diagram.get_input_port(0).FixValue(context, [-rig.load])
    simulator.AdvanceTo(rig.plant.time_step())  # one step: the discrete plant's (sampled) contact results
    results = rig.plant.get_contact_results_output_port().Eval(plant_context)
    return rig, context, results


def test_surface_sums_equal_a_per_face_loop(pressed):
    _, _, results = pressed
    assert results.num_hydroelastic_contacts() == 2
    for k in range(2):
        surface = results.hydroelastic_contact_info(k).contact_surface()
        assert not surface.is_triangle() and surface.num_faces() > 100
        area, pa, pac, peak, n = _surface_sums(surface)
        ref = faces_reference(surface)
        assert n == surface.num_faces()
        assert area == pytest.approx(ref[0], rel=REL) and area == pytest.approx(surface.total_area(), rel=REL)
        assert pa == pytest.approx(ref[1], rel=REL) and pa > 0
        np.testing.assert_allclose(pac, ref[2], rtol=REL, atol=0)
        assert peak == pytest.approx(ref[3], rel=REL) and peak > 0


def test_reporter_outputs_equal_the_reference(pressed):
    rig, context, results = pressed
    rc = rig.reporter.GetMyContextFromRoot(context)
    out = {name: rig.reporter.GetOutputPort(name).Eval(rc) for name in
           ("medial_force", "lateral_force", "medial_cop", "lateral_cop", "contact_area", "peak_pressure")}
    for j, side in enumerate(("medial", "lateral")):
        pair = (rig.ids[f"tibia_{side}"], rig.ids[f"femur_{side}"])
        info = next(results.hydroelastic_contact_info(k) for k in range(results.num_hydroelastic_contacts())
                    if {results.hydroelastic_contact_info(k).contact_surface().id_M(),
                        results.hydroelastic_contact_info(k).contact_surface().id_N()} == set(pair))
        surface = info.contact_surface()
        sign = 1.0 if surface.id_M() == pair[0] else -1.0  # the force on the insert
        area, pa, pac, peak = faces_reference(surface)
        np.testing.assert_allclose(out[f"{side}_force"], sign * np.asarray(info.F_Ac_W().translational()),
                                   rtol=REL, atol=0)
        np.testing.assert_allclose(out[f"{side}_cop"], pac / pa, rtol=REL, atol=0)
        assert out["contact_area"][j] == pytest.approx(area, rel=REL)
        assert out["peak_pressure"][j] == pytest.approx(peak, rel=REL)
        m = compartment_contact(results, [pair], axis_W=(0.0, 1.0, 0.0))
        assert m.compressive == pytest.approx(-m.force_W[1], rel=REL) and m.compressive > 0  # insert pushed down
    assert out["contact_area"][2] == 0.0 and out["peak_pressure"][2] == 0.0   # no patellofemoral pairs here
