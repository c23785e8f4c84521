"""Nothing lost, nothing mixed: verified videos, resumes that cannot mix scenes, one run per output.

Failures are injected deterministically (a video writer that leaves a
truncated file, a lock held by a helper process); one test also fills a
real, small tmpfs where this process may mount one (root), and skips,
saying why, where it may not.
"""

import os
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from PIL import Image

import softgl.animate as anim
from softgl import cli
from softgl.animate import (AnimationMismatch, OutputBusy, VideoFailed, animate, frame_name,
                            output_lock, video_frames)
from softgl.scenes.cold_place import ColdPlace

from .common import ROOT

W, H, N, FPS = 48, 28, 3, 6.0
SMALL = ["--size", f"{W}x{H}", "--terrain-resolution", "24", "--water-resolution", "6", "-q"]


def scene(**kw):
    return ColdPlace(width=kw.pop("width", W), height=kw.pop("height", H), terrain_resolution=24,
                     water_resolution=6, **kw)


def frames_in(folder):
    return sorted(n for n in os.listdir(folder) if n.startswith("frame_"))


def pixels(path):
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def run_cli(capsys, *args):
    code = cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


# ------------------------------------------------- item 2: verified video

class TruncatingWriter:
    """A video writer that 'succeeds' but leaves what a full disk leaves: a header, no frames."""

    def __init__(self, path):
        self.path = path

    def append_data(self, frame):
        with open(self.path, "ab") as f:
            f.write(b"\x00\x00\x00\x18ftypisom" if os.path.getsize(self.path) == 0 else b"")

    def close(self):
        pass


@pytest.mark.parametrize("ext", [".mp4", ".gif"])
def test_a_video_that_does_not_read_back_keeps_its_frames_and_resume_finishes_it(tmp_path, monkeypatch,
                                                                                  capsys, ext):
    out = tmp_path / f"clip{ext}"
    real = anim._open_writer
    monkeypatch.setattr(anim, "_open_writer", lambda tmp, e, fps: TruncatingWriter(tmp))
    code, stdout, err = run_cli(capsys, "animate", out, *SMALL, "--frames", N, "--fps", FPS)
    assert code == 1, err
    assert stdout == ""                                     # no success printed
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert "was not written" in err and "--resume" in err
    assert not out.exists()
    folder = tmp_path / f".clip{ext}.frames"
    assert frames_in(folder) == [frame_name(i) for i in range(N)]   # nothing deleted
    assert sorted(os.listdir(tmp_path)) == [f".clip{ext}.frames"]   # no partial video, no lock
    before = {n: os.stat(folder / n).st_mtime_ns for n in frames_in(folder)}
    # The disk has room again: --resume assembles the video from the kept frames.
    monkeypatch.setattr(anim, "_open_writer", real)
    monkeypatch.setattr(anim, "save_image", lambda *a, **k: pytest.fail("a kept frame was re-rendered"))
    code, stdout, err = run_cli(capsys, "animate", out, *SMALL, "--frames", N, "--fps", FPS, "--resume")
    assert code == 0, err
    assert stdout.strip() == str(out)
    assert video_frames(str(out), ext, FPS) == N
    assert sorted(os.listdir(tmp_path)) == [out.name]
    assert before  # the kept frames were the ones the first run wrote


def test_a_writer_that_raises_leaves_no_partial_and_no_unraisable_exception(tmp_path, monkeypatch):
    """A GIF writer failing on a full disk: one error, no 'Exception ignored' from its __del__."""
    import gc

    import imageio.v2 as iio

    unraisable = []
    monkeypatch.setattr(sys, "unraisablehook", lambda u: unraisable.append(u))
    folder = tmp_path / "frames"
    anim.render_frames(scene(), str(folder), anim.frame_times(0.0, N, FPS), progress=False)
    paths = [str(folder / frame_name(i)) for i in range(N)]

    def full_disk_writer(tmp, ext, fps):
        w = iio.get_writer(tmp, format="GIF", mode="I", duration=1000.0 / fps, loop=0)
        real_close = w.close

        def close():
            real_close()
            raise OSError(28, "No space left on device")
        w.close = close
        return w

    monkeypatch.setattr(anim, "_open_writer", full_disk_writer)
    with pytest.raises(VideoFailed, match="No space left on device"):
        anim.assemble_video(paths, str(tmp_path / "a.gif"), FPS, folder=str(folder))
    gc.collect()
    assert unraisable == []
    assert sorted(os.listdir(tmp_path)) == ["frames"]


def _mount_tmpfs(path, size):
    path.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here to fill a real disk ({r.stderr.strip() or 'not root'})")


