"""Invalid input is rejected with a clear ValueError before any kernel runs.

Every call here runs with the kernels' entry points replaced by a function
that fails the test if it is ever called, so a rejection that comes from a
kernel (a Numba typing error, an IndexError under NUMBA_BOUNDSCHECK, or
worse a silent out-of-bounds access without it) cannot pass for
validation.  Buffers handed to a rejected call are left as they were.
"""

import contextlib
import importlib
from unittest import mock

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from softgl.framebuffer import Framebuffer
from softgl.raster import (
    VisibilityBuffer, draw, interpolate, rasterize, shade_fullscreen, triangle_setup,
)
from softgl.texture import Texture2D, TextureCube

from .common import first_varying, soup

KERNEL_ENTRY_POINTS = [
    ("softgl.raster.visibility", "_prepare"),
    ("softgl.raster.visibility", "raster_tiles"),
    ("softgl.raster.forward", "_prepare"),
    ("softgl.raster.interp", "_triangle_setup"),
    ("softgl.raster.interp", "_interpolate"),
    ("softgl.raster.forward", "_run_parts"),
    ("softgl.texture", "_sample_many"),
    ("softgl.texture", "_sample_cube_many"),
]


@contextlib.contextmanager
def no_kernel_runs():
    def refuse(*args, **kwargs):
        raise AssertionError("a kernel ran before the input was validated")

    with contextlib.ExitStack() as stack:
        for module, name in KERNEL_ENTRY_POINTS:
            stack.enter_context(mock.patch.object(importlib.import_module(module), name, refuse))
        yield


def rejected(fn, match=None):
    """``fn()`` raises ValueError (matching ``match``) and no kernel ran; returns the message."""
    with no_kernel_runs(), pytest.raises(ValueError, match=match) as info:
        fn()
    return str(info.value)


def py_fragment(v, x, y, uniforms):
    return (1.0, 0.0, 0.0, 1.0)


W, H = 8, 6
POS = np.array([[-1, -1, 0, 1], [1, -1, 0, 1], [0, 1, 0, 1],
                [-1, 1, 0.5, 1], [1, 1, 0.5, 1], [0, -1, 0.5, 1]], np.float32)
IDX = soup(2)
N = POS.shape[0]
VARY = np.zeros((N, 2), np.float32)


class Targets:
    """A visibility buffer and a framebuffer that must stay untouched."""

    def __init__(self):
        self.vis = VisibilityBuffer(W, H)
        self.fb = Framebuffer(W, H)
        self.fb.clear((0.25, 0.5, 0.75, 1.0))

    def untouched(self):
        assert (self.vis.tri_id == -1).all() and (self.vis.depth == 1.0).all()
        assert (self.fb.color == np.float32([0.25, 0.5, 0.75, 1.0])).all()
        assert (self.fb.depth == 1.0).all()


def _all_paths(targets, pos, idx, match):
    """rasterize, draw and triangle_setup each reject (pos, idx) with ``match``."""
    rejected(lambda: rasterize(targets.vis, pos, idx), match)
    rejected(lambda: draw(targets.fb, pos, None, idx, first_varying), match)
    rejected(lambda: triangle_setup(pos, idx, W, H), match)
    targets.untouched()


INDEX_DTYPES = [np.int8, np.int16, np.int64, np.uint8, np.uint16, np.uint32, np.uint64,
                np.float16, np.float32, np.float64, np.bool_, np.complex64, object]
BAD_INDEX_SHAPES = [IDX.ravel(), IDX[:, :2], np.concatenate([IDX, IDX[:, :1]], 1), IDX[:, :, None],
                    IDX[None], np.array(0, np.int32), np.zeros(0, np.int32), np.zeros((0, 2), np.int32)]


