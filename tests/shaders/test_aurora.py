"""The aurora skybox: the port against its GLSL original, and fast against reference.

* both kernels against llvmpipe running ``glsl/aurora.frag`` with the same
  camera and uniforms, at several times and cameras (figures printed with
  ``image_report``; run pytest with ``-s`` to see them);
* the fast (float32, vectorised) kernel against the reference (scalar,
  float64) kernel: max abs error <= 1e-4 and mean <= 1e-6 per channel;
* the interface: masks, ``sky_color``, ``sky_colors``, validation;
* the algebra the fast kernel relies on (the folded avgCol weights).
"""

import re

import numba
import numpy as np
import pytest
from hypothesis import given, strategies as st

from softgl.shaders import aurora
from tests.conftest import image_report

W, H = 160, 90

# name -> look_at arguments; together they cover a level view over the
# horizon, a turned and raised view, a rolled camera (an oblique horizon), a
# view near the zenith, and a camera moved far and high (ray-origin parallax).
CAMERAS = {
    "horizon": dict(eye=(0.0, 3.0, 0.0), target=(0.0, 7.0, -20.0), fov=60.0),
    "east": dict(eye=(4.0, 2.0, -3.0), target=(30.0, 14.0, -5.0), fov=50.0),
    "rolled": dict(eye=(5.0, 2.0, 5.0), target=(25.0, 9.0, -10.0), fov=70.0, up=(0.3, 1.0, 0.0)),
    "zenith": dict(eye=(0.0, 1.0, 0.0), target=(0.4, 20.0, 0.3), fov=90.0),
    "far_high": dict(eye=(-60.0, 25.0, 80.0), target=(-50.0, 24.0, 60.0), fov=60.0),
}


def uniforms(camera, time, width=W, height=H):
    c = CAMERAS[camera]
    return aurora.AuroraUniforms.look_at(c["eye"], c["target"], c["fov"], width / height,
                                         time=time, up=c.get("up", (0.0, 1.0, 0.0)))


GL_CASES = [("horizon", 0.0), ("horizon", 7.5), ("horizon", 123.4), ("east", 3.0),
            ("rolled", 50.0), ("zenith", 11.0), ("far_high", 2.0)]


# ------------------------------------------------------------ vs llvmpipe
@pytest.mark.gl
@pytest.mark.parametrize("camera, time", GL_CASES)
def test_port_matches_glsl_on_llvmpipe(gl, camera, time):
    u = uniforms(camera, time)
    expected = gl.render_fullscreen(aurora.glsl(), (W, H), uniforms=u.gl_uniforms(W, H))
    fast = aurora.render_sky(W, H, u)
    ref = aurora.render_sky(W, H, u, method="reference")
    for name, image in (("fast", fast), ("reference", ref)):
        mae, max_err, psnr = image_report(f"aurora {camera} t={time} {name} vs llvmpipe",
                                          image, expected)
        assert mae <= 1 / 255 and psnr >= 40.0          # the project's thresholds
        assert mae <= 2e-6 and max_err <= 2e-4 and psnr >= 80.0   # what the port achieves
    # the images are not trivially equal: there is an aurora in them
    assert expected[..., 1].max() > 0.2


# ------------------------------------------------------------ fast vs reference
FAST_CASES = [(cam, t) for cam in CAMERAS for t in (0.0, 42.0)] + [("horizon", 1000.0)]


@pytest.mark.parametrize("camera, time", FAST_CASES)
def test_fast_kernel_matches_reference_kernel(camera, time):
    w, h = 96, 54
    u = uniforms(camera, time, w, h)
    fast = aurora.render_sky(w, h, u)
    ref = aurora.render_sky(w, h, u, method="reference")
    diff = np.abs(fast.astype(np.float64) - ref)
    image_report(f"aurora {camera} t={time} fast vs reference", fast, ref)
    assert diff.max() <= 1e-4
    assert diff.mean(axis=(0, 1)).max() <= 1e-6
    assert np.all(fast[..., 3] == 1.0)


