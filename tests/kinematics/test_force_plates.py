"""Force plates from c3d: the Grand Challenge PS trial against the dataset authors' GRF .mot, plate types 1-4 from
known wrenches, the writer read back by load_trial, and bad input."""


import numpy as np
import pytest

from drake_limb.errors import InputError
from drake_limb.kinematics.force_plates import (align_to_trc, cop_and_free_moment, free_moment_wrench,
                                                kistler_wrench, read_force_plates, rotation_from_spec,
                                                surface_moment, write_grf_mot)
from tests.paths import SHARED_DATA

PS = SHARED_DATA / "grand_challenge_PS_fifth_modenese"
C3D, TRC, MOT = PS / "c3d/PS_ngait_og_ss1.c3d", PS / "trc/PS_ngait_og_ss1.trc", PS / "ExternalLoads/PS_ngait_og_ss1_kinetics.mot"
needs_ps = pytest.mark.skipif(not C3D.is_file(), reason="Grand Challenge PS data not available")
# The authors' table is reproduced by a 2nd-order zero-lag Butterworth at 45.5 Hz run over the .trc window only
# (fitted: the dataset does not state its filter; see benchmarks/RESULTS.md "Force plates from c3d").
AUTHORS_LOWPASS = 45.5


@pytest.fixture(scope="module")
def ps():
    from drake_limb.io.storage import read_storage
    from drake_limb.kinematics.trc import read_trc

    a = align_to_trc(C3D, read_trc(TRC))
    kw = dict(rotation=a.rotation, time_offset=a.time_offset, start=a.window[0], end=a.window[1])
    return a, kw, read_storage(MOT)


def _rmse(data, ref, plate, kind, mask=slice(None), axes="xyz"):
    cols = data.columns()
    return max(float(np.sqrt(np.mean((cols[f"{plate}_ground_{kind}{a}"][mask]
                                      - ref.column(f"{plate}_ground_{kind}{a}")[mask]) ** 2))) for a in axes)


@needs_ps
def test_ps_plates_match_the_authors_grf_table(ps):
    a, kw, ref = ps
    # The .trc is this c3d's window from frame 618, in a frame rotated x=-90, y=180 (Z-up lab -> Y-up).
    np.testing.assert_array_equal(a.rotation, rotation_from_spec("x=-90,y=180"))
    assert a.snapped and a.residual_rms < 1e-6 and a.time_offset == pytest.approx(617 / 120)
    data = read_force_plates(C3D, lowpass_hz=AUTHORS_LOWPASS, **kw)
    assert len(data.time) == len(ref.time) == 1320
    np.testing.assert_allclose(data.time, ref.time, atol=1e-7)
    for p in data.plates:
        n = p.number
        on = np.abs(ref.column(f"{n}_ground_force_vy")) > 0
        assert p.type == 2 and np.array_equal(p.loaded, on)          # the 20 N threshold, sample for sample
        assert _rmse(data, ref, n, "force_v") < 0.05                   # N (peaks ~840-900 N)
        assert 1000 * _rmse(data, ref, n, "force_p", on, "xz") < 0.05  # mm, during stance
        assert _rmse(data, ref, n, "force_p") < 1e-4                   # unloaded: both at the plate centre
        assert _rmse(data, ref, n, "torque_") < 0.005                  # N m
        assert p.force[on, 1].min() > 20.0 and np.all(p.cop[:, 1] == pytest.approx(-0.006))
    # Unfiltered, over the whole record then windowed: the same to filter noise (a few N, mm).
    raw = read_force_plates(C3D, rotation=a.rotation, time_offset=a.time_offset).window(*a.window)
    for p in raw.plates:
        on = np.abs(ref.column(f"{p.number}_ground_force_vy")) > 0
        assert _rmse(raw, ref, p.number, "force_v") < 3.0
        assert 1000 * _rmse(raw, ref, p.number, "force_p", on & p.loaded, "xz") < 7.0


def _rot(spec):
    return rotation_from_spec(spec)


