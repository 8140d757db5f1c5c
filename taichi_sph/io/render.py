"""Drawing: the water as one body with a smooth free surface (`surface`) or as soft dots
(`particles`), walls, a water palette, a colour bar.

The surface view splats each particle's weight (1 - d^2 / R^2)^2 over SURFACE_REACH spacings
and draws the water where that field passes SURFACE_LEVEL of its value in the bulk. On a
lattice of spacing s the field is pi R^2 / (3 s^2) inside and half that at the edge of the
water's own area (half a row outside the outer centres); SURFACE_LEVEL is its share half a
spacing further out (the weight's 1D marginal is (16 / 15) R (1 - x^2 / R^2)^(5/2)), so the
drawn outline stands half a spacing outside the water's area, as the particle view's dots
do, and a jet one or two particles wide stays one body (looked at: at the edge's own level,
0.5, the spill's stream breaks into beads). A particle whose own pixel lies below the level
(spray: a drop of a few, a splash's loose particles) is drawn as a dot over it. The colour
is the field-weighted mean of the colouring; a thin band inside the outline is lightened,
as a lit meniscus.

One path for every output: the offscreen frames of GIFs and PNGs, and the window's
canvas, all come from `Renderer.draw()`, which fills `Renderer.image` (a (W, H) field
of RGB, origin at the bottom left, as GGUI's canvas.set_image takes it). The window keeps a
strip on the left for its text (`panel_width`), so the text never covers the water.
"""

import math

import numpy as np
import taichi as ti

from ..config.errors import ConfigError
from ..config.runtime import on_cpu
from ..core.fields import Fields, Ledger
from ..core.host import load

COLOURINGS = ("speed", "density", "pressure")
STYLES = ("surface", "particles")  # the first is the default (docs/window.md says why)
# spacings: the surface view's smoothing radius (the SPH support's). Looked at 2, 2.5 and 3 on
# the spill's stream and the bucket's splash: wider ones bead a thin jet more (their level is
# a larger share of the bulk's), and round the splash's sheets off
SURFACE_REACH = 2.0
BULK_FIELD = math.pi * SURFACE_REACH**2 / 3.0  # the field inside the water (unit spacing)


def surface_level(reach):
    """The share of the bulk's field half a spacing outside the edge of a half plane of water,
    for a reach in spacings: the integral from 1 / (2 reach) to 1 of the weight's 1D
    marginal (16 / 15) (1 - u^2)^(5/2), over its full integral pi / 3 (0.258 at 2)."""
    u = np.linspace(0.5 / reach, 1.0, 4001)
    marginal = (16.0 / 15.0) * (1.0 - u * u) ** 2.5
    return float(np.sum(0.5 * (marginal[1:] + marginal[:-1]) * np.diff(u)) / (math.pi / 3.0))


SURFACE_LEVEL = surface_level(SURFACE_REACH)  # where the drawn outline stands
SURFACE_EDGE = 0.15  # of the level: the contour's antialiased band, either side
RIM_BAND, RIM_LIGHT = 0.6, 0.22  # the lit band: field up to (1 + band) x level, its blend
FOAM = (0.92, 0.97, 1.00)  # the palette's white end
UNITS = {"speed": "m/s", "density": "kg/m^3", "pressure": "Pa"}
# The colour bar in a strip of its own at the right edge (pictures at least LEGEND_FROM pixels
# wide): the strip's, the bar's width and its margin in pixels, its span of the height
LEGEND_STRIP, LEGEND_WIDTH, LEGEND_MARGIN, LEGEND_SPAN = 80, 10, 12, (0.2, 0.8)
LEGEND_FROM = 320
BACKGROUND = (0.06, 0.07, 0.10)
PANEL = (0.035, 0.04, 0.055)
WALL = (0.55, 0.53, 0.50)
BODY = (0.80, 0.52, 0.25)  # a rigid body: wood
LABEL_INK = (0.85, 0.88, 0.92)  # the legend's text