@st.composite
def bad_indices(draw):
    """(indices, message pattern): out of range, a wrong dtype, a wrong shape, not an array."""
    kind = draw(st.sampled_from(["too_big", "negative", "dtype", "shape", "not_an_array"]))
    idx = IDX.copy()
    r, c = draw(st.integers(0, idx.shape[0] - 1)), draw(st.integers(0, 2))
    if kind == "too_big":
        idx[r, c] = draw(st.one_of(st.just(N), st.integers(N, 2**31 - 1)))
        return idx, "must lie in"
    if kind == "negative":
        idx[r, c] = draw(st.one_of(st.just(-1), st.integers(-2**31, -1)))
        return idx, "must lie in"
    if kind == "dtype":
        return IDX.astype(draw(st.sampled_from(INDEX_DTYPES))), "indices must be int32"
    if kind == "shape":
        return draw(st.sampled_from(BAD_INDEX_SHAPES)), r"indices must be a \(T, 3\) array"
    return draw(st.sampled_from([IDX.tolist(), tuple(map(tuple, IDX)), None, 3])), \
        "indices must be a NumPy array"


@given(bad_indices())
def test_bad_indices_are_rejected(bad):
    idx, match = bad
    _all_paths(Targets(), POS, idx, match)


POS_DTYPES = [np.float16, np.float64, np.int32, np.int64, np.bool_, np.complex64, object]
BAD_POS_SHAPES = [POS[:, :3], np.concatenate([POS, POS[:, :1]], 1), POS.ravel(), POS[:, :, None],
                  POS[None], np.array(0, np.float32)]


@st.composite
def bad_positions(draw):
    kind = draw(st.sampled_from(["dtype", "shape", "not_an_array"]))
    if kind == "dtype":
        return POS.astype(draw(st.sampled_from(POS_DTYPES))), "pos_clip must be float32"
    if kind == "shape":
        return draw(st.sampled_from(BAD_POS_SHAPES)), r"pos_clip must be an \(N, 4\) array"
    return draw(st.sampled_from([POS.tolist(), None, 1.0])), "pos_clip must be a NumPy array"


@given(bad_positions())
def test_bad_positions_are_rejected(bad):
    pos, match = bad
    _all_paths(Targets(), pos, IDX, match)


def test_indices_past_a_shorter_vertex_array():
    # the vertex array of another mesh, or one cut short
    t = Targets()
    _all_paths(t, POS[:4], IDX, r"must lie in \[0, 4\), got \[0, 5\]")
    _all_paths(t, np.zeros((0, 4), np.float32), IDX, r"must lie in \[0, 0\)")


@pytest.mark.parametrize("value", [0, -1, 16385, 2**70, 1.5, float("nan"), float("inf"),
                                   float("-inf"), 1e300, "8", None, [8]])
def test_bad_buffer_sizes(value):
    for make in (VisibilityBuffer, Framebuffer):
        msg = rejected(lambda: make(value, 4), "size (must be|is too large)")
        assert repr(value) in msg
        rejected(lambda: make(4, value), "size (must be|is too large)")


@pytest.mark.parametrize("value, match", [
    (-1, "does not fit int32"), (2**31 - 2, "does not fit int32"), (2**40, "does not fit int32"),
    (1.5, "whole number"), (float("nan"), "whole number"), (float("inf"), "whole number"),
    (None, "whole number"), ("x", "whole number"), ("3", "whole number"), (True, "whole number"),
])
def test_bad_id_base(value, match):
    t = Targets()
    rejected(lambda: rasterize(t.vis, POS, IDX, id_base=value), match)
    t.untouched()


@pytest.mark.parametrize("box", [
    (1, 2, 3), (0, 0, 4, 4, 4), (0, 0, -1, 4), (0, 0, 4, -1), (0.5, 0, 4, 4), (0, 0, 4, 4.25),
    (True, 0, 4, 4), (float("nan"), 0, 4, 4), (0, float("inf"), 4, 4), ("0", 0, 4, 4), "box", 5,
    (0, 0, 2**31, 4), (-2**31 - 1, 0, 4, 4), (2**70, 0, 4, 4), [None] * 4,
])
def test_bad_scissor(box):
    t = Targets()
    rejected(lambda: rasterize(t.vis, POS, IDX, scissor=box), "scissor")
    rejected(lambda: draw(t.fb, POS, None, IDX, first_varying, scissor=box), "scissor")
    t.untouched()


