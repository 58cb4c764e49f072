"""Force-plate data from a c3d file: per plate force, centre of pressure (CoP) and free moment, as a GRF table.

C3D ``FORCE_PLATFORM`` group (C3D User Guide, Motion Lab Systems 2008, ch. "Force platforms"):

- ``USED`` plates; per plate ``TYPE``, ``CORNERS`` (4 × 3, lab frame, ``POINT:UNITS``), ``ORIGIN`` (3, plate
  frame, ``POINT:UNITS``), ``CHANNEL`` (1-based analog channels), ``CAL_MATRIX`` (type 4: 6 × 6, column-major).
- Plate frame from the corners (numbered +x+y, −x+y, −x−y, +x−y): x̂ ∥ c1 − c2, ŷ ⟂ x̂ in the plane of c1 − c4,
  ẑ = x̂ × ŷ (into the floor for most plates); R = [x̂ ŷ ẑ] maps plate to lab; the surface centre S is the corners'
  mean. Channel values come from ezc3d with ``ANALOG:SCALE``/``OFFSET``/``GEN_SCALE`` applied (file units, see
  ``drake_limb.emg.io.read_c3d_analogs``), then converted to N, N·m, m by ``ANALOG:UNITS`` (moments without units:
  N·``POINT:UNITS``).
- Channels per type (plate frame):
  1. Fx, Fy, Fz, CoPx, CoPy, Tz (CoP relative to S on the surface);
  2. Fx, Fy, Fz, Mx, My, Mz about the transducer origin O;
  3. Kistler eight channels fx12, fx34, fy14, fy23, fz1..fz4 with ``ORIGIN`` = (a, b, az0), the sensor offsets:
     F = (fx12 + fx34, fy14 + fy23, Σfz), M_O = (b(fz1 + fz2 − fz3 − fz4), a(−fz1 + fz2 + fz3 − fz4),
     b(−fx12 + fx34) + a(fy14 − fy23)) (Kistler "Multicomponent force plate" formulae) with r = (0, 0, az0);
  4. as type 2 after [F; M] = CAL_MATRIX · channels.
  For types 2–4 ``ORIGIN`` (type 3: its z) is r, the surface centre seen from O in the plate frame; its z is ≤ 0
  (the surface lies above O); files writing the opposite vector (z > 0) are flipped, as ezc3d and BTK do.
- Moment about S: M_S = M_O + F × r. CoP on the surface (p·ẑ = 0) where the in-plane moment vanishes:
  p = (−M_S,y / F_z, M_S,x / F_z, 0); free moment T = M_S − p × F (only its ẑ component is non-zero).
- Sign: the channels are the ground reaction on the subject (the convention of ezc3d, BTK and OpenSim's c3d
  adapter): after rotation into a Y-up model frame the loaded frames' vertical force must be positive, which is
  checked.

Processing: optional zero-lag low-pass (Butterworth, ``lowpass_order`` applied forward and backward, on the plate
frame F and M_S before the CoP, as is usual: filtering a CoP blows up near zero load), then a threshold on the normal
force (|F·ẑ| < ``threshold`` N: the plate is unloaded; force and free moment 0, CoP at the plate centre), then the
rotation lab → model (``rotation``; OpenSim's convention is Y up; e.g. a Z-up lab walking along +y is
``"x=-90"``; the Grand Challenge PS lab is ``"x=-90,y=180"``). The table (``write_grf_mot``) has OpenSim's
external-loads layout, per plate i ``{i}_ground_force_v{x,y,z}`` [N], ``{i}_ground_force_p{x,y,z}`` [m], then
``{i}_ground_torque_{x,y,z}`` [N·m] — the layout of the Grand Challenge ``*_kinetics.mot`` that
``drake_limb.model.trial.load_trial`` reads with ``GroundForceColumns.with_prefix("1_ground_force_v",
"1_ground_force_p", "1_ground_torque_")``.

Time: t_i = (first analog frame + i) / analog rate − ``time_offset`` (ezc3d's 0-based first frame, so t = 0 at c3d
frame 1, as for the EMG reader).
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, filtfilt

from drake_limb.errors import InputError

_LENGTH = {"mm": 1e-3, "millimeters": 1e-3, "cm": 1e-2, "m": 1.0, "meters": 1.0}
_FORCE = {"n": 1.0, "newton": 1.0, "newtons": 1.0, "kn": 1e3}
_MOMENT = {"nmm": 1e-3, "n.mm": 1e-3, "n*mm": 1e-3, "n-mm": 1e-3, "n mm": 1e-3, "nm": 1.0, "n.m": 1.0,
           "n*m": 1.0, "n-m": 1.0, "n m": 1.0, "knm": 1e3, "nmm/1000": 1.0}
CHANNELS_PER_TYPE = {1: 6, 2: 6, 3: 8, 4: 6}
KIND = {1: ("force", "force", "force", "length", "length", "moment"), 2: ("force",) * 3 + ("moment",) * 3,
        3: ("force",) * 8, 4: ("raw",) * 6}


# -- pure physics ------------------------------------------------------------------------------------------------

def plate_frame(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(R, S): rotation plate → lab with columns x̂, ŷ, ẑ from the four corners (4, 3), and the surface centre S."""
    c = np.asarray(corners, dtype=float)
    x = c[0] - c[1]
    y = c[0] - c[3]
    z = np.cross(x, y)
    y = np.cross(z, x)
    R = np.stack([v / np.linalg.norm(v) for v in (x, y, z)], axis=1)
    return R, c.mean(axis=0)


