"""Water (paper section 2): the port against its GLSL original on llvmpipe."""

import numpy as np
import pytest

from softgl import optics
from softgl.camera import Camera
from softgl.raster import MeshFragments, VisibilityBuffer, rasterize
from softgl.scenes import ColdPlace
from softgl.scenes.maps import default_height_map
from softgl.scenes.pipeline import Renderer
from softgl.reference.scene import GLColdPlace
from softgl.shaders import glsl_source, water
from softgl.shaders.terrain import TerrainParams
from softgl.texture import Texture2D
from tests.conftest import image_report

MAE_MAX = 1.0 / 255.0
PSNR_MIN = 40.0


def _rgba(img):
    img = np.asarray(img, np.float32)
    if img.shape[-1] == 4:
        return img
    return np.concatenate([img, np.ones(img.shape[:-1] + (1,), np.float32)], -1)


def _render_water(cam, w, h, t, params, reflection_img, height_img, terrain_params,
                  method="fast", refraction_img=None, sky=None):
    vp = cam.view_projection(w / h)
    mvp = cam.mirrored(params.level).view_projection(w / h)
    xz, idx = water.water_grid(terrain_params.size, 48)
    pos, world = water.water_vertex(xz, vp, t, params)
    vis = VisibilityBuffer(w, h)
    rasterize(vis, pos, idx)
    out = np.zeros((h, w, 4), np.float32)
    out[..., 3] = 1.0
    refraction_img = reflection_img[::-1, ::-1] if refraction_img is None else refraction_img
    refl = Texture2D(_rgba(reflection_img), filter="linear", wrap="clamp_to_edge")
    refr = Texture2D(_rgba(refraction_img), filter="linear", wrap="clamp_to_edge")
    hmap = Texture2D(height_img[:, :, None], filter="linear", wrap="clamp_to_edge")
    water.shade_water(out, MeshFragments.of(vis, pos, idx), world, t,
                      water.WaterTextures(refl, refr, hmap), params, cam.eye, terrain_params,
                      view_proj=vp, mirror_view_proj=mvp, sky=sky, method=method)
    return out, xz, idx, vp, mvp


def test_swell_normal_is_the_analytic_derivative():
    table = water.wave_table(water.WaterParams())
    rng = np.random.default_rng(3)
    eps = 1e-3
    for x, z, t in rng.uniform(-10, 10, (20, 3)):
        n = water.swell_normal(table, x, z, t)
        dydx = (water.swell(table, x + eps, z, t) - water.swell(table, x - eps, z, t)) / (2 * eps)
        dydz = (water.swell(table, x, z + eps, t) - water.swell(table, x, z - eps, t)) / (2 * eps)
        expect = np.array([-dydx, 1.0, -dydz])
        np.testing.assert_allclose(n, expect / np.linalg.norm(expect), atol=1e-6)


def test_head_on_calm_water_reflects_the_normal_incidence_fresnel_fraction():
    # Looking straight down on still water with a white reflection and a
    # black lake: the colour is FR at normal incidence, ((n1 - n2) / (n1 + n2))^2.
    params = water.WaterParams(amplitudes=(0.0, 0.0, 0.0, 0.0), fog_density=0.0,
                               deep_color=(0.0, 0.0, 0.0))
    cam = Camera(eye=(0.0, 5.0, 0.0), target=(0.0, 0.0, 0.0), up=(0.0, 0.0, -1.0), fov_y=2.0)
    w = h = 8
    white = np.ones((h, w, 3), np.float32)
    out, *_ = _render_water(cam, w, h, 0.0, params, white, np.zeros((4, 4), np.float32),
                            TerrainParams(), refraction_img=np.zeros((h, w, 3), np.float32))
    r0 = ((params.eta1 - params.eta2) / (params.eta1 + params.eta2)) ** 2
    np.testing.assert_allclose(out[..., :3], r0, rtol=2e-4)
    assert out[..., :3].mean() == pytest.approx(
        float(optics.fresnel_reflectance(np.float32(1.0), np.float32(params.eta1),
                                         np.float32(params.eta2))), rel=2e-4)


@pytest.mark.gl
@pytest.mark.parametrize("method", ["fast", "reference"])
@pytest.mark.parametrize("t, eye", [(0.0, (0.0, 2.0, 9.0)), (2.5, (0.0, 2.0, 9.0)),
                                    (1.0, (0.5, -0.4, 3.0))])