def test_bad_visibility_buffer():
    rejected(lambda: rasterize(np.full((H, W), -1, np.int32), POS, IDX), "VisibilityBuffer")
    vis = VisibilityBuffer(W, H)
    vis.tri_id = vis.tri_id.astype(np.int64)
    rejected(lambda: rasterize(vis, POS, IDX), "vis.tri_id must be")
    vis = VisibilityBuffer(W, H)
    vis.depth.flags.writeable = False
    rejected(lambda: rasterize(vis, POS, IDX), "vis.depth must be a writeable")
    vis = VisibilityBuffer(W, H)
    vis.depth = np.asfortranarray(vis.depth)
    rejected(lambda: rasterize(vis, POS, IDX), "C-contiguous")
    rejected(lambda: rasterize(VisibilityBuffer(W, H), POS, IDX, depth_func="greater"), "depth_func")


class _Target:
    def __init__(self, color, depth):
        self.color = color
        self.depth = depth


def _color(**flags):
    a = np.zeros((H, W, 4), np.float32)
    for k, v in flags.items():
        setattr(a.flags, k, v)
    return a


def test_bad_stencil_attachments():
    for bad in (np.zeros((H, W), np.int32), np.zeros((H, W + 1), np.uint8),
                np.zeros((H, W), np.uint8).tolist(), np.zeros((H, 2 * W), np.uint8)[:, ::2]):
        t = _Target(_color(), None)
        t.stencil = bad
        rejected(lambda: draw(t, POS, None, IDX, first_varying), "stencil attachment")
        rejected(lambda: shade_fullscreen(t, first_varying), "stencil attachment")
    fb = Framebuffer(W, H, stencil=True)
    for bad in (1.5, True, "0"):
        with pytest.raises(ValueError, match="clear stencil"):
            fb.clear(stencil=bad)


@pytest.mark.parametrize("target, match", [
    (None, "target must be"), (np.zeros((H, W, 3), np.float32), "target must be"),
    (np.zeros((H, W, 4)), "target must be"), (np.zeros((H, W, 4), np.float32)[:, ::2], "target must be"),
    (np.zeros((H, W, 4), np.float32).tolist(), "target must be"),
    (_color(writeable=False), "read-only"),
    (_Target(_color(writeable=False), None), "read-only"),
    (_Target(_color(), np.ones((H, W + 1), np.float32)), "depth attachment"),
    (_Target(_color(), np.ones((H, W))), "depth attachment"),
    (_Target(_color(), np.ones((H, W), np.float32).tolist()), "depth attachment"),
    (_Target(_color(), np.asfortranarray(np.ones((H, W), np.float32))), "depth attachment"),
    (_Target(_color(), np.ones((H, W), np.float32)[::-1]), "depth attachment"),
])
def test_bad_draw_targets(target, match):
    rejected(lambda: draw(target, POS, None, IDX, first_varying), match)
    ro = np.ones((H, W), np.float32)
    ro.flags.writeable = False
    # a read-only depth attachment is rejected even with the depth test off
    rejected(lambda: draw(_Target(_color(), ro), POS, None, IDX, first_varying, depth_test=False),
             "depth attachment")
    if not isinstance(target, _Target) or target.depth is None:
        rejected(lambda: shade_fullscreen(target, first_varying), match)


