"""Scenes: TOML files in taichi_sph/scenes/ (shipped with the package), loaded and validated.

A scene file has a top-level `name` and `description` and these tables (SI units):
  [domain]   size = [w, h] (the box [0, w] x [0, h]); walls = true|false
  [[fluid]]  min, max (a rectangle of water at the start), or centre, radii (an ellipse with
             semi-axes radii = [a, b]: a disc when a = b); velocity (optional)
  [[solid]]  min, max (a rectangle of wall inside the domain: a bucket's floor or side)
  [[motion]] solids = [k, ...] (1 = the first [[solid]]) moving as one rigid group about
             `pivot`: key frames `keys` = [[t, angle, dx, dy], ...] (s, degrees anticlockwise,
             m; linear in between), and/or `rate` (degrees/s) and `velocity` (m/s) between
             `start` and `stop`; `limits` = [low, high] degrees the angle keeps within (the
             window's [ and ] keys tip it at `key_rate` degrees/s within them);
             `pivot_clockwise` (optional): the pivot while the angle is below 0 (a bucket tips
             about the corner it leans on)
  [[body]]   a rigid body the water moves: min, max (a box) or centre, radius (a disc), and
             density (kg/m^3), velocity (m/s at the start, optional); the water inside it at
             the start is not created
  [emitter]  position, velocity, width, start, stop (optional: a stream pouring in)
  [params]   any name of the parameter table (taichi_sph/registry.py: PARAMETERS); checked
             when a run is built from the scene, where every method's parameters are known
  [render]   size = [width, height] in pixels; window_particles = N (the window's resolution)
"""

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .errors import ConfigError
from .params import CORE, suggest

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

MOST_PARTICLES = CORE["particles"].high
SCENE_DIR = Path(__file__).resolve().parent.parent / "scenes"

TABLE_KEYS = {
    "domain": {"size": "pair", "walls": bool},
    "fluid": {"min": "pair", "max": "pair", "centre": "pair", "radii": "pair", "velocity": "pair"},
    "solid": {"min": "pair", "max": "pair"},
    "motion": {
        "solids": list,
        "pivot": "pair",
        "keys": list,
        "rate": float,
        "velocity": "pair",
        "start": float,
        "stop": float,
        "limits": "pair",
        "key_rate": float,
        "pivot_clockwise": "pair",
    },
    "body": {
        "min": "pair",
        "max": "pair",
        "centre": "pair",
        "radius": float,
        "density": float,
        "velocity": "pair",
    },
    "emitter": {
        "position": "pair",
        "velocity": "pair",
        "width": float,
        "start": float,
        "stop": float,
    },
    "render": {"size": "pair", "window_particles": int},
}
REQUIRED = {
    "domain": ("size",),
    "fluid": (),
    "solid": ("min", "max"),
    "motion": ("solids", "pivot"),
    "body": ("density",),
    "emitter": ("position", "velocity", "width"),
    "render": (),
}
TOP_KEYS = {"name", "description", "params", *TABLE_KEYS}


@dataclass(frozen=True)
class Box:
    min: tuple
    max: tuple

    @property
    def area(self):
        return (self.max[0] - self.min[0]) * (self.max[1] - self.min[1])

    def overlaps(self, other):
        return all(self.min[k] < other.max[k] and other.min[k] < self.max[k] for k in (0, 1))

    def contains(self, x):
        """Mask of the points x (n, 2) inside (a lattice filling the box lies wholly inside)."""
        return ((x >= self.min) & (x <= self.max)).all(axis=1)

    def lattice_box(self, steps):
        """The box a start lattice fills: the block itself (the lattice stretches to fit it)."""
        return self.min, self.max


