"""Read marker trajectories from a ``.trc`` file (Motion Analysis / OpenSim track-row-column format).

Layout: line 1 ``PathFileType 4 (X/Y/Z) name``; line 2 header keys (DataRate, CameraRate, NumFrames, NumMarkers,
Units, ...); line 3 their values; line 4 ``Frame# Time`` and the marker names (each followed by two empty cells);
line 5 the ``X1 Y1 Z1 ...`` labels; then (after optional blank lines) one row per frame. A gap (marker not seen)
is an empty field, or (``zeros_as_gaps``, the default) a marker at exactly (0, 0, 0): Motion Analysis exports of
the Grand Challenge trials write gaps that way (e.g. DM_smooth1_new.trc, R_Knee_Lateral); a real marker at the
lab origin to the file's precision does not happen. Gaps become NaN and are counted per marker (``gaps``). Positions are returned in meters whatever the file's
``Units`` (mm, cm, m).
"""

from __future__ import annotations

import dataclasses
import difflib
import os
from dataclasses import dataclass

import numpy as np

from drake_limb.errors import InputError

UNITS = {"mm": 1e-3, "millimeters": 1e-3, "cm": 1e-2, "centimeters": 1e-2, "m": 1.0, "meters": 1.0}


@dataclass(frozen=True, eq=False)
class MarkerData:
    """Marker trajectories.

    Attributes:
        path: the source file.
        rate: data rate [Hz] (header ``DataRate``).
        units: the file's unit flag (positions are converted to meters regardless).
        markers: marker names, in file order.
        frame: (n,) frame numbers.
        time: (n,) times [s].
        positions: (n, m, 3) positions [m] in the lab frame of the file; NaN where the marker is missing.
        header: the header's key → value fields (line 2 → line 3), e.g. ``OrigDataStartFrame``.
    """

    path: str
    rate: float
    units: str
    markers: tuple[str, ...]
    frame: np.ndarray
    time: np.ndarray
    positions: np.ndarray
    header: dict = dataclasses.field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.time)

    @property
    def gaps(self) -> dict[str, int]:
        """Number of frames each marker is missing in (markers with no gap included, with 0)."""
        missing = np.isnan(self.positions).any(axis=2)
        return {m: int(missing[:, j].sum()) for j, m in enumerate(self.markers)}

    def index(self, name: str) -> int:
        if name not in self.markers:
            close = difflib.get_close_matches(name, self.markers, n=3, cutoff=0.6)
            hint = f"did you mean {', '.join(map(repr, close))}?" if close else f"it has {list(self.markers)}."
            raise InputError(f"no marker named {name!r}; {hint} Check the marker set against the file.", self.path)
        return self.markers.index(name)

    def marker(self, name: str) -> np.ndarray:
        """(n, 3) trajectory of ``name`` [m]; InputError naming close matches if unknown."""
        return self.positions[:, self.index(name)]

    def select(self, names) -> MarkerData:
        """Only the markers ``names`` (in that order); InputError for unknown names (all of them listed)."""
        names = list(names)
        unknown = [n for n in names if n not in self.markers]
        if unknown:
            if len(unknown) == 1:
                self.index(unknown[0])
            raise InputError(f"no markers named {unknown}; the file has {list(self.markers)}.", self.path)
        idx = [self.markers.index(n) for n in names]
        return dataclasses.replace(self, markers=tuple(names), positions=self.positions[:, idx])

    def window(self, t0: float, t1: float) -> MarkerData:
        """Frames with t0 <= time <= t1 [s] (tolerance 1e-9 s); InputError if none."""
        keep = (self.time >= t0 - 1e-9) & (self.time <= t1 + 1e-9)
        if not keep.any():
            raise InputError(f"no frames in [{t0:g}, {t1:g}] s; the file covers [{self.time[0]:g}, "
                             f"{self.time[-1]:g}] s.", self.path)
        return dataclasses.replace(self, frame=self.frame[keep], time=self.time[keep],
                                   positions=self.positions[keep])

    def mean(self, t0: float | None = None, t1: float | None = None) -> dict[str, np.ndarray]:
        """Mean position [m] of each marker over [t0, t1] (whole file by default), ignoring gaps; markers never
        seen are left out."""
        d = self.window(self.time[0] if t0 is None else t0, self.time[-1] if t1 is None else t1)
        out = {}
        for j, m in enumerate(d.markers):
            p = d.positions[:, j]
            ok = ~np.isnan(p).any(axis=1)
            if ok.any():
                out[m] = p[ok].mean(axis=0)
        return out


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.rstrip("\r\n").split("\t")]