@pytest.mark.parametrize("kw, match", [
    (dict(varyings=VARY[:-1]), r"varyings must be \(N, V\) with N = 6"),
    (dict(varyings=np.zeros((N + 1, 2), np.float32)), r"varyings must be \(N, V\)"),
    (dict(varyings=np.zeros((N, 2, 1), np.float32)), r"varyings must be \(N, V\)"),
    (dict(varyings=VARY.astype(np.float64)), "varyings must be float32"),
    (dict(varyings=VARY.astype(np.int32)), "varyings must be float32"),
    (dict(varyings=VARY.astype(object)), "varyings must be float32"),
    (dict(varyings=np.zeros((N, 2), "U1")), "varyings must be float32"),
    (dict(fragment=py_fragment), "fragment must be a Numba-compiled function"),
    (dict(fragment=None), "fragment must be a Numba-compiled function"),
    (dict(fragment=3), "fragment must be a Numba-compiled function"),
    (dict(fragment=print), "fragment must be a Numba-compiled function"),
    (dict(blend="multiply"), "blend"),
    (dict(depth_func="sometimes"), "depth_func"),
    (dict(depth_func=[1]), "depth_func"),
    (dict(depth_func=0x0208), "depth_func"),
    (dict(blend=("src_alpha",)), "blend must be"),
    (dict(blend=("src_alpha", "one", "zero")), "blend must be"),
    (dict(blend=("src_alpha", "bogus")), "blend factor must be one of"),
    (dict(blend=("src_alpha", 0x9999)), "blend factor must be one of"),
    (dict(blend=(True, "one")), "GL name or enum"),
    (dict(blend=("src1_color", "one")), "dual-source"),
    (dict(blend=(0x88FA, "one")), "dual-source"),
    (dict(blend=3), "blend must be"),
    (dict(blend_equation="multiply"), "blend_equation"),
    (dict(blend_equation=("add", "max", "min")), "blend_equation"),
    (dict(blend_equation=[["add"]]), "blend_equation"),
    (dict(blend_color=(1.0, 2.0, 3.0)), "blend_color"),
    (dict(blend_color=(0.0, 0.0, np.nan, 0.0)), "blend_color"),
    (dict(blend_color="red"), "blend_color"),
    (dict(color_mask=(True, True, True)), "color_mask"),
    (dict(color_mask=(1, 2, 0, 0)), "color_mask"),
    (dict(color_mask=True), "color_mask"),
    (dict(cull="sides"), "cull"),
    (dict(cull=["back"]), "cull"),
    (dict(front_face="left"), "front_face"),
    (dict(polygon_offset=(1.0,)), "polygon_offset"),
    (dict(polygon_offset=(np.inf, 0.0)), "polygon_offset"),
    (dict(polygon_offset=(True, 0.0)), "polygon_offset"),
    (dict(depth_write="yes"), "depth_write"),
    (dict(depth_test=2), "depth_test"),
    (dict(cull_back=3), "cull_back"),
    (dict(cull="front", cull_back=True), "not both"),
    (dict(state="fast"), "state must be a RenderState"),
    (dict(stencil=3), "stencil must be None, a StencilFace"),
    (dict(stencil={"funk": "less"}), "stencil: .*funk"),
    (dict(stencil={"func": "sometimes"}), "depth_func must be one of"),
    (dict(stencil={"ref": 1.5}), "stencil ref must be a whole number"),
    (dict(stencil={"ref": True}), "stencil ref must be a whole number"),
    (dict(stencil={"value_mask": "ff"}), "stencil value_mask"),
    (dict(stencil={"write_mask": None}), "stencil write_mask"),
    (dict(stencil={"sfail": "explode"}), "stencil sfail must be one of"),
    (dict(stencil={"dpfail": 0x1234}), "stencil dpfail must be one of"),
    (dict(stencil={"dppass": ["keep"]}), "stencil dppass must be one of"),
    (dict(stencil_back={"func": "less"}), "stencil_back needs stencil="),
    (dict(depth_clamp="on"), "depth_clamp"),
    (dict(mode="line"), "mode must be one of"),
    (dict(mode="quads"), "mode must be one of"),
    (dict(mode=None), "mode must be one of"),
    (dict(point_size=2.0), "point_size is for mode='points'"),
    (dict(mode="points", point_size=np.nan), "point_size must be"),
    (dict(mode="points", point_size=[1.0, 2.0]), "point_size must be"),
    (dict(mode="points", point_size="big"), "point_size must be"),
    (dict(mode="points", point_size=np.full(N, np.inf)), "point_size must be"),
    (dict(mode="lines", point_size=2.0), "point_size is for mode='points'"),
    (dict(line_width=2.0), "line_width is for the line modes"),
    (dict(mode="points", line_width=2.0), "line_width is for the line modes"),
    (dict(mode="lines", line_width=0.0), "line_width must be a finite number > 0"),
    (dict(mode="line_strip", line_width=-3), "line_width must be a finite number > 0"),
    (dict(mode="line_loop", line_width=np.nan), "line_width must be a finite number > 0"),
    (dict(mode="lines", line_width=np.inf), "line_width must be a finite number > 0"),
    (dict(mode="lines", line_width="wide"), "line_width must be a finite number > 0"),
    (dict(mode="lines", line_width=[1.0, 2.0]), "line_width must be a finite number > 0"),
])
def test_bad_draw_arguments(kw, match):
    t = Targets()
    args = dict(varyings=VARY, fragment=first_varying)
    args.update({k: v for k, v in kw.items() if k in args})
    opts = {k: v for k, v in kw.items() if k not in args}
    idx = None if opts.get("mode") in ("points", "lines", "line_strip", "line_loop") else IDX
    rejected(lambda: draw(t.fb, POS, args["varyings"], idx, args["fragment"], (), **opts), match)
    t.untouched()