@dataclass(frozen=True)
class Ellipse:
    """Water inside the ellipse about `centre` with semi-axes `radii` (a disc when equal)."""

    centre: tuple
    radii: tuple

    @property
    def area(self):
        return math.pi * self.radii[0] * self.radii[1]

    @property
    def min(self):  # of the bounding box, which the lattice fills before the ellipse cuts it
        return tuple(c - r for c, r in zip(self.centre, self.radii))

    @property
    def max(self):
        return tuple(c + r for c, r in zip(self.centre, self.radii))

    def overlaps(self, box):
        """Whether the ellipse meets the rectangle `box` (its nearest point to the centre,
        scaled by the semi-axes, lies within the unit circle)."""
        near = [min(max(self.centre[k], box.min[k]), box.max[k]) for k in (0, 1)]
        return sum(((near[k] - self.centre[k]) / self.radii[k]) ** 2 for k in (0, 1)) < 1.0

    def lattice_box(self, steps):
        """The box a start lattice fills before the ellipse cuts it: centred, a whole even
        number of lattice `steps` on each side, so the lattice keeps its nominal spacing."""
        half = [steps[k] * math.ceil(self.radii[k] / steps[k]) for k in (0, 1)]
        return (self.centre[0] - half[0], self.centre[1] - half[1]), (
            self.centre[0] + half[0],
            self.centre[1] + half[1],
        )

    def contains(self, x):
        """Mask of the points x (n, 2) strictly inside."""
        return (
            ((x[:, 0] - self.centre[0]) / self.radii[0]) ** 2
            + ((x[:, 1] - self.centre[1]) / self.radii[1]) ** 2
        ) < 1.0


def _fluid_block(table, source):
    """A [[fluid]] table as a Box (min, max) or an Ellipse (centre, radii), never both."""
    box, ellipse = {"min", "max"} & table.keys(), {"centre", "radii"} & table.keys()
    where = f"{source}: [[fluid]]"
    if box and ellipse:
        raise ConfigError(
            f"{where} gives both a rectangle (min, max) and an ellipse (centre, radii): give one"
        )
    if ellipse:
        if ellipse != {"centre", "radii"}:
            raise ConfigError(f"{where} needs both 'centre' and 'radii' for an ellipse")
        return Ellipse(table["centre"], _positive_pair(table["radii"], f"{where} radii"))
    if box != {"min", "max"}:
        raise ConfigError(
            f"{where} needs 'min' and 'max' (a rectangle) or 'centre' and 'radii' (an ellipse)"
        )
    return Box(table["min"], table["max"])


@dataclass(frozen=True)
class Disc:
    """The disc about `centre` of `radius`."""

    centre: tuple
    radius: float

    @property
    def area(self):
        return math.pi * self.radius**2

    @property
    def min(self):
        return tuple(c - self.radius for c in self.centre)

    @property
    def max(self):
        return tuple(c + self.radius for c in self.centre)

    def overlaps(self, box):
        return Ellipse(self.centre, (self.radius, self.radius)).overlaps(box)

    def contains(self, x):
        return ((x - np.asarray(self.centre)) ** 2).sum(axis=1) < self.radius**2


@dataclass(frozen=True)
class Body:
    """A rigid body the water moves: a Box or a Disc of `density` (kg/m^3)."""

    shape: object
    density: float
    velocity: tuple = (0.0, 0.0)  # m/s at the start

    @property
    def mass(self):
        """kg per m of depth."""
        return self.density * self.shape.area

    @property
    def centre(self):
        return tuple(0.5 * (a + b) for a, b in zip(self.shape.min, self.shape.max))

    @property
    def inertia(self):
        """kg m^2 per m of depth, about the centre: M (w^2 + h^2) / 12, or M R^2 / 2."""
        if isinstance(self.shape, Disc):
            return 0.5 * self.mass * self.shape.radius**2
        w, h = (b - a for a, b in zip(self.shape.min, self.shape.max))
        return self.mass * (w * w + h * h) / 12.0

    def clear_of(self, x, margin):
        """Mask of the points x (n, 2) at least `margin` outside the body."""
        s = self.shape
        if isinstance(s, Disc):
            return ((x - np.asarray(s.centre)) ** 2).sum(axis=1) >= (s.radius + margin) ** 2
        return ~((x > np.array(s.min) - margin) & (x < np.array(s.max) + margin)).all(axis=1)