@pytest.mark.parametrize("ext", [".mp4", ".gif"])
def test_a_real_full_disk(tmp_path, ext):
    disk = tmp_path / "disk"
    _mount_tmpfs(disk, "520k")
    try:
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (ROOT, os.environ.get("PYTHONPATH"))
                                                          if p))
        args = [sys.executable, "-m", "softgl", "animate", str(disk / f"a{ext}"), "--frames", "8",
                "--size", "320x180", "--terrain-resolution", "24", "--water-resolution", "6", "-q"]
        r = subprocess.run(args, capture_output=True, text=True, env=env, timeout=600)
        assert r.returncode != 0, "a video on a full disk was reported as success"
        assert r.stdout == ""
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert "Traceback" not in r.stderr and "Exception ignored" not in r.stderr
        assert not (disk / f"a{ext}").exists()
        folder = disk / f".a{ext}.frames"
        kept = frames_in(folder)
        assert not [n for n in os.listdir(disk) if "partial" in n]
        # Room again: --resume finishes the video from the frames kept.
        subprocess.run(["mount", "-o", "remount,size=16m", str(disk)], check=True)
        r = subprocess.run(args + ["--resume"], capture_output=True, text=True, env=env, timeout=600)
        assert r.returncode == 0, r.stderr
        assert video_frames(str(disk / f"a{ext}"), ext, 24.0) == 8
        assert os.listdir(disk) == [f"a{ext}"]
        assert len(kept) >= 1
    finally:
        subprocess.run(["umount", "-l", str(disk)], capture_output=True)


# ------------------------------------------ item 3: resume cannot mix scenes

@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """A finished 3-frame folder animation of the default small scene."""
    folder = tmp_path_factory.mktemp("made") / "frames"
    animate(scene(), str(folder), frames=N, fps=FPS, progress=False)
    return folder


def _copy(made, tmp_path):
    dst = tmp_path / "frames"
    shutil.copytree(made, dst)
    return dst


@pytest.mark.parametrize("kw, start, size, named", [
    (dict(seed=99), 0.0, (W, H), "seed (7 -> 99)"),
    (dict(passes=("terrain", "sky")), 0.0, (W, H), "passes"),
    (dict(snow="reference"), 0.0, (W, H), "snow"),
    ({}, 0.5, (W, H), "frame times"),
    ({}, 0.0, (64, 36), "size (48x28 -> 64x36)"),
])
def test_resume_with_other_parameters_is_refused_naming_what_differs(made, tmp_path, capsys, kw, start,
                                                                     size, named):
    folder = _copy(made, tmp_path)
    before = {n: (folder / n).read_bytes() for n in os.listdir(folder)}
    with pytest.raises(AnimationMismatch, match=r"another animation.*--overwrite") as exc:
        animate(scene(width=size[0], height=size[1], **kw), str(folder), start=start, frames=N, fps=FPS,
                resume=True, progress=False)
    assert named in str(exc.value)
    assert "\n" not in str(exc.value)
    assert {n: (folder / n).read_bytes() for n in os.listdir(folder)} == before  # nothing touched
    # The command line says the same in one line, exit status 2.
    args = ["animate", folder, *SMALL, "--frames", N, "--fps", FPS, "--seed", 99]
    code, _, err = run_cli(capsys, *args, "--resume")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "seed (7 -> 99)" in err
    # --overwrite starts again: the frames are those of a clean run of the new scene.
    code, _, err = run_cli(capsys, *args, "--overwrite")
    assert code == 0, err
    clean = tmp_path / "clean"
    animate(scene(seed=99), str(clean), frames=N, fps=FPS, progress=False)
    for i in range(N):
        assert (folder / frame_name(i)).read_bytes() == (clean / frame_name(i)).read_bytes()


def test_a_more_frames_or_an_unrecorded_folder_is_refused_too(made, tmp_path):
    folder = _copy(made, tmp_path)
    with pytest.raises(AnimationMismatch, match=r"frames \(3 -> 5\)"):
        animate(scene(), str(folder), frames=5, fps=FPS, resume=True, progress=False)
    # Without --resume as well: the folder holds another animation.
    with pytest.raises(AnimationMismatch, match="seed"):
        animate(scene(seed=3), str(folder), frames=N, fps=FPS, progress=False)
    os.unlink(folder / anim.RECORD_NAME)
    with pytest.raises(AnimationMismatch, match="no record"):
        animate(scene(), str(folder), frames=N, fps=FPS, resume=True, progress=False)