@pytest.mark.parametrize("indices, match", [
    (np.zeros((2, 3), np.int32), "1-D array"), (np.arange(5), "int32"),
    (np.arange(5, dtype=np.float32), "int32"), (np.array([0, 1, 9], np.int32), r"in \[0, 6\)"),
    (np.array([0, -1, 2], np.int32), r"in \[0, 6\)"),
])
@pytest.mark.parametrize("mode", ["triangle_strip", "triangle_fan", "points", "lines",
                                  "line_strip", "line_loop"])
def test_bad_strip_and_fan_indices(mode, indices, match):
    t = Targets()
    rejected(lambda: draw(t.fb, POS, VARY, indices, first_varying, (), mode=mode), match)
    t.untouched()


def test_unknown_state_options_are_a_type_error():
    t = Targets()
    with no_kernel_runs(), pytest.raises(TypeError, match="unknown render state option 'blending'"):
        draw(t.fb, POS, VARY, IDX, first_varying, (), blending="alpha")
    with no_kernel_runs(), pytest.raises(TypeError, match="unknown render state option"):
        shade_fullscreen(t.fb, first_varying, cul="back")
    rejected(lambda: shade_fullscreen(t.fb, first_varying, depth_func="greater"), "no geometry")
    t.untouched()


@pytest.mark.parametrize("fragment", [py_fragment, None, 3, print])
def test_fullscreen_needs_a_compiled_fragment(fragment):
    t = Targets()
    rejected(lambda: shade_fullscreen(t.fb, fragment), "Numba-compiled")
    rejected(lambda: shade_fullscreen(t.fb, first_varying, blend="max"), "blend")
    t.untouched()


@pytest.mark.parametrize("case", ["indices_two_columns", "indices_past_varyings", "indices_float",
                                  "tri_id_float", "tri_id_3d", "tri_id_list", "varyings_3d",
                                  "varyings_text", "setup_rows"])