@dataclass(frozen=True)
class Motion:
    """A rigid group of the scene's solids moved by a prescribed motion (and, in the window,
    by the tilt keys): x' = pivot + R(angle) (x - pivot) + offset."""

    solids: tuple  # indices into Scene.solids (0 = the first)
    pivot: tuple
    pivot_clockwise: tuple | None = None  # the pivot while the angle is below 0 (None: pivot)
    keys: tuple = ()  # (t s, angle rad, dx m, dy m), times increasing
    rate: float = 0.0  # rad/s between start and stop
    velocity: tuple = (0.0, 0.0)  # m/s between start and stop
    start: float = 0.0
    stop: float = math.inf
    limits: tuple = (-math.pi, math.pi)  # rad
    key_rate: float = math.radians(30.0)  # rad/s: the window's tilt keys

    def prescribed(self, t):
        """(angle without the limits, (dx, dy)) at time t: the key frames plus the rates."""
        angle, dx, dy = 0.0, 0.0, 0.0
        if self.keys:
            times = [k[0] for k in self.keys]
            angle, dx, dy = (np.interp(t, times, [k[j] for k in self.keys]) for j in (1, 2, 3))
        span = min(max(t - self.start, 0.0), self.stop - self.start)
        return angle + self.rate * span, (
            dx + self.velocity[0] * span,
            dy + self.velocity[1] * span,
        )

    def place(self, x, angle, offset):
        """The points x (n, 2) of the group at rest moved to `angle` and `offset`."""
        pivot = np.asarray(self.pivot if angle >= 0 or self.pivot_clockwise is None
                           else self.pivot_clockwise)  # fmt: skip
        c, s = math.cos(angle), math.sin(angle)
        r = np.asarray(x, np.float64) - pivot
        return pivot + np.stack([c * r[:, 0] - s * r[:, 1], s * r[:, 0] + c * r[:, 1]], 1) + offset

    @property
    def key_only(self):
        """Whether only the window's tilt keys turn it (no key frames, rate or velocity): it
        starts at rest in the scene's pose, which its limits always hold."""
        return not self.keys and self.rate == 0.0 and self.velocity == (0.0, 0.0)

    def horizon(self):
        """The last time the prescribed motion changes."""
        last = self.keys[-1][0] if self.keys else 0.0
        moves = self.rate != 0.0 or self.velocity != (0.0, 0.0)
        return max(last, self.stop if moves else 0.0)


@dataclass(frozen=True)
class Emitter:
    """A nozzle of the given width pouring a stream at `velocity` between `start` and `stop`."""

    position: tuple
    velocity: tuple
    width: float
    start: float
    stop: float

    @property
    def speed(self):
        return math.hypot(*self.velocity)


