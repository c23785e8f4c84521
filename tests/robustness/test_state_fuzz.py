"""Fuzzed fixed-function state (softgl.raster.state) on fuzzed geometry through ``draw``.

Every example draws into a guarded framebuffer already holding colours and
depths, with a random RenderState (every blend factor and equation, blend
colours up to 1e30, colour masks, GL's eight depth functions, culling
modes, both windings, polygon offsets up to 1e30 in either direction, the
depth clamp,
stencil state for one or both faces with references and masks far outside
8 bits) and must: not crash, write nothing outside the buffers, keep every
depth in [0, 1] and never NaN, leave masked channels, (without depth
writes) the depth buffer and the stencil bits outside the write masks
untouched.  Culling and the depth clamp are checked exactly against
the reference rasterizer's coverage count, and polygon offset against the
same draw without it.
"""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from softgl.raster import RenderState, draw
from softgl.raster.reference import coverage_count_ref
from softgl.raster import StencilFace
from softgl.raster.state import (
    CULL_MODES, DEPTH_FUNCTIONS, EQUATIONS, FACTORS, FRONT_FACES, STENCIL_OPS,
)

from .common import (
    assert_guards_intact, first_varying, guarded_fb, reference_applies,
)
from .test_geometry_fuzz import HUGE, SMALL_SIZES, meshes

NUMBER = st.one_of(HUGE, st.floats(-4.0, 4.0, allow_nan=False))
FACTOR = st.sampled_from(sorted(FACTORS))
EQUATION = st.sampled_from(sorted(EQUATIONS))
OP = st.sampled_from(sorted(STENCIL_OPS))
FACES = st.builds(StencilFace, func=st.sampled_from(list(DEPTH_FUNCTIONS)),
                  ref=st.integers(-1000, 1000), value_mask=st.integers(-2**40, 2**40),
                  sfail=OP, dpfail=OP, dppass=OP, write_mask=st.integers(-2**40, 2**40))


@st.composite
def _stencils(draw):
    front = draw(st.one_of(st.none(), FACES))
    back = draw(st.one_of(st.none(), FACES)) if front is not None else None
    return {"stencil": front, "stencil_back": back}


BASE_STATES = st.builds(
    RenderState,
    blend=st.one_of(st.none(), st.sampled_from(["alpha", "additive"]),
                    st.tuples(FACTOR, FACTOR), st.tuples(FACTOR, FACTOR, FACTOR, FACTOR)),
    blend_equation=st.one_of(EQUATION, st.tuples(EQUATION, EQUATION)),
    blend_color=st.tuples(NUMBER, NUMBER, NUMBER, NUMBER),
    color_mask=st.tuples(*[st.booleans()] * 4),
    depth_test=st.booleans(),
    depth_func=st.sampled_from(list(DEPTH_FUNCTIONS)),
    depth_write=st.booleans(),
    cull=st.sampled_from([None, *CULL_MODES]),
    front_face=st.sampled_from(FRONT_FACES),
    polygon_offset=st.one_of(st.none(), st.tuples(NUMBER, NUMBER)),
    depth_clamp=st.booleans(),
)
STATES = st.builds(lambda base, stencil: RenderState.of(base, stencil), BASE_STATES, _stencils())


def _filled(width, height, seed):
    fb, guards = guarded_fb(width, height, stencil=True)
    rng = np.random.default_rng(seed)
    fb.color[...] = rng.uniform(-1, 2, fb.color.shape).astype(np.float32)
    fb.depth[...] = rng.uniform(0, 1, fb.depth.shape).astype(np.float32)
    fb.stencil[...] = rng.integers(0, 256, fb.stencil.shape, dtype=np.uint8)
    return fb, guards


