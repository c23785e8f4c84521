"""Animations on a dask.distributed cluster: the same frames as a serial render, however run.

A two-worker LocalCluster (separate processes, one thread each) is started
here; the tests render a few tiny frames on it and compare them, pixel for
pixel and float for float, with frames rendered in this process.  Faults
are injected through ``frame_hook``, which runs on the worker before each
frame: one kills its worker process the first time, one always raises.
"""

import os
import shutil

import numpy as np
import pytest
from PIL import Image

pytest.importorskip("distributed", reason="dask.distributed is not installed "
                    '(pip install "softgl[distributed]")')

from softgl.animate import frame_name, frame_times, render_frames  # noqa: E402
from softgl.distributed import (FramesFailed, float_frame_name, frames_to_render,  # noqa: E402
                                render_animation)
from softgl.scenes.cold_place import ColdPlace  # noqa: E402
from softgl.scenes.pipeline import Renderer  # noqa: E402

W, H, N, FPS, START = 48, 27, 5, 6.0, 0.25


def small_scene(**kw):
    return ColdPlace(width=W, height=H, terrain_resolution=24, water_resolution=6, **kw)


def pixels(path):
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


# ---------------------------------------------------------------- hooks
# These run in the worker processes, which import this module to unpickle them.

class LogFrames:
    """Record which frame each process rendered, and how many Renderers it built."""

    def __init__(self, folder):
        self.folder = str(folder)

    def __call__(self, index, t):
        import softgl.distributed as d

        with open(os.path.join(self.folder, f"{index}.{os.getpid()}"), "w") as f:
            f.write(str(d.renderers_built))


class ExitOnce:
    """Kill the worker process abruptly on frame ``index``, the first time only."""

    def __init__(self, index, marker):
        self.index, self.marker = index, str(marker)

    def __call__(self, index, t):
        if index == self.index:
            try:
                fd = os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                return
            os.close(fd)
            os._exit(1)


class AlwaysFail:
    """Frame ``index`` raises every time it is tried; each try is counted."""

    def __init__(self, index, folder):
        self.index, self.folder = index, str(folder)

    def __call__(self, index, t):
        if index == self.index:
            with open(os.path.join(self.folder, "tries"), "a") as f:
                f.write("x")
            raise RuntimeError(f"cannot render frame {index}")


# ---------------------------------------------------------------- fixtures

