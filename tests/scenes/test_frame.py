"""The whole frame: softgl's pipeline against the same pipeline of GLSL originals."""

import numpy as np
import pytest

from softgl.camera import Camera
from softgl.scenes import PASSES, ColdPlace
from softgl.scenes.pipeline import Renderer, render_frame
from softgl.reference.scene import GLColdPlace
from softgl.shaders.aurora import DEFAULT_STYLE, PAPER_STYLE, AuroraStyle
from softgl.shaders.terrain import TerrainShading
from softgl.shaders.water import WaterParams
from tests.conftest import image_report

MAE_MAX = 1.0 / 255.0
PSNR_MIN = 40.0


@pytest.mark.gl
@pytest.mark.parametrize("t", [0.5, 3.0])
def test_full_frame_matches_the_glsl_pipeline(gl, t):
    scene = ColdPlace(width=160, height=90, terrain_resolution=128)
    ours = Renderer(scene).render(t)
    ref = GLColdPlace(gl, scene)
    theirs = ref.render(t)
    ref.release()
    mae, _, psnr = image_report(f"full frame t={t}", ours[..., :3], theirs[..., :3])
    assert mae <= MAE_MAX and psnr >= PSNR_MIN


@pytest.mark.gl
def test_still_camera_frame_matches_the_glsl_pipeline(gl):
    scene = ColdPlace(width=128, height=72, terrain_resolution=96,
                      camera=Camera(eye=(3.0, 2.5, 8.0), target=(-1.0, 0.8, -5.0)))
    ours = Renderer(scene).render(7.25)
    ref = GLColdPlace(gl, scene)
    theirs = ref.render(7.25)
    ref.release()
    mae, _, psnr = image_report("still camera t=7.25", ours[..., :3], theirs[..., :3])
    assert mae <= MAE_MAX and psnr >= PSNR_MIN


def test_passes_switch_off():
    base = ColdPlace(width=48, height=27, terrain_resolution=32, water_resolution=8)
    frames = {}
    for drop in PASSES:
        scene = ColdPlace(width=48, height=27, terrain_resolution=32, water_resolution=8,
                          passes=tuple(p for p in PASSES if p != drop))
        frames[drop] = Renderer(scene).render(1.0)
    full = Renderer(base).render(1.0)
    for drop, img in frames.items():
        assert not np.array_equal(img, full), f"switching off {drop} changed nothing"
    nothing = Renderer(ColdPlace(width=48, height=27, terrain_resolution=32, water_resolution=8,
                                 passes=())).render(1.0)
    np.testing.assert_array_equal(nothing, np.broadcast_to([0, 0, 0, 1], nothing.shape))


def test_render_frame_shape_dtype_and_determinism():
    a = render_frame(t=1.5, size=(64, 36), terrain_resolution=32, water_resolution=8)
    b = render_frame(t=1.5, size=(64, 36), terrain_resolution=32, water_resolution=8)
    assert a.shape == (36, 64, 3) and a.dtype == np.float32
    np.testing.assert_array_equal(a, b)
    assert np.isfinite(a).all() and a.min() >= 0.0


def test_time_drives_the_frame():
    r = Renderer(ColdPlace(width=64, height=36, terrain_resolution=32, water_resolution=8))
    a, b = r.render(1.0), r.render(1.5)
    for name, sl in (("sky", np.s_[:8]), ("water", np.s_[-8:])):
        assert not np.array_equal(a[sl], b[sl]), f"the {name} did not move with time"