def test_image_looks_like_an_aurora():
    u = uniforms("horizon", 3.0)
    img = aurora.render_sky(W, H, u)
    ndc_y = (H - np.arange(H) - 0.5) / H * 2.0 - 1.0
    horizon_ndc = -np.tan(np.arctan2(4.0, 20.0)) / np.tan(np.radians(30.0))
    sky, ground = img[ndc_y > horizon_ndc + 0.05], img[ndc_y < horizon_ndc - 0.05]
    assert np.all(np.isfinite(img)) and img.min() >= 0.0 and img.max() <= 1.0
    # green and teal curtains above the horizon: where bright, green beats red
    # everywhere and blue on average
    bright = sky[sky[..., 1] > 0.15]
    assert len(bright) > 20
    assert np.all(bright[:, 1] > bright[:, 0]) and bright[:, 1].mean() > 1.2 * bright[:, 2].mean()
    # and only the dark blue gradient below it: blue the strongest channel
    assert np.all(ground[..., 2] > ground[..., 0]) and np.all(ground[..., 2] > ground[..., 1])
    assert ground[..., :3].max() < 0.2


def test_aurora_moves_smoothly_in_time():
    a = aurora.render_sky(96, 54, uniforms("horizon", 10.0, 96, 54))
    b = aurora.render_sky(96, 54, uniforms("horizon", 10.1, 96, 54))
    c = aurora.render_sky(96, 54, uniforms("horizon", 40.0, 96, 54))
    small, large = np.abs(a - b).mean(), np.abs(a - c).mean()
    print(f"mean change: 0.1 s {small:.2e}, 30 s {large:.2e}")
    assert 0.0 < small < 0.1 * large


# ------------------------------------------------------------ interface
@pytest.mark.parametrize("kernel", ["fast", "reference"])
@pytest.mark.parametrize("dtype", [np.bool_, np.uint8])
def test_shade_sky_writes_only_masked_pixels(rng, kernel, dtype):
    w, h = 64, 36
    u = uniforms("rolled", 5.0, w, h)
    full = aurora.render_sky(w, h, u, method=kernel)
    mask = rng.random((h, w)) < 0.6
    mask[5] = True                  # a full row
    mask[6] = False                 # an empty row
    mask[7, ::2] = True             # one-pixel spans
    mask[7, 1::2] = False
    out = np.full((h, w, 4), -7.0, np.float32)
    result = aurora.shade_sky(out, mask.astype(dtype), u, method=kernel)
    assert result is out
    assert np.all(out[~mask] == -7.0)
    # Exact for both kernels: every SIMD lane computes what the scalar
    # remainder would (softgl.config.FASTMATH), so a pixel does not depend on
    # which span it was shaded in.
    np.testing.assert_array_equal(out[mask], full[mask])


def test_sky_color_is_the_reference_pixel():
    w, h = 32, 18
    u = uniforms("east", 9.0, w, h)
    ref = aurora.render_sky(w, h, u, method="reference")
    for row, col in [(0, 0), (3, 17), (9, 31), (17, 5)]:
        rd = aurora.camera_ray(col + 0.5, h - row - 0.5, float(w), float(h), u.cam_fwd,
                               u.cam_right, u.cam_up, u.tan_half_fov, u.aspect)
        np.testing.assert_allclose(aurora.sky_color(rd, u), ref[row, col], rtol=0, atol=1e-6)


def test_sky_colors_matches_sky_color(rng):
    u = uniforms("horizon", 17.0)
    dirs = rng.standard_normal((700, 3))
    dirs[:50, 1] = rng.uniform(-0.02, 0.02, 50)     # near the horizon
    dirs *= rng.uniform(0.5, 3.0, (700, 1))         # not unit: normalised inside
    got = aurora.sky_colors(dirs.reshape(7, 100, 3), u).reshape(700, 4)
    expected = np.array([aurora.sky_color(tuple(d), u) for d in dirs])
    assert np.abs(got - expected).max() <= 1e-4
    assert aurora.sky_colors(np.zeros((0, 3)), u).shape == (0, 4)