@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, memory_limit="1GiB",
                     dashboard_address=None, scheduler_kwargs={"dashboard_address": ":0"},
                     silence_logs=50)
    yield c
    c.close()


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The reference: the frames rendered in this process, PNGs and float data."""
    folder = tmp_path_factory.mktemp("serial")
    scene = small_scene()
    render_frames(scene, str(folder), frame_times(START, N, FPS), progress=False)
    r = Renderer(scene)
    floats = [r.render(float(t)) for t in frame_times(START, N, FPS)]
    return [pixels(folder / frame_name(i)) for i in range(N)], floats


def assert_same_as_serial(folder, serial, floats=False):
    ref_png, ref_float = serial
    for i in range(N):
        got = pixels(os.path.join(folder, frame_name(i)))
        assert got.shape == (H, W, 3)
        np.testing.assert_array_equal(got, ref_png[i], err_msg=f"frame {i}")
        if floats:
            a = np.load(os.path.join(folder, float_frame_name(i)))
            assert a.dtype == np.float32 and a.shape == (H, W, 4)
            assert a.tobytes() == ref_float[i].tobytes(), f"frame {i} float data differ"


# ---------------------------------------------------------------- tests

def test_cluster_frames_are_bit_identical_and_one_renderer_per_process(cluster, serial, tmp_path):
    log = tmp_path / "log"
    log.mkdir()
    out = tmp_path / "frames"
    got = render_animation(small_scene(), str(out), start=START, frames=N, fps=FPS,
                           dask_address=cluster.scheduler_address, progress=False,
                           save_float=True, frame_hook=LogFrames(log))
    assert got == str(out)
    assert_same_as_serial(out, serial, floats=True)
    assert not [p for p in os.listdir(out) if "partial" in p]
    # Every frame rendered once; each process built one Renderer for all its frames.
    entries = sorted(os.listdir(log))
    assert sorted(int(e.split(".")[0]) for e in entries) == list(range(N))
    assert all((log / e).read_text() == "1" for e in entries)


def test_frames_sent_back_when_the_folder_is_not_shared(cluster, serial, tmp_path):
    out = tmp_path / "frames"
    render_animation(small_scene(), str(out), start=START, frames=N, fps=FPS,
                     dask_address=cluster.scheduler_address, progress=False,
                     shared_folder=False, save_float=True)
    assert_same_as_serial(out, serial, floats=True)


def test_a_worker_killed_mid_run_loses_no_frame(cluster, serial, tmp_path):
    marker = tmp_path / "killed"
    out = tmp_path / "frames"
    render_animation(small_scene(), str(out), start=START, frames=N, fps=FPS,
                     dask_address=cluster.scheduler_address, progress=False,
                     frame_hook=ExitOnce(2, marker))
    assert marker.exists()          # a worker really died on frame 2
    assert_same_as_serial(out, serial)


def test_a_frame_that_always_fails_is_reported_and_the_others_are_written(cluster, serial, tmp_path):
    out = tmp_path / "frames"
    with pytest.raises(FramesFailed) as info:
        render_animation(small_scene(), str(out), start=START, frames=N, fps=FPS,
                         dask_address=cluster.scheduler_address, progress=False, retries=1,
                         frame_hook=AlwaysFail(3, tmp_path))
    err = info.value
    assert list(err.failures) == [3]
    assert "cannot render frame 3" in err.failures[3]
    assert "frame 3" in str(err) and "1 of 5 frames failed" in str(err)
    assert (tmp_path / "tries").read_text() == "xx"          # the first try and one retry
    for i in range(N):
        assert (out / frame_name(i)).exists() == (i != 3)
    assert frames_to_render(str(out), N, W, H, resume=True) == [3]
    # A rerun with resume renders only the missing frame, then assembles nothing more.
    render_animation(small_scene(), str(out), start=START, frames=N, fps=FPS,
                     dask_address=cluster.scheduler_address, progress=False, resume=True)
    assert_same_as_serial(out, serial)


def test_resume_renders_only_missing_or_broken_frames(cluster, serial, tmp_path):
    out = tmp_path / "frames"
    render_animation(small_scene(), str(out), start=START, frames=N, fps=FPS,
                     dask_address=cluster.scheduler_address, progress=False)
    (out / frame_name(1)).write_bytes(b"\x89PNG truncated")
    (out / frame_name(4)).unlink()
    Image.new("RGB", (W + 1, H)).save(out / frame_name(0))     # wrong size
    kept = {i: os.stat(out / frame_name(i)).st_mtime_ns for i in (2, 3)}
    log = tmp_path / "log"
    log.mkdir()
    render_animation(small_scene(), str(out), start=START, frames=N, fps=FPS,
                     dask_address=cluster.scheduler_address, progress=False, resume=True,
                     frame_hook=LogFrames(log))
    assert sorted(int(e.split(".")[0]) for e in os.listdir(log)) == [0, 1, 4]
    assert {i: os.stat(out / frame_name(i)).st_mtime_ns for i in (2, 3)} == kept
    assert_same_as_serial(out, serial)


def test_local_workers_make_a_gif_in_frame_order(serial, tmp_path):
    import imageio.v2 as iio

    out = tmp_path / "clip.gif"
    render_animation(small_scene(), str(out), start=START, frames=N, fps=FPS, workers=2, progress=False)
    assert os.listdir(tmp_path) == ["clip.gif"]          # the frame folder is gone
    # The same GIF as one assembled from the serial frames.
    ref = tmp_path / "ref"
    ref.mkdir()
    for i, img in enumerate(serial[0]):
        Image.fromarray(img).save(ref / frame_name(i))
    from softgl.animate import assemble_video

    assemble_video([str(ref / frame_name(i)) for i in range(N)], str(tmp_path / "ref.gif"), FPS)
    got, want = iio.mimread(out), iio.mimread(tmp_path / "ref.gif")
    assert len(got) == N
    for a, b in zip(got, want):
        np.testing.assert_array_equal(a, b)
    shutil.rmtree(ref)


def test_without_workers_it_renders_here(serial, tmp_path):
    out = tmp_path / "frames"
    render_animation(small_scene(), str(out), start=START, frames=N, fps=FPS, progress=False)
    assert_same_as_serial(out, serial)
    out2 = tmp_path / "floats"
    render_animation(small_scene(), str(out2), start=START, frames=N, fps=FPS, progress=False,
                     save_float=True)
    assert_same_as_serial(out2, serial, floats=True)


@pytest.mark.parametrize("kw, msg", [
    (dict(workers=0), "workers must be"),
    (dict(workers=2, dask_address="tcp://127.0.0.1:1"), "at most one"),
    (dict(retries=-1), "retries must be"),
    (dict(frames=0), "frames must be"),
    (dict(fps=0.0), "fps must be"),
    (dict(workers=2, numba_threads=0), "numba_threads must be"),
])
def test_bad_arguments(tmp_path, kw, msg):
    args = dict(start=0.0, frames=2, fps=6.0, progress=False)
    args.update(kw)
    with pytest.raises(ValueError, match=msg):
        render_animation(small_scene(), str(tmp_path / "f"), **args)
    assert os.listdir(tmp_path) == []


def test_unreachable_scheduler_is_an_os_error(tmp_path, monkeypatch):
    import dask

    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        with pytest.raises(OSError, match="cannot reach the dask scheduler"):
            render_animation(small_scene(), str(tmp_path / "f"), frames=2, fps=6.0, progress=False,
                             dask_address="tcp://127.0.0.1:9", connect_timeout=5)