@pytest.mark.parametrize("kw, msg", [
    (dict(width=0), "at least 1x1"),
    (dict(width=-5), "at least 1x1"),
    (dict(width=100000), "too large"),
    (dict(width=12.5), "whole number"),
    (dict(passes=("terrain", "clouds")), "unknown pass 'clouds'"),
    (dict(snow="quick"), "snow must be one of"),
    (dict(terrain_resolution=1), "terrain_resolution"),
    (dict(seed=-1), "seed"),
    (dict(camera=42), "camera must be"),
    (dict(preset="photoreal"), "preset must be one of"),
    (dict(snow_intensity=float("nan")), r"snow_intensity must be finite and in \[0, 10000\]"),
    (dict(water=WaterParams(eta2=0.0)), r"water.eta2 must be finite and in \(0, 100\]"),
    (dict(water=WaterParams(eta1=-1.0)), r"water.eta1"),
    (dict(water=WaterParams(max_offset=float("inf"))), r"water.max_offset"),
    (dict(water=WaterParams(level=1e39)), r"water.level"),
    (dict(water=WaterParams(amplitudes=(0.0, 0.0, float("nan"), 0.0))), r"water.amplitudes"),
    (dict(shading=TerrainShading(light_position=(0.0, float("inf"), 0.0))),
     r"shading.light_position"),
    (dict(shading=TerrainShading(bump=2.0)), r"shading.bump"),
    (dict(sky=AuroraStyle(gain=float("nan"))), "aurora gain"),
    (dict(water=(1, 2)), "water must be a softgl WaterParams"),
])
def test_bad_scene_options_are_rejected(kw, msg):
    with pytest.raises(ValueError, match=msg):
        ColdPlace(**kw)


@pytest.mark.parametrize("t", [float("nan"), float("inf"), "soon", 1e39, -2e6])
def test_bad_times_are_rejected(t):
    r = Renderer(ColdPlace(width=16, height=9, terrain_resolution=8, water_resolution=4))
    with pytest.raises(ValueError, match="time must be"):
        r.render(t)


def test_render_into_a_reused_frame_buffer_gives_the_same_frames():
    for passes in (None, ("terrain", "water", "reflection", "sky")):
        kw = {} if passes is None else {"passes": passes}
        scene = ColdPlace(width=48, height=27, terrain_resolution=32, water_resolution=8, **kw)
        r = Renderer(scene)
        buf = np.full((27, 48, 4), np.nan, np.float32)
        for t in (0.3, 1.1):
            assert r.render(t, out=buf) is buf
            np.testing.assert_array_equal(buf, Renderer(scene).render(t))
    with pytest.raises(ValueError, match="out must be"):
        r.render(0.0, out=np.empty((27, 48, 3), np.float32))


@pytest.mark.parametrize("passes", [None, ("terrain", "water", "reflection", "sky"),
                                    ("terrain", "water", "snow")])
def test_a_still_camera_reuses_the_terrain_and_renders_the_same_bits(passes):
    # A camera path that stands, moves, stands elsewhere and comes back:
    # frame 1 of each standing spell renders everything, frame 2 builds the
    # static terrain layers, later ones copy them in; a move must drop them.
    # Every frame must equal a fresh renderer's.
    kw = {} if passes is None else {"passes": passes}
    here = Camera(eye=(0.0, 1.7, 9.0), target=(0.0, 0.5, -4.0))
    there = Camera(eye=(1.0, 2.0, 8.0), target=(0.0, 0.5, -4.0))

    def path(t):
        if 1.0 <= t < 2.0:
            return Camera(eye=(t - 1.0, 1.7 + 0.3 * (t - 1.0), 9.0 - (t - 1.0)),
                          target=(0.0, 0.5, -4.0))
        return there if 2.0 <= t < 3.0 else here

    scene = ColdPlace(width=64, height=36, terrain_resolution=48, water_resolution=12,
                      camera=path, **kw)
    r = Renderer(scene)
    kept = []
    for t in (0.1, 0.4, 0.7, 1.2, 1.5, 2.1, 2.4, 2.7, 3.1, 3.4, 3.7):
        np.testing.assert_array_equal(r.render(t), Renderer(scene).render(t))
        kept.append(r._static is not None)
    assert kept == [False, True, True, False, False, False, True, True, False, True, True]


def test_a_moving_camera_never_uses_static_layers():
    scene = ColdPlace(width=64, height=36, terrain_resolution=48, water_resolution=12)
    r = Renderer(scene)
    for t in (0.2, 0.9, 1.6):
        np.testing.assert_array_equal(r.render(t), Renderer(scene).render(t))
        assert r._static is None