def test_below_the_horizon_is_the_background_only(rng):
    u = uniforms("horizon", 5.0)
    for _ in range(20):
        d = rng.standard_normal(3)
        d[1] = -abs(d[1])
        rd = tuple(d / np.linalg.norm(d))
        rgba = aurora.sky_color(rd, u)
        assert rgba == aurora.background(rd, u.style) + (1.0,)


def test_validation():
    u = uniforms("horizon", 0.0)
    with pytest.raises(ValueError):
        aurora.shade_sky(np.zeros((4, 4, 4), np.float64), None, u)
    with pytest.raises(ValueError):
        aurora.shade_sky(np.zeros((4, 4, 3), np.float32), None, u)
    with pytest.raises(ValueError):
        aurora.shade_sky(np.zeros((4, 4, 4), np.float32), np.ones((4, 5), bool), u)
    with pytest.raises(ValueError):
        aurora.shade_sky(np.zeros((4, 4, 4), np.float32), None, u, method="gpu")
    with pytest.raises(TypeError):
        aurora.shade_sky(np.zeros((4, 4, 4), np.float32), None, tuple(u))
    with pytest.raises(ValueError):
        aurora.render_sky(4, 4, u._replace(time=float("nan")))


# ------------------------------------------------------------ algebra and parts
@pytest.mark.parametrize("style", [aurora.DEFAULT_STYLE, aurora.PAPER_STYLE])
def test_folded_step_weights_equal_the_avgcol_recurrence(rng, style):
    """Sum_j rzt_j * step_w[j] is the paper's avgCol loop times the gain (/ 1.5 if soft)."""
    u = uniforms("horizon", 0.0)._replace(style=style.flags())
    step_w = aurora._frame_tables(u)[1].astype(np.float64)
    scale = style.gain / (1.5 if style.soft else 1.0)
    for _ in range(5):
        rzt = rng.uniform(0.0, 0.55, aurora.STEPS)
        col, avg = np.zeros(4), np.zeros(4)
        for i in range(aurora.STEPS):
            col2 = np.append((np.sin(1.0 - np.array([2.15, -0.5, 1.2]) + i * 0.043) * 0.5 + 0.5)
                             * rzt[i], rzt[i])
            avg = avg * 0.5 + col2 * 0.5
            t = min(max(i / 5.0, 0.0), 1.0)
            col += avg * np.exp2(-i * 0.065 - 2.5) * t * t * (3.0 - 2.0 * t)
        np.testing.assert_allclose(rzt @ step_w, col * scale, rtol=1e-6)


def test_python_constants_match_the_glsl():
    src = aurora.glsl()
    for name in ("SKY_SCALE", "NOISE_SPEED"):
        m = re.search(rf"const float {name} = ([0-9.]+);", src)
        assert m and float(m.group(1)) == getattr(aurora, name), name
    c, s = aurora.OCTAVE_TURN
    assert "mat2(%.5f, %.5f, -%.5f, %.5f)" % (c, s, s, c) in src
    assert f"rot(p.x * {aurora.POINT_TURN})" in src and f"bp * {aurora.NOISE_FREQ}" in src
    assert f"pow(rz * {aurora.NOISE_SCALE}, {aurora.NOISE_POWER})" in src
    assert "vec3 horizon = vec3(%.3f, %.3f, %.3f);" % aurora.HORIZON_COLOR in src
    assert "vec3 zenith = vec3(%.3f, %.3f, %.3f);" % aurora.ZENITH_COLOR in src
    assert "vec3(%.2f, %.2f, %.2f) * (band" % aurora.GLOW_COLOR in src


@given(st.floats(-1e4, 1e4))
def test_tri_is_a_unit_period_triangle_wave(x):
    v = aurora.tri(x)
    assert 0.01 <= v <= 0.49
    assert abs(aurora.tri(x + 1.0) - v) < 1e-9
    assert abs(aurora.tri(-x) - v) < 1e-9