@dataclass(frozen=True)
class Scene:
    name: str
    description: str
    domain: tuple
    walls: bool
    fluid: tuple  # of (Box or Ellipse, velocity)
    solids: tuple  # of Box
    emitter: Emitter | None
    motions: tuple = ()  # of Motion
    bodies: tuple = ()  # of Body
    params: dict = field(default_factory=dict)  # as the file gives them, checked by the run
    source: str = "scene"  # the file (or "scene"), for error messages
    render_size: tuple = (480, 360)
    window_particles: int | None = (
        None  # the window opens the scene at this resolution (None: its own)
    )

    @classmethod
    def load(cls, name_or_path):
        """A scene by name (taichi_sph/scenes/NAME.toml) or by path to a .toml file."""
        path = Path(name_or_path)
        if path.suffix != ".toml":
            path = SCENE_DIR / f"{name_or_path}.toml"
            if not path.is_file():
                raise ConfigError(
                    f"unknown scene '{name_or_path}'{suggest(str(name_or_path), available())}; "
                    f"known: {', '.join(available())}"
                )
        if not path.is_file():
            raise ConfigError(f"scene file '{path}' does not exist")
        try:
            with open(path, "rb") as f:
                data = tomllib.load(f)
        except tomllib.TOMLDecodeError as err:
            raise ConfigError(f"scene file '{path}' is not valid TOML: {err}") from None
        except OSError as err:
            raise ConfigError(f"scene file '{path}' cannot be read: {err.strerror}") from None
        return cls.from_dict(data, source=str(path))

    @classmethod
    def from_dict(cls, data, source="scene"):
        _check_keys(data, TOP_KEYS, source)
        if "domain" not in data:
            raise ConfigError(f"{source}: missing table [domain]")
        domain = _table(data["domain"], "domain", source)
        fluid = [_table(t, "fluid", source) for t in _list(data, "fluid", source)]
        solids = [_table(t, "solid", source) for t in _list(data, "solid", source)]
        motions = [_table(t, "motion", source) for t in _list(data, "motion", source)]
        bodies = [_table(t, "body", source) for t in _list(data, "body", source)]
        emitter = _table(data["emitter"], "emitter", source) if "emitter" in data else None
        render = _table(data["render"], "render", source) if "render" in data else {}
        params = data.get("params", {})
        if not isinstance(params, dict):
            raise ConfigError(f"{source}: [params] must be a table")
        scene = cls(
            name=str(data.get("name", Path(source).stem)),
            description=str(data.get("description", "")),
            domain=_positive_pair(domain["size"], f"{source}: domain.size"),
            walls=domain.get("walls", True),
            fluid=tuple((_fluid_block(t, source), t.get("velocity", (0.0, 0.0))) for t in fluid),
            solids=tuple(Box(t["min"], t["max"]) for t in solids),
            motions=tuple(_motion(t, len(solids), f"{source}: [[motion]]") for t in motions),
            bodies=tuple(_body(t, f"{source}: [[body]] {k + 1}") for k, t in enumerate(bodies)),
            emitter=Emitter(**{"start": 0.0, "stop": math.inf, **emitter})
            if emitter is not None
            else None,
            params=dict(params),
            source=source,
            render_size=tuple(int(v) for v in render.get("size", (480, 360))),
            window_particles=render.get("window_particles"),
        )
        scene.validate(source)
        return scene

    def without_key_motions(self):
        """A copy in which the [[motion]] groups that only the window's tilt keys turn are
        static solids: a run without a window has no keys, and a group that never moves still
        costs the moving walls' passes (the headless bucket: 0.6 s of a warm start's set-up
        and first step, 2 s of a cold one's)."""
        return replace(self, motions=tuple(m for m in self.motions if not m.key_only))

    def with_params(self, **overrides):
        """A copy with parameters overridden (None values are ignored); the run checks them."""
        given = {k: v for k, v in overrides.items() if v is not None}
        return replace(self, params={**self.params, **given})

    def validate(self, source):
        w, h = self.domain
        inside = Box((0.0, 0.0), (w, h))
        for box, _ in self.fluid:
            _check_box(box, inside, f"{source}: fluid block {box.min}..{box.max}")
            for solid in self.solids:
                if box.overlaps(solid):
                    raise ConfigError(
                        f"{source}: fluid block {box.min}..{box.max} overlaps the solid "
                        f"{solid.min}..{solid.max}"
                    )
        for solid in self.solids:
            _check_box(solid, inside, f"{source}: solid {solid.min}..{solid.max}")
        self._validate_motions(source)
        self._validate_bodies(source)
        if self.emitter is not None:
            e = self.emitter
            if not (0 < e.position[0] < w and 0 < e.position[1] < h):
                raise ConfigError(f"{source}: emitter position {e.position} is outside the domain")
            if e.width <= 0 or e.speed <= 0 or e.stop <= e.start:
                raise ConfigError(
                    f"{source}: the emitter needs width > 0, a non-zero velocity and stop > start"
                )
        if not self.fluid and self.emitter is None:
            raise ConfigError(f"{source}: the scene has no [[fluid]] block and no [emitter]")
        count = self.window_particles
        if count is not None and (isinstance(count, bool) or not 1 <= count <= MOST_PARTICLES):
            raise ConfigError(
                f"{source}: render.window_particles = {count!r} must be a whole number of "
                f"particles from 1 to {MOST_PARTICLES:,}"
            )
        if min(self.render_size) < 16 or max(self.render_size) > 4096:
            raise ConfigError(
                f"{source}: render.size {self.render_size} must be between 16 and 4096 pixels"
            )

    @property
    def static_solids(self):
        """The solids no [[motion]] moves, in scene order."""
        moving = {k for m in self.motions for k in m.solids}
        return tuple(box for k, box in enumerate(self.solids) if k not in moving)

    def _validate_motions(self, source):
        """No solid in two motions; every solid stays inside the domain through its motion
        (sampled over its prescribed times, at every angle its limits allow)."""
        seen, (w, h) = set(), self.domain
        for motion in self.motions:
            if seen & set(motion.solids):
                raise ConfigError(f"{source}: a solid is in two [[motion]] groups")
            seen |= set(motion.solids)
            boxes = [self.solids[k] for k in motion.solids]
            corners = np.array(
                [(x, y) for b in boxes for x in (b.min[0], b.max[0]) for y in (b.min[1], b.max[1])]
            )
            if math.isinf(motion.stop) and motion.velocity != (0.0, 0.0):
                raise ConfigError(
                    f"{source}: [[motion]] of solids {[k + 1 for k in motion.solids]} "
                    "translates with no stop: it would leave the domain"
                )
            # each time once: a motion that only the keys turn has one (t = 0), not 201
            times = np.linspace(0.0, motion.horizon(), 201)
            for t in np.unique(np.concatenate([times, [k[0] for k in motion.keys]])):
                angle, offset = motion.prescribed(t)
                low, high = motion.limits
                for a in (min(max(angle, low), high), *np.linspace(low, high, 37)):
                    x = motion.place(corners, a, offset)
                    if (x < -1e-9).any() or (x > np.array([w, h]) + 1e-9).any():
                        raise ConfigError(
                            f"{source}: [[motion]] of solids {[k + 1 for k in motion.solids]} "
                            f"carries a solid out of the domain (at {math.degrees(a):.0f} "
                            f"degrees, t = {t:.2f} s): narrow its limits or move its pivot"
                        )

    def _validate_bodies(self, source):
        """Each body inside the domain, off every solid and every other body."""
        w, h = self.domain
        for k, body in enumerate(self.bodies):
            name = f"{source}: body {k + 1}"
            s = body.shape
            if isinstance(s, Box):
                _check_box(s, Box((0.0, 0.0), (w, h)), name)
            elif min(s.min) < 0 or s.max[0] > w or s.max[1] > h:
                raise ConfigError(f"{name} is not inside the domain {self.domain}")
            for j, solid in enumerate(self.solids):
                if s.overlaps(solid):
                    raise ConfigError(f"{name} overlaps solid {j + 1} {solid.min}..{solid.max}")
            for j, other in enumerate(self.bodies[:k]):
                if _bodies_overlap(body, other):
                    raise ConfigError(f"{name} overlaps body {j + 1}")

    def fluid_area(self, duration):
        """Area of water the scene holds by `duration`: its blocks plus what the emitter pours."""
        area = sum(box.area for box, _ in self.fluid)
        if self.emitter is not None:
            e = self.emitter
            area += e.width * e.speed * max(0.0, min(e.stop, duration) - e.start)
        return area


