"""Integer fragment outputs (``out uvec4``, ``out ivec2``, ``out uint``) beside float ones.

GL writes them to integer attachments exactly; softgl returns them as
int32 / uint32 images that must equal llvmpipe's bit for bit.
"""

import numpy as np
import pytest

from softgl.compiler import ProgramError, compile_glsl
from softgl.compiler.reference import render_on_llvmpipe

# a picking / G-buffer style shader: an id buffer, a hash for debugging, a colour
GBUFFER = """#version 330
uniform uint u_seed;
uniform int u_cells;
layout(location = 0) out vec4 color;
layout(location = 1) out uvec4 hash;
layout(location = 2) out ivec2 cell;
layout(location = 3) out uint object_id;

uint mix32(uint x) {
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

void main() {
    uvec2 p = uvec2(gl_FragCoord.xy);
    uint a = mix32(p.x + 4096u * p.y + u_seed);
    ivec2 c = ivec2(gl_FragCoord.xy) / u_cells - ivec2(2, 1);
    cell = c;
    object_id = uint(c.x + 16 * c.y) ^ (a & 0xF0000000u);
    hash = uvec4(a, mix32(a), a >> 24, 0xFFFFFFFFu);
    color = vec4(float(a & 255u) / 255.0, vec2(c) * 0.1, 1.0);
}
"""


@pytest.mark.gl
@pytest.mark.parametrize("backend", ["scalar", "soa"])
def test_integer_outputs_equal_llvmpipe_bit_for_bit(gl, backend):
    prog = compile_glsl(GBUFFER, backend=backend)
    u = {"u_seed": 0x9E3779B9, "u_cells": 5}
    ours = prog.render_outputs((23, 17), uniforms=u)
    ref = render_on_llvmpipe(gl, prog, (23, 17), uniforms=u, outputs=True)
    assert [o.dtype for o in ours] == [np.float32, np.uint32, np.int32, np.uint32]
    assert [r.dtype for r in ref] == [o.dtype for o in ours]
    for name, a, b in zip(prog.outputs, ours, ref):
        np.testing.assert_array_equal(a, b, err_msg=name)
    # the values are real: negative cells, hashes with the top bit set, all four ids distinct
    assert ours[2][..., 0].min() == -2 and ours[1][..., 0].max() > 2 ** 31
    assert len(np.unique(ours[3][..., 0] & 0xFF)) > 4


def test_an_integer_output_from_a_mesh_draw_and_where_a_float_colour_is_needed():
    vert = """#version 330
    in vec2 a_pos;
    flat out uint v_id;
    void main() { v_id = uint(gl_VertexID / 3) + 7u; gl_Position = vec4(a_pos, 0.0, 1.0); }
    """
    frag = """#version 330
    flat in uint v_id;
    out uint id;
    void main() { id = v_id; }
    """
    prog = compile_glsl(frag, vert)
    tri = np.array([(-1, -1), (1, -1), (-1, 1), (1, -1), (1, 1), (-1, 1)], np.float32)
    ids = prog.draw((6, 4), {"a_pos": tri})
    assert ids.dtype == np.uint32
    assert set(np.unique(ids[..., 0])) == {7, 8}
    np.testing.assert_array_equal(ids[..., 1:], 0)
    with pytest.raises(ProgramError, match="integer output"):
        prog.draw((6, 4), {"a_pos": tri}, target=np.zeros((4, 6, 4), np.float32))


def test_shade_fullscreen_refuses_an_integer_output_zero():
    from softgl import shade_fullscreen

    prog = compile_glsl("#version 330\nout ivec4 v;\nvoid main() { v = ivec4(1, 2, 3, 4); }\n")
    np.testing.assert_array_equal(prog.render((3, 2)), np.tile(np.int32([1, 2, 3, 4]), (2, 3, 1)))
    with pytest.raises(ProgramError, match="integer output"):
        shade_fullscreen(np.zeros((2, 3, 4), np.float32), prog)
