"""The frame's pass list: one list, read by every place that names the passes."""

import numpy as np
import pytest

from softgl.bench import PASS_ORDER
from softgl.scenes import PASSES, ColdPlace
from softgl.scenes import passes as P
from softgl.scenes.pipeline import Renderer

SMALL = dict(width=32, height=18, terrain_resolution=16, water_resolution=6)


def test_every_buffer_a_pass_reads_is_written_before_it():
    written = set(P.INPUTS)
    for p in P.FRAME:
        missing = set(p.reads) - written
        assert not missing, f"{p.name} reads {sorted(missing)} before any pass writes it"
        assert p.writes, f"{p.name} writes nothing"
        written |= set(p.writes)


def test_the_switches_timing_keys_and_cli_come_from_the_list(capsys):
    names = [p.name for p in P.FRAME]
    assert len(set(names)) == len(names)
    assert PASSES == tuple(p.name for p in P.FRAME if p.switch)
    assert PASS_ORDER == tuple(names) + ("frame",)
    from softgl.cli import build_parser

    with pytest.raises(SystemExit):
        build_parser().parse_args(["render", "--help"])
    assert ",".join(PASSES) in capsys.readouterr().out


@pytest.mark.parametrize("post", [False, True])
def test_a_frame_times_each_pass_that_runs_in_list_order(post):
    from softgl.scenes import PostPass
    from tests.scenes.frames_before import _grain

    kw = {"post": [PostPass(_grain, uniforms=(np.float32(32.0), np.float32(18.0)))]} if post else {}
    timings = {}
    Renderer(ColdPlace(**SMALL, **kw)).render(0.5, timings)
    assert list(timings) == [k for k in PASS_ORDER if k != "post" or post]
    assert timings["frame"] == pytest.approx(sum(v for k, v in timings.items() if k != "frame"))


def test_a_pass_joins_a_renderer_by_its_list():
    # the recipe of docs/architecture.md, "add a pass": a pass object in the list
    class Invert(P.Pass):
        name = "invert"
        reads = ("frame",)
        writes = ("frame",)

        def run(self, fs):
            fs.frame = 1.0 - fs.frame

    scene = ColdPlace(**SMALL)
    plain = Renderer(scene).render(0.5)
    r = Renderer(scene)
    r.passes = P.FRAME + (Invert(),)
    timings = {}
    np.testing.assert_array_equal(r.render(0.5, timings), 1.0 - plain)
    assert list(timings)[-2:] == ["invert", "frame"]


def test_other_renderers_name_their_steps_after_the_passes():
    with pytest.raises(ValueError, match="no pass named 'fog'"):
        P.run_passes(ColdPlace(**SMALL), {"fog": lambda: None}, None)
    ran = []
    P.run_passes(ColdPlace(**SMALL), {n: (lambda n=n: ran.append(n)) for n in ("snow", "sky", "post")},
                 None)
    assert ran == ["sky", "snow"]      # frame order; post only with post passes
