"""Every output format written through a save that fails halfway leaves the previous file untouched.

The failure is injected (the encoder writes part of its output, then the
disk is full), so nothing here depends on timing: a save that wrote to the
final name directly would leave the half-written bytes there, and a save
that did not clean up would leave its temporary file.
"""

import errno
import os

import numpy as np
import pytest
from PIL import Image

import softgl.animate as anim
from softgl.image import save_image

OLD = b"the previous file, which must survive"


def _full_disk():
    return OSError(errno.ENOSPC, "No space left on device")


def _frame():
    return np.random.default_rng(3).random((9, 11, 3)).astype(np.float32)


@pytest.mark.parametrize("ext", [".png", ".npy", ".jpg", ".tiff"])
def test_an_image_save_that_fails_halfway(tmp_path, monkeypatch, ext):
    path = tmp_path / f"out{ext}"
    path.write_bytes(OLD)
    written = []
    if ext == ".npy":
        real = np.save

        def half_save(f, arr, *a, **k):
            import io

            buf = io.BytesIO()
            real(buf, arr)
            f.write(buf.getvalue()[: len(buf.getvalue()) // 2])
            written.append(f.name)
            raise _full_disk()
        monkeypatch.setattr(np, "save", half_save)
    else:
        def half_save(self, fp, *a, **k):
            with open(fp, "wb") as f:
                f.write(b"\x89PNG\r\n\x1a\n" + b"\0" * 100)
            written.append(fp)
            raise _full_disk()
        monkeypatch.setattr(Image.Image, "save", half_save)
    with pytest.raises(OSError, match="No space left"):
        save_image(path, _frame())
    assert written, "the injected failure did not run"
    assert path.read_bytes() == OLD
    assert os.listdir(tmp_path) == [path.name]


class HalfWriter:
    """Writes the first frame's bytes, then the disk is full."""

    def __init__(self, path):
        self.path, self.n = path, 0

    def append_data(self, frame):
        self.n += 1
        if self.n == 2:
            raise _full_disk()
        with open(self.path, "ab") as f:
            f.write(np.asarray(frame).tobytes()[:500])

    def close(self):
        pass


@pytest.mark.parametrize("ext", [".gif", ".mp4"])
def test_a_video_save_that_fails_halfway(tmp_path, monkeypatch, ext):
    frames = tmp_path / "frames"
    frames.mkdir()
    paths = []
    for i in range(3):
        p = frames / anim.frame_name(i)
        save_image(p, _frame() * (i + 1) / 3)
        paths.append(str(p))
    out = tmp_path / f"clip{ext}"
    out.write_bytes(OLD)
    monkeypatch.setattr(anim, "_open_writer", lambda tmp, e, fps: HalfWriter(tmp))
    with pytest.raises(anim.VideoFailed, match="No space left"):
        anim.assemble_video(paths, str(out), 6.0, folder=str(frames))
    assert out.read_bytes() == OLD
    assert sorted(os.listdir(tmp_path)) == sorted([out.name, "frames"])
    assert sorted(os.listdir(frames)) == [os.path.basename(p) for p in paths]
