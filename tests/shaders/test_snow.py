"""The snow post-process: hash, flake, particle table, fast vs reference, GLSL vs port."""

import numpy as np
import pytest
from hypothesis import given, note, strategies as st

from softgl.shaders import glsl_source, snow
from tests.conftest import image_report

# Sizes: non-square, odd, tall, tiny; times: the start, early, mid and late
# (large time * speed products), which between them put flakes across the
# bottom, top, left and right edges (checked below).
SIZES = [(160, 90), (121, 67), (64, 64), (37, 200), (333, 9), (1, 1)]
TIMES = [0.0, 3.7, 41.3, 1234.5]


def gradient_scene(width, height):
    """A dark, non-trivial scene: gradients in x and y, alpha 1."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    u = (x + 0.5) / width
    v = (y + 0.5) / height
    return np.stack([0.05 + 0.3 * u, 0.4 * v, 0.2 + 0.1 * u * v, np.ones_like(u)],
                    axis=-1).astype(np.float32)


def pcg_hash_py(v):
    """The hash in plain Python integers, as GLSL's uint arithmetic defines it."""
    m = 0xFFFFFFFF
    state = (v * 747796405 + 2891336453) & m
    word = (((state >> ((state >> 28) + 4)) ^ state) * 277803737) & m
    return (word >> 22) ^ word


def flake_mask_numpy(particles, i, width, height):
    """Pixels where particle ``i`` adds anything, recomputed in NumPy float32."""
    f = np.float32
    y, x = np.mgrid[0:height, 0:width]
    u = (x.astype(f) + f(0.5)) / f(width)
    v = ((height - 1 - y).astype(f) + f(0.5)) / f(height)
    lean = (f(0.25) - v) * f(0.1)
    dx = u - (lean + particles.center[i, 0])
    dy = v - particles.center[i, 1]
    return np.sqrt(dx * dx + dy * dy) < particles.radius[i]


# ------------------------------------------------------------------ random
def test_pcg_hash_is_the_uint_formula():
    inputs = [0, 1, 2, 199, 12345, 0x7FFFFFFF, 0x80000000, 0xFFFFFFFF, 0xDEADBEEF]
    assert [snow.pcg_hash(v) for v in inputs] == [pcg_hash_py(v) for v in inputs]


def test_rnd_is_uniform_in_unit_interval_and_salts_are_independent():
    n = 20000
    a = np.array([snow.rnd(i, snow.SALT_SPEED) for i in range(n)])
    b = np.array([snow.rnd(i, snow.SALT_X) for i in range(n)])
    for r in (a, b):
        assert r.min() >= 0.0 and r.max() < 1.0
        assert abs(r.mean() - 0.5) < 0.01
        hist = np.histogram(r, bins=10, range=(0, 1))[0]
        assert hist.min() > 0.9 * n / 10 and hist.max() < 1.1 * n / 10
        # neighbouring particles are not correlated
        assert abs(np.corrcoef(r[:-1], r[1:])[0, 1]) < 0.03
    assert abs(np.corrcoef(a, b)[0, 1]) < 0.03


def test_rnd_values_are_exact_float32_24_bit_fractions():
    for i in (0, 7, 199):
        r = snow.rnd(i, snow.SALT_X)
        assert r == np.float32(r) and (r * 2 ** 24).is_integer()
        assert r == (pcg_hash_py(i ^ snow.SALT_X) >> 8) / 2 ** 24


# ------------------------------------------------------------------- flake
@given(st.floats(1e-4, 0.1), st.floats(0.0, 1.0))
def test_draw_circle_is_one_at_centre_zero_from_radius_on_and_monotone(radius, s):
    r = np.float32(radius)
    assert snow.draw_circle(np.float32(0.0), r) == 1.0
    assert snow.draw_circle(r, r) == 0.0
    assert snow.draw_circle(np.float32(radius * (1 + s)), r) == 0.0
    d0, d1 = np.float32(radius * s * 0.5), np.float32(radius * s)
    note(f"d0={d0}, d1={d1}")
    assert 0.0 <= snow.draw_circle(d1, r) <= snow.draw_circle(d0, r) <= 1.0


