"""Textures: wrap formulas, channel padding, filters vs llvmpipe, mipmaps, LOD, cube maps."""

import numpy as np
import pytest
from numba import njit

from softgl import transform
from softgl._jit import kernel
from softgl.raster import (
    VisibilityBuffer, barycentric_derivatives, barycentrics, rasterize, triangle_setup,
)
from softgl.texture import (
    CLAMP_TO_EDGE, MIRRORED_REPEAT, REPEAT, Texture2D, TextureCube, base_level_linear,
    bilinear_blend, bilinear_footprint, cube_face, lod_from_gradients, texture, texture_grad,
    wrap_texel,
)

W, H = 64, 48

SAMPLE_FS = """#version 330
uniform sampler2D tex;
uniform vec2 scale;
uniform vec2 offset;
uniform int mirror;
uniform float lod;
out vec4 frag;
vec2 mirrored(vec2 uv) {            // GL_MIRRORED_REPEAT applied to the coordinates
    vec2 t = mod(uv, 2.0);
    return mix(t, 2.0 - t, step(1.0, t));
}
void main() {
    vec2 uv = gl_FragCoord.xy * scale + offset;
    if (mirror == 1) uv = mirrored(uv);
    frag = lod < 0.0 ? texture(tex, uv) : textureLod(tex, uv, lod);
}
"""


def _frag_uv(scale, offset, width=W, height=H):
    """The uv the GLSL above computes per pixel (exact binary fractions: no rounding)."""
    ys, xs = np.mgrid[0:height, 0:width]
    u = (xs + np.float32(0.5)).astype(np.float32) * np.float32(scale[0]) + np.float32(offset[0])
    v = (height - ys - np.float32(0.5)).astype(np.float32) * np.float32(scale[1]) + np.float32(offset[1])
    return u.astype(np.float32), v.astype(np.float32)


def _gl_sample(gl, gltex, scale, offset, mirror=False, lod=-1.0):
    return gl.render_fullscreen(SAMPLE_FS, (W, H), textures={"tex": gltex},
                                uniforms={"scale": tuple(scale), "offset": tuple(offset),
                                          "mirror": int(mirror), "lod": float(lod)})


def test_wrap_formulas():
    size = 5
    for i in range(-23, 24):
        assert wrap_texel(i, size, REPEAT) == i % size
        assert wrap_texel(i, size, CLAMP_TO_EDGE) == min(max(i, 0), size - 1)
        # mirrored: ... 1 0 | 0 1 2 3 4 | 4 3 2 1 0 | 0 1 ...
        k, r = divmod(i, size)
        assert wrap_texel(i, size, MIRRORED_REPEAT) == (r if k % 2 == 0 else size - 1 - r)


@pytest.mark.parametrize("channels", [1, 2, 3, 4])
def test_channels_are_padded_like_gl(channels):
    img = np.random.default_rng(channels).uniform(0, 1, (3, 5, channels)).astype(np.float32)
    tex = Texture2D(img if channels > 1 else img[..., 0], filter="nearest")
    got = tex.sample(np.float32(0.1), np.float32(0.9))          # texel (0, top row)
    want = np.array([0.0, 0.0, 0.0, 1.0], np.float32)
    want[:channels] = img[0, 0]
    np.testing.assert_array_equal(got, want)


def test_uv_origin_is_the_bottom_left_texel_centre():
    img = np.arange(4 * 8, dtype=np.float32).reshape(4, 8)      # row 0 at the top
    tex = Texture2D(img, filter="linear", wrap="clamp_to_edge")
    # texel centres: ((i + 0.5) / W, (j + 0.5) / H) with j counted from the bottom row
    assert tex.sample(0.5 / 8, 0.5 / 4)[0] == img[3, 0]
    assert tex.sample(7.5 / 8, 3.5 / 4)[0] == img[0, 7]
    # halfway between two texel centres: their mean
    assert tex.sample(1.0 / 8, 0.5 / 4)[0] == 0.5 * (img[3, 0] + img[3, 1])