def test_rotation_spec():
    np.testing.assert_array_equal(_rot("x=-90"), [[1, 0, 0], [0, 0, 1], [0, -1, 0]])   # Z-up -> Y-up
    np.testing.assert_array_equal(_rot("x=-90,y=180") @ [1.0, 2.0, 3.0], [-1.0, 3.0, 2.0])
    for bad in ("q=90", "x=ninety"):
        with pytest.raises(InputError, match="rotation"):
            _rot(bad)
    with pytest.raises(InputError, match="proper"):
        rotation_from_spec(np.diag([1.0, 1.0, -1.0]))


# A plate with z down (most plates): a wrench applied at surface point P (relative to the surface centre S, plate
# frame) with free moment Tz about the normal; the transducer origin O is h below the surface, at z = +h.
F = np.array([[35.0, -80.0, -700.0], [-12.0, 40.0, -300.0]])     # ground reaction in plate axes (up = -z)
P = np.array([[0.061, -0.123, 0.0], [-0.20, 0.05, 0.0]])
TZ = np.array([1.7, -0.4])
H = 0.041


def _moment_about(point):
    return np.cross(P - point, F) + np.outer(TZ, [0.0, 0.0, 1.0])


def _check(p, T):
    np.testing.assert_allclose(p, P, atol=1e-12)
    np.testing.assert_allclose(T, np.outer(TZ, [0, 0, 1]), atol=1e-10)


def test_type2_origin_either_sign_convention():
    M_O = _moment_about(np.array([0.0, 0.0, H]))
    _check(*cop_and_free_moment(F, surface_moment(F, M_O, (0.0, 0.0, -H))))   # r = S - O


def test_type1_cop_and_free_moment_channels():
    _check(*cop_and_free_moment(F, free_moment_wrench(F, P, TZ)))


def test_type3_kistler_channels_from_sensor_statics():
    """Eight Kistler channels from the statics of four sensors at (±a, ±b) in the sensor plane h below the top
    (numbered +a+b, -a+b, -a-b, +a-b), least-norm load sharing; the reader formulae must give back P and Tz."""
    a, b = 0.12, 0.20
    xy = np.array([[a, b], [-a, b], [-a, -b], [a, -b]])
    M_O = _moment_about(np.array([0.0, 0.0, H]))
    ch = []
    for f, m in zip(F, M_O):
        # Unknowns: fx of sensors 1..4, fy 1..4, fz 1..4 (12); equilibrium: ΣF = f, Σ r_i × f_i = m (r_i in z = 0).
        A = np.zeros((6, 12))
        A[0, 0:4] = A[1, 4:8] = A[2, 8:12] = 1.0
        A[3, 8:12] = xy[:, 1]                       # Mx = Σ y fz
        A[4, 8:12] = -xy[:, 0]                      # My = -Σ x fz
        A[5, 0:4], A[5, 4:8] = -xy[:, 1], xy[:, 0]  # Mz = Σ (x fy - y fx)
        s = np.linalg.lstsq(A, np.concatenate([f, m]), rcond=None)[0]
        fx, fy, fz = s[0:4], s[4:8], s[8:12]
        ch.append([fx[0] + fx[1], fx[2] + fx[3], fy[0] + fy[3], fy[1] + fy[2], *fz])
    Fk, Mk = kistler_wrench(np.array(ch), a, b)
    np.testing.assert_allclose(Fk, F, atol=1e-9)
    _check(*cop_and_free_moment(Fk, surface_moment(Fk, Mk, (0.0, 0.0, -H))))


def _edit(tmp_path, name, edit):
    import ezc3d

    c = ezc3d.c3d(str(C3D))
    edit(c)
    out = tmp_path / name
    c.write(str(out))
    return out