def test_kept_frames_are_verified_against_their_digests(made, tmp_path, monkeypatch):
    folder = _copy(made, tmp_path)
    good = {i: (folder / frame_name(i)).read_bytes() for i in range(N)}
    # A same-size grey PNG in place of frame 1, and frame 2 of another scene.
    Image.new("RGB", (W, H), (128, 128, 128)).save(folder / frame_name(1))
    other = tmp_path / "other"
    animate(scene(seed=5), str(other), frames=N, fps=FPS, progress=False)
    shutil.copy(other / frame_name(2), folder / frame_name(2))
    rendered = []
    real = anim.save_image
    monkeypatch.setattr(anim, "save_image", lambda p, img, **k: (rendered.append(os.path.basename(p)),
                                                                 real(p, img, **k)))
    animate(scene(), str(folder), frames=N, fps=FPS, resume=True, progress=False)
    assert rendered == [frame_name(1), frame_name(2)]
    for i in range(N):
        assert (folder / frame_name(i)).read_bytes() == good[i]


def test_a_gif_does_not_accept_another_scenes_frames(tmp_path):
    gif = tmp_path / "a.gif"
    times = anim.frame_times(0.0, N, FPS)
    _, folder, _ = anim.plan(scene(), str(gif), 0.0, N, FPS)
    anim.render_frames(scene(), folder, times, progress=False)   # an interrupted run's frames
    with pytest.raises(AnimationMismatch, match="seed"):
        animate(scene(seed=99), str(gif), frames=N, fps=FPS, resume=True, progress=False)
    assert not gif.exists()


# -------------------------------------------------- item 4: one run per output

HOLDER = textwrap.dedent("""
    import sys
    from softgl.animate import output_lock
    with output_lock(sys.argv[1]):
        print("locked", flush=True)
        sys.stdin.read()
""")


@pytest.mark.parametrize("name", ["frames", "a.gif", "a.mp4"])
def test_a_second_run_on_the_same_output_fails_at_once_naming_the_first(tmp_path, capsys, name):
    out = tmp_path / name
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (ROOT, os.environ.get("PYTHONPATH")) if p))
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(out)], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert holder.stdout.readline().strip() == "locked"
        listing = sorted(os.listdir(tmp_path))
        code, stdout, err = run_cli(capsys, "animate", out, *SMALL, "--frames", N)
        assert code == 2
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
        assert f"pid {holder.pid}" in err and "another softgl run" in err
        assert sorted(os.listdir(tmp_path)) == listing     # nothing written, nothing removed
        with pytest.raises(OutputBusy):
            with output_lock(out):
                pass
    finally:
        holder.communicate("", timeout=60)
    # The holder has gone (its lock with it): the output is free again.
    with output_lock(out):
        pass


def test_a_stale_lock_of_a_killed_run_is_taken_over(tmp_path):
    out = tmp_path / "frames"
    lock = output_lock(out)
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()
    with open(lock.path, "w") as f:   # what a SIGKILLed run leaves: the file, no flock
        f.write(f"pid {dead} on here\n")
    animate(scene(), str(out), frames=1, fps=FPS, progress=False)
    assert not os.path.exists(lock.path)
    assert frames_in(out) == [frame_name(0)]


# --------------------------------------------- item 10: smaller, in animate

def test_names_at_the_filesystem_limit(tmp_path):
    from softgl.image import save_image

    limit = os.pathconf(tmp_path, "PC_NAME_MAX")
    img = np.zeros((4, 5, 3), np.float32)
    for ext in (".png", ".npy"):
        name = "n" * (249 - len(ext)) + ext
        save_image(tmp_path / name, img)
        assert (tmp_path / name).exists()
    name = "v" * (limit - 4) + ".gif"      # the longest a GIF's name can be
    animate(scene(), str(tmp_path / name), frames=2, fps=FPS, progress=False)
    assert video_frames(str(tmp_path / name), ".gif", FPS) == 2
    assert sorted(len(n) for n in os.listdir(tmp_path)) == [249, 249, limit]


def test_stale_partial_files_are_removed_on_every_path(tmp_path):
    """The serial path, and render_animation's own (used by --workers and --dask)."""
    from softgl.distributed import render_animation

    for k, kw in enumerate([{}, {"frame_hook": _no_hook}]):
        folder = tmp_path / f"f{k}"
        render_animation(scene(), str(folder), frames=2, fps=FPS, progress=False, **kw)
        os.unlink(folder / frame_name(1))
        (folder / ".frame_00001.x1y2z3.partial.png").write_bytes(b"\x89PNG half")
        render_animation(scene(), str(folder), frames=2, fps=FPS, progress=False, resume=True, **kw)
        assert [n for n in os.listdir(folder) if "partial" in n] == []
        assert frames_in(folder) == [frame_name(0), frame_name(1)]


def _no_hook(index, t):
    return None