def test_validation():
    img = np.zeros((4, 4, 3), np.float32)
    with pytest.raises(ValueError, match="filter"):
        Texture2D(img, filter="cubic")
    with pytest.raises(ValueError, match="mipmaps"):
        Texture2D(img, filter="trilinear")
    with pytest.raises(ValueError, match="wrap"):
        Texture2D(img, wrap="border")
    with pytest.raises(ValueError, match="float"):
        Texture2D(np.zeros((4, 4), np.uint8))
    with pytest.raises(ValueError, match="mip level 1"):
        Texture2D(img, mipmaps=[np.zeros((3, 2, 3), np.float32)])
    with pytest.raises(ValueError, match="6 faces"):
        TextureCube([img] * 5)


@pytest.mark.gl
@pytest.mark.parametrize("filter", ["nearest", "linear"])
@pytest.mark.parametrize("wrap", ["repeat", "clamp_to_edge", "mirrored_repeat"])
def test_sampling_matches_llvmpipe(gl, filter, wrap):
    rng = np.random.default_rng(hash((filter, wrap)) % 2**32)
    img = rng.uniform(0, 1, (4, 8, 4)).astype(np.float32)
    # uv from -1.27 to 2.72 in u: every wrap mode is exercised on both sides
    scale, offset = (1 / 16, 1 / 12), (-1.265625, -0.8125)
    gl_wrap = "clamp_to_edge" if wrap == "mirrored_repeat" else wrap
    gltex = gl.texture(img, filter=filter, wrap=gl_wrap)
    ref = _gl_sample(gl, gltex, scale, offset, mirror=wrap == "mirrored_repeat")
    gltex.release()
    u, v = _frag_uv(scale, offset)
    ours = Texture2D(img, filter=filter, wrap=wrap).sample(u, v)
    err = np.abs(ours - ref)
    print(f"{filter}/{wrap}: max abs err {err.max():.2e}, mean {err.mean():.2e}")
    assert err.max() < 1e-5


@pytest.mark.gl
def test_generated_mipmaps_match_llvmpipe(gl):
    img = np.random.default_rng(8).uniform(0, 1, (8, 16, 4)).astype(np.float32)
    ours = Texture2D(img, filter="nearest", mipmaps=True)
    gltex = gl.texture(img, filter="nearest_mipmap_nearest", mipmaps=True)
    assert ours.n_levels == 5
    for lvl in range(ours.n_levels):
        ref = _gl_sample(gl, gltex, (1 / W, 1 / H), (0.0, 0.0), lod=float(lvl))
        u, v = _frag_uv((1 / W, 1 / H), (0.0, 0.0))
        got = ours.sample(u, v, lod=np.float32(lvl))
        err = np.abs(got - ref).max()
        print(f"mip level {lvl}: max abs err {err:.2e}")
        assert err < 1e-6
    gltex.release()


def test_texture_lod_blends_levels():
    img = np.random.default_rng(9).uniform(0, 1, (8, 8, 4)).astype(np.float32)
    tex = Texture2D(img, filter="trilinear", mipmaps=True)
    u, v = np.float32(0.3), np.float32(0.6)
    l0 = Texture2D(tex.level(0).copy(), filter="linear").sample(u, v)
    l1 = Texture2D(tex.level(1).copy(), filter="linear").sample(u, v)
    np.testing.assert_allclose(tex.sample(u, v, lod=0.25), l0 + 0.25 * (l1 - l0), atol=1e-6)
    # beyond the last level: the last level; at or below 0: magnification (level 0)
    np.testing.assert_allclose(tex.sample(u, v, lod=9.0), tex.level(3)[0, 0], atol=1e-6)
    np.testing.assert_allclose(tex.sample(u, v, lod=-2.0), l0, atol=1e-6)