@needs_ps
def test_type4_calibration_matrix(tmp_path, ps):
    """Plates re-encoded as type 4: channels v' = C⁻¹ v with a coupled, scaled C in CAL_MATRIX give back the
    type-2 result (C is applied as [F; M] = C v', C[i, j] = CAL_MATRIX[i, j, plate])."""
    _, kw, _ = ps
    rng = np.random.default_rng(0)
    C = np.diag([2.0, 0.5, 1.5, 3.0, 0.8, 1.2]) + 0.05 * rng.standard_normal((6, 6))

    def edit(c):
        fp = c["parameters"]["FORCE_PLATFORM"]
        fp["TYPE"]["value"] = np.array([4, 4, 4])
        c.add_parameter("FORCE_PLATFORM", "CAL_MATRIX", np.repeat(C[:, :, None], 3, axis=2))
        an = c["data"]["analogs"]
        for p in range(3):
            rows = slice(6 * p, 6 * p + 6)
            an[0, rows, :] = np.linalg.solve(C, an[0, rows, :])
        c["data"]["analogs"] = an

    t4 = read_force_plates(_edit(tmp_path, "type4.c3d", edit), **kw)
    t2 = read_force_plates(C3D, **kw)
    for p4, p2 in zip(t4.plates, t2.plates):
        assert p4.type == 4
        np.testing.assert_array_equal(p4.loaded, p2.loaded)
        np.testing.assert_allclose(p4.force, p2.force, atol=1e-3)
        np.testing.assert_allclose(p4.cop, p2.cop, atol=1e-6)
        np.testing.assert_allclose(p4.torque, p2.torque, atol=1e-3)   # c3d analogs are float32


@needs_ps
def test_bad_force_plate_input(tmp_path):
    def set_param(name, value):
        def edit(c):
            c["parameters"]["FORCE_PLATFORM"][name]["value"] = value
        return edit

    with pytest.raises(InputError, match=r"type7\.c3d.*FORCE_PLATFORM:TYPE of plate 3 is 7"):
        read_force_plates(_edit(tmp_path, "type7.c3d", set_param("TYPE", np.array([2, 2, 7]))))
    chan = np.arange(1, 19).reshape(3, 6).T.copy()
    chan[5, 1] = 40
    with pytest.raises(InputError, match=r"chan\.c3d.*FORCE_PLATFORM:CHANNEL of plate 2 .*\[40\].*36"):
        read_force_plates(_edit(tmp_path, "chan.c3d", set_param("CHANNEL", chan)))
    with pytest.raises(InputError, match=r"none\.c3d.*no force plates"):
        read_force_plates(_edit(tmp_path, "none.c3d", set_param("USED", np.array([0]))))
    with pytest.raises(InputError, match=r"type4\.c3d.*CAL_MATRIX"):
        read_force_plates(_edit(tmp_path, "type4.c3d", set_param("TYPE", np.array([4, 4, 4]))))
    with pytest.raises(InputError, match="rotation lab → model is wrong"):
        read_force_plates(C3D, rotation="x=90")      # Z-up lab turned upside down: the GRF points down
    with pytest.raises(InputError, match="model frame"):
        write_grf_mot(tmp_path / "lab.mot", read_force_plates(C3D))


@needs_ps
def test_grf_command_writes_a_table_load_trial_reads(tmp_path, root):
    from drake_limb.kinematics.cli import run_grf
    from drake_limb.model.limb_model import load_limb_model
    from drake_limb.model.trial import GroundForceColumns, load_trial

    out = tmp_path / "grf.mot"
    s = run_grf(C3D, out, trc=TRC, lowpass=AUTHORS_LOWPASS, quiet=True)
    assert s["plates"][1]["loaded_samples"] == 845 and s["trc_fit_residual_mm"] < 1e-3
    desc = load_limb_model(root / "models/gc5_ps_left/limb.yaml").description
    cols = GroundForceColumns.with_prefix("1_ground_force_v", "1_ground_force_p", "1_ground_torque_")
    ours = load_trial(desc, PS / "IK/PS_ngait_og_ss1_kinematics.mot", out, grf_columns=cols)
    theirs = load_trial(desc, PS / "IK/PS_ngait_og_ss1_kinematics.mot", MOT, grf_columns=cols)
    assert (ours.start, ours.end) == (theirs.start, theirs.end)
    np.testing.assert_allclose(ours.grf, theirs.grf, atol=0.5)   # N, m, N m
