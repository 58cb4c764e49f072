"""Predicted ground reaction per force plate from Drake's hydroelastic contact results: force, centre of pressure
(CoP) and free moment, in the layout of the measured GRF (OpenSim's ``ground_force_v*``, ``_p*``, ``ground_torque_*``).

Per plate P, the contact pairs (sole geometry, plate geometry) are summed into one wrench on the shoe about the world
origin O: f = Σ f_k, M_O = Σ (τ_k + c_k × f_k), with f_k, τ_k the force and torque on the shoe at the contact-surface
centroid c_k (Drake's ``F_Ac_W`` acts on geometry M's body: the sign flips when the sole is N).

The CoP is the point p on the plate surface (height h along the vertical axis) about which the moment has no
horizontal component — the force-plate definition used by OpenSim's GRF files. With y vertical, r = p − O:

    M_p = M_O − r × f,   M_p,x = 0, M_p,z = 0   ⇒   r_x = (M_O,z + h f_x) / f_y,   r_z = (−M_O,x + h f_z) / f_y,

and the free moment is the vertical component left, T_y = M_O,y − (r_z f_x − r_x f_z). Below ``threshold`` [N] of
vertical force the CoP is undefined (NaN) and the wrench is reported as zero.

A pressure patch (faces with areas A_i, centroids c_i and pressures p_i on a flat surface, normal n) has the CoP
Σ p_i A_i c_i / Σ p_i A_i — the same point as the wrench CoP when the patch lies on the plate plane
(``patch_center_of_pressure``, tested against it).

Scalar types: the functions take floats or numpy object arrays of AutoDiffXd (the float path is unchanged), and
``GroundReactionReporter_[T]`` (T = float or AutoDiffXd; ``GroundReactionReporter`` is the float one) is
scalar-convertible: it reads the AutoDiffXd plant's contact results. The swing/stance switch (``threshold``) is
decided on the value (piecewise derivatives). What Drake 1.51 differentiates — hydroelastic compliant–rigid and
compliant–compliant pairs, meshes included, not compliant half spaces against compliant geometry (refused at any
scalar type) — is stated in ``drake_limb.contact.metrics``; the reporter is checked on compliant sole pads over a
rigid plate and floor against finite differences (tests/optimization/test_autodiff_systems.py).
"""

from __future__ import annotations

import sys

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults, ContactResults_
from pydrake.systems.framework import LeafSystem_, ValueProducer
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_limb.muscles.autodiff import is_autodiff, values


def _dtype(*xs):
    """object when any of ``xs`` holds AutoDiffXd entries (an AutoDiffXd scalar or object array), else float."""
    return object if any(isinstance(x, AutoDiffXd) or is_autodiff(np.asarray(x)) for x in xs) else float


def wrench_about_origin(forces_W, torques_W, points_W) -> tuple[np.ndarray, np.ndarray]:
    """(f, M_O): the sum of forces f_k [N] with torques τ_k [N m] applied at points c_k [m], about the origin."""
    dt = _dtype(forces_W, torques_W, points_W)
    f = np.asarray(forces_W, dtype=dt).reshape(-1, 3)
    tau = np.asarray(torques_W, dtype=dt).reshape(-1, 3)
    c = np.asarray(points_W, dtype=dt).reshape(-1, 3)
    return f.sum(axis=0), (tau + np.cross(c, f)).sum(axis=0)