def test_bad_interpolate_arguments(case):
    """interpolate reads ``indices[t, 2]`` and ``varyings[i]`` for every drawn pixel."""
    vis = VisibilityBuffer(W, H)
    rasterize(vis, POS, IDX)
    setup = triangle_setup(POS, IDX, W, H)
    args = dict(vis=vis, setup=setup, indices=IDX, varyings=VARY)
    match = {
        "indices_two_columns": (dict(indices=IDX[:, :2], setup=setup), r"\(T, 3\) integer array"),
        "indices_past_varyings": (dict(varyings=VARY[:4]), r"must lie in \[0, 4\)"),
        "indices_float": (dict(indices=IDX.astype(np.float32)), "integer array"),
        "tri_id_float": (dict(vis=vis.depth), "int32 tri_id"),
        "tri_id_3d": (dict(vis=vis.tri_id[:, :, None]), "int32 tri_id"),
        "tri_id_list": (dict(vis=vis.tri_id.tolist()), "int32 tri_id"),
        "varyings_3d": (dict(varyings=VARY[:, :, None]), r"varyings must be \(N, V\)"),
        "varyings_text": (dict(varyings=np.zeros((N, 2), "U1")), "numeric"),
        "setup_rows": (dict(setup=setup[:1]), r"setup must be \(2, 9\)"),
    }[case]
    args.update(match[0])
    rejected(lambda: interpolate(args["vis"], args["setup"], args["indices"], args["varyings"]),
             match[1])


IMG = np.zeros((4, 4, 3), np.float32)


@pytest.mark.parametrize("image, match", [
    (np.zeros((0, 0, 3), np.float32), "got shape"), (np.zeros((0, 4), np.float32), "got shape"),
    (np.zeros((4, 0, 1), np.float32), "got shape"), (np.zeros((4, 4, 0), np.float32), "C in 1..4"),
    (np.zeros((4, 4, 5), np.float32), "C in 1..4"), (np.zeros(4, np.float32), "got shape"),
    (np.zeros((2, 2, 2, 2), np.float32), "got shape"), (np.float32(1.0), "got shape"),
    (np.zeros((4, 4, 3), np.uint8), "float array"), (np.zeros((4, 4), np.uint16), "float array"),
    (np.zeros((4, 4), bool), "float array"), (np.zeros((4, 4), object), "float array"),
    (np.zeros((4, 4), np.complex64), "float array"),
])
def test_bad_texture_images(image, match):
    rejected(lambda: Texture2D(image), match)
    rejected(lambda: TextureCube([image] * 6), match)
    rejected(lambda: Texture2D(IMG, mipmaps=[image]), match)


@pytest.mark.parametrize("kw, match", [
    (dict(filter="cubic"), "filter must be one of"), (dict(filter=None), "filter must be one of"),
    (dict(filter="trilinear"), "samples mipmaps"),
    (dict(wrap="border"), "wrap must be"), (dict(wrap=None), "wrap must be"), (dict(wrap=3), "wrap must be"),
    (dict(wrap=("repeat",)), "wrap must be"), (dict(wrap=("repeat", "x")), "wrap must be"),
    (dict(mipmaps=5), "mipmaps must be"), (dict(mipmaps="yes"), "mipmaps must be"),
    (dict(mipmaps=[np.zeros((3, 2, 3), np.float32)]), "mip level 1 must be 2 x 2"),
])
def test_bad_sampler_state(kw, match):
    rejected(lambda: Texture2D(IMG, **kw), match)


@pytest.mark.parametrize("faces, match", [
    (None, "list of 6 face images"), (3, "list of 6 face images"), ("faces", "list of 6 face images"),
    ([IMG] * 5, "needs 6 faces"), ([IMG] * 7, "needs 6 faces"),
    ([np.zeros((2, 3, 3), np.float32)] * 6, "square"),
    ([IMG] * 5 + [np.zeros((4, 4, 1), np.float32)], "same channels"),
    ([IMG] * 5 + [np.zeros((8, 8, 3), np.float32)], "square 4 x 4"),
])
def test_bad_cube_faces(faces, match):
    rejected(lambda: TextureCube(faces), match)


def test_bad_sample_arguments():
    cube = TextureCube([IMG] * 6)
    rejected(lambda: cube.sample([1.0, 2.0]), r"directions must be \(\.\.\., 3\)")
    rejected(lambda: cube.sample(1.0), r"directions must be \(\.\.\., 3\)")
    rejected(lambda: Texture2D(IMG).sample(np.zeros(3), np.zeros(4)))   # not broadcastable
