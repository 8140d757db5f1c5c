"""The Taichi kernels agree with the NumPy references, integrate to 1, and sum well on lattices."""

import math

import numpy as np
import pytest

from taichi_sph.core import reference as ref

H = 0.013


def radial_integral(kernel, h, samples=200001):
    r = np.linspace(0.0, h, samples)
    f = kernel(r, h) * 2.0 * math.pi * r
    return float(np.sum(0.5 * (f[1:] + f[:-1])) * (r[1] - r[0]))


@pytest.mark.parametrize("kernel", [ref.quartic, ref.spiky, ref.cubic])
def test_kernels_integrate_to_one_over_the_plane(kernel):
    assert radial_integral(kernel, H) == pytest.approx(1.0, abs=1e-6)


def test_paper_printed_constants_are_the_ones_corrected():
    # eq. 9 as printed, 10 / (3 pi h^5), integrates to 1/3; eq. 10's 3D constant is not 2D's
    printed_spiky = lambda r, h: ref.spiky(r, h) / 3.0  # noqa: E731
    assert radial_integral(printed_spiky, H) == pytest.approx(1.0 / 3.0, abs=1e-6)
    # the 2D viscosity Laplacian constant makes the Laplacian integrate like Mueller's 3D one:
    # integral of (h - r) 2 pi r dr = pi h^3 / 3, so 40 / (pi h^5) gives 40 / (3 h^2)
    assert radial_integral(ref.viscosity_laplacian, H) == pytest.approx(
        40.0 / (3.0 * H * H), rel=1e-6
    )


def test_paper_cohesion_kernel_is_discontinuous_at_its_support():
    inside = ref.paper_cohesion(np.array([0.0, 0.999 * H]), H)
    assert inside[0] == pytest.approx(0.0, abs=1e-9)
    assert inside[1] * H * H == pytest.approx(2.77, abs=0.02)
    assert ref.paper_cohesion(H, H) == 0.0


def test_akinci_cohesion_is_2d_normalised_with_its_repulsive_core():
    """The 2D constant makes the plane integral the 3D spline's over space, 79/336 at h = 1
    (TrixiParticles PR #1259); the core is repulsive below 0.273 h, continuous at h / 2
    (where it peaks) and 0 from h; the 2D Kirkwood-Buff moment is 395 / (25536 pi) x 3 h^2
    (../shared/notes/surface-tension.md, section 2)."""
    assert radial_integral(ref.akinci_cohesion, 1.0) == pytest.approx(79.0 / 336.0, rel=1e-5)
    r = np.array([0.1, 0.27, 0.28, 0.5 - 1e-9, 0.5 + 1e-9, 1.0]) * H
    c = ref.akinci_cohesion(r, H)
    assert c[0] < 0.0 and c[1] < 0.0 < c[2]
    assert c[3] == pytest.approx(c[4], rel=1e-6)
    samples = np.linspace(0.0, H, 10001)
    assert samples[np.argmax(ref.akinci_cohesion(samples, H))] == pytest.approx(0.5 * H, rel=1e-3)
    assert c[5] == 0.0
    moment = ref.radial_moment(ref.akinci_cohesion, H, 3)
    assert moment / 3.0 == pytest.approx(395.0 / (25536.0 * math.pi) * H * H, rel=1e-4)


def test_akinci_adhesion_is_2d_normalised_and_lives_between_half_the_support_and_it():
    """The plane integral equals the 3D spline's over space (0.01578 at h = 1, its constant
    0.007 x 65/42); 0 up to h / 2 and from h, largest at 3h / 4, the same at every h once
    scaled by h^2."""
    r = np.linspace(0.5, 1.0, 400001)
    in_space = float(
        np.sum(4 * math.pi * r**2 * 0.007 * np.maximum(-4 * r * r + 6 * r - 2, 0) ** 0.25)
        * (r[1] - r[0])
    )
    assert radial_integral(ref.akinci_adhesion, 1.0) == pytest.approx(in_space, rel=1e-4)
    assert radial_integral(ref.akinci_adhesion, H) == pytest.approx(in_space, rel=1e-4)
    a = ref.akinci_adhesion(np.array([0.0, 0.3, 0.5, 0.75, 1.0, 1.2]) * H, H)
    assert a[0] == a[1] == a[2] == a[4] == a[5] == 0.0
    samples = np.linspace(0.0, H, 10001)
    assert samples[np.argmax(ref.akinci_adhesion(samples, H))] == pytest.approx(0.75 * H, rel=1e-3)