# ---------------------------------------------------------- particle table
@pytest.mark.parametrize("width,height", [(160, 90), (37, 200)])
@pytest.mark.parametrize("time", TIMES)
def test_particle_bbox_holds_every_pixel_the_flake_touches(width, height, time):
    p = snow.snow_particles(width, height, snow.SnowUniforms(time=time))
    assert p.center.shape == (200, 2) and p.radius.shape == (200,) and p.bbox.shape == (200, 4)
    assert np.all((p.center[:, 1] >= 0) & (p.center[:, 1] <= 1))
    assert np.all((p.radius >= 0.002) & (p.radius <= 0.002 + 1.21 * 0.012))
    for i in range(200):
        rows, cols = np.nonzero(flake_mask_numpy(p, i, width, height))
        r0, r1, c0, c1 = p.bbox[i]
        if rows.size:
            assert r0 <= rows.min() and rows.max() < r1, i
            assert c0 <= cols.min() and cols.max() < c1, i


def test_test_times_put_flakes_across_every_edge():
    cut = dict(bottom=0, top=0, left=0, right=0)
    for time in TIMES:
        p = snow.snow_particles(160, 90, snow.SnowUniforms(time=time))
        y, r = p.center[:, 1], p.radius
        x = p.center[:, 0] + (0.25 - y) * 0.1      # centre at the flake's own height
        cut["bottom"] += np.sum(y < r)
        cut["top"] += np.sum(y > 1 - r)
        cut["left"] += np.sum((x - r < 0) & (x + r > 0))
        cut["right"] += np.sum((x - r < 1) & (x + r > 1))
    assert min(cut.values()) > 0, cut


# --------------------------------------------------- fast against reference
@pytest.mark.parametrize("width,height", SIZES)
@pytest.mark.parametrize("time", TIMES)
def test_fast_kernel_equals_reference_kernel(width, height, time):
    scene = gradient_scene(width, height)
    u = snow.SnowUniforms(time=time)
    fast = snow.apply_snow(scene, u, method="fast")
    ref = snow.apply_snow(scene, u, method="reference")
    assert np.abs(fast - ref).max() <= 1e-6
    # Same terms, same order, fast-math off: bit for bit.
    np.testing.assert_array_equal(fast, ref)


@given(width=st.integers(1, 70), height=st.integers(1, 70),
       time=st.floats(-1e3, 1e4, allow_nan=False), count=st.integers(0, 300),
       intensity=st.floats(0.0, 2.0))
def test_fast_equals_reference_for_any_size_time_and_count(width, height, time, count, intensity):
    scene = gradient_scene(width, height)
    u = snow.SnowUniforms(time=time, count=count, intensity=intensity)
    np.testing.assert_array_equal(snow.apply_snow(scene, u, method="fast"),
                                  snow.apply_snow(scene, u, method="reference"))


def test_pixels_outside_every_flake_keep_the_scene_texel():
    width, height = 160, 90
    scene = gradient_scene(width, height)
    u = snow.SnowUniforms(time=41.3)
    p = snow.snow_particles(width, height, u)
    covered = np.zeros((height, width), bool)
    for r0, r1, c0, c1 in p.bbox:
        covered[r0:r1, c0:c1] = True
    out = snow.apply_snow(scene, u)
    np.testing.assert_array_equal(out[~covered], scene[~covered])
    assert np.all(out >= scene) and np.any(out > scene)
    # vec4(...) adds to every channel, alpha included, equally.
    np.testing.assert_allclose(out[..., 3] - scene[..., 3], out[..., 0] - scene[..., 0], atol=1e-6)


@pytest.mark.parametrize("method", ["fast", "reference"])
def test_out_argument_and_in_place(method):
    scene = gradient_scene(121, 67)
    u = snow.SnowUniforms(time=3.7)
    want = snow.apply_snow(scene, u, method=method)
    out = np.full_like(scene, np.nan)
    assert snow.apply_snow(scene, u, method=method, out=out) is out
    np.testing.assert_array_equal(out, want)
    work = scene.copy()
    snow.apply_snow(work, u, method=method, out=work)
    np.testing.assert_array_equal(work, want)


def test_no_particles_is_a_copy_and_input_is_untouched():
    scene = gradient_scene(33, 17)
    keep = scene.copy()
    out = snow.apply_snow(scene, snow.SnowUniforms(time=1.0, count=0))
    np.testing.assert_array_equal(out, scene)
    snow.apply_snow(scene, snow.SnowUniforms(time=1.0))
    np.testing.assert_array_equal(scene, keep)