@given(meshes(), SMALL_SIZES, STATES, st.integers(0, 2**32 - 1))
def test_any_state_keeps_the_buffers_sound(mesh, size, state, seed):
    pos, idx = mesh
    fb, guards = _filled(*size, seed)
    color0, depth0, stencil0 = fb.color.copy(), fb.depth.copy(), fb.stencil.copy()
    draw(fb, pos, pos[:, :2].copy(), idx, first_varying, (), state=state)
    assert_guards_intact(guards)
    if state.stencil is None:
        np.testing.assert_array_equal(fb.stencil, stencil0)
    else:
        masks = {state.stencil.write_mask & 0xFF, (state.stencil_back or state.stencil).write_mask
                 & 0xFF}
        keep = ~np.uint8(masks.pop() | (masks.pop() if masks else 0))
        np.testing.assert_array_equal(fb.stencil & keep, stencil0 & keep)
    assert np.all((fb.depth >= 0.0) & (fb.depth <= 1.0))
    for ch in range(4):
        if not state.color_mask[ch]:
            np.testing.assert_array_equal(fb.color[..., ch], color0[..., ch])
    if not (state.depth_test and state.depth_write):
        np.testing.assert_array_equal(fb.depth, depth0)
    if state.cull == "front_and_back" or (state.depth_test and state.depth_func == "never"):
        np.testing.assert_array_equal(fb.color, color0)


def _count(pos, idx, size, **kw):
    fb, guards = guarded_fb(*size, depth=False)
    draw(fb, pos, None, idx, first_varying, (), blend="additive", depth_test=False, **kw)
    assert_guards_intact(guards)
    return fb.color[..., 0]


@given(meshes(), SMALL_SIZES)
def test_culling_splits_the_triangles_by_winding(mesh, size):
    # and the depth clamp's coverage (no near and far clipping) is the reference's
    pos, idx = mesh
    everything = _count(pos, idx, size)
    fronts = _count(pos, idx, size, cull="back")
    backs = _count(pos, idx, size, cull="front")
    np.testing.assert_array_equal(fronts + backs, everything)
    np.testing.assert_array_equal(_count(pos, idx, size, cull="front", front_face="cw"), fronts)
    np.testing.assert_array_equal(_count(pos, idx, size, cull="back", front_face="cw"), backs)
    assert not _count(pos, idx, size, cull="front_and_back").any()
    clamped = _count(pos, idx, size, depth_clamp=True)
    if reference_applies(pos, idx, *size):
        with np.errstate(over="ignore", invalid="ignore"):
            for bits, image in ((1, fronts), (2, backs), (4, clamped)):
                np.testing.assert_array_equal(image, coverage_count_ref(pos, idx, *size,
                                                                        cull_back=bits))


@given(meshes(), SMALL_SIZES, st.tuples(NUMBER, NUMBER))
def test_polygon_offset_moves_depth_only(mesh, size, offset):
    # depth_func always: the same pixels drawn, each depth moved the way the offset points
    pos, idx = mesh
    plain, _ = guarded_fb(*size)
    draw(plain, pos, None, idx, first_varying, (), depth_func="always")
    moved, guards = guarded_fb(*size)
    draw(moved, pos, None, idx, first_varying, (), depth_func="always", polygon_offset=offset)
    assert_guards_intact(guards)
    np.testing.assert_array_equal(moved.color, plain.color)
    assert np.all((moved.depth >= 0.0) & (moved.depth <= 1.0))
    if offset[0] <= 0 and offset[1] <= 0:
        assert np.all(moved.depth <= plain.depth)
    if offset[0] >= 0 and offset[1] >= 0:
        assert np.all(moved.depth >= plain.depth)
    if offset == (0.0, 0.0):
        np.testing.assert_array_equal(moved.depth, plain.depth)


@given(meshes(), SMALL_SIZES, STATES, st.lists(st.one_of(HUGE, st.floats(0.0, 40.0)), min_size=1,
                                               max_size=1), st.integers(0, 2**32 - 1))
def test_points_keep_the_buffers_sound(mesh, size, state, point_size, seed):
    # the mesh's vertices as points, of one size from the huge values above
    # (finite ones only) and [0, 40]
    pos, _ = mesh
    ps = point_size[0]
    fb, guards = _filled(*size, seed)
    color0 = fb.color.copy()
    if not np.isfinite(ps):
        return
    draw(fb, pos, None, None, first_varying, (), mode="points", point_size=abs(ps), state=state)
    assert_guards_intact(guards)
    assert np.all((fb.depth >= 0.0) & (fb.depth <= 1.0))
    for ch in range(4):
        if not state.color_mask[ch]:
            np.testing.assert_array_equal(fb.color[..., ch], color0[..., ch])


