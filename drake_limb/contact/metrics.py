"""Knee contact metrics from Drake hydroelastic contact results: per-compartment force, centre of pressure, area and
peak pressure, as pure functions plus a LeafSystem that wires them to ports.

Drake reports one ``HydroelasticContactInfo`` per geometry pair (M, N); ``F_Ac_W()`` is the spatial force on M's
body at the contact-surface centroid C, expressed in world. For a pair whose "side" geometry S (the tibial insert
or the patellar button) is N, the force on S is −F_Ac_W. Per face i of the contact surface (area A_i, centroid c_i,
pressure p_i = e_MN at c_i):

    contact area      A   = Σ A_i
    centre of pressure  p_CoP_W = Σ p_i A_i c_i / Σ p_i A_i     (force-weighted: p_i A_i is the face's normal force)
    peak pressure     p_max = max p_i

Several pairs (e.g. the button against both femoral halves) are summed into one compartment: forces and areas add,
CoPs combine weighted by Σ p_i A_i, the peak is the max.

Scalar types: the functions take ``ContactResults`` of float or AutoDiffXd (the plant's ``ToAutoDiffXd()`` copy),
and ``KneeContactReporter_[T]`` (T = float or AutoDiffXd; ``KneeContactReporter`` is the float one) is scalar-
convertible. AutoDiff derivatives are those of Drake's AutoDiffXd contact surfaces (faces' areas, centroids and
pressures differentiated with respect to the geometry poses) and forces, for the current set of faces: the face
set, the peak pressure's face (max p_i) and the in/out-of-contact switch are decided on the values, so derivatives
are piecewise. What Drake 1.51 differentiates (measured, drake 1.51.1 wheel): hydroelastic compliant–rigid and
compliant–compliant pairs, primitives and meshes (a compliant box on a rigid box, on a compliant box and on a rigid
half space; the DM knee's compliant insert mesh on its rigid femoral-component mesh), on continuous plants and on
the discrete SAP plant (Drake issue #14136 "AutoDiff support for hydroelastic contact", closed, PR #14943 and
#15040 wiring the derivatives through ``QueryObject``; issue #21370 "Initial support of AutoDiff through SAP",
closed). Not differentiable, because Drake refuses them at any scalar type: a compliant geometry against a compliant
half space, and rigid–rigid pairs under the hydroelastic-only model (under ``hydroelastic_with_fallback`` they become
point contacts, not hydroelastic contacts, and never reach these reporters). Caveat outside the reporters, measured:
Drake 1.51's ``MultibodyPlant.ToAutoDiffXd()`` drops the joint actuators' PD gains (``has_controller()`` is False on
the copy), so an AutoDiff copy of a rig whose flexion is PD-held computes another SAP step (1.7 N of the DM knee's
lateral force) until the gains are set again on the copy (``drake_limb.plant.scalar_conversion``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import sys

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.geometry import GeometryId, SceneGraphInspector
from pydrake.multibody.plant import ContactResults, ContactResults_
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem_, ValueProducer
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_limb.errors import InputError


@dataclass(frozen=True)
class PairContact:
    """Contact of one geometry pair (or of a compartment: a sum of pairs).

    force_W: force on the side geometry's body [N], world; force_on_other_W = −force_W.
    compressive: −force_W · axis_W [N] (positive when the side is pushed against ``axis_W``, the direction from the
        side towards its partner, e.g. the tibial superior axis).
    cop_W: pressure-weighted centroid of the contact faces [m] (NaN when there is no contact).
    area: Σ A_i [m²]; peak_pressure: max p_i [Pa]; pressure_force: Σ p_i A_i [N]; num_faces: contact polygons.
    """

    force_W: np.ndarray
    compressive: float
    cop_W: np.ndarray
    area: float
    peak_pressure: float
    pressure_force: float
    num_faces: int

    @property
    def force_on_other_W(self) -> np.ndarray:
        return -self.force_W


def no_contact(autodiff: bool = False) -> PairContact:
    """Metrics of a compartment out of contact (zero force and area, NaN centre of pressure); AutoDiffXd entries
    (no derivatives) when ``autodiff``."""
    if autodiff:
        zero = AutoDiffXd(0.0)
        return PairContact(np.full(3, zero), zero, np.full(3, AutoDiffXd(np.nan)), zero, zero, zero, 0)
    return PairContact(np.zeros(3), 0.0, np.full(3, np.nan), 0.0, 0.0, 0.0, 0)


def _is_autodiff_results(contact_results) -> bool:
    return isinstance(contact_results, ContactResults_[AutoDiffXd])


def resolve_geometry(inspector: SceneGraphInspector, geometry: GeometryId | str) -> GeometryId:
    """A GeometryId as is, or the unique geometry whose name equals ``geometry`` or ends with ``::geometry``."""
    if isinstance(geometry, GeometryId):
        return geometry
    matches = [g for g in inspector.GetAllGeometryIds()
               if inspector.GetName(g) == geometry or inspector.GetName(g).endswith("::" + geometry)]
    if len(matches) != 1:
        raise InputError(f"contact geometry name {geometry!r} matches {len(matches)} geometries (need exactly one)")
    return matches[0]


def _surface_sums(surface, autodiff: bool = False) -> tuple[float, float, np.ndarray, float, int]:
    """(Σ A_i, Σ p_i A_i, Σ p_i A_i c_i, max p_i, n) over the faces of a ContactSurface (AutoDiffXd entries for an
    AutoDiffXd surface, ``autodiff``; the peak is the pressure of the face with the largest value)."""
    field = surface.tri_e_MN() if surface.is_triangle() else surface.poly_e_MN()
    n = surface.num_faces()
    if autodiff:
        zero = AutoDiffXd(0.0)
        area = np.array([surface.area(i) for i in range(n)] + [zero], dtype=object)  # a zero: sums of no face
        centroid = np.array([surface.centroid(i) for i in range(n)] + [np.full(3, zero)], dtype=object)
        pressure = np.array([field.EvaluateCartesian(i, centroid[i]) for i in range(n)] + [zero], dtype=object)
        pa = pressure * area
        peak = pressure[int(np.argmax([p.value() for p in pressure[:n]]))] if n else zero
        return area.sum(), pa.sum(), pa @ centroid, peak, n
    # Float path: the per-face values come from Drake's accessors (the bindings have no bulk getter of a polygon
    # surface's areas, centroids or pressures); they are gathered with map() into arrays and the sums are numpy
    # (same values and operation order as a per-face loop: `faces_reference` in the tests). 1.5 → ~1.3 µs per face.
    faces = range(n)
    area = np.fromiter(map(surface.area, faces), dtype=float, count=n)
    centroids = list(map(surface.centroid, faces))
    pressure = np.fromiter(map(field.EvaluateCartesian, faces, centroids), dtype=float, count=n)
    centroid = np.array(centroids, dtype=float).reshape(n, 3)
    pa = pressure * area
    return float(area.sum()), float(pa.sum()), pa @ centroid, float(pressure.max(initial=0.0)), n


def compartment_contact(contact_results: ContactResults, pairs: Sequence[tuple[GeometryId, GeometryId]],
                        axis_W=(0.0, 0.0, 1.0)) -> PairContact:
    """Contact metrics summed over the hydroelastic pairs listed as (side, other) geometry ids (order of the pair
    in Drake's results does not matter). Pairs not in contact contribute nothing."""
    axis = np.asarray(axis_W, dtype=float)
    axis = axis / np.linalg.norm(axis)
    wanted = set(pairs)
    ad = _is_autodiff_results(contact_results)
    force = np.zeros(3)
    area = pa_sum = peak = 0.0
    pac = np.zeros(3)
    if ad:  # AutoDiffXd accumulators (the float path keeps its floats)
        zero = AutoDiffXd(0.0)
        force, pac, area, pa_sum, peak = np.full(3, zero), np.full(3, zero), zero, zero, zero
    n_faces = 0
    for k in range(contact_results.num_hydroelastic_contacts()):
        info = contact_results.hydroelastic_contact_info(k)
        surface = info.contact_surface()
        id_M, id_N = surface.id_M(), surface.id_N()
        if (id_M, id_N) in wanted:       # side is M: F_Ac_W acts on it
            sign = 1.0
        elif (id_N, id_M) in wanted:     # side is N: it receives −F_Ac_W
            sign = -1.0
        else:
            continue
        force += sign * np.asarray(info.F_Ac_W().translational())
        a, s, sc, pmax, n = _surface_sums(surface, ad)
        area += a
        pa_sum += s
        pac += sc
        peak = max(peak, pmax) if not ad else (pmax if pmax.value() > peak.value() else peak)
        n_faces += n
    if ad:
        cop = pac / pa_sum if pa_sum.value() > 0 else np.full(3, AutoDiffXd(np.nan))
        return PairContact(force, -force @ axis, cop, area, peak, pa_sum, n_faces)
    cop = pac / pa_sum if pa_sum > 0 else np.full(3, np.nan)
    return PairContact(force, float(-force @ axis), cop, area, peak, pa_sum, n_faces)


def all_pair_contacts(contact_results: ContactResults, inspector: SceneGraphInspector | None = None,
                      axis_W=(0.0, 0.0, 1.0)) -> dict[tuple[str, str], PairContact]:
    """Metrics of every hydroelastic pair in the results, keyed by (name_M, name_N) (or str of the ids), with the
    force reported on M."""
    out = {}
    for k in range(contact_results.num_hydroelastic_contacts()):
        s = contact_results.hydroelastic_contact_info(k).contact_surface()
        key = ((inspector.GetName(s.id_M()), inspector.GetName(s.id_N())) if inspector is not None
               else (str(s.id_M()), str(s.id_N())))
        out[key] = compartment_contact(contact_results, [(s.id_M(), s.id_N())], axis_W)
    return out


@TemplateSystem.define("KneeContactReporter_", T_list=(float, AutoDiffXd), scope=sys.modules[__name__])
def KneeContactReporter_(T):

    class Impl(LeafSystem_[T]):
        """Reports medial, lateral tibiofemoral and patellofemoral contact from Drake's ``ContactResults``.

        Input ``contact_results`` (abstract ContactResults, e.g. the plant's ``contact_results`` output).
        Outputs (world frame, SI): ``medial_force``, ``lateral_force``, ``patellofemoral_force`` (3 each: the force
        on the tibial insert / patellar button); ``medial_cop``, ``lateral_cop`` (3 each; NaN out of contact);
        ``contact_area`` (3: medial, lateral, PF) [m²]; ``peak_pressure`` (3: medial, lateral, PF) [Pa].

        Scalar-convertible (float, AutoDiffXd): the AutoDiffXd copy reads the AutoDiffXd plant's contact results
        (what Drake differentiates, and the piecewise parts: module docstring).

        Args:
            medial_pairs, lateral_pairs, patellofemoral_pairs: (side, other) geometry pairs: ids, or names
                resolved with ``inspector`` (side = tibial-insert or patellar-button geometry).
            inspector: needed only when pairs are given by name.
        """

        @property
        def pairs(self) -> dict:
            """The resolved geometry-id pairs of each compartment."""
            return dict(zip(("medial", "lateral", "patellofemoral"), self._pairs))

        def _construct(self, *, medial_pairs: Iterable, lateral_pairs: Iterable, patellofemoral_pairs: Iterable = (),
                       inspector: SceneGraphInspector | None = None, converter=None):
            def ids(pairs):
                out = []
                for side, other in pairs:
                    if not (isinstance(side, GeometryId) and isinstance(other, GeometryId)) and inspector is None:
                        raise InputError("KneeContactReporter: contact pairs given by name need the inspector")
                    out.append((resolve_geometry(inspector, side) if inspector else side,
                                resolve_geometry(inspector, other) if inspector else other))
                return out

            pairs = (ids(medial_pairs), ids(lateral_pairs), ids(patellofemoral_pairs))
            if not pairs[0] or not pairs[1]:
                raise InputError("KneeContactReporter: medial_pairs and lateral_pairs must each name ≥ 1 pair")
            self._setup(pairs, converter)

        def _construct_copy(self, other, converter=None):
            self._setup(other._pairs, converter)

        def _setup(self, pairs, converter):
            LeafSystem_[T].__init__(self, converter)
            self.set_name("knee_contact_reporter")
            self._pairs = pairs
            ad = T is not float
            self._contact_results = self.DeclareAbstractInputPort("contact_results",
                                                                  AbstractValue.Make(ContactResults_[T]()))
            ticket = {self._contact_results.ticket()}
            model = AbstractValue.Make((no_contact(ad), no_contact(ad), no_contact(ad)))
            self._metrics = self.DeclareCacheEntry(
                description="knee contact metrics",
                value_producer=ValueProducer(allocate=model.Clone, calc=self._calc_metrics),
                prerequisites_of_calc=ticket)

            def port(name, size, getter):
                def calc(context, output):
                    output.SetFromVector(getter(self._metrics.Eval(context)))
                return self.DeclareVectorOutputPort(name, size, calc, prerequisites_of_calc=ticket)

            port("medial_force", 3, lambda m: m[0].force_W)
            port("lateral_force", 3, lambda m: m[1].force_W)
            port("patellofemoral_force", 3, lambda m: m[2].force_W)
            port("medial_cop", 3, lambda m: m[0].cop_W)
            port("lateral_cop", 3, lambda m: m[1].cop_W)
            port("contact_area", 3, lambda m: np.array([c.area for c in m], dtype=object if ad else float))
            port("peak_pressure", 3, lambda m: np.array([c.peak_pressure for c in m], dtype=object if ad else float))

        def _calc_metrics(self, context, abstract_value):
            results = self._contact_results.Eval(context)
            ad = T is not float
            abstract_value.set_value(tuple(compartment_contact(results, pairs) if pairs else no_contact(ad)
                                           for pairs in self._pairs))

    return Impl


KneeContactReporter = KneeContactReporter_[None]


def AddKneeContactReporter(builder, plant, compartments: dict, geometry_ids: dict) -> KneeContactReporter:
    """Add a ``KneeContactReporter`` for ``compartments`` ({"medial"|"lateral"|"patellofemoral": [(side, other)
    geometry names]}, names resolved through ``geometry_ids``) fed by the plant's contact results."""
    pairs = {c: [(geometry_ids[a], geometry_ids[b]) for a, b in p] for c, p in compartments.items()}
    reporter = builder.AddSystem(KneeContactReporter(medial_pairs=pairs["medial"], lateral_pairs=pairs["lateral"],
                                                     patellofemoral_pairs=pairs.get("patellofemoral", ())))
    builder.Connect(plant.get_contact_results_output_port(), reporter.GetInputPort("contact_results"))
    return reporter