def center_of_pressure(force, moment_O, *, height: float = 0.0, vertical_axis: int = 1,
                       threshold: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(CoP [m], free moment [N m] (only its vertical component is non-zero)) of the wrench (f, M_O) on the plane
    {p : p[vertical_axis] = height}; (NaN, 0) when f[vertical] ≤ threshold (module docstring)."""
    dt = _dtype(force, moment_O)
    f, M = np.asarray(force, dtype=dt), np.asarray(moment_O, dtype=dt)
    v = vertical_axis
    a, b = (v + 1) % 3, (v + 2) % 3  # (x, z) for y vertical: a right-handed cycle (v, a, b)
    if not values(f[v]) > threshold:
        return np.full(3, np.nan, dtype=dt), np.zeros(3, dtype=dt)
    r = np.zeros(3, dtype=dt)
    r[v] = height
    # M_p = M − r × f. Components a and b must vanish; with the cycle (v, a, b):
    # (r × f)_a = r_b f_v − r_v f_b and (r × f)_b = r_v f_a − r_a f_v.
    r[b] = (M[a] + height * f[b]) / f[v]
    r[a] = (height * f[a] - M[b]) / f[v]
    M_p = M - np.cross(r, f)
    free = np.zeros(3, dtype=dt)
    free[v] = M_p[v]
    return r, free


def patch_center_of_pressure(centroids, areas, pressures) -> np.ndarray:
    """Σ p_i A_i c_i / Σ p_i A_i [m] of a pressure patch (NaN when it carries no load)."""
    c = np.asarray(centroids, dtype=float).reshape(-1, 3)
    w = np.asarray(areas, dtype=float) * np.asarray(pressures, dtype=float)
    return (w @ c) / w.sum() if w.sum() > 0 else np.full(3, np.nan)


def grf_row(force, moment_O, *, height: float, vertical_axis: int = 1, threshold: float = 1.0) -> np.ndarray:
    """The 9-vector [f, CoP, free moment] of a measured-GRF row; zero force and NaN CoP below ``threshold``."""
    cop, free = center_of_pressure(force, moment_O, height=height, vertical_axis=vertical_axis,
                                   threshold=threshold)
    dt = _dtype(force, moment_O)
    f = np.asarray(force, dtype=dt) if np.all(np.isfinite(values(cop))) else np.zeros(3, dtype=dt)
    return np.concatenate([f, cop, free])


def plate_wrenches(contact_results: ContactResults, plate_of: dict, sole_ids: set) -> dict:
    """{plate: (f, M_O)} on the shoe, summed over the hydroelastic pairs (sole, surface); ``plate_of`` maps a
    surface GeometryId to its plate (or "floor") name."""
    out = {}
    for k in range(contact_results.num_hydroelastic_contacts()):
        info = contact_results.hydroelastic_contact_info(k)
        surface = info.contact_surface()
        id_M, id_N = surface.id_M(), surface.id_N()
        if id_M in sole_ids and id_N in plate_of:
            sign, plate = 1.0, plate_of[id_N]
        elif id_N in sole_ids and id_M in plate_of:
            sign, plate = -1.0, plate_of[id_M]
        else:
            continue
        F = info.F_Ac_W()
        f, M = wrench_about_origin(sign * F.translational(), sign * F.rotational(), surface.centroid())
        f0, M0 = out.get(plate, (np.zeros(3), np.zeros(3)))
        out[plate] = (f0 + f, M0 + M)
    return out


@TemplateSystem.define("GroundReactionReporter_", T_list=(float, AutoDiffXd), scope=sys.modules[__name__])
def GroundReactionReporter_(T):

    class Impl(LeafSystem_[T]):
        """Per-plate predicted GRF from the plant's ``contact_results``.

        Outputs: ``grf_<plate>`` for each plate (and ``grf_floor`` when there is a floor) and ``grf_total`` (all
        surfaces together, CoP on the plane at ``total_height``), each 9: force on the foot [N], CoP [m], free
        moment [N m], world frame. Scalar-convertible (float, AutoDiffXd; module docstring).

        Args:
            plate_of: surface GeometryId → plate name (floor tiles → "floor").
            sole_ids: the shoe's sole GeometryIds.
            heights: plate name → surface height [m] along ``vertical_axis``.
        """

        def _construct(self, *, plate_of: dict, sole_ids, heights: dict, total_height: float, vertical_axis: int = 1,
                       threshold: float = 1.0, converter=None):
            self._init_args = dict(plate_of=dict(plate_of), sole_ids=set(sole_ids), heights=dict(heights),
                                   total_height=float(total_height), vertical_axis=vertical_axis,
                                   threshold=threshold)
            LeafSystem_[T].__init__(self, converter)
            self.set_name("ground_reaction_reporter")
            self._plate_of, self._sole_ids = dict(plate_of), set(sole_ids)
            self._heights, self._total_height = dict(heights), float(total_height)
            self._v, self._threshold = vertical_axis, threshold
            self._results = self.DeclareAbstractInputPort("contact_results", AbstractValue.Make(ContactResults_[T]()))
            ticket = {self._results.ticket()}
            self._names = list(dict.fromkeys(self._plate_of.values()))
            model = AbstractValue.Make({})
            self._rows = self.DeclareCacheEntry(
                description="per-plate ground reaction", value_producer=ValueProducer(allocate=model.Clone,
                                                                                      calc=self._calc_rows),
                prerequisites_of_calc=ticket)
            for name in self._names + ["total"]:
                self.DeclareVectorOutputPort(f"grf_{name}", 9,
                                             lambda context, out, n=name: out.SetFromVector(
                                                 self._rows.Eval(context)[n]),
                                             prerequisites_of_calc=ticket)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, **other._init_args, converter=converter)

        @property
        def plates(self) -> list[str]:
            return list(self._names)

        def _calc_rows(self, context, abstract_value):
            wrenches = plate_wrenches(self._results.Eval(context), self._plate_of, self._sole_ids)
            zero = (np.zeros(3), np.zeros(3))
            rows = {n: grf_row(*wrenches.get(n, zero), height=self._heights[n], vertical_axis=self._v,
                               threshold=self._threshold) for n in self._names}
            f = sum((w[0] for w in wrenches.values()), np.zeros(3))
            M = sum((w[1] for w in wrenches.values()), np.zeros(3))
            rows["total"] = grf_row(f, M, height=self._total_height, vertical_axis=self._v,
                                    threshold=self._threshold)
            if T is not float:  # plates without contact give float rows: AutoDiffXd constants
                rows = {n: np.array([x if isinstance(x, AutoDiffXd) else AutoDiffXd(float(x)) for x in r],
                                    dtype=object) for n, r in rows.items()}
            abstract_value.set_value(rows)

    return Impl


GroundReactionReporter = GroundReactionReporter_[None]


def AddGroundReactionReporter(builder, plant, ground, ids, *, vertical_axis: int = 1) -> GroundReactionReporter:
    """Add a ``GroundReactionReporter`` for the ``Ground``'s plates and floor (``ShoeIds`` from the shoe's hook) fed by
    the plant's contact results; the total's CoP is on the first plate's surface plane."""
    plate_names = {p.name for p in ground.plates}
    plate_of = {gid: (name if name in plate_names else "floor") for name, gid in ids.surfaces.items()}
    heights = {p.name: p.height for p in ground.plates}
    if ground.floor_tiles:
        heights["floor"] = ground.floor_height
    reporter = builder.AddSystem(GroundReactionReporter(plate_of=plate_of, sole_ids=set(ids.sole.values()),
                                                        heights=heights, total_height=ground.plates[0].height,
                                                        vertical_axis=vertical_axis))
    builder.Connect(plant.get_contact_results_output_port(), reporter.get_input_port(0))
    return reporter
