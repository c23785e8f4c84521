"""The animation writer: frames encoded on a thread while the next renders, PNG levels, GIF counts."""

import errno
import os

import numpy as np
import pytest
from PIL import Image

import softgl.animate as anim
from softgl import cli
from softgl.animate import frame_name, frame_times, render_frames, video_frames
from softgl.scenes.cold_place import ColdPlace

W, H = 40, 24


def scene():
    return ColdPlace(width=W, height=H, terrain_resolution=16, water_resolution=4)


def pixels(path):
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def test_png_level_changes_the_file_size_not_the_pixels(tmp_path):
    times = frame_times(0.0, 3, 12.0)
    got = {}
    for level in (0, 9):
        folder = tmp_path / f"l{level}"
        render_frames(scene(), str(folder), times, progress=False, png_level=level)
        got[level] = [folder / frame_name(i) for i in range(3)]
    for a, b in zip(got[0], got[9]):
        np.testing.assert_array_equal(pixels(a), pixels(b))
        assert os.path.getsize(a) >= W * H * 3 > os.path.getsize(b)    # level 0 is stored
    # and the frames are the renderer's frames, converted once
    from softgl.image import to_uint8
    from softgl.scenes.pipeline import Renderer

    direct = to_uint8(Renderer(scene()).render(float(times[1]))[..., :3])
    np.testing.assert_array_equal(pixels(got[0][1]), direct)


def test_a_failing_write_on_the_writer_thread_reaches_the_caller_and_leaves_whole_frames(
        tmp_path, monkeypatch):
    real = anim.save_image
    calls = []

    def full_disk(path, img, **kw):
        calls.append(path)
        if len(calls) == 3:
            raise OSError(errno.ENOSPC, "No space left on device", path)
        return real(path, img, **kw)

    monkeypatch.setattr(anim, "save_image", full_disk)
    folder = tmp_path / "frames"
    with pytest.raises(OSError, match="No space left"):
        render_frames(scene(), str(folder), frame_times(0.0, 6, 12.0), progress=False)
    names = sorted(n for n in os.listdir(folder) if not n.startswith(".softgl"))
    assert names == [frame_name(0), frame_name(1)]              # whole frames, no partial
    digests = anim.read_digests(str(folder))
    assert sorted(digests) == [0, 1]
    # resume renders the rest and keeps the two
    monkeypatch.setattr(anim, "save_image", real)
    before = {n: os.stat(folder / n).st_mtime_ns for n in names}
    render_frames(scene(), str(folder), frame_times(0.0, 6, 12.0), progress=False, resume=True)
    assert {n: os.stat(folder / n).st_mtime_ns for n in names} == before
    assert len([n for n in os.listdir(folder) if n.startswith("frame_")]) == 6


@pytest.mark.parametrize("fps", [24.0, 30.0, 25.0, 60.0])
def test_a_gif_reads_back_with_every_frame_at_common_frame_rates(tmp_path, fps):
    # 30 frames, 10 of them identical in a run (Pillow merges those into one longer
    # frame); the durations are whole centiseconds, 1000 / fps is not
    rng = np.random.default_rng(3)
    folder = tmp_path / "f"
    folder.mkdir()
    paths = []
    same = rng.integers(0, 256, (6, 8, 3), dtype=np.uint8)
    for i in range(30):
        img = same if 10 <= i < 20 else rng.integers(0, 256, (6, 8, 3), dtype=np.uint8)
        p = folder / frame_name(i)
        Image.fromarray(img).save(p)
        paths.append(str(p))
    out = tmp_path / "a.gif"
    anim.assemble_video(paths, str(out), fps, folder=str(folder))
    assert video_frames(str(out), ".gif", fps) == 30


def test_png_level_on_the_command_line(tmp_path, capsys):
    out = tmp_path / "frames"
    code = cli.main(["animate", str(out), "--size", f"{W}x{H}", "--terrain-resolution", "16",
                     "--water-resolution", "4", "--frames", "2", "-q", "--png-level", "0"])
    assert code == 0
    assert len([n for n in os.listdir(out) if n.startswith("frame_")]) == 2
    capsys.readouterr()
    assert cli.main(["animate", str(out), "--png-level", "12"]) == 2
    assert "--png-level: the level must lie in [0, 9], got '12'" in capsys.readouterr().err
    with pytest.raises(ValueError, match="png_level must be a whole number from 0"):
        render_frames(scene(), str(tmp_path / "x"), frame_times(0.0, 1, 12.0), png_level=10)