def test_water_shader_matches_its_glsl_original(gl, t, eye, method):
    # The same synthetic reflection and refraction images on both sides
    # isolate the water shader: the lookups along R and T, the sky along the
    # ray where the images' coverage is partial, the Fresnel mix, the
    # absorption and fog; from above and from under the water.
    from softgl.shaders import aurora
    w, h = 160, 90
    cam = Camera(eye=eye, target=(0.0, 0.0, -2.0))
    params = water.WaterParams()
    terrain_params = TerrainParams()
    yy, xx = np.mgrid[0:h, 0:w] / np.array([h, w])[:, None, None]
    cover = np.clip(np.sin(7 * xx + 3 * yy) * 2 + 0.5, 0, 1)
    reflection = np.stack([xx * cover, yy * cover, (0.5 + 0.5 * np.sin(12 * xx) * np.cos(9 * yy))
                           * cover, cover], -1).astype(np.float32)
    refraction = np.ascontiguousarray(reflection[::-1, :, [2, 0, 1, 3]])
    height_img = default_height_map(64)
    eye_, right, up, fwd = cam.world_basis()
    sky = aurora.AuroraUniforms(t, eye_, right, up, fwd, cam.tan_half_fov, w / h).canonical()
    ours, xz, idx, vp, mvp = _render_water(cam, w, h, t, params, reflection, height_img,
                                           terrain_params, method, refraction, sky)
    uniforms = water.gl_uniforms(params, vp, cam.eye, t, (w, h), terrain_params,
                                 mirror_view_proj=mvp, sky=aurora.DEFAULT_STYLE)
    textures = {"u_reflection": gl.texture(reflection, filter="linear", wrap="clamp_to_edge"),
                "u_refraction": gl.texture(refraction, filter="linear", wrap="clamp_to_edge"),
                "u_height": gl.texture(height_img, filter="linear", wrap="clamp_to_edge")}
    theirs = gl.render_mesh(glsl_source("water.vert"), glsl_source("water.frag"), (w, h),
                            {"in_xz": xz}, idx, uniforms=uniforms, textures=textures,
                            clear=(0.0, 0.0, 0.0, 1.0))
    assert (theirs[..., :3] != 0).any(-1).mean() > 0.4
    mae, _, psnr = image_report(f"water t={t} {method}", ours[..., :3], theirs[..., :3])
    assert mae <= MAE_MAX and psnr >= PSNR_MIN


@pytest.mark.parametrize("t", [0.3, 4.0])
def test_fast_water_kernel_matches_the_one_fragment_at_a_time_kernel(t):
    # Rows of up to 600 water fragments (more than one chunk of the span
    # kernel), a reflection texture of another size than the screen (the
    # lookup divides by the screen size), a height map of yet another.
    w, h = 600, 60
    cam = Camera(eye=(0.0, 1.2, 6.0), target=(0.0, 0.0, -2.0), fov_y=70.0)
    params = water.WaterParams()
    terrain_params = TerrainParams()
    rng = np.random.default_rng(3)
    from softgl.shaders import aurora
    reflection = rng.random((47, 131, 4), dtype=np.float32)
    refraction = rng.random((33, 97, 4), dtype=np.float32)
    height_img = default_height_map(64)
    eye, right, up, fwd = cam.world_basis()
    sky = aurora.AuroraUniforms(t, eye, right, up, fwd, cam.tan_half_fov, w / h).canonical()
    fast, *_ = _render_water(cam, w, h, t, params, reflection, height_img, terrain_params, "fast",
                             refraction, sky)
    ref, *_ = _render_water(cam, w, h, t, params, reflection, height_img, terrain_params,
                            "reference", refraction, sky)
    covered = (ref[..., :3] != 0).any(-1)
    assert covered.sum(1).max() > 256
    assert np.array_equal(covered, (fast[..., :3] != 0).any(-1))
    # The same float32 operations in the same order, in SIMD lanes or one at
    # a time (no fast-math flag lets a lane round differently): the same bits.
    np.testing.assert_array_equal(fast, ref)


def test_fast_water_kernel_needs_bilinear_textures():
    img = np.zeros((4, 4, 3), np.float32)
    bad = Texture2D(img, filter="nearest", wrap="clamp_to_edge")
    good = Texture2D(img[..., 0:1], filter="linear", wrap="clamp_to_edge")
    out = np.zeros((2, 2, 4), np.float32)
    tri_id = np.full((2, 2), -1, np.int32)
    with pytest.raises(ValueError, match="reflection texture: this kernel needs a linear"):
        water.shade_water(out, MeshFragments(tri_id, 0, np.zeros((0, 9)),
                                             np.zeros((0, 3), np.int32)),
                          np.zeros((0, 3), np.float32), 0.0, water.WaterTextures(bad, good, good),
                          water.WaterParams(), (0.0, 1.0, 0.0), TerrainParams(),
                          view_proj=np.eye(4), mirror_view_proj=np.eye(4))


@pytest.mark.gl
@pytest.mark.parametrize("eye", [(4.0, 2.2, 9.0), (0.0, -0.3, 0.0), (0.0, 0.0, 4.0),
                                 (0.0, 0.4, 3.0)])
def test_reflection_refraction_and_water_passes_match_the_glsl_pipeline(gl, eye):
    # Cameras above, below and at the water's rest plane (the issue's
    # underwater camera among them).
    cam = Camera(eye=eye, target=(1.0, 0.0, 0.0) if eye[1] <= 0 else (-1.0, 0.8, -5.0))
    scene = ColdPlace(width=160, height=90, terrain_resolution=128, camera=cam,
                      passes=("reflection", "refraction", "terrain", "water", "sky"))
    ours = Renderer(scene).render(1.0)
    ref = GLColdPlace(gl, scene)
    theirs = ref.render(1.0)
    ref.release()
    mae, _, psnr = image_report("reflection+terrain+water", ours[..., :3], theirs[..., :3])
    assert mae <= MAE_MAX and psnr >= PSNR_MIN