def kistler_wrench(ch: np.ndarray, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """Force and moment about the sensor-plane centre O from Kistler's eight channels (n, 8) (type 3)."""
    fx12, fx34, fy14, fy23, fz1, fz2, fz3, fz4 = np.asarray(ch, dtype=float).T
    F = np.stack([fx12 + fx34, fy14 + fy23, fz1 + fz2 + fz3 + fz4], axis=1)
    M = np.stack([b * (fz1 + fz2 - fz3 - fz4), a * (-fz1 + fz2 + fz3 - fz4), b * (-fx12 + fx34) + a * (fy14 - fy23)],
                 axis=1)
    return F, M


def surface_moment(F: np.ndarray, M_origin: np.ndarray, r: np.ndarray) -> np.ndarray:
    """M_S = M_O + F × r: moment about the surface centre S, r = S − O (plate frame)."""
    return M_origin + np.cross(F, np.asarray(r, dtype=float))


def cop_and_free_moment(F: np.ndarray, M_S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """CoP p (n, 3) on the surface relative to S and free moment T (n, 3) = M_S − p × F, plate frame.
    Rows with F_z = 0 give NaN (to be masked by the load threshold)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.stack([-M_S[:, 1] / F[:, 2], M_S[:, 0] / F[:, 2], np.zeros(len(F))], axis=1)
    return p, M_S - np.cross(p, F)


def free_moment_wrench(F: np.ndarray, cop: np.ndarray, tz: np.ndarray) -> np.ndarray:
    """Type 1: M_S from the CoP p and the free moment Tz about ẑ: M_S = p × F + Tz ẑ."""
    return np.cross(cop, F) + np.stack([np.zeros(len(F)), np.zeros(len(F)), tz], axis=1)


def rotation_from_spec(spec) -> np.ndarray:
    """Rotation lab → model from ``"x=-90,y=180"`` (successive rotations [deg] about the fixed lab axes, applied
    left to right), a 3 × 3 matrix, or None (identity)."""
    if spec is None or (isinstance(spec, str) and not spec.strip()):
        return np.eye(3)
    if not isinstance(spec, str):
        R = np.asarray(spec, dtype=float)
        if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
            raise InputError(f"rotation {spec!r} is not a proper 3 × 3 rotation matrix")
        return R
    R = np.eye(3)
    for part in spec.split(","):
        axis, _, angle = part.strip().partition("=")
        axis = axis.strip().lower()
        try:
            a = np.deg2rad(float(angle))
        except ValueError:
            raise InputError(f"rotation {spec!r}: {part.strip()!r} must be AXIS=DEGREES (e.g. x=-90)") from None
        if axis not in ("x", "y", "z"):
            raise InputError(f"rotation {spec!r}: axis {axis!r} must be x, y or z")
        c, s = np.cos(a), np.sin(a)
        i, j = [(1, 2), (2, 0), (0, 1)]["xyz".index(axis)]
        Ra = np.eye(3)
        Ra[i, i], Ra[i, j], Ra[j, i], Ra[j, j] = c, -s, s, c
        R = Ra @ R
    return np.where(np.abs(R) < 1e-12, 0.0, R)


def lowpass(data: np.ndarray, rate: float, cutoff_hz: float, order: int = 2, where: str | None = None) -> np.ndarray:
    """Zero-lag Butterworth low-pass of the columns of ``data`` (filtfilt: the ``order`` filter run both ways)."""
    if not (0 < cutoff_hz < rate / 2):
        raise InputError(f"low-pass cutoff {cutoff_hz} Hz must be in (0, {rate / 2:g}) Hz (the Nyquist frequency)",
                         where)
    b, a = butter(order, cutoff_hz / (rate / 2))
    if len(data) <= 3 * max(len(a), len(b)):
        raise InputError(f"only {len(data)} analog samples: too short to filter", where)
    return filtfilt(b, a, data, axis=0)


# -- data --------------------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Plate:
    """One plate's ground reaction on the subject at the analog rate, in the frame of ``ForcePlates.frame``.

    force (n, 3) [N], cop (n, 3) [m] on the plate surface (the centre where unloaded), torque (n, 3) [N·m] the free
    moment (along the plate normal), loaded (n,) bool (normal force ≥ threshold); corners (4, 3) [m], centre (3,),
    axes (3, 3) plate → frame; type: C3D plate type; channels: the analog labels used."""

    number: int
    type: int
    channels: tuple[str, ...]
    corners: np.ndarray
    centre: np.ndarray
    axes: np.ndarray
    force: np.ndarray
    cop: np.ndarray
    torque: np.ndarray
    loaded: np.ndarray


@dataclass(frozen=True, eq=False)
class ForcePlates:
    source: str
    time: np.ndarray
    rate: float
    plates: tuple[Plate, ...]
    frame: str = "lab"                      # "lab" or "model"
    rotation: np.ndarray = dataclasses.field(default_factory=lambda: np.eye(3))
    lowpass_hz: float | None = None
    threshold: float = 0.0

    def rotated(self, spec) -> ForcePlates:
        """The same data in the model frame: every vector and point × R (lab → model, ``rotation_from_spec``)."""
        R = rotation_from_spec(spec)
        plates = tuple(dataclasses.replace(p, corners=p.corners @ R.T, centre=R @ p.centre, axes=R @ p.axes,
                                           force=p.force @ R.T, cop=p.cop @ R.T, torque=p.torque @ R.T)
                       for p in self.plates)
        return dataclasses.replace(self, plates=plates, frame="model", rotation=R @ self.rotation)

    def window(self, t0: float | None = None, t1: float | None = None) -> ForcePlates:
        t0 = self.time[0] if t0 is None else t0
        t1 = self.time[-1] if t1 is None else t1
        keep = (self.time >= t0 - 1e-9) & (self.time <= t1 + 1e-9)
        if not keep.any():
            raise InputError(f"no analog samples in [{t0:g}, {t1:g}] s; the file covers [{self.time[0]:g}, "
                             f"{self.time[-1]:g}] s", self.source)
        plates = tuple(dataclasses.replace(p, force=p.force[keep], cop=p.cop[keep], torque=p.torque[keep],
                                           loaded=p.loaded[keep]) for p in self.plates)
        return dataclasses.replace(self, time=self.time[keep], plates=plates)

    def columns(self) -> dict[str, np.ndarray]:
        """The GRF table columns (module docstring), forces and points of every plate, then the torques."""
        out = {}
        for p in self.plates:
            for j, a in enumerate("xyz"):
                out[f"{p.number}_ground_force_v{a}"] = p.force[:, j]
            for j, a in enumerate("xyz"):
                out[f"{p.number}_ground_force_p{a}"] = p.cop[:, j]
        for p in self.plates:
            for j, a in enumerate("xyz"):
                out[f"{p.number}_ground_torque_{a}"] = p.torque[:, j]
        return out


def _param(group: dict, name: str, src: str, gname: str = "FORCE_PLATFORM"):
    if name not in group or "value" not in group[name]:
        raise InputError(f"parameter {gname}:{name} is missing; the c3d cannot describe its force plates without "
                         "it. Re-export the trial with the force-plate parameters.", src)
    return group[name]["value"]


def _unit_scale(table: dict, unit: str, kind: str, label: str, src: str) -> float:
    key = unit.strip().lower().replace("·", ".")
    if key not in table:
        raise InputError(f"ANALOG:UNITS of channel {label!r} is {unit!r}, not a known {kind} unit "
                         f"({', '.join(sorted(table))}); fix the parameter.", src)
    return table[key]


def read_force_plates(path: str | os.PathLike, *, threshold: float = 20.0, lowpass_hz: float | None = None,
                      lowpass_order: int = 2, rotation=None, time_offset: float = 0.0,
                      start: float | None = None, end: float | None = None, plates=None) -> ForcePlates:
    """Force plates of a c3d trial (module docstring); ``rotation`` (lab → model) None keeps the lab frame.

    Args:
        threshold: normal force [N] below which a plate is unloaded (0: never).
        lowpass_hz: zero-lag low-pass cutoff [Hz] on F and M (None: unfiltered).
        start, end: keep only the samples in [start, end] s (after ``time_offset``), before filtering — the filter
            then sees only this window (its start-up transient falls inside it).
        plates: 1-based plate numbers to keep (None: all ``USED`` plates).

    Raises InputError naming the file and the parameter: no FORCE_PLATFORM group or none used, a plate type other
    than 1–4, CORNERS/ORIGIN/CHANNEL/CAL_MATRIX missing or too short, a channel number beyond the analog channels,
    unknown units, a vertical force pointing down after ``rotation`` (wrong rotation or sign).
    """
    from drake_limb.emg.io import read_c3d_analogs

    src = str(path)
    analogs = read_c3d_analogs(src)  # InputError: no ezc3d, no file, unreadable, no analog channels
    import ezc3d

    params = ezc3d.c3d(src)["parameters"]
    fp = params.get("FORCE_PLATFORM")
    if not fp or "USED" not in fp or int(np.atleast_1d(fp["USED"]["value"])[0]) == 0:
        raise InputError("the c3d has no force plates (FORCE_PLATFORM:USED is missing or 0); GRF must come from "
                         "another file (e.g. an OpenSim .mot).", src)
    used = int(np.atleast_1d(fp["USED"]["value"])[0])
    types = np.atleast_1d(np.asarray(_param(fp, "TYPE", src))).astype(int)
    if len(types) < used:
        raise InputError(f"FORCE_PLATFORM:TYPE has {len(types)} values for USED={used} plates", src)
    corners_all = np.asarray(_param(fp, "CORNERS", src), dtype=float)   # ezc3d: (3, 4, plates)
    origin_all = np.asarray(_param(fp, "ORIGIN", src), dtype=float)     # (3, plates)
    channel_all = np.asarray(_param(fp, "CHANNEL", src)).astype(int)    # (channels, plates)
    if corners_all.ndim == 2:
        corners_all = corners_all[:, :, None]
    if origin_all.ndim == 1:
        origin_all = origin_all[:, None]
    if channel_all.ndim == 1:
        channel_all = channel_all[:, None]
    point_units = str(np.atleast_1d(params["POINT"].get("UNITS", {}).get("value", ["m"]))[0]).strip() or "m"
    if point_units.lower() not in _LENGTH:
        raise InputError(f"POINT:UNITS {point_units!r} is not mm, cm or m; the plate corners cannot be placed", src)
    length = _LENGTH[point_units.lower()]
    units = analogs.units or ("",) * len(analogs.labels)
    time = analogs.time - time_offset
    keep = np.ones(len(time), bool)
    if start is not None or end is not None:
        t0, t1 = (time[0] if start is None else start), (time[-1] if end is None else end)
        keep = (time >= t0 - 1e-9) & (time <= t1 + 1e-9)
        if not keep.any():
            raise InputError(f"no analog samples in [{t0:g}, {t1:g}] s; the file covers [{time[0]:g}, "
                             f"{time[-1]:g}] s (time_offset {time_offset:g} s)", src)
    time, channel_data = time[keep], analogs.data[keep]
    wanted = range(1, used + 1) if plates is None else plates
    out = []
    for number in wanted:
        i = int(number) - 1
        if not 0 <= i < used:
            raise InputError(f"no force plate {number}: the file has {used} (FORCE_PLATFORM:USED)", src)
        kind = int(types[i])
        if kind not in CHANNELS_PER_TYPE:
            raise InputError(f"FORCE_PLATFORM:TYPE of plate {number} is {kind}; only types 1, 2, 3 (Kistler) and 4 "
                             "(with CAL_MATRIX) are supported. Export the plate as type 2 or 4.", src)
        n_ch = CHANNELS_PER_TYPE[kind]
        if corners_all.shape[:2] != (3, 4) or corners_all.shape[2] <= i:
            raise InputError(f"FORCE_PLATFORM:CORNERS has shape {corners_all.shape}, no 4 corners for plate "
                             f"{number}", src)
        if origin_all.shape[0] != 3 or origin_all.shape[1] <= i:
            raise InputError(f"FORCE_PLATFORM:ORIGIN has shape {origin_all.shape}, no origin for plate {number}", src)
        if channel_all.shape[0] < n_ch or channel_all.shape[1] <= i:
            raise InputError(f"FORCE_PLATFORM:CHANNEL has shape {channel_all.shape}: plate {number} (type {kind}) "
                             f"needs {n_ch} channels", src)
        chans = channel_all[:n_ch, i]
        bad = [int(c) for c in chans if not 1 <= c <= len(analogs.labels)]
        if bad:
            raise InputError(f"FORCE_PLATFORM:CHANNEL of plate {number} names analog channel(s) {bad}, but the file "
                             f"has {len(analogs.labels)} (ANALOG:USED); the plate's channels are missing.", src)
        idx = [int(c) - 1 for c in chans]
        labels = tuple(analogs.labels[k] for k in idx)
        raw = channel_data[:, idx].copy()
        for j, k in enumerate(idx):
            what = KIND[kind][j]
            if what == "force":
                raw[:, j] *= _unit_scale(_FORCE, units[k] or "N", "force", labels[j], src)
            elif what == "moment":
                raw[:, j] *= _unit_scale(_MOMENT, units[k] or f"N{point_units}", "moment", labels[j], src)
            elif what == "length":
                raw[:, j] *= _unit_scale(_LENGTH, units[k] or point_units, "length", labels[j], src)
        R, S = plate_frame(corners_all[:, :, i].T * length)
        r = origin_all[:, i] * length
        if kind == 1:
            F = raw[:, :3]
            M_S = free_moment_wrench(F, np.column_stack([raw[:, 3:5], np.zeros(len(raw))]), raw[:, 5])
        elif kind == 3:
            a, b, az0 = r
            F, M_O = kistler_wrench(raw, a, b)
            M_S = surface_moment(F, M_O, (0.0, 0.0, -abs(az0)))
        else:
            if kind == 4:
                cal = np.asarray(fp.get("CAL_MATRIX", {}).get("value", []), dtype=float)
                if cal.ndim != 3 or cal.shape[:2] != (6, 6) or cal.shape[2] <= i:
                    raise InputError(f"FORCE_PLATFORM:CAL_MATRIX (shape {cal.shape}) has no 6 × 6 matrix for type-4 "
                                     f"plate {number}", src)
                # [F; M] = C v with C[i, j] = CAL_MATRIX value i + 6 j (column-major; ezc3d's (6, 6, plates)
                # array is indexed [i, j, plate]). The result is in N and N·POINT:UNITS unless the channels state
                # force / moment units (voltages are calibrated by C).
                raw = raw @ cal[:, :, i].T
                fu, mu = units[idx[0]].strip().lower(), units[idx[3]].strip().lower()
                raw[:, :3] *= _FORCE.get(fu, 1.0)
                raw[:, 3:] *= _MOMENT.get(mu, _MOMENT.get(f"n{point_units.lower()}", 1.0))
            if r[2] > 0:
                r = -r
            F, M_S = raw[:, :3], surface_moment(raw[:, :3], raw[:, 3:], r)
        if lowpass_hz:
            both = lowpass(np.hstack([F, M_S]), analogs.rate, lowpass_hz, lowpass_order, src)
            F, M_S = both[:, :3], both[:, 3:]
        p, T = cop_and_free_moment(F, M_S)
        T[:, :2] = 0.0   # zero by construction of p; drop the round-off
        loaded = np.abs(F[:, 2]) >= threshold if threshold > 0 else np.abs(F[:, 2]) > 0
        F = np.where(loaded[:, None], F, 0.0)
        T = np.where(loaded[:, None], T, 0.0)
        p = np.where(loaded[:, None], p, 0.0)
        out.append(Plate(number=int(number), type=kind, channels=labels, corners=corners_all[:, :, i].T * length,
                         centre=S, axes=R, force=F @ R.T, cop=S + p @ R.T, torque=T @ R.T, loaded=loaded))
    data = ForcePlates(src, time, analogs.rate, tuple(out), lowpass_hz=lowpass_hz,
                       threshold=threshold)
    if rotation is not None:
        data = data.rotated(rotation)
        for pl in data.plates:
            if pl.loaded.any() and np.median(pl.force[pl.loaded, 1]) < 0:
                raise InputError(f"plate {pl.number}: the vertical (Y) force in the model frame is mostly negative "
                                 f"(median {np.median(pl.force[pl.loaded, 1]):.0f} N) with rotation {rotation!r}; "
                                 "the rotation lab → model is wrong (Y must point up).", src)
    return data


def write_grf_mot(path: str | os.PathLike, data: ForcePlates, *, name: str | None = None) -> None:
    """The GRF table of ``data`` as an OpenSim .mot (module docstring layout); readable by ``load_trial``."""
    from drake_limb.io.storage import write_storage

    if data.frame != "model":
        raise InputError("write the GRF in the model frame: give a rotation lab → model (e.g. 'x=-90')", str(path))
    write_storage(path, data.time, data.columns(), name=name or os.path.splitext(os.path.basename(str(path)))[0])


@dataclass(frozen=True)
class TrcAlignment:
    """How a .trc exported from a c3d sits in it: rotation lab → trc frame R (p_trc = R p_c3d + t), translation t
    [m], time_offset [s] (t_trc = t_c3d − time_offset), the trc's analog-rate time window, and the fit's residual
    RMS [m] over ``markers`` common markers."""

    rotation: np.ndarray
    translation: np.ndarray
    time_offset: float
    window: tuple[float, float]
    residual_rms: float
    markers: int
    snapped: bool


def align_to_trc(c3d_path: str | os.PathLike, trc) -> TrcAlignment:
    """Rotation and time base of a .trc (``MarkerData``) written from the c3d ``c3d_path``.

    The trc's first row is c3d point frame ``OrigDataStartFrame`` (1-based, trc header); the rotation is the
    least-squares fit (Kabsch) of the common markers over the trc's frames, snapped to the nearest signed axis
    permutation when it is within 0.5° of one (lab frames are axis-aligned), and refused when the residual is
    above 5 mm (the trc is not from this c3d, or the markers are relabelled).
    """
    import ezc3d

    src = str(c3d_path)
    start = trc.header.get("OrigDataStartFrame", "").strip()
    if not start.isdigit():
        raise InputError("the .trc header has no OrigDataStartFrame: the c3d frame of its first row is unknown; give "
                         "--time-offset and --rotation instead.", trc.path)
    c = ezc3d.c3d(src)
    labels = [str(x).strip() for x in c["parameters"]["POINT"]["LABELS"]["value"]]
    rate = float(np.atleast_1d(c["parameters"]["POINT"]["RATE"]["value"])[0])
    unit = str(np.atleast_1d(c["parameters"]["POINT"].get("UNITS", {}).get("value", ["m"]))[0]).strip().lower()
    pts = np.asarray(c["data"]["points"], dtype=float)[:3] * _LENGTH.get(unit, 1.0)   # (3, markers, frames)
    first = int(c["header"]["points"]["first_frame"])                                  # 0-based
    k0 = int(start) - 1 - first
    if not 0 <= k0 < pts.shape[2]:
        raise InputError(f"OrigDataStartFrame {start} is outside the c3d's frames {first + 1}–{first + pts.shape[2]}",
                         trc.path)
    n = min(len(trc.time), pts.shape[2] - k0)
    common = [m for m in trc.markers if m in labels]
    if len(common) < 3:
        raise InputError(f"only {len(common)} markers are named alike in the .trc and the c3d; cannot fit the "
                         "rotation: give --rotation.", trc.path)
    A = np.concatenate([pts[:, labels.index(m), k0:k0 + n].T for m in common])
    B = np.concatenate([trc.marker(m)[:n] for m in common])
    ok = np.isfinite(A).all(axis=1) & np.isfinite(B).all(axis=1) & ~(A == 0).all(axis=1)
    A, B = A[ok], B[ok]
    ca, cb = A.mean(axis=0), B.mean(axis=0)
    U, _, Vt = np.linalg.svd((A - ca).T @ (B - cb))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    snap = np.round(R)
    snapped = bool(np.all(np.abs(snap).sum(axis=0) == 1) and np.all(np.abs(snap).sum(axis=1) == 1)
                   and np.degrees(np.arccos(np.clip((np.trace(snap.T @ R) - 1) / 2, -1, 1))) < 0.5)
    if snapped:
        R = snap
    t = cb - R @ ca
    res = float(np.sqrt(np.mean(np.sum((A @ R.T + t - B) ** 2, axis=1))))
    if res > 5e-3:
        raise InputError(f"the .trc markers do not match the c3d's (fit residual {1000 * res:.1f} mm over "
                         f"{len(common)} markers); is the .trc exported from {os.path.basename(src)}?", trc.path)
    offset = (int(start) - 1) / rate - float(trc.time[0])
    analog_rate = float(np.atleast_1d(c["parameters"]["ANALOG"]["RATE"]["value"])[0])
    # Through the last frame's analog sub-frames; from the row count (trc times are often rounded to 1 ms).
    end = float(trc.time[0]) + len(trc.time) / rate - 1.0 / analog_rate
    return TrcAlignment(R + 0.0, t, offset, (float(trc.time[0]), end), res, len(common), snapped)
