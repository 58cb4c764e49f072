"""Frozen dataclasses describing a lower-limb model: segments, joints, coordinates and muscles.

Pure data, no Drake systems. Units are SI (m, kg, N, s, rad). Readers in ``drake_limb.io`` fill these from
OpenSim files; ``drake_limb.plant`` turns them into a MultibodyPlant. Every constructor checks its values and
raises ``InputError`` naming the offending field.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drake_limb.errors import InputError


def _vec3(value, what: str) -> tuple[float, float, float]:
    v = tuple(float(x) for x in np.asarray(value, dtype=float).ravel())
    if len(v) != 3 or not all(np.isfinite(v)):
        raise InputError(f"{what} must be three finite numbers, got {value!r}")
    return v


@dataclass(frozen=True)
class Function1D:
    """A scalar function of one coordinate, as OpenSim defines them.

    kind: ``"constant"`` (y[0]), ``"linear"`` (y[0]*q + y[1]), ``"spline"`` (natural cubic spline through the
    knots ``x`` → ``y``; OpenSim ``SimmSpline`` and ``NaturalCubicSpline`` are both read as natural splines).
    Outside its knots a spline continues along its end tangent (linear extrapolation, as OpenSim evaluates it).
    """

    kind: str
    x: tuple[float, ...] = ()
    y: tuple[float, ...] = ()

    def __post_init__(self):
        if self.kind not in ("constant", "linear", "spline"):
            raise InputError(f"unknown function kind {self.kind!r}")
        if self.kind == "spline":
            if len(self.x) != len(self.y) or len(self.x) < 2:
                raise InputError("a spline needs matching x and y knots, at least two")
            if np.any(np.diff(self.x) <= 0):
                raise InputError(f"spline knots must increase strictly, got x={self.x}")

    def __call__(self, q):
        """Value at ``q`` (float or array)."""
        q = np.asarray(q, dtype=float)
        if self.kind == "constant":
            return np.full_like(q, self.y[0])
        if self.kind == "linear":
            return self.y[0] * q + self.y[1]
        cs, lo, hi = self._spline(), self.x[0], self.x[-1]
        inside = np.clip(q, lo, hi)
        return cs(inside) + cs(inside, 1) * (q - inside)

    def derivative(self, q):
        """dy/dq at ``q``."""
        q = np.asarray(q, dtype=float)
        if self.kind == "constant":
            return np.zeros_like(q)
        if self.kind == "linear":
            return np.full_like(q, self.y[0])
        return self._spline()(np.clip(q, self.x[0], self.x[-1]), 1)

    def _spline(self):
        from scipy.interpolate import CubicSpline

        cache = self.__dict__.get("_cs")
        if cache is None:
            x, y = np.asarray(self.x), np.asarray(self.y)
            # A two-knot spline is a straight line; CubicSpline needs bc 'not-a-knot' there.
            cache = CubicSpline(x, y, bc_type="natural" if len(x) > 2 else "not-a-knot")
            object.__setattr__(self, "_cs", cache)
        return cache


@dataclass(frozen=True)
class Body:
    """A rigid segment: mass [kg], centre of mass in the body frame [m], inertia about the COM in the body frame
    [kg m^2] as (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)."""

    name: str
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]

    def __post_init__(self):
        if not np.isfinite(self.mass) or self.mass <= 0:
            raise InputError(f"body {self.name!r}: mass must be positive, got {self.mass}")
        object.__setattr__(self, "com", _vec3(self.com, f"body {self.name!r} mass_center"))
        inertia = tuple(float(x) for x in self.inertia)
        if len(inertia) != 6 or min(inertia[:3]) < 0:
            raise InputError(f"body {self.name!r}: inertia must be 6 numbers with non-negative moments")
        object.__setattr__(self, "inertia", inertia)


@dataclass(frozen=True)
class TransformAxis:
    """One of a joint's six axes (OpenSim SpatialTransform): a rotation or translation along ``axis`` (unit vector
    in the joint's parent frame for translations; successive body-fixed for rotations), by ``function`` of
    ``coordinate`` (None: constant)."""

    kind: str  # "rotation" | "translation"
    axis: tuple[float, float, float]
    coordinate: str | None
    function: Function1D


@dataclass(frozen=True)
class Joint:
    """A joint between ``parent`` and ``child`` bodies.

    The parent offset frame P is at ``X_PF`` in the parent body, the child offset frame at ``X_CM`` in the child;
    each is (translation xyz [m], orientation as body-fixed x-y-z angles [rad]). ``axes`` lists the six
    transform axes (three rotations first), the motion of M in F.
    """

    name: str
    parent: str
    child: str
    parent_offset: tuple[tuple[float, float, float], tuple[float, float, float]]
    child_offset: tuple[tuple[float, float, float], tuple[float, float, float]]
    axes: tuple[TransformAxis, ...]

    def coordinates(self) -> list[str]:
        names = []
        for ax in self.axes:
            if ax.coordinate and ax.coordinate not in names:
                names.append(ax.coordinate)
        return names


@dataclass(frozen=True)
class Coordinate:
    """A generalized coordinate: name, range [rad or m], default value."""

    name: str
    joint: str
    range: tuple[float, float]
    default: float = 0.0
    is_rotation: bool = True


@dataclass(frozen=True)
class PathPoint:
    """A musculotendon path point fixed in ``body`` at ``location`` [m, body frame].

    Conditional (OpenSim ConditionalPathPoint): active only while ``coordinate`` lies in ``active_range`` [rad].
    Moving (OpenSim MovingPathPoint): ``moving`` holds the x, y, z location functions of ``coordinate``.
    """

    body: str
    location: tuple[float, float, float]
    coordinate: str | None = None
    active_range: tuple[float, float] | None = None
    moving: tuple[Function1D, Function1D, Function1D] | None = None

    def __post_init__(self):
        object.__setattr__(self, "location", _vec3(self.location, f"path point on {self.body!r}"))
        if (self.active_range is not None or self.moving is not None) and not self.coordinate:
            raise InputError(f"path point on {self.body!r}: conditional/moving point needs a coordinate")


@dataclass(frozen=True)
class WrapSurface:
    """A wrapping surface a muscle path may wrap over (OpenSim WrapObject + the muscle's PathWrap).

    ``kind``: ``"cylinder"`` (dimensions (radius, length), axis z of the surface frame), ``"sphere"`` ((radius,)) or
    ``"ellipsoid"`` ((a, b, c) semi-axes along x, y, z). The surface frame is fixed in ``body`` at ``translation`` [m]
    with orientation ``rotation`` (body-fixed x-y-z angles [rad], OpenSim ``xyz_body_rotation``). ``quadrant``:
    ``"all"`` or ``"±x"``, ``"±y"``, ``"±z"`` (the half of the surface the path may touch). ``range``: 1-based path
    point indices (start, end) the wrap applies between, values < 1 meaning the first/last point. ``method``: the
    PathWrap method (OpenSim's ellipsoid plane heuristic; kept for reference, ``drake_limb.muscles.wrapping``
    uses a geodesic for every method).
    """

    name: str
    body: str
    kind: str
    dimensions: tuple[float, ...]
    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    quadrant: str = "all"
    range: tuple[int, int] = (-1, -1)
    method: str = "hybrid"

    def __post_init__(self):
        n_dims = {"cylinder": 2, "sphere": 1, "ellipsoid": 3}
        if self.kind not in n_dims:
            raise InputError(f"wrap surface {self.name!r}: kind must be one of {sorted(n_dims)}, got {self.kind!r}")
        dims = tuple(float(x) for x in self.dimensions)
        if len(dims) != n_dims[self.kind] or not all(np.isfinite(dims[:1 if self.kind == "cylinder" else 3])) \
                or min(dims) <= 0:
            raise InputError(f"wrap surface {self.name!r}: a {self.kind} needs {n_dims[self.kind]} positive "
                             f"dimensions, got {self.dimensions!r}")
        object.__setattr__(self, "dimensions", dims)
        object.__setattr__(self, "translation", _vec3(self.translation, f"wrap surface {self.name!r} translation"))
        object.__setattr__(self, "rotation", _vec3(self.rotation, f"wrap surface {self.name!r} rotation"))
        quadrant = self.quadrant.strip().lower()
        if quadrant not in ("all", "x", "+x", "-x", "y", "+y", "-y", "z", "+z", "-z"):
            raise InputError(f"wrap surface {self.name!r}: quadrant must be all or [+-]x/y/z, got {self.quadrant!r}")
        object.__setattr__(self, "quadrant", quadrant)
        object.__setattr__(self, "range", (int(self.range[0]), int(self.range[1])))


@dataclass(frozen=True)
class Muscle:
    """Hill-type musculotendon parameters (OpenSim DeGrooteFregly2016Muscle conventions).

    max_isometric_force F_max [N] > 0; optimal_fiber_length l_opt [m] > 0; tendon_slack_length l_TS [m] > 0;
    pennation_angle_at_optimal α0 [rad] in [0, π/2); max_contraction_velocity v_max [l_opt/s] > 0 (default 10);
    tendon_strain_at_one_norm_force (default 0.049); passive_fiber_strain_at_one_norm_force (default 0.6);
    activation / deactivation time constants [s] (defaults 0.010 / 0.040, Razu & Guess 2018);
    passive_fiber_zero_length: normalized fiber length where the passive force reaches 0, in [0.2, 1 + passive
    strain) (default 0.2, De Groote; 1.0 = Thelen 2003 / Millard 2012's default curve, 0 below l_opt);
    fiber_damping β ≥ 0 [F_max per unit normalized fiber velocity] (default 0; Millard2012EquilibriumMuscle's:
    0.1).
    """

    name: str
    max_isometric_force: float
    optimal_fiber_length: float
    tendon_slack_length: float
    pennation_angle_at_optimal: float
    path: tuple[PathPoint, ...]
    max_contraction_velocity: float = 10.0
    tendon_strain_at_one_norm_force: float = 0.049
    passive_fiber_strain_at_one_norm_force: float = 0.6
    activation_time_constant: float = 0.010
    deactivation_time_constant: float = 0.040
    wraps: tuple[WrapSurface, ...] = ()
    passive_fiber_zero_length: float = 0.2
    fiber_damping: float = 0.0

    def __post_init__(self):
        for field_name in ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length",
                           "max_contraction_velocity", "tendon_strain_at_one_norm_force",
                           "passive_fiber_strain_at_one_norm_force", "activation_time_constant",
                           "deactivation_time_constant"):
            value = getattr(self, field_name)
            if not np.isfinite(value) or value <= 0:
                raise InputError(f"muscle {self.name!r}: {field_name} must be positive, got {value}")
        if not 0.2 <= self.passive_fiber_zero_length < 1.0 + self.passive_fiber_strain_at_one_norm_force:
            raise InputError(f"muscle {self.name!r}: passive_fiber_zero_length must be in [0.2, 1 + "
                             f"passive_fiber_strain_at_one_norm_force), got {self.passive_fiber_zero_length}")
        if not np.isfinite(self.fiber_damping) or self.fiber_damping < 0:
            raise InputError(f"muscle {self.name!r}: fiber_damping must be >= 0, got {self.fiber_damping}")
        if not 0 <= self.pennation_angle_at_optimal < np.pi / 2:
            raise InputError(f"muscle {self.name!r}: pennation_angle_at_optimal must be in [0, pi/2) rad, "
                             f"got {self.pennation_angle_at_optimal}")
        if len(self.path) < 2:
            raise InputError(f"muscle {self.name!r}: a path needs at least two points, got {len(self.path)}")

    def pcsa(self, specific_tension: float) -> float:
        """Physiological cross-sectional area [m^2] = F_max / σ (σ: specific tension [Pa])."""
        return self.max_isometric_force / specific_tension


@dataclass(frozen=True)
class CoordinateCoupler:
    """OpenSim CoordinateCouplerConstraint: dependent = scale · function(independent)."""

    name: str
    dependent: str
    independent: str
    function: Function1D
    scale: float = 1.0

    def __call__(self, q):
        return self.scale * self.function(q)


@dataclass(frozen=True)
class LimbDescription:
    """Everything the plant builder needs: bodies, joints, coordinates, muscles, and where they came from."""

    name: str
    source: str
    bodies: tuple[Body, ...]
    joints: tuple[Joint, ...]
    coordinates: tuple[Coordinate, ...]
    muscles: tuple[Muscle, ...]
    couplers: tuple[CoordinateCoupler, ...] = ()
    extra: dict = field(default_factory=dict, compare=False)

    def coupler_of(self, coordinate: str) -> CoordinateCoupler | None:
        """The coupler whose dependent coordinate is ``coordinate``, if any."""
        return next((c for c in self.couplers if c.dependent == coordinate), None)

    @property
    def independent_coordinates(self) -> tuple[Coordinate, ...]:
        """Coordinates that are not driven by a coupler (the plant's generalized coordinates)."""
        return tuple(c for c in self.coordinates if self.coupler_of(c.name) is None)

    def body(self, name: str) -> Body:
        for b in self.bodies:
            if b.name == name:
                return b
        raise InputError(f"no body named {name!r} in {self.name} (bodies: {[b.name for b in self.bodies]})",
                         self.source)

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise InputError(f"no joint named {name!r} in {self.name}", self.source)

    def coordinate(self, name: str) -> Coordinate:
        for c in self.coordinates:
            if c.name == name:
                return c
        raise InputError(f"no coordinate named {name!r} in {self.name}", self.source)

    @property
    def total_mass(self) -> float:
        return float(sum(b.mass for b in self.bodies))