def test_lod_from_gradients_is_log2_rho():
    tex = Texture2D(np.zeros((32, 64, 1), np.float32), mipmaps=True)
    # du/dx = 4 texels per pixel in u, dv/dy = 1 texel in v: rho = 4, lambda = 2
    lam = lod_from_gradients(tex.data, 4.0 / 64, 0.0, 0.0, 1.0 / 32)
    assert abs(lam - 2.0) < 1e-6


LEVELS_VS = """#version 330
in vec4 in_pos;
in vec2 in_uv;
out vec2 v_uv;
void main() { gl_Position = in_pos; v_uv = in_uv; }
"""
LEVELS_FS = """#version 330
uniform sampler2D tex;
in vec2 v_uv;
out vec4 frag;
void main() { frag = texture(tex, v_uv); }
"""


@njit
def _shade_grad(tri_id, setup, indices, uv, tex, out):
    height, width = tri_id.shape
    for r in range(height):
        for c in range(width):
            t = tri_id[r, c]
            if t < 0:
                continue
            x, y = c + 0.5, height - r - 0.5
            b0, b1, b2 = barycentrics(setup, t, x, y)
            d = barycentric_derivatives(setup, t, x, y)
            i0, i1, i2 = indices[t, 0], indices[t, 1], indices[t, 2]
            u = b0 * uv[i0, 0] + b1 * uv[i1, 0] + b2 * uv[i2, 0]
            v = b0 * uv[i0, 1] + b1 * uv[i1, 1] + b2 * uv[i2, 1]
            dudx = d[0] * uv[i0, 0] + d[1] * uv[i1, 0] + d[2] * uv[i2, 0]
            dvdx = d[0] * uv[i0, 1] + d[1] * uv[i1, 1] + d[2] * uv[i2, 1]
            dudy = d[3] * uv[i0, 0] + d[4] * uv[i1, 0] + d[5] * uv[i2, 0]
            dvdy = d[3] * uv[i0, 1] + d[4] * uv[i1, 1] + d[5] * uv[i2, 1]
            rgba = texture_grad(tex, np.float32(u), np.float32(v), dudx, dvdx, dudy, dvdy)
            for k in range(4):
                out[r, c, k] = rgba[k]


@pytest.mark.gl
@pytest.mark.parametrize("filter", ["trilinear", "nearest_mipmap_nearest"])
def test_mip_level_selection_on_a_receding_plane_matches_llvmpipe(gl, filter):
    # Level l is a constant colour with red = l / 8: the image shows the level chosen.
    size = 64
    levels = [np.full((max(1, size >> l), max(1, size >> l), 4), [l / 8.0, 0.5, 0.25, 1.0], np.float32)
              for l in range(7)]
    tex = Texture2D(levels[0], filter=filter, wrap="repeat", mipmaps=levels[1:])
    gltex = gl.texture_levels(levels, filter=filter, wrap="repeat")
    # a floor plane receding to the horizon, the texture repeating along it
    p = np.array([[-4.0, 0.0, 1.0], [4.0, 0.0, 1.0], [4.0, 0.0, -30.0], [-4.0, 0.0, -30.0]])
    uv = np.array([[0, 0], [1, 0], [1, 7.75], [0, 7.75]], np.float32)
    idx = np.array([[0, 1, 2], [0, 2, 3]], np.int32)
    mvp = transform.perspective(50.0, W / H, 0.1, 50.0) @ transform.look_at((0, 1.0, 2.0), (0, 0.3, -5.0))
    pos = transform.to_clip(mvp, p)
    ref = gl.render_mesh(LEVELS_VS, LEVELS_FS, (W, H), {"in_pos": pos, "in_uv": uv}, idx,
                         textures={"tex": gltex})
    gltex.release()
    vis = VisibilityBuffer(W, H)
    rasterize(vis, pos, idx)
    ours = np.zeros((H, W, 4), np.float32)
    _shade_grad(vis.tri_id, triangle_setup(pos, idx, W, H), idx, uv, tex.data, ours)
    drawn = vis.tri_id >= 0
    lam_ours, lam_gl = 8 * ours[..., 0][drawn], 8 * ref[..., 0][drawn]
    err = np.abs(lam_ours - lam_gl)
    print(f"{filter}: level of detail vs llvmpipe over {drawn.sum()} pixels: mean abs diff "
          f"{err.mean():.3f}, max {err.max():.3f} (levels {lam_ours.min():.2f}..{lam_ours.max():.2f})")
    assert lam_ours.max() - lam_ours.min() > 4.0       # the plane spans most levels
    # llvmpipe takes one level of detail per 2x2 quad from finite differences
    # (and approximates rho and log2); softgl's derivatives are analytic and
    # per pixel, so near the horizon, where the level changes fast, they differ
    if filter == "trilinear":
        assert err.mean() < 0.15 and err.max() < 0.6
    else:
        assert (err > 0.5).mean() < 0.25 and err.max() <= 1.0 + 1e-6