@pytest.mark.parametrize("ratio, expected", [(2.0, 1.0146), (2.5, 0.9947), (3.0, 1.0021)])
def test_lattice_sums(ratio, expected):
    # sum of W V over a lattice is the notes' figure (physics.md), within 2 % of 1 for eq. 6;
    # the peaked spiky kernel sums to 1.27 at h = 2 dx, which the mass calibration absorbs
    dx = H / ratio
    assert ref.lattice_sum(ref.quartic, dx, H) * dx * dx == pytest.approx(expected, abs=1e-4)
    assert ref.lattice_sum(ref.spiky, dx, H) * dx * dx > 1.0
    reach = int(ratio) + 1
    k = np.arange(-reach, reach + 1) * dx
    gx, gy = np.meshgrid(k, k)
    offsets = np.stack([gx.ravel(), gy.ravel()], axis=1)
    for gradient in (ref.quartic_gradient, ref.spiky_gradient, ref.cubic_gradient):
        assert np.abs(gradient(offsets, H).sum(axis=0) * dx * dx).max() < 1e-9 / H


def test_gradients_match_finite_differences():
    rng = np.random.default_rng(1)
    dx = rng.uniform(-H, H, size=(200, 2)) * 0.7
    eps = 1e-7
    for value, gradient in (
        (ref.quartic, ref.quartic_gradient),
        (ref.spiky, ref.spiky_gradient),
        (ref.cubic, ref.cubic_gradient),
    ):
        for axis in (0, 1):
            step = np.zeros(2)
            step[axis] = eps
            numeric = (
                value(np.linalg.norm(dx + step, axis=1), H)
                - value(np.linalg.norm(dx - step, axis=1), H)
            ) / (2 * eps)
            assert np.allclose(gradient(dx, H)[:, axis], numeric, rtol=1e-4, atol=1e-3 / H**3)


def test_taichi_kernels_agree_with_numpy(ti_cpu):
    ti = ti_cpu
    from taichi_sph.core.kernels import SmoothingKernels

    kernels = SmoothingKernels(H)
    rng = np.random.default_rng(0)
    dx = rng.uniform(-1.1 * H, 1.1 * H, size=(500, 2)).astype(np.float32)
    out = np.zeros((500, 13), np.float32)

    @ti.kernel
    def evaluate(dx: ti.types.ndarray(), out: ti.types.ndarray()):
        for i in range(dx.shape[0]):
            d = ti.Vector([dx[i, 0], dx[i, 1]])
            r2 = d.dot(d)
            r = ti.sqrt(r2)
            g = kernels.quartic_gradient(d, r2)
            s = kernels.spiky_gradient(d, r)
            c = kernels.cubic_gradient_factor(r) * d
            values = [
                kernels.quartic(r2),
                kernels.spiky(r),
                kernels.quartic_laplacian(r2),
                kernels.viscosity_laplacian(r),
                kernels.paper_cohesion(r),
                g[0],
                s[0],
                s[1],
                kernels.cubic(r),
                c[0],
                c[1],
                kernels.akinci_cohesion(r),
                kernels.akinci_adhesion(r),
            ]
            for k in ti.static(range(13)):
                out[i, k] = values[k]

    evaluate(dx, out)
    d64 = dx.astype(np.float64)
    r = np.linalg.norm(d64, axis=1)
    expected = np.stack(
        [
            ref.quartic(r, H),
            ref.spiky(r, H),
            ref.quartic_laplacian(r, H),
            ref.viscosity_laplacian(r, H),
            ref.paper_cohesion(r, H),
            ref.quartic_gradient(d64, H)[:, 0],
            *ref.spiky_gradient(d64, H).T,
            ref.cubic(r, H),
            *ref.cubic_gradient(d64, H).T,
            ref.akinci_cohesion(r, H),
            ref.akinci_adhesion(r, H),
        ],
        axis=1,
    )
    scale = np.abs(expected).max(axis=0)
    near_edge = np.abs(r - H) < 1e-6 * H  # f32 and f64 may disagree which side of h these fall
    assert np.abs(out[~near_edge] - expected[~near_edge]).max(axis=0).max() <= 1e-5 * scale.max()
    assert np.all(np.abs(out[~near_edge] - expected[~near_edge]) <= 2e-5 * scale + 1e-12)


@pytest.mark.parametrize("packing", ["square", "hexagonal"])
def test_cubic_spline_sums_and_gradients_are_near_exact_on_lattices(packing):
    # DFSPH's kernel at h = 2 dx: W V sums within 0.3 % of 1, the gradient normalisation within
    # 2 % (the spiky kernel's are 1.27 and 0.70, which WCSPH calibrates away)
    dx = H / 2.0
    volume = 1.0 / ref.lattice_sum(ref.cubic, dx, H, packing)  # the calibrated rest volume
    assert volume / (dx * dx) == pytest.approx(1.0, abs=3e-3)
    assert ref.gradient_normalisation(ref.cubic_gradient, dx, H, volume, packing) == pytest.approx(
        1.0, abs=0.02
    )
    spiky_volume = 1.0 / ref.lattice_sum(ref.spiky, dx, H, packing)
    assert ref.gradient_normalisation(ref.spiky_gradient, dx, H, spiky_volume, packing) < 0.71