def _motion(table, solid_count, where):
    """A [[motion]] table as a Motion (angles in the file in degrees)."""
    solids = table["solids"]
    if not solids or not all(
        isinstance(k, int) and not isinstance(k, bool) and 1 <= k <= solid_count for k in solids
    ):
        raise ConfigError(
            f"{where} solids = {solids!r} must list solids by number, 1 to {solid_count}"
        )
    if len(set(solids)) != len(solids):
        raise ConfigError(f"{where} solids = {solids!r} lists a solid twice")
    keys = []
    for key in table.get("keys", []):
        if not (isinstance(key, list) and len(key) == 4 and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in key
        )):  # fmt: skip
            raise ConfigError(f"{where} keys: {key!r} must be [t, angle, dx, dy] (s, degrees, m)")
        keys.append((float(key[0]), math.radians(key[1]), float(key[2]), float(key[3])))
    if any(b[0] <= a[0] for a, b in zip(keys, keys[1:])) or (keys and keys[0][0] < 0):
        raise ConfigError(f"{where} keys: the times must start at 0 or later and increase")
    low, high = table.get("limits", (-180.0, 180.0))
    if not -180.0 <= low <= 0.0 <= high <= 180.0:
        raise ConfigError(
            f"{where} limits = {[low, high]} must hold 0 and lie within -180 to 180 degrees"
        )
    start, stop = table.get("start", 0.0), table.get("stop", math.inf)
    if stop <= start or start < 0:
        raise ConfigError(f"{where} needs 0 <= start < stop (s)")
    key_rate = table.get("key_rate", 30.0)
    if not 0.0 <= key_rate <= 360.0:
        raise ConfigError(f"{where} key_rate = {key_rate:g} must be 0 to 360 degrees/s")
    return Motion(
        solids=tuple(k - 1 for k in solids),
        pivot=table["pivot"],
        pivot_clockwise=table.get("pivot_clockwise"),
        keys=tuple(keys),
        rate=math.radians(table.get("rate", 0.0)),
        velocity=table.get("velocity", (0.0, 0.0)),
        start=start,
        stop=stop,
        limits=(math.radians(low), math.radians(high)),
        key_rate=math.radians(key_rate),
    )