def test_bad_arguments_are_refused():
    scene = gradient_scene(8, 4)
    u = snow.SnowUniforms(time=0.0)
    with pytest.raises(ValueError):
        snow.apply_snow(scene[..., :3], u)
    with pytest.raises(ValueError):
        snow.apply_snow(scene, u, method="splat")
    with pytest.raises(ValueError):
        snow.apply_snow(scene, u, out=np.empty((4, 8, 4), np.float64))


# --------------------------------------------------------- GLSL against port
def _glsl_helpers():
    """snow.frag's declarations and functions, without its main()."""
    src = glsl_source("snow.frag")
    head, sep, _ = src.partition("void main()")
    assert sep, "snow.frag has no main()"
    return head


@pytest.mark.gl
def test_glsl_hash_and_rnd_match_the_port_bit_for_bit(gl):
    width, height = 64, 32
    probe = _glsl_helpers() + """
void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    int i = p.x + p.y * int(u_resolution.x);
    uint h = pcg_hash(uint(i) * 2654435761u + 12345u);   // spread over all of uint
    frag_color = vec4(rnd(i, SALT_SPEED), rnd(i, SALT_X),
                      float(h >> 16u), float(h & 0xFFFFu));
}
"""
    img = gl.render_fullscreen(probe, (width, height),
                               uniforms={"u_resolution": (float(width), float(height))})
    got = img[::-1].reshape(-1, 4)           # index i = x + y * width, y up
    n = width * height
    want_speed = np.array([snow.rnd(i, snow.SALT_SPEED) for i in range(n)], np.float32)
    want_x = np.array([snow.rnd(i, snow.SALT_X) for i in range(n)], np.float32)
    hashes = [pcg_hash_py((i * 2654435761 + 12345) & 0xFFFFFFFF) for i in range(n)]
    np.testing.assert_array_equal(got[:, 0], want_speed)
    np.testing.assert_array_equal(got[:, 1], want_x)
    np.testing.assert_array_equal(got[:, 2], np.array([h >> 16 for h in hashes], np.float32))
    np.testing.assert_array_equal(got[:, 3], np.array([h & 0xFFFF for h in hashes], np.float32))


@pytest.mark.gl
@pytest.mark.parametrize("time", TIMES)
def test_glsl_particle_formulas_match_the_table(gl, time):
    # The loop body's per-particle values evaluated by llvmpipe, particle
    # i at pixel i; sin and cos may differ in the last bits.
    probe = _glsl_helpers() + """
void main() {
    int i = int(gl_FragCoord.x);
    float j = float(i);
    float speed = 0.01 + rnd(i, SALT_SPEED) * (0.7 + 0.5 * cos(j / (float(210) * 0.25)));
    float x0 = rnd(i, SALT_X) + 0.1 * cos((u_time * 0.05) + sin(j));
    float cy = mod(sin(j) - speed * (u_time * 0.1 * (0.1 + 0.2)), 1.0);
    frag_color = vec4(speed, x0, cy, 0.002 + speed * 0.012);
}
"""
    got = gl.render_fullscreen(probe, (200, 1), uniforms={"u_time": float(time)})[0]
    p = snow.snow_particles(200, 1, snow.SnowUniforms(time=time))
    np.testing.assert_allclose(got[:, 0], p.speed, rtol=0, atol=2e-6)
    np.testing.assert_allclose(got[:, 1], p.center[:, 0], rtol=0, atol=2e-6)
    dy = np.abs(got[:, 2] - p.center[:, 1])
    np.testing.assert_array_less(np.minimum(dy, 1 - dy), 2e-5)   # y wraps at 1
    np.testing.assert_allclose(got[:, 3], p.radius, rtol=0, atol=2e-7)


@pytest.mark.gl
@pytest.mark.parametrize("width,height", [(160, 90), (121, 67)])
@pytest.mark.parametrize("time", TIMES)
def test_port_matches_glsl_original(gl, width, height, time):
    scene = gradient_scene(width, height)
    u = snow.SnowUniforms(time=time)
    ref = gl.render_fullscreen(glsl_source("snow.frag"), (width, height),
                               uniforms=snow.gl_uniforms(u, width, height),
                               textures={"u_scene": gl.texture(scene, filter="nearest")})
    ours = snow.apply_snow(scene, u)
    assert np.any(np.abs(ours - scene).max(axis=-1) > 0.3), "no flakes drawn"
    mae, _, psnr = image_report(f"snow {width}x{height} t={time}", ours, ref)
    assert mae <= 1 / 255
    assert psnr >= 40.0
