"""Drawing: particles splatted as soft discs into a Taichi image, walls, a water palette.

One path for every output: the offscreen frames of GIFs and PNGs, and the window's
canvas, all come from `Renderer.draw()`, which fills `Renderer.image` (a (W, H) field
of RGB, origin at the bottom left, as GGUI's canvas.set_image takes it). The window keeps a
strip on the left for its text (`panel_width`), so the text never covers the water.
"""

import numpy as np
import taichi as ti

COLOURINGS = ("speed", "density", "pressure")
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

    def __init__(self, sim, size, panel_width=0):
        self.sim = sim  # read through its public API only: scene, spacing, view()
        self.width, self.height = int(size[0]), int(size[1])
        self.panel_width = int(panel_width)
        w, h = sim.scene.domain
        self.has_legend = self.width - self.panel_width >= LEGEND_FROM
        view = self.width - self.panel_width - (LEGEND_STRIP if self.has_legend else 0)
        self.scale = min(view / w, self.height / h)  # pixels per metre, aspect kept
        self.offset = ti.Vector(
            [self.panel_width + 0.5 * (view - w * self.scale), 0.5 * (self.height - h * self.scale)]
        )
        self.radius = max(1.5, 1.1 * sim.spacing * self.scale)  # splat radius, pixels
        self.image = ti.Vector.field(3, ti.f32, shape=(self.width, self.height))
        self.weight = ti.field(ti.f32, shape=(self.width, self.height))
        self.value = ti.field(ti.f32, shape=(self.width, self.height))
        self.background = ti.Vector.field(3, ti.f32, shape=(self.width, self.height))
        self.background.from_numpy(self._background(sim.scene))
        self.colouring = "speed"
        self.scale_range = (0.0, 1.0)  # the colouring's (low, high) of the last draw
        self.sink = None  # (centre (2,) m, radius m) of a drain to draw, or None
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
        self._splat(
            view.count,
            view.x,
            view.v,
            view.rho,
            view.p,
            COLOURINGS.index(self.colouring),
            low,
            high,
        )
        shapes = view.shapes
        if shapes is not None and len(shapes):
            self._draw_shapes(np.ascontiguousarray(shapes, np.float32), len(shapes))
        if self.sink is not None:
            centre, reach = self.sink
            self._draw_ring(float(centre[0]), float(centre[1]), float(reach))
        if self.has_legend:
            self._draw_legend()
        return self.image

    @ti.kernel
    def _draw_ring(self, cx: ti.f32, cy: ti.f32, reach: ti.f32):
        """A drain: a ring two pixels wide at its reach, in the walls' colour."""
        centre = ti.Vector([cx, cy]) * self.scale + self.offset
        r = reach * self.scale
        lo = ti.max(ti.cast(ti.floor(centre - r - 2.0), ti.i32), 0)
        hi = ti.min(ti.cast(ti.ceil(centre + r + 2.0), ti.i32),
                    ti.Vector([self.width - 1, self.height - 1]))  # fmt: skip
        for a, b in ti.ndrange((lo[0], hi[0] + 1), (lo[1], hi[1] + 1)):
            d = (ti.Vector([a, b]) + 0.5 - centre).norm()
            if ti.abs(d - r) <= 1.0 and a >= self.panel_width:
                self.image[a, b] = ti.Vector(WALL)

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
            reach = half.norm() + 1.0
            colour = ti.Vector(WALL)
            if shapes[k, 6] > 0.5:
                colour = ti.Vector(BODY)
            lo = ti.max(ti.cast(ti.floor(centre - reach), ti.i32), 0)
            hi = ti.min(
                ti.cast(ti.ceil(centre + reach), ti.i32),
                ti.Vector([self.width - 1, self.height - 1]),
            )
            c, s = ti.cos(angle), ti.sin(angle)
            for a, b in ti.ndrange((lo[0], hi[0] + 1), (lo[1], hi[1] + 1)):
                r = ti.Vector([a, b]) + 0.5 - centre
                q = ti.Vector([c * r[0] + s * r[1], -s * r[0] + c * r[1]])
                inside = ti.abs(q[0]) <= half[0] and ti.abs(q[1]) <= half[1]
                if shapes[k, 0] > 0.5:
                    inside = r.norm() <= half[0]
                if inside and a >= self.panel_width:
                    self.image[a, b] = colour

    def frame(self):
        """The current frame as a (height, width, 3) uint8 array, top row first, with the
        colour bar's range and unit written beside it."""
        img = self.draw().to_numpy()
        pixels = np.flipud(
            np.transpose(np.clip(img * 255.0 + 0.5, 0, 255).astype(np.uint8), (1, 0, 2))
        )
        return self._label_legend(pixels) if self.has_legend else pixels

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
    def _splat(
        self,
        n: ti.i32,
        x: ti.template(),
        v: ti.template(),
        rho: ti.template(),
        pressure: ti.template(),
        colouring: ti.i32,
        low: ti.f32,
        high: ti.f32,
    ):
        for i, j in self.weight:
            self.weight[i, j] = 0.0
            self.value[i, j] = 0.0
        r = self.radius
        for p in range(n):
            centre = x[p] * self.scale + self.offset
            q = v[p].norm()
            if colouring == 1:
                q = rho[p]
            elif colouring == 2:
                q = pressure[p]
            q = ti.math.clamp((q - low) / (high - low), 0.0, 1.0)
            lo = ti.max(ti.cast(ti.floor(centre - r), ti.i32), 0)
            hi = ti.min(
                ti.cast(ti.ceil(centre + r), ti.i32), ti.Vector([self.width - 1, self.height - 1])
            )
            for a, b in ti.ndrange((lo[0], hi[0] + 1), (lo[1], hi[1] + 1)):
                d2 = ((ti.Vector([a, b]) + 0.5 - centre) ** 2).sum() / (r * r)
                if d2 < 1.0:
                    k = (1.0 - d2) ** 2
                    self.weight[a, b] += k
                    self.value[a, b] += k * q
        for i, j in self.image:
            w = self.weight[i, j]
            alpha = ti.math.smoothstep(0.25, 0.7, w)
            q = self.value[i, j] / ti.max(w, 1e-6)
            self.image[i, j] = ti.math.mix(self.background[i, j], self._palette(q), alpha)

    @ti.func
    def _palette(self, q):
        """Deep blue (slow, rest) through bright cyan to white foam (fast, high)."""
        deep = ti.Vector([0.05, 0.22, 0.60])
        cyan = ti.Vector([0.20, 0.65, 0.95])
        foam = ti.Vector([0.92, 0.97, 1.00])
        c = ti.math.mix(deep, cyan, ti.min(q * 2.0, 1.0))
        if q > 0.5:
            c = ti.math.mix(cyan, foam, (q - 0.5) * 2.0)
        return c