@pytest.mark.parametrize("eye", [(0.0, 1.7, 9.0), (4.0, 0.4, -3.0), (2.0, 6.0, 2.0),
                                 (0.0, 0.09, 4.0), (16.0, 2.0, 0.0), (0.0, -0.3, 1.0)])
def test_leaving_out_the_underwater_terrain_keeps_the_frame(eye):
    # The renderer drops terrain triangles that lie wholly below the swell
    # where they cannot be seen; the frame must equal one that draws them
    # all.  Eyes high, low (just above the swell, where the rule must not
    # apply), and outside the terrain square.
    scene = ColdPlace(width=96, height=54, terrain_resolution=96, water_resolution=24,
                      camera=Camera(eye=eye, target=(0.0, -0.3, -2.0)))
    culled = Renderer(scene)
    full = Renderer(scene)
    full._terrain_triangles = lambda camera, e, under: {
        "main": full.terrain_idx, "mirror": full.terrain_idx, "beyond": full.terrain_idx}
    assert culled._terrain_idx_dry.shape[0] < culled.terrain_idx.shape[0]
    assert culled._terrain_idx_wet.shape[0] < culled.terrain_idx.shape[0]
    for t in (0.4, 1.8):
        np.testing.assert_array_equal(culled.render(t), full.render(t))


@pytest.mark.parametrize("what", ["eye", "target"])
def test_a_camera_drifting_by_one_ulp_gives_a_fresh_renderers_frames(what):
    # The still-camera layers are kept only for exactly the same camera: a
    # camera creeping by one ulp of the eye (or of the view, through the
    # target) every frame must never reuse the previous frame's terrain.
    base = np.array([0.0, 1.7, 9.0]) if what == "eye" else np.array([0.0, 0.5, -4.0])

    def path(t):
        v = base.copy()
        for _ in range(int(round(t * 10))):
            v = np.nextafter(v, np.inf)
        eye, target = (v, (0.0, 0.5, -4.0)) if what == "eye" else ((0.0, 1.7, 9.0), v)
        return Camera(eye=tuple(eye), target=tuple(target))

    scene = ColdPlace(width=48, height=27, terrain_resolution=32, water_resolution=8,
                      camera=path)
    r = Renderer(scene)
    for t in (0.0, 0.1, 0.2, 0.3):
        np.testing.assert_array_equal(r.render(t), Renderer(scene).render(t))
        # (a drift of the target may leave the float64 view matrix as it
        # was, and then the kept layers are the right ones)
        assert r._static is None or what == "target"
    # the same camera twice does keep them
    r.render(0.3)
    assert r._static is not None


def test_presets_choose_the_parameters_and_explicit_ones_win():
    paper = ColdPlace(width=16, height=9, preset="paper")
    assert paper.shading.fog_density == 0.0 and paper.water.fog_density == 0.0
    assert paper.sky == PAPER_STYLE and paper.sky.gain == 1.0 and not paper.sky.soft
    default = ColdPlace(width=16, height=9)
    assert default.sky == DEFAULT_STYLE and default.shading == TerrainShading()
    own = ColdPlace(width=16, height=9, preset="paper", water=WaterParams(fog_density=0.5))
    assert own.water.fog_density == 0.5 and own.shading.fog_density == 0.0
    # the two looks differ where the paper is silent: fog and sky
    kw = dict(width=48, height=27, terrain_resolution=32, water_resolution=8)
    a = Renderer(ColdPlace(preset="paper", **kw)).render(1.0)
    b = Renderer(ColdPlace(**kw)).render(1.0)
    assert np.abs(a - b).mean() > 1e-3


@pytest.mark.gl
def test_paper_preset_matches_the_glsl_pipeline(gl):
    scene = ColdPlace(width=160, height=90, terrain_resolution=128, preset="paper")
    ours = Renderer(scene).render(2.0)
    ref = GLColdPlace(gl, scene)
    theirs = ref.render(2.0)
    ref.release()
    mae, _, psnr = image_report("paper preset frame", ours[..., :3], theirs[..., :3])
    assert mae <= 1 / 255 and psnr >= 40.0
