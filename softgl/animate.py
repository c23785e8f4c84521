"""Animations: a time range rendered to a PNG sequence, a GIF or an MP4.

Frames are written atomically (temporary name, then rename), so an
interrupted run leaves only complete frames; with ``resume=True`` frames
already on disk (and decodable at the right size) are kept and only the
missing ones are rendered.  A GIF or MP4 is assembled from a frame folder
beside it (``.NAME.frames/``), in frame order, into a temporary file that
is renamed into place; the folder is removed once the video is complete.
"""

from __future__ import annotations

import os
import shutil

import numpy as np

from .image import atomic_path, save_image

VIDEO_SUFFIXES = (".gif", ".mp4")


def frame_name(i: int) -> str:
    return f"frame_{i:05d}.png"


def frame_ok(path: str, width: int, height: int) -> bool:
    """True if ``path`` is a complete, decodable PNG of the expected size."""
    from PIL import Image

    try:
        with Image.open(path) as im:
            if im.size != (width, height):
                return False
            im.load()
        return True
    except Exception:
        return False


def remove_partials(folder: str) -> int:
    """Delete temporary frame files left by a process that was killed outright (SIGKILL)."""
    n = 0
    for name in os.listdir(folder):
        if name.startswith(".frame_") and ".partial" in name:
            try:
                os.unlink(os.path.join(folder, name))
                n += 1
            except FileNotFoundError:
                pass
    return n


def frame_times(start: float, frames: int, fps: float) -> np.ndarray:
    return start + np.arange(frames, dtype=np.float64) / fps


def _progress(total, initial, enabled):
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="frame", dynamic_ncols=True)


def render_frames(scene, folder: str, times, *, resume=False, progress=True, renderer=None) -> list[str]:
    """Render each time of ``times`` to ``folder/frame_NNNNN.png``; return the paths."""
    from .scenes.pipeline import Renderer

    os.makedirs(folder, exist_ok=True)
    remove_partials(folder)
    paths = [os.path.join(folder, frame_name(i)) for i in range(len(times))]
    if resume:
        todo = [i for i, p in enumerate(paths) if not frame_ok(p, scene.width, scene.height)]
    else:
        todo = list(range(len(paths)))
    bar = _progress(len(paths), len(paths) - len(todo), progress)
    renderer = renderer or Renderer(scene)
    frame = None   # one frame buffer for the whole run: each frame is saved before the next
    try:
        for i in todo:
            frame = renderer.render(float(times[i]), out=frame)
            save_image(paths[i], frame[..., :3])
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return paths


def assemble_video(paths, out: str, fps: float) -> str:
    """Write the frames at ``paths`` in order into a GIF or MP4 at ``out``, atomically."""
    import imageio.v2 as iio

    ext = os.path.splitext(out)[1].lower()
    with atomic_path(out) as tmp:
        if ext == ".gif":
            writer = iio.get_writer(tmp, format="GIF", mode="I", duration=1000.0 / fps, loop=0)
        else:
            writer = iio.get_writer(tmp, format="FFMPEG", mode="I", fps=fps, codec="libx264",
                                    quality=8, macro_block_size=1, pixelformat="yuv420p")
        try:
            for p in paths:
                writer.append_data(iio.imread(p))
        finally:
            writer.close()
    return out


def plan(scene, out, start, frames, fps):
    """Validate an animation request; return ``(times, frame folder, is_video)``.

    ``out`` is a folder (PNG sequence) or a ``.gif`` / ``.mp4`` file, whose
    frames go to the hidden folder ``.NAME.frames/`` beside it.
    """
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer, float)) \
            or not np.isfinite(frames) or int(frames) != frames or frames < 1:
        raise ValueError(f"frames must be a whole number >= 1, got {frames!r}")
    if not (np.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be a positive number, got {fps!r}")
    if not np.isfinite(start):
        raise ValueError(f"start must be finite, got {start!r}")
    out = os.fspath(out)
    times = frame_times(float(start), int(frames), float(fps))
    ext = os.path.splitext(out)[1].lower()
    parent = os.path.dirname(os.path.abspath(out.rstrip("/\\") or "."))
    if not os.path.isdir(parent):
        raise ValueError(f"output folder does not exist: {parent}")
    if not os.access(parent, os.W_OK):
        raise ValueError(f"output folder is not writable: {parent}")
    if ext in VIDEO_SUFFIXES:
        if ext == ".mp4" and (scene.width % 2 or scene.height % 2):
            raise ValueError(f"MP4 (yuv420p) needs an even width and height, got {scene.width}x{scene.height}")
        return times, os.path.join(parent, f".{os.path.basename(out)}.frames"), True
    if ext:
        raise ValueError(f"animate writes a folder of PNGs, a .gif or a .mp4; got {out!r}")
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"{out!r} exists and is not a folder")
    return times, os.path.abspath(out), False


def animate(scene, out: str, *, start: float = 0.0, frames: int = 48, fps: float = 24.0,
            resume: bool = False, progress: bool = True) -> str:
    """Render ``frames`` frames from time ``start`` at ``fps`` to ``out``.

    ``out`` is a folder (PNG sequence), or a ``.gif`` / ``.mp4`` file.
    Returns ``out``.
    """
    times, folder, is_video = plan(scene, out, start, frames, fps)
    paths = render_frames(scene, folder, times, resume=resume, progress=progress)
    if is_video:
        assemble_video(paths, out, fps)
        shutil.rmtree(folder, ignore_errors=True)
    return out
