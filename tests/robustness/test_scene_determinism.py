"""The same frame is the same bits: across runs, renderers, processes and thread counts.

A small ColdPlace (96x54, every pass) is rendered here twice over, with a
fresh Renderer and with one that has rendered other times in between, and
in two fresh interpreters with ``NUMBA_NUM_THREADS=1`` and ``2``, which save
the float frames as ``.npy``; every copy must be identical to the bit.
"""

import os
import textwrap

import numpy as np

from softgl.scenes import ColdPlace
from softgl.scenes.pipeline import Renderer

from .common import run_python

SCENE = dict(width=96, height=54, terrain_resolution=64, water_resolution=24)
TIMES = (0.0, 1.7, 5.25)

SCRIPT = textwrap.dedent("""
    import sys
    import numpy as np
    from softgl.scenes import ColdPlace
    from softgl.scenes.pipeline import Renderer
    import numba

    out = {out!r}
    r = Renderer(ColdPlace(**{scene!r}))
    for k, t in enumerate({times!r}):
        np.save(f"{{out}}/frame_{{k}}.npy", r.render(t))
    print(numba.get_num_threads())
""")


def _render_here():
    r = Renderer(ColdPlace(**SCENE))
    return [r.render(t) for t in TIMES], r


def _render_in_subprocess(folder, threads):
    os.makedirs(folder)
    out = run_python(SCRIPT.format(out=str(folder), scene=SCENE, times=TIMES),
                     NUMBA_NUM_THREADS=threads)
    assert int(out.split()[-1]) == threads
    return [np.load(os.path.join(folder, f"frame_{k}.npy")) for k in range(len(TIMES))]


def _same_bits(a, b, what):
    assert a.dtype == b.dtype == np.float32 and a.shape == b.shape, what
    assert a.tobytes() == b.tobytes(), f"{what}: {int((a != b).sum())} values differ"


def test_frames_are_bit_identical_across_runs_processes_and_thread_counts(tmp_path):
    first, renderer = _render_here()
    for f in first:
        assert f.shape == (54, 96, 4) and np.isfinite(f).all()
    assert not np.array_equal(first[0], first[1]), "time must change the frame"
    # the same renderer again, in another order (state from other frames must not leak in)
    for k in (2, 0, 1):
        _same_bits(renderer.render(TIMES[k]), first[k], f"same renderer, t={TIMES[k]}")
    # a new renderer in this process
    again, _ = _render_here()
    for k, (a, b) in enumerate(zip(first, again)):
        _same_bits(a, b, f"second renderer, t={TIMES[k]}")
    # fresh processes, one and two threads
    for threads in (1, 2):
        frames = _render_in_subprocess(tmp_path / f"threads_{threads}", threads)
        for k, (a, b) in enumerate(zip(first, frames)):
            _same_bits(b, a, f"NUMBA_NUM_THREADS={threads} process, t={TIMES[k]}")