@given(st.floats(-50.0, 50.0), st.floats(-50.0, 50.0), st.floats(0.0, 1e3))
def test_tri_noise_is_a_clamped_inverse_power(px, py, time):
    v = aurora.tri_noise_2d((px, py), aurora.NOISE_SPEED, time)
    assert 0.0 <= v <= 0.55


# ------------------------------------------------------------ SIMD
@pytest.mark.skipif(numba.config.DISABLE_JIT or numba.config.BOUNDSCHECK,
                    reason="needs the JIT without bounds checks")
def test_the_march_loop_is_vectorised():
    """The fast kernel's hot loop compiles to packed float32 code, no libm calls."""
    fn = aurora._span_march_two_steps
    opts = {k: v for k, v in fn.targetoptions.items() if k not in ("cache", "nopython")}
    fresh = numba.njit(**opts)(fn.py_func)      # compiled now, so its assembly exists
    f32, n = np.float32, 64
    w = (f32(0.1),) * 4
    buf = np.ones(6 * aurora.MARCH_CHUNK, f32)
    fresh(buf, n, f32(0), f32(0), f32(1), f32(2), w, w, (f32(0.5),) * 2)
    asm = fresh.inspect_asm(fresh.signatures[0])
    # the triangle waves' floors (2 steps x 5 octaves x 4) and the octaves'
    # arithmetic on ymm/zmm
    assert len(re.findall(r"\bvrndscaleps\s+\$\d+, %[yz]mm|\bvroundps\s+\$\d+, %[yz]mm", asm)) >= 40
    assert len(re.findall(r"\bv(?:fmadd\d+|fmsub\d+|mul|add|sub)ps\s+%[yz]mm", asm)) >= 60


# ------------------------------------------------------------ styles
@pytest.mark.gl
@pytest.mark.parametrize("camera, time", [("horizon", 3.0), ("rolled", 50.0)])
@pytest.mark.parametrize("style", [aurora.PAPER_STYLE,
                                   aurora.AuroraStyle(gain=1.3, soft=True, fade=False,
                                                      gradient=False, glow=True)])
def test_styles_match_glsl_on_llvmpipe(gl, camera, time, style):
    u = uniforms(camera, time)._replace(style=style.flags())
    expected = gl.render_fullscreen(aurora.glsl(), (W, H), uniforms=u.gl_uniforms(W, H))
    for kernel in ("fast", "reference"):
        got = aurora.render_sky(W, H, u, method=kernel)
        mae, max_err, psnr = image_report(f"aurora {style} {camera} {kernel}", got, expected)
        assert mae <= 2e-6 and max_err <= 2e-4 and psnr >= 80.0
    assert expected[..., 1].max() > 0.2


def test_paper_style_is_the_bare_march_over_one_dark_blue():
    u = uniforms("horizon", 3.0)._replace(style=aurora.PAPER_STYLE.flags())
    for rd in [(0.0, -0.5, -0.8), (0.3, -0.01, -0.9)]:
        rd = tuple(np.array(rd) / np.linalg.norm(rd))
        assert aurora.sky_color(rd, u)[:3] == pytest.approx(aurora.HORIZON_COLOR, abs=1e-7)
    rd = tuple(np.array([0.1, 0.3, -0.9]) / np.linalg.norm([0.1, 0.3, -0.9]))
    a = aurora.aurora(tuple(np.array(u.ro) * aurora.SKY_SCALE), rd, u.time, 1.0)
    expect = np.array(aurora.HORIZON_COLOR) * (1.0 - a[3]) + np.array(a[:3])
    np.testing.assert_allclose(aurora.sky_color(rd, u)[:3], expect, atol=1e-7)


def test_the_old_kernel_keyword_still_works_and_says_it_is_method_now():
    u = aurora.AuroraUniforms.look_at((0.0, 1.7, 9.0), (0.0, 3.0, -4.0), 55.0, 2.0, time=1.0)
    with pytest.warns(DeprecationWarning, match="kernel= is now method="):
        old = aurora.render_sky(6, 3, u, kernel="reference")
    np.testing.assert_array_equal(old, aurora.render_sky(6, 3, u, method="reference"))