def read_trc(path: str | os.PathLike, markers=None, *, zeros_as_gaps: bool = True) -> MarkerData:
    """Read ``path`` into MarkerData (meters).

    Args:
        markers: optional marker names to keep (in this order); unknown names raise InputError.
        zeros_as_gaps: a marker whose three values are exactly 0 in a frame is missing there (module docstring).

    Raises:
        InputError naming the file and the line: missing file, short header, unknown ``Units``, no or
        non-numeric ``DataRate``, NumMarkers disagreeing with the names, a row with too many or too few fields
        (truncated), a non-numeric value, fewer rows than ``NumFrames`` (truncated file), times not increasing.
    """
    src = str(path)
    try:
        with open(path, encoding="utf-8-sig") as f:
            lines = f.read().splitlines()
    except FileNotFoundError:
        raise InputError("marker file not found; check the path.", src) from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"cannot read the marker file ({e}); is it a .trc text file?", src) from None
    if len(lines) < 5 or not lines[0].startswith("PathFileType"):
        raise InputError("not a .trc file: expected a 'PathFileType' first line and a 5-line header.", src)
    keys, values = _cells(lines[1]), _cells(lines[2])
    header = {k: v for k, v in zip(keys, values) if k}
    units = header.get("Units", "").strip()
    if units.lower() not in UNITS:
        raise InputError(f"header Units={units!r} is not one of mm, cm, m; set the Units field (line 3) to the "
                         "unit the positions are in.", src)
    scale = UNITS[units.lower()]
    try:
        rate = float(header.get("DataRate", ""))
    except ValueError:
        raise InputError(f"header DataRate={header.get('DataRate')!r} is not a number (line 3).", src) from None
    if not np.isfinite(rate) or rate <= 0:
        raise InputError(f"header DataRate={rate} must be positive (line 3).", src)
    names_row = _cells(lines[3])
    if len(names_row) < 2 or names_row[0].lower() != "frame#" or names_row[1].lower() != "time":
        raise InputError("line 4 must start with 'Frame#' and 'Time' followed by the marker names.", src)
    names = [n for n in names_row[2:] if n]
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise InputError(f"line 4: duplicate marker names {dup}.", src)
    declared = header.get("NumMarkers")
    if declared is not None and declared.strip().isdigit() and int(declared) != len(names):
        raise InputError(f"header NumMarkers={declared} but line 4 names {len(names)} markers.", src)
    n_fields = 2 + 3 * len(names)
    rows, frames, times = [], [], []
    for line_no, line in enumerate(lines[5:], start=6):
        if not line.strip():
            continue
        cells = _cells(line)
        # Trailing tabs after the last value are allowed; a gap keeps its (empty) cells, so a row with fewer
        # fields than the header implies is a truncated row.
        while len(cells) > n_fields and cells[-1] == "":
            cells.pop()
        if len(cells) != n_fields:
            what = "the row is truncated" if len(cells) < n_fields else "there are extra values"
            raise InputError(f"line {line_no}: {len(cells)} fields, expected {n_fields} (Frame#, Time and 3 per "
                             f"marker for {len(names)} markers); {what}. Re-export the file (gaps must be kept "
                             "as empty tab-separated fields).", src)
        try:
            frames.append(int(float(cells[0])))
            times.append(float(cells[1]))
            row = [float(c) if c else np.nan for c in cells[2:]]
        except ValueError:
            bad = next(c for c in cells if c and not _is_number(c))
            raise InputError(f"line {line_no}: value {bad!r} is not a number.", src) from None
        rows.append(row)
    if not rows:
        raise InputError("no data rows after the header; the file is empty or truncated.", src)
    declared_frames = header.get("NumFrames", "").strip()
    if declared_frames.isdigit() and int(declared_frames) != len(rows):
        raise InputError(f"header NumFrames={declared_frames} but the file has {len(rows)} data rows; the file "
                         "may be truncated. Re-export it or correct NumFrames.", src)
    time = np.array(times)
    if np.any(np.diff(time) <= 0):
        k = int(np.flatnonzero(np.diff(time) <= 0)[0]) + 1
        raise InputError(f"frame {frames[k]}: time {time[k]:g} s does not increase from {time[k - 1]:g} s.", src)
    pos = np.array(rows, dtype=float).reshape(len(rows), len(names), 3) * scale
    # A marker counts as missing in a frame if any of its three coordinates is empty.
    pos[np.isnan(pos).any(axis=2)] = np.nan
    if zeros_as_gaps:
        pos[(pos == 0.0).all(axis=2)] = np.nan
    data = MarkerData(src, rate, units, tuple(names), np.array(frames), time, pos, header)
    return data if markers is None else data.select(markers)


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def write_trc(path: str | os.PathLike, data: MarkerData, *, units: str = "mm") -> None:
    """Write ``data`` as a .trc (gaps as empty fields), positions converted to ``units``."""
    if units.lower() not in UNITS:
        raise InputError(f"units {units!r} must be one of mm, cm, m.", str(path))
    s = 1.0 / UNITS[units.lower()]
    n, m = len(data.time), len(data.markers)
    out = [f"PathFileType\t4\t(X/Y/Z)\t{os.path.basename(str(path))}",
           "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
           f"{data.rate:.2f}\t{data.rate:.2f}\t{n}\t{m}\t{units}\t{data.rate:.2f}\t1\t{n}",
           "Frame#\tTime\t" + "".join(f"{name}\t\t\t" for name in data.markers).rstrip("\t"),
           "\t\t" + "\t".join(f"X{j + 1}\tY{j + 1}\tZ{j + 1}" for j in range(m)), ""]
    for k in range(n):
        vals = ["" if np.isnan(v) else f"{v * s:.6f}" for v in data.positions[k].ravel()]
        out.append(f"{int(data.frame[k])}\t{data.time[k]:.6f}\t" + "\t".join(vals))
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")