CUBE_FS = """#version 330
uniform samplerCube cube;
uniform vec3 dirs[64];
out vec4 frag;
void main() {
    int i = int(gl_FragCoord.x) + 8 * int(gl_FragCoord.y);
    frag = texture(cube, dirs[i]);
}
"""


def _cube_faces(size, rng):
    faces = rng.uniform(0, 1, (6, size, size, 4)).astype(np.float32)
    return faces


@pytest.mark.gl
def test_cube_face_selection_at_edges_and_corners_matches_llvmpipe(gl):
    rng = np.random.default_rng(10)
    faces = np.zeros((6, 2, 2, 4), np.float32)
    faces[..., 0] = np.arange(6)[:, None, None] / 8.0       # red = face index / 8
    faces[..., 1] = rng.uniform(0, 1, (6, 2, 2))             # green: which texel
    faces[..., 3] = 1.0
    dirs = []
    for sx in (-1, 1):
        for sy in (-1, 1):
            for sz in (-1, 1):
                dirs.append((sx, sy, sz))                     # corners
            dirs += [(sx, sy, 0.3), (sx, sy, -0.3)]            # edges of the x/y faces
        dirs += [(sx, 0.2, 1), (sx, -0.6, -1)]                 # edges of x/z
    for sy in (-1, 1):
        dirs += [(0.4, sy, 1), (-0.4, sy, -1)]                 # edges of y/z
    dirs += [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    dirs = np.array(dirs + [(0.3, 0.2, 0.9)] * (64 - len(dirs)), np.float32)
    cube = TextureCube(faces, filter="nearest")
    gltex = gl.texture_cube(faces, filter="nearest")
    img = gl.render_fullscreen(CUBE_FS, (8, 8), textures={"cube": gltex},
                               uniforms={"dirs": dirs.ravel()})
    gltex.release()
    ref = img[::-1].reshape(64, 4)        # pixel i = x + 8 y with y counted from the bottom
    ours = cube.sample(dirs)
    faces_gl = np.rint(ref[:, 0] * 8).astype(int)
    faces_ours = np.rint(ours[:, 0] * 8).astype(int)
    for d, fo, fg in zip(dirs, faces_ours, faces_gl):
        assert fo == fg, f"direction {d}: softgl face {fo}, llvmpipe face {fg}"
    np.testing.assert_array_equal(ours, ref)
    # the tie rule itself: z before y before x
    assert cube_face(1.0, 1.0, 1.0)[0] == 4 and cube_face(1.0, -1.0, 0.0)[0] == 3


@pytest.mark.gl
def test_cube_bilinear_sampling_matches_llvmpipe(gl):
    rng = np.random.default_rng(11)
    faces = _cube_faces(4, rng)
    d = rng.normal(size=(64, 3)).astype(np.float32)
    cube = TextureCube(faces, filter="linear")
    gltex = gl.texture_cube(faces, filter="linear")
    gl.set_seamless_cube_maps(False)     # softgl filters each face on its own
    try:
        img = gl.render_fullscreen(CUBE_FS, (8, 8), textures={"cube": gltex}, uniforms={"dirs": d.ravel()})
    finally:
        gl.set_seamless_cube_maps(True)
        gltex.release()
    err = np.abs(cube.sample(d) - img[::-1].reshape(64, 4))
    print(f"cube bilinear: max abs err {err.max():.2e}")
    assert err.max() < 1e-5


def test_cube_face_orientation_follows_gl_table():
    # +X face, looking along +x with +y up: the top-left texel of the face
    # image is towards (+y, +z) (s = -z, t = -y, row 0 is t = 0).
    faces = np.zeros((6, 2, 2, 1), np.float32)
    faces[0, 0, 0, 0] = 1.0
    cube = TextureCube(faces, filter="nearest")
    assert cube.sample(np.array([1.0, 0.5, 0.5], np.float32))[0] == 1.0
    assert cube.sample(np.array([1.0, -0.5, 0.5], np.float32))[0] == 0.0


# ------------------------------------------------------------ the span form

@kernel
def _span_lookups(tex, texels, w, h, wrap_s, wrap_t, u, v, ours, theirs):
    # The span form in a SIMD loop (footprints) and a scalar loop (loads),
    # as the shading kernels run it, next to texture() one lookup at a time.
    n = u.shape[0]
    a = np.empty(n, np.float32)
    b = np.empty(n, np.float32)
    k = np.empty((4, n), np.int32)
    for i in range(n):
        a[i], b[i], k[0, i], k[1, i], k[2, i], k[3, i] = bilinear_footprint(
            u[i], v[i], w, h, wrap_s, wrap_t)
    for i in range(n):
        for ch in range(4):
            ours[i, ch] = bilinear_blend(texels, ch, a[i], b[i], k[0, i], k[1, i], k[2, i], k[3, i])
        ref = texture(tex, u[i], v[i])
        for ch in range(4):
            theirs[i, ch] = ref[ch]


@pytest.mark.parametrize("wrap", ["repeat", "clamp_to_edge", "mirrored_repeat",
                                  ("repeat", "clamp_to_edge")])
@pytest.mark.parametrize("size", [(1, 1), (7, 3), (64, 48), (131, 47)])
def test_span_form_is_texture_to_the_bit(wrap, size):
    w, h = size
    rng = np.random.default_rng(w * 1000 + h)
    tex = Texture2D(rng.random((h, w, 4), dtype=np.float32), filter="linear", wrap=wrap)
    texels, tw, th, ws, wt = base_level_linear(tex)
    n = 4000
    # texel centres and edges, far repeats, just off integers, huge, NaN and inf
    u = np.concatenate([rng.uniform(-3, 4, n), np.arange(-2 * w, 3 * w) / w,
                        (np.arange(-2 * w, 3 * w) + 0.5) / w, [1e9, -1e9, 3e38, np.nan, np.inf,
                                                               -np.inf, 0.0, -0.0, 1.0]])
    v = np.resize(np.concatenate([rng.uniform(-3, 4, n), (np.arange(-2 * h, 3 * h) + 0.5) / h,
                                  [np.nan, 1e9, -np.inf]]), u.shape)
    u = u.astype(np.float32)
    v = rng.permutation(v).astype(np.float32)
    ours = np.empty((u.shape[0], 4), np.float32)
    theirs = np.empty_like(ours)
    _span_lookups(tex.data, texels, tw, th, ws, wt, u, v, ours, theirs)
    np.testing.assert_array_equal(ours, theirs)


def test_span_form_refuses_nearest_filtering():
    with pytest.raises(ValueError, match="linear"):
        base_level_linear(Texture2D(np.zeros((2, 2, 1), np.float32), filter="nearest"))
