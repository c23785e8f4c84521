"""Today's frames against the frames of the pipeline before its passes became objects.

``frame_digests.json`` (see ``frames_before.py``) holds, per case, the
SHA-256 of each frame's float32 bits and its timing keys, as the hand-wired
pipeline of f7eeee1 rendered them on this project's CI host.  The pass
list must give the same bits (and the same timing keys) on that host; on
another CPU or compiler the kernels may round differently, and the test
says so and skips.

One change of timing keys is expected: the compiled GLSL frame
(``shaders="glsl"``) runs the very passes of the hand ports since its
shaders moved behind the stages interface (softgl/scenes/stages.py), so it
times the coverage pass ("raster") too.  Its bits are those of before.
"""

import json

import pytest

from tests.scenes import frames_before as fb

RECORD = json.loads(fb.DIGESTS.read_text())
KEYS_ADDED = {"glsl": ["raster"]}


@pytest.fixture(scope="module")
def same_host():
    here = fb.host()
    if here != RECORD["host"]:
        pytest.skip(f"the digests were taken on another host or compiler ({RECORD['host'][:60]}...); "
                    f"this one is {here[:60]}...")


@pytest.mark.parametrize("case", sorted(fb.CASES))
def test_softgl_frames_are_the_bits_of_before(same_host, case):
    want = [[bits, sorted(keys + KEYS_ADDED.get(case, []))] for bits, keys in RECORD["softgl"][case]]
    assert want == [list(x) for x in fb.render_case(case, fb.CASES[case])]


@pytest.mark.gl
@pytest.mark.parametrize("case", sorted(fb.GL_CASES))
def test_llvmpipe_reference_frames_are_the_bits_of_before(same_host, gl, case):
    assert RECORD["llvmpipe"][case] == [list(x) for x in fb.render_gl_case(gl, case, fb.GL_CASES[case])]


def test_the_record_covers_every_case():
    assert sorted(RECORD["softgl"]) == sorted(fb.CASES)
    assert sorted(RECORD["llvmpipe"]) == sorted(fb.GL_CASES)
    assert all(len(RECORD["softgl"][c]) == len(fb.CASES[c]) for c in fb.CASES)