@ti.data_oriented
class Renderer:
    """Draws one simulation into an image of `size` (width, height) pixels, the scene in the
    part right of `panel_width` pixels and, where the picture is wide enough, left of a strip
    that holds the colour bar."""

    def __init__(self, sim, size, panel_width=0, style=STYLES[0]):
        if style not in STYLES:
            raise ConfigError(f"render: {style!r} is not a style: {' or '.join(STYLES)}")
        # read through its public API only: scene, spacing, view(), sink(), pointer()
        self.sim = sim
        self.width, self.height = int(size[0]), int(size[1])
        self.panel_width = int(panel_width)
        w, h = sim.scene.domain
        self.has_legend = self.width - self.panel_width >= LEGEND_FROM
        view = self.width - self.panel_width - (LEGEND_STRIP if self.has_legend else 0)
        self.scale = min(view / w, self.height / h)  # pixels per metre, aspect kept
        self.offset = ti.Vector(
            [self.panel_width + 0.5 * (view - w * self.scale), 0.5 * (self.height - h * self.scale)]
        )
        self.radius = max(1.5, 1.1 * sim.spacing * self.scale)  # a dot's radius, pixels
        # the surface's smoothing radius, pixels (at least a dot's, so coarse pictures stay filled)
        self.reach = max(self.radius * 1.5, SURFACE_REACH * sim.spacing * self.scale)
        self.style = style
        # splat serially on the CPU: Taichi demotes a serial loop's += to plain adds, and the
        # atomic adds of a parallel splat cost more than the second core gives (measured: the
        # surface view's splat 1.63 -> 0.81 ms at 480 x 360, 3,000 particles); a GPU needs the
        # parallel loop
        self.serial = on_cpu()
        # the surface's field lives on a grid of cells a third of its reach (bilinear between):
        # a ninth of the pixels' splatting (measured: 8.4 -> ms a frame at 1020 x 540)
        self.cell = max(1.0, self.reach / 3.0)
        cells = (int(self.width / self.cell) + 2, int(self.height / self.cell) + 2)
        self._trees = Ledger(self)  # its fields go back to Taichi with the renderer
        pixels = (self.width, self.height)
        with self._trees.building(), Fields() as fields:
            self.field = fields.vector(2, ti.f32, cells)  # (weight, weighted colouring)
            # per pixel column and row: its coarse cell and fraction (the bilinear sampling's)
            self.columns = (fields.scalar(ti.i32, self.width), fields.scalar(ti.f32, self.width))
            self.rows = (fields.scalar(ti.i32, self.height), fields.scalar(ti.f32, self.height))
            self.image = fields.vector(3, ti.f32, pixels)
            self.weight = fields.scalar(ti.f32, pixels)
            self.value = fields.scalar(ti.f32, pixels)
            self.background = fields.vector(3, ti.f32, pixels)
        background = self._background(sim.scene)
        load(*zip(self.columns, self._cells(self.width, cells[0])),
             *zip(self.rows, self._cells(self.height, cells[1])),
             (self.background, background), (self.image, background))  # fmt: skip
        # the pixels (inclusive) of the domain's box: every frame redraws only these, the
        # rest of the picture stays the background (and the colour bar, drawn each frame)
        ox, oy = self.offset[0], self.offset[1]
        self.first = ti.Vector([max(int(ox), self.panel_width), max(int(oy), 0)])
        x1 = min(int(math.ceil(ox + w * self.scale)), self.width) - 1
        y1 = min(int(math.ceil(oy + h * self.scale)), self.height) - 1
        self.last = ti.Vector([x1, y1])
        self.box = ((self.first[0], x1 + 1), (self.first[1], y1 + 1))  # its ranges, for ndrange
        self.colouring = "speed"
        self.scale_range = (0.0, 1.0)  # the colouring's (low, high) of the last draw
        self._labels = None  # ((colouring, range), the legend text's box and coverage)

    def _background(self, scene):
        """Dark backdrop with the domain outlined and the static solids filled (built once,
        NumPy; the moving ones are drawn each frame)."""
        img = np.empty((self.width, self.height, 3), np.float32)
        img[:] = BACKGROUND
        img[: self.panel_width] = PANEL
        ox, oy = self.offset[0], self.offset[1]
        w, h = scene.domain
        img[int(ox) : int(ox + w * self.scale), int(oy) : int(oy + h * self.scale)] = (
            np.array(BACKGROUND) * 1.6
        )
        for box in scene.static_solids:
            x0, y0 = int(ox + box.min[0] * self.scale), int(oy + box.min[1] * self.scale)
            x1, y1 = (
                int(np.ceil(ox + box.max[0] * self.scale)),
                int(np.ceil(oy + box.max[1] * self.scale)),
            )
            img[x0:x1, y0:y1] = WALL
        return img

    def domain_point(self, cursor):
        """Window fractions (origin bottom left) -> metres in the scene's domain, or None where
        the cursor is off the scene (on the panel, or past the domain's edges)."""
        px, py = cursor[0] * self.width, cursor[1] * self.height
        x, y = (px - self.offset[0]) / self.scale, (py - self.offset[1]) / self.scale
        w, h = self.sim.scene.domain
        return (x, y) if px >= self.panel_width and 0.0 <= x <= w and 0.0 <= y <= h else None

    def window_point(self, point):
        """Metres in the scene's domain -> window fractions (origin bottom left):
        `domain_point`'s inverse."""
        pixel = np.asarray(point, np.float64) * self.scale + self.offset.to_numpy()
        return tuple(pixel / (self.width, self.height))

    def draw(self):
        """Fill `image` with the current frame."""
        view = self.sim.view()
        low, high = view.scales[self.colouring]  # the pressure solver's own scales
        self.scale_range = (low, high)
        colouring = COLOURINGS.index(self.colouring)
        surface = self.style == "surface"
        self._water(view.count, view.x, view.v, view.rho, view.p, colouring, low, high, surface)
        shapes = view.shapes
        if shapes is not None and len(shapes):
            self._draw_shapes(np.ascontiguousarray(shapes, np.float32), len(shapes))
        for centre, reach, colour in self.rings():
            self._draw_ring(float(centre[0]), float(centre[1]), float(reach), ti.Vector(colour))
        if self.has_legend:
            self._draw_legend()
        return self.image

    def rings(self):
        """The rings to draw, [(centre (2,) m, radius m, colour)]: the simulation's drain (in
        the walls' colour) and the mouse's reach while a hand acts (in the text's)."""
        sink, hand = self.sim.sink(), self.sim.pointer()
        out = [] if sink is None else [(sink[0], sink[1], WALL)]
        return out if hand is None else [*out, (hand[1], hand[3], LABEL_INK)]

    @ti.kernel
    def _draw_ring(self, cx: ti.f32, cy: ti.f32, reach: ti.f32, colour: ti.types.vector(3, ti.f32)):
        """A ring two pixels wide at `reach` of a centre: a drain's (in the walls' colour), the
        mouse's (in the text's)."""
        centre = ti.Vector([cx, cy]) * self.scale + self.offset
        r = reach * self.scale
        lo, hi = self._box(centre, r + 2.0)
        for a, b in ti.ndrange((lo[0], hi[0] + 1), (lo[1], hi[1] + 1)):
            d = (ti.Vector([a, b]) + 0.5 - centre).norm()
            if ti.abs(d - r) <= 1.0:
                self.image[a, b] = colour

    def legend(self):
        """What the colours mean: 'speed 0 to 2.43 m/s' (the last draw's range; the palette
        runs from deep blue at the low end to white at the high end, clamped outside)."""
        low, high = self.scale_range
        return f"{self.colouring} {low:.4g} to {high:.4g} {UNITS[self.colouring]}"

    def _legend_box(self):
        """(x0, y0, x1, y1) of the colour bar in pixels, origin at the bottom left."""
        x1 = self.width - LEGEND_MARGIN
        y0, y1 = (int(f * self.height) for f in LEGEND_SPAN)
        return x1 - LEGEND_WIDTH, y0, x1, y1

    @ti.kernel
    def _draw_legend(self):
        """The colour bar, low at the bottom, framed in the walls' colour."""
        x0, y0, x1, y1 = ti.static(self._legend_box())
        for a, b in ti.ndrange((x0 - 1, x1 + 1), (y0 - 1, y1 + 1)):
            colour = ti.Vector(WALL)
            if x0 <= a < x1 and y0 <= b < y1:
                colour = self._palette((b - y0 + 0.5) / (y1 - y0))
            self.image[a, b] = colour

    @ti.kernel
    def _draw_shapes(self, shapes: ti.types.ndarray(), count: ti.i32):
        """The moving solids and bodies over the water, each filled in its own frame."""
        for k in range(count):
            centre = ti.Vector([shapes[k, 1], shapes[k, 2]]) * self.scale + self.offset
            angle, half = shapes[k, 3], ti.Vector([shapes[k, 4], shapes[k, 5]]) * self.scale
            colour = ti.Vector(WALL)
            if shapes[k, 6] > 0.5:
                colour = ti.Vector(BODY)
            c, s = ti.cos(angle), ti.sin(angle)
            # the turned box's axis-aligned extent (a disc's: its radius), a pixel over
            reach = ti.Vector([ti.abs(c) * half[0] + ti.abs(s) * half[1],
                               ti.abs(s) * half[0] + ti.abs(c) * half[1]]) + 1.0  # fmt: skip
            if shapes[k, 0] > 0.5:
                reach = ti.Vector([half[0], half[0]]) + 1.0
            lo, hi = self._box(centre, reach)
            for a, b in ti.ndrange((lo[0], hi[0] + 1), (lo[1], hi[1] + 1)):
                r = ti.Vector([a, b]) + 0.5 - centre
                q = ti.Vector([c * r[0] + s * r[1], -s * r[0] + c * r[1]])
                inside = ti.abs(q[0]) <= half[0] and ti.abs(q[1]) <= half[1]
                if shapes[k, 0] > 0.5:
                    inside = r.norm() <= half[0]
                if inside:
                    self.image[a, b] = colour

    def frame(self):
        """The current frame as a (height, width, 3) uint8 array, top row first, with the
        colour bar's range and unit written beside it."""
        self.draw()
        pixels = np.empty((self.height, self.width, 3), np.uint8)
        self._to_pixels(pixels)  # one pass (to_numpy, then NumPy's clip and cast: 2 ms a frame)
        return self._label_legend(pixels) if self.has_legend else pixels

    @ti.kernel
    def _to_pixels(self, out: ti.types.ndarray(dtype=ti.u8, ndim=3)):
        """The image's colours in [0, 1] as bytes, rows top first."""
        for a, b in self.image:
            c = ti.math.clamp(self.image[a, b] * 255.0 + 0.5, 0.0, 255.0)
            for k in ti.static(range(3)):
                out[self.height - 1 - b, a, k] = ti.cast(c[k], ti.u8)

    def _label_legend(self, pixels):
        """The bar's high value at its top, its low value at its bottom and the quantity with
        its unit above it, right-aligned to its left (Pillow's default font): the text's
        coverage is drawn once per (colouring, range) and blended in (drawing it each frame
        took 2 ms, a quarter of a frame)."""
        key = (self.colouring, self.scale_range)
        if self._labels is None or self._labels[0] != key:
            self._labels = (key, self._label_coverage(pixels.shape[:2]))
        (top, bottom, left, right), coverage = self._labels[1]
        region = pixels[top:bottom, left:right].astype(np.float32)
        ink = np.array([255.0 * c for c in LABEL_INK], np.float32)
        blended = region + coverage[..., None] * (ink - region)
        out = pixels.copy()
        out[top:bottom, left:right] = (blended + 0.5).astype(np.uint8)
        return out

    def _label_coverage(self, shape):
        """((top, bottom, left, right) rows and columns, coverage in [0, 1]) of the labels'
        text drawn white on black."""
        from PIL import Image, ImageDraw, ImageFont

        mask = Image.new("L", (shape[1], shape[0]), 0)
        draw, font = ImageDraw.Draw(mask), ImageFont.load_default()
        x0, y0, _, y1 = self._legend_box()
        low, high = self.scale_range
        top, bottom = self.height - y1, self.height - y0  # rows from the top
        labels = (
            (f"{high:.3g}", top),
            (f"{low:.3g}", bottom),
            (f"{self.colouring} ({UNITS[self.colouring]})", top - 14),
        )
        for text, row in labels:
            width = draw.textlength(text, font=font)
            draw.text((x0 - 4 - width, row - 5), text, fill=255, font=font)
        coverage = np.asarray(mask, np.float32) / 255.0
        rows, columns = np.nonzero(coverage)
        if len(rows) == 0:
            return (0, 0, 0, 0), coverage[:0, :0]
        box = (rows.min(), rows.max() + 1, columns.min(), columns.max() + 1)
        return box, coverage[box[0] : box[1], box[2] : box[3]]

    @ti.kernel
    def _water(
        self,
        n: ti.i32,
        x: ti.template(),
        v: ti.template(),
        rho: ti.template(),
        pressure: ti.template(),
        colouring: ti.i32,
        low: ti.f32,
        high: ti.f32,
        surface: ti.template(),
    ):
        """The water, as one body (`_body`) or as dots (`_dots`): one kernel, compiled once per
        view."""
        if ti.static(surface):
            self._body(n, x, v, rho, pressure, colouring, low, high)
        else:
            self._dots(n, x, v, rho, pressure, colouring, low, high)

    @ti.func
    def _dots(self, n, x, v, rho, pressure, colouring, low, high):
        """The particle view: a soft disc a particle."""
        self._accumulate(n, x, v, rho, pressure, colouring, low, high, self.radius)
        for i, j in ti.ndrange(*self.box):
            w = self.weight[i, j]
            alpha = ti.math.smoothstep(0.25, 0.7, w)
            q = self.value[i, j] / ti.max(w, 1e-6)
            self.image[i, j] = ti.math.mix(self.background[i, j], self._palette(q), alpha)

    @ti.func
    def _accumulate(self, n, x, v, rho, pressure, colouring, low, high, r):
        """weight = sum_p (1 - d^2 / r^2)^2 over the particles within r (pixels) of each pixel,
        value = the same sum of their colouring."""
        for i, j in ti.ndrange(*self.box):
            self.weight[i, j] = 0.0
            self.value[i, j] = 0.0
        ti.loop_config(serialize=self.serial)
        for p in range(n):
            centre = x[p] * self.scale + self.offset
            q = self._quantity(p, v, rho, pressure, colouring, low, high)
            lo, hi = self._box(centre, r)
            for a, b in ti.ndrange((lo[0], hi[0] + 1), (lo[1], hi[1] + 1)):
                d2 = ((ti.Vector([a, b]) + 0.5 - centre) ** 2).sum() / (r * r)
                if d2 < 1.0:
                    k = (1.0 - d2) ** 2
                    self.weight[a, b] += k
                    self.value[a, b] += k * q

    @ti.func
    def _quantity(self, p, v, rho, pressure, colouring, low, high):
        """Particle p's colouring in [0, 1] of its (low, high) scale."""
        q = v[p].norm()
        if colouring == 1:
            q = rho[p]
        elif colouring == 2:
            q = pressure[p]
        return ti.math.clamp((q - low) / (high - low), 0.0, 1.0)

    @ti.func
    def _box(self, centre, r):
        """The pixels (lo, hi) inclusive within r of centre, clipped to the domain's box."""
        lo = ti.max(ti.cast(ti.floor(centre - r), ti.i32), self.first)
        hi = ti.min(ti.cast(ti.ceil(centre + r), ti.i32), self.last)
        return lo, hi

    @ti.func
    def _body(self, n, x, v, rho, pressure, colouring, low, high):
        """The surface view (the module's docstring): the field on the coarse grid, the body
        where its bilinear sample passes the level, then the spray."""
        for u, w in self.field:
            self.field[u, w] = ti.Vector([0.0, 0.0])
        r, cell = self.reach, self.cell
        ti.loop_config(serialize=self.serial)
        for p in range(n):
            centre = (x[p] * self.scale + self.offset) / cell  # in cells
            q = self._quantity(p, v, rho, pressure, colouring, low, high)
            reach = r / cell
            lo = ti.max(ti.cast(ti.floor(centre - reach), ti.i32), 0)
            hi = ti.min(ti.cast(ti.ceil(centre + reach), ti.i32), ti.Vector(self.field.shape) - 1)
            for a, b in ti.ndrange((lo[0], hi[0] + 1), (lo[1], hi[1] + 1)):
                d2 = ((ti.Vector([a, b]) + 0.5 - centre) ** 2).sum() / (reach * reach)
                if d2 < 1.0:
                    k = (1.0 - d2) ** 2
                    self.field[a, b] += ti.Vector([k, k * q])
        level = SURFACE_LEVEL * BULK_FIELD
        for i, j in ti.ndrange(*self.box):
            u, w = self.columns[0][i], self.rows[0][j]
            colour = self.background[i, j]
            near = ti.max(self.field[u, w][0], self.field[u + 1, w][0],
                          self.field[u, w + 1][0], self.field[u + 1, w + 1][0])  # fmt: skip
            if near > (1.0 - SURFACE_EDGE) * level:  # else no water here: most of a picture
                f = self._bilinear(u, w, self.columns[1][i], self.rows[1][j])
                alpha = ti.math.smoothstep(
                    (1.0 - SURFACE_EDGE) * level, (1.0 + SURFACE_EDGE) * level, f[0]
                )
                rim = 1.0 - ti.math.smoothstep(level, (1.0 + RIM_BAND) * level, f[0])
                water = ti.math.mix(self._palette(f[1] / f[0]), ti.Vector(FOAM), RIM_LIGHT * rim)
                colour = ti.math.mix(colour, water, alpha)
            self.image[i, j] = colour
        dot = self.radius
        for p in range(n):  # spray: particles outside the drawn body, as dots
            centre = x[p] * self.scale + self.offset
            if self._sample(centre)[0] < level:
                colour = self._palette(self._quantity(p, v, rho, pressure, colouring, low, high))
                lo, hi = self._box(centre, dot)
                for a, b in ti.ndrange((lo[0], hi[0] + 1), (lo[1], hi[1] + 1)):
                    d2 = ((ti.Vector([a, b]) + 0.5 - centre) ** 2).sum() / (dot * dot)
                    if d2 < 1.0:
                        k = ti.math.smoothstep(0.0, 0.5, 1.0 - d2)
                        self.image[a, b] = ti.math.mix(self.image[a, b], colour, k)

    @ti.func
    def _sample(self, pixel):
        """The coarse field (weight, weighted colouring) at a pixel position, bilinear."""
        g = pixel / self.cell - 0.5
        base = ti.math.clamp(ti.cast(ti.floor(g), ti.i32), 0, ti.Vector(self.field.shape) - 2)
        t = ti.math.clamp(g - base, 0.0, 1.0)
        return self._bilinear(base[0], base[1], t[0], t[1])

    @ti.func
    def _bilinear(self, u, w, s, t):
        """The field between cells (u, w) and (u + 1, w + 1) at fractions (s, t)."""
        f0 = ti.math.mix(self.field[u, w], self.field[u + 1, w], s)
        f1 = ti.math.mix(self.field[u, w + 1], self.field[u + 1, w + 1], s)
        return ti.math.mix(f0, f1, t)

    def _cells(self, pixels, cells):
        """Per pixel centre along one axis (NumPy), its coarse cell (the lower of the two it lies
        between) and its fraction of the way to the next: the bilinear sampling's, separable."""
        g = (np.arange(pixels) + 0.5) / self.cell - 0.5
        base = np.clip(np.floor(g), 0, cells - 2).astype(np.int32)
        return base, np.clip(g - base, 0.0, 1.0).astype(np.float32)

    @ti.func
    def _palette(self, q):
        """Deep blue (slow, rest) through bright cyan to white foam (fast, high)."""
        deep = ti.Vector([0.05, 0.22, 0.60])
        cyan = ti.Vector([0.20, 0.65, 0.95])
        foam = ti.Vector(FOAM)
        c = ti.math.mix(deep, cyan, ti.min(q * 2.0, 1.0))
        if q > 0.5:
            c = ti.math.mix(cyan, foam, (q - 0.5) * 2.0)
        return c