LINE_MODES = st.sampled_from(["lines", "line_strip", "line_loop"])
LINE_WIDTHS = st.one_of(st.sampled_from([1e30, 1e10, 3.4e38, 1e-30]), st.floats(1e-6, 40.0))


@given(meshes(), SMALL_SIZES, STATES, LINE_MODES, LINE_WIDTHS, st.integers(0, 2**32 - 1))
def test_lines_keep_the_buffers_sound(mesh, size, state, mode, line_width, seed):
    # the mesh's vertices as a line draw of any width, through any state
    pos, idx = mesh
    fb, guards = _filled(*size, seed)
    color0, depth0 = fb.color.copy(), fb.depth.copy()
    draw(fb, pos, pos[:, :2].copy(), idx.reshape(-1), first_varying, (), mode=mode,
         line_width=line_width, state=state)
    assert_guards_intact(guards)
    assert np.all((fb.depth >= 0.0) & (fb.depth <= 1.0))
    for ch in range(4):
        if not state.color_mask[ch]:
            np.testing.assert_array_equal(fb.color[..., ch], color0[..., ch])
    if not (state.depth_test and state.depth_write):
        np.testing.assert_array_equal(fb.depth, depth0)


@given(meshes(), SMALL_SIZES, st.integers(1, 4))
def test_a_segment_covers_a_pixel_once_and_reverses_at_its_ends(mesh, size, line_width):
    # each segment alone: no pixel twice; a -> b and b -> a differ only in the
    # fragments at the ends (one column or row of w each) when nothing is clipped
    pos, idx = mesh
    a, b = int(idx[0, 0]), int(idx[0, 1])
    counts = [_count(pos, np.array(pair, np.int32), size, mode="lines", line_width=line_width)
              for pair in ((a, b), (b, a))]
    for c in counts:
        assert c.max(initial=0) <= 1
    p = pos[[a, b]].astype(np.float64)
    inside = np.isfinite(p).all() and (np.abs(p[:, :3]) <= p[:, 3:]).all() and (p[:, 3] > 0).all()
    if inside:
        assert (counts[0] != counts[1]).sum() <= 2 * line_width


@given(meshes(), SMALL_SIZES, STATES, st.sampled_from([1, 2, 4, 8]),
       st.sampled_from(["triangles", "lines", "points"]), st.integers(0, 2**32 - 1))
def test_multisample_draws_keep_the_buffers_sound(mesh, size, state, samples, mode, seed):
    # any state into a multisample framebuffer already holding values, every mode
    from softgl.raster import MultisampleFramebuffer

    pos, idx = mesh
    fb = MultisampleFramebuffer(*size, samples, stencil=True)
    rng = np.random.default_rng(seed)
    fb.color[...] = rng.uniform(-1, 2, fb.color.shape).astype(np.float32)
    fb.depth[...] = rng.uniform(0, 1, fb.depth.shape).astype(np.float32)
    fb.stencil[...] = rng.integers(0, 256, fb.stencil.shape, dtype=np.uint8)
    color0, depth0 = fb.color.copy(), fb.depth.copy()
    indices = idx if mode == "triangles" else idx.reshape(-1)
    draw(fb, pos, pos[:, :2].copy(), indices, first_varying, (), mode=mode, state=state)
    assert np.all((fb.depth >= 0.0) & (fb.depth <= 1.0))
    for ch in range(4):
        if not state.color_mask[ch]:
            np.testing.assert_array_equal(fb.color[..., ch], color0[..., ch])
    if not (state.depth_test and state.depth_write):
        np.testing.assert_array_equal(fb.depth, depth0)
    resolved = fb.resolve().color
    with np.errstate(over="ignore", invalid="ignore"):
        np.testing.assert_array_equal(resolved, fb.color.sum(0, dtype=np.float32) / samples)