def _body(table, where):
    """A [[body]] table as a Body: a box (min, max) or a disc (centre, radius)."""
    box, disc = {"min", "max"} & table.keys(), {"centre", "radius"} & table.keys()
    if (box and disc) or (box != {"min", "max"} and disc != {"centre", "radius"}):
        raise ConfigError(f"{where} needs min and max (a box) or centre and radius (a disc)")
    velocity = table.get("velocity", (0.0, 0.0))
    if not table["density"] > 0:
        raise ConfigError(f"{where} density = {table['density']:g} must be positive (kg/m^3)")
    if disc:
        if not table["radius"] > 0:
            raise ConfigError(f"{where} radius = {table['radius']:g} must be positive")
        return Body(Disc(table["centre"], table["radius"]), table["density"], velocity)
    return Body(Box(table["min"], table["max"]), table["density"], velocity)


def _bodies_overlap(a, b):
    """Whether two bodies' shapes meet (boxes by their extents, a disc by its nearest point)."""
    if isinstance(a.shape, Box) and isinstance(b.shape, Box):
        return a.shape.overlaps(b.shape)
    if isinstance(a.shape, Disc) and isinstance(b.shape, Disc):
        d = math.dist(a.shape.centre, b.shape.centre)
        return d < a.shape.radius + b.shape.radius
    disc, box = (a.shape, b.shape) if isinstance(a.shape, Disc) else (b.shape, a.shape)
    return disc.overlaps(box)


def available():
    """Names of the scenes shipped in taichi_sph/scenes."""
    return sorted(p.stem for p in SCENE_DIR.glob("*.toml"))


def _check_keys(data, allowed, where):
    for key in data:
        if key not in allowed:
            raise ConfigError(f"{where}: unknown key '{key}'{suggest(key, allowed)}")


def _list(data, key, source):
    value = data.get(key, [])
    if not isinstance(value, list) or not all(isinstance(t, dict) for t in value):
        raise ConfigError(f"{source}: '{key}' must be an array of tables ([[{key}]])")
    return value


def _table(table, name, where):
    """Check one table's keys and value types against TABLE_KEYS[name]; returns it converted."""
    if not isinstance(table, dict):
        raise ConfigError(f"{where}: [{name}] must be a table")
    spec = TABLE_KEYS[name]
    _check_keys(table, spec, f"{where} [{name}]")
    for key in REQUIRED[name]:
        if key not in table:
            raise ConfigError(f"{where}: [{name}] is missing '{key}'")
    return {key: _value(value, spec[key], f"{where}: {name}.{key}") for key, value in table.items()}


def _value(value, kind, label):
    if kind == "pair":
        return _pair(value, label)
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{label} = {value!r} must be a number")
        return float(value)
    if not isinstance(value, kind):
        raise ConfigError(f"{label} = {value!r} must be {kind.__name__}")
    return value


def _pair(value, label):
    if (
        not isinstance(value, list)
        or len(value) != 2
        or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in value
        )
    ):
        raise ConfigError(f"{label} = {value!r} must be a pair of numbers, like [0.5, 1.0]")
    return (float(value[0]), float(value[1]))


def _positive_pair(pair, label):
    if min(pair) <= 0:
        raise ConfigError(f"{label} = {list(pair)} must be positive")
    return pair


def _check_box(box, inside, label):
    if not (box.min[0] < box.max[0] and box.min[1] < box.max[1]):
        raise ConfigError(f"{label}: min must be below max on both axes")
    if (
        box.min[0] < inside.min[0]
        or box.min[1] < inside.min[1]
        or box.max[0] > inside.max[0]
        or box.max[1] > inside.max[1]
    ):
        raise ConfigError(f"{label} is not inside the domain {inside.max}")
