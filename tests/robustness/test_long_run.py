"""Rendering many frames in one Renderer keeps memory flat.

After a warm-up, 60 more frames must leave neither Python allocations
(tracemalloc, which sees NumPy's buffers) nor the resident set
(``/proc/self/statm``, which also sees the kernels' own allocations)
noticeably bigger: far less than keeping one frame per render would.
"""

import gc
import os
import tracemalloc

import pytest

from softgl.scenes import ColdPlace
from softgl.scenes.pipeline import Renderer

SCENE = dict(width=96, height=54, terrain_resolution=64, water_resolution=24)
WARM_UP = 8
FRAMES = 60
FRAME_BYTES = 96 * 54 * 4 * 4


def rss_bytes():
    """Resident set size of this process, from /proc/self/statm (Linux)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs /proc/self/statm (Linux)")
def test_many_frames_keep_memory_flat():
    r = Renderer(ColdPlace(**SCENE))
    for k in range(WARM_UP):
        r.render(0.1 * k)
    gc.collect()
    rss0 = rss_bytes()
    tracemalloc.start()
    try:
        for k in range(FRAMES):
            frame = r.render(1.0 + k / 24.0)
        del frame
        gc.collect()
        traced, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    grown = rss_bytes() - rss0
    leak_per_frame = FRAMES * FRAME_BYTES          # what keeping every frame would cost
    print(f"{FRAMES} frames: Python allocations kept {traced / 1024:.0f} KiB (peak "
          f"{peak / 1024:.0f} KiB), resident set grew {grown / 1024:.0f} KiB; one frame is "
          f"{FRAME_BYTES / 1024:.0f} KiB")
    assert traced < 2 * FRAME_BYTES
    assert peak < 40 * FRAME_BYTES, "a frame's temporaries should be a few frames' worth"
    assert grown < max(leak_per_frame, 8 << 20)
