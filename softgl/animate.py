"""Animations: a time range rendered to a PNG sequence, a GIF or an MP4.

Frames are written atomically (temporary name, then rename), so an
interrupted run leaves only complete frames.  Each frame is converted to 8
bits as soon as it is rendered and encoded (PNG at zlib level
``DEFAULT_PNG_LEVEL`` unless ``png_level`` says otherwise) on a writer
thread while the next frame renders.  A GIF or MP4 is encoded on that
thread too, frame by frame in order, into a temporary file that is renamed
into place; its frames are also kept in a folder beside it
(``.NAME.frames/``) until the video reads back whole, so an interrupted
run resumes from them.

Nothing lost, nothing mixed, nothing corrupted:

* **One run per output.**  A run holds a lock file beside its output
  (``.NAME.lock``, holding the owner's PID and host) for its whole
  duration; a second run on the same output fails at once with
  :class:`OutputBusy`, naming the running process.  The lock is an
  ``flock`` on that file, so a lock left by a killed run is stale and
  simply taken over.
* **A record of what the frames are.**  The frame folder holds
  ``.softgl-animation.json`` (softgl's version, the image size, every
  frame time and the scene's parameters) and ``.softgl-digests`` (the
  SHA-256 of every frame written, one line per frame).  With
  ``resume=True`` a folder recorded for another animation is refused with
  :class:`AnimationMismatch` naming what differs; kept frames must match
  their digests (the others are rendered again).  ``overwrite=True``
  discards what is there and starts again.  Without either, a folder that
  holds frames of another (or an unrecorded) animation is refused too.
* **Verified video.**  A GIF or MP4 is read back before anything is
  deleted or reported: it must decode with every frame.  Otherwise
  :class:`VideoFailed` is raised, the frames stay, and a rerun with
  ``resume=True`` assembles the video from them.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import os
import re
import shutil
import socket

import numpy as np

from .image import atomic_path, save_image, sibling_name

VIDEO_SUFFIXES = (".gif", ".mp4")
#: At most this many frames per animation (11.6 hours at 24 fps).
MAX_FRAMES = 1_000_000
RECORD_NAME = ".softgl-animation.json"
DIGESTS_NAME = ".softgl-digests"
_FRAME_RE = re.compile(r"^frame_\d{5,}\.(png|npy)$")


class OutputBusy(ValueError):
    """Another process is writing the same output (reported in one line)."""


class AnimationMismatch(ValueError):
    """The frame folder holds frames of another animation (reported in one line)."""


class VideoFailed(RuntimeError):
    """The GIF or MP4 could not be written or did not read back; the frames are kept."""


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
    try:
        names = os.listdir(folder)
    except FileNotFoundError:
        return 0
    for name in names:
        if name.startswith(".") and ".partial" in name:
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


# ------------------------------------------------------------------ the lock

class output_lock:
    """Hold the lock of output ``out`` (a file ``.NAME.lock`` beside it) for a ``with`` block.

    Raises :class:`OutputBusy` at once if a live process holds it.  The lock
    is an exclusive ``flock`` on the file, which the kernel releases when its
    holder dies, so a lock file left by a killed run is stale and taken over.
    """

    def __init__(self, out):
        out = os.fspath(out).rstrip("/\\") or "."
        parent = os.path.dirname(os.path.abspath(out))
        self.path = os.path.join(parent, sibling_name(os.path.basename(os.path.abspath(out)),
                                                      prefix=".", suffix=".lock", folder=parent))
        self.out = out
        self._fd = None

    def __enter__(self):
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX: no lock
            return self
        for _ in range(10):
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                holder = _read_holder(fd)
                os.close(fd)
                raise OutputBusy(f"{self.out} is being written by another softgl run ({holder}); "
                                 f"wait for it to finish or stop it") from None
            # The file may have been removed (by its previous holder, on its
            # way out) between our open and our flock: then lock the new one.
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(self.path))
            except FileNotFoundError:
                same = False
            if same:
                os.ftruncate(fd, 0)
                os.write(fd, f"pid {os.getpid()} on {socket.gethostname()}\n".encode())
                self._fd = fd
                return self
            os.close(fd)
        raise OutputBusy(f"{self.out}: could not take its lock file {self.path}")  # pragma: no cover

    def __exit__(self, *exc):
        if self._fd is not None:
            try:
                os.unlink(self.path)
            except FileNotFoundError:
                pass
            os.close(self._fd)
            self._fd = None
        return False


def _read_holder(fd) -> str:
    try:
        text = os.pread(fd, 200, 0).decode(errors="replace").strip()
    except OSError:
        text = ""
    return text or "a process that has not written its PID yet"


# ------------------------------------------------------------- the record

def _digest_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def file_digest(path: str) -> str | None:
    try:
        with open(path, "rb") as f:
            return _digest_bytes(f.read())
    except OSError:
        return None


def _describe_value(v) -> str:
    if isinstance(v, str) and len(v) > 200:      # a shader's source: named by its digest
        return f"text of {len(v)} characters sha256 {_digest_bytes(v.encode())[:16]}"
    if isinstance(v, np.ndarray):
        return f"array {v.shape} {v.dtype} sha256 {_digest_bytes(np.ascontiguousarray(v).tobytes())[:16]}"
    text = repr(v)
    if " at 0x" in text:   # a function or an object without a value repr
        try:
            import cloudpickle

            return f"{type(v).__name__} {_digest_bytes(cloudpickle.dumps(v))[:16]}"
        except Exception:
            return f"{type(v).__name__} {getattr(v, '__qualname__', '')}"
    return text


def scene_description(scene) -> dict:
    """The scene's parameters as ``{name: text}``; maps are named by a digest of their pixels."""
    d = {}
    if dataclasses.is_dataclass(scene):
        items = [(f.name, getattr(scene, f.name)) for f in dataclasses.fields(scene)]
    else:
        items = sorted((k, v) for k, v in vars(scene).items() if not k.startswith("_"))
    for name, v in items:
        if name in ("height_map", "normal_map"):
            continue   # described by the image in use, below, whatever its source
        if name == "post" and not v:
            continue   # no passes of the user's: the record as it was before they existed
        if hasattr(v, "_fields"):   # a NamedTuple of parameters: one entry per field
            for k in v._fields:
                d[f"{name}.{k}"] = _describe_value(getattr(v, k))
        else:
            d[name] = _describe_value(v)
    for name, attr in (("height map", "height_image"), ("normal map", "normal_image")):
        img = getattr(scene, attr, None)
        if img is not None:
            d[name] = _describe_value(np.asarray(img))
    return d


def make_record(scene, times) -> dict:
    from . import __version__

    return {"what": "softgl animation", "softgl": __version__,
            "size": f"{scene.width}x{scene.height}", "frames": len(times),
            "times": [float(t) for t in times], "scene": scene_description(scene)}


def record_differences(old: dict, new: dict) -> list[str]:
    """What differs between two records, each as ``'name (old -> new)'``."""
    out = []
    for key in ("softgl", "size", "frames"):
        if old.get(key) != new.get(key):
            out.append(f"{'softgl version' if key == 'softgl' else key} ({old.get(key)} -> {new.get(key)})")
    ot, nt = old.get("times") or [], new.get("times") or []
    if len(ot) == len(nt) and ot != nt:
        i = next(k for k, (a, b) in enumerate(zip(ot, nt)) if a != b)
        out.append(f"frame times (frame {i} at {ot[i]!r} s -> {nt[i]!r} s)")
    os_, ns = old.get("scene") or {}, new.get("scene") or {}
    for k in sorted(set(os_) | set(ns), key=lambda k: (list(ns).index(k) if k in ns else 1 << 30, k)):
        a, b = os_.get(k, "unset"), ns.get(k, "unset")
        if a != b:
            both_arrays = str(a).startswith("array") and str(b).startswith("array")
            out.append(f"{k} (other pixels)" if both_arrays else f"{k} ({a} -> {b})")
    return out


def _read_record(folder):
    path = os.path.join(folder, RECORD_NAME)
    try:
        with open(path, encoding="utf-8") as f:
            rec = json.load(f)
        if not isinstance(rec, dict) or rec.get("what") != "softgl animation":
            raise ValueError
        return rec
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return {"what": "unreadable"}


def _write_record(folder, record):
    with atomic_path(os.path.join(folder, RECORD_NAME)) as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            json.dump(record, f)


def read_digests(folder) -> dict:
    """``{frame index: sha256}`` from the folder's digest log (a torn last line is ignored)."""
    out = {}
    try:
        with open(os.path.join(folder, DIGESTS_NAME), encoding="ascii", errors="replace") as f:
            for line in f:
                parts = line.split()
                if len(parts) == 2 and parts[0].isdigit() and len(parts[1]) == 64 and line.endswith("\n"):
                    out[int(parts[0])] = parts[1]
    except FileNotFoundError:
        pass
    return out


class DigestLog:
    """Appends ``index sha256`` for every frame written to the folder's digest log."""

    def __init__(self, folder, fresh: bool):
        self.folder = folder
        self.path = os.path.join(folder, DIGESTS_NAME)
        if fresh:
            with open(self.path, "w"):
                pass

    def add(self, index: int, path: str | None = None, data: bytes | None = None):
        digest = _digest_bytes(data) if data is not None else file_digest(path)
        if digest is None:
            return
        with open(self.path, "a", encoding="ascii") as f:
            f.write(f"{int(index)} {digest}\n")


def _frame_files(folder) -> list[str]:
    try:
        return sorted(n for n in os.listdir(folder) if _FRAME_RE.match(n))
    except FileNotFoundError:
        return []


def start_frames(scene, folder: str, times, *, resume=False, overwrite=False) -> tuple[list[int], DigestLog]:
    """Check ``folder`` against this animation and write its record; return (frames to render, log).

    See the module docstring for the rules.  Kept frames (``resume``) are
    those whose file matches the digest recorded when it was written.
    """
    if resume and overwrite:
        raise ValueError("resume and overwrite exclude each other")
    os.makedirs(folder, exist_ok=True)
    remove_partials(folder)
    record = make_record(scene, times)
    old = _read_record(folder)
    present = _frame_files(folder)
    n = len(times)
    if overwrite:
        for name in present + [DIGESTS_NAME, RECORD_NAME]:
            try:
                os.unlink(os.path.join(folder, name))
            except FileNotFoundError:
                pass
        old, present = None, []
    if old is None and present:
        raise AnimationMismatch(f"{folder} holds {len(present)} frame files but no record of what they "
                                f"show ({RECORD_NAME}); use --overwrite to replace them")
    if old is not None and old.get("what") == "unreadable":
        raise AnimationMismatch(f"{folder}: its record {RECORD_NAME} is unreadable; "
                                f"use --overwrite to start again")
    if old is not None:
        diff = record_differences(old, record)
        if diff:
            raise AnimationMismatch(f"{folder} holds frames of another animation: {'; '.join(diff)}; "
                                    f"use --overwrite to start again")
    keep = set()
    if resume and old is not None:
        digests = read_digests(folder)
        for i in range(n):
            want = digests.get(i)
            if want is not None and file_digest(os.path.join(folder, frame_name(i))) == want:
                keep.add(i)
    if old != record:
        _write_record(folder, record)
    log = DigestLog(folder, fresh=not keep)
    if keep:   # rewrite the log with the verified frames only
        with atomic_path(log.path) as tmp:
            digests = read_digests(folder)
            with open(tmp, "w", encoding="ascii") as f:
                f.writelines(f"{i} {digests[i]}\n" for i in sorted(keep))
    return [i for i in range(n) if i not in keep], log


def renderer_for(scene):
    """What renders ``scene``'s frames: ``scene.make_renderer()`` where it has one (a
    shader file, :class:`softgl.shadertoy.ShaderScene`), else the scene pipeline's Renderer."""
    make = getattr(scene, "make_renderer", None)
    if make is not None:
        return make()
    from .scenes.pipeline import Renderer

    return Renderer(scene)


#: PNG frames are written at this zlib level unless asked otherwise (``png_level``),
#: with libpng's Sub filter (softgl.image._save_png8): the same pixels as Pillow's
#: default level 6 in several times less time, for files a few per cent larger.
DEFAULT_PNG_LEVEL = 1


class _FrameWriter:
    """Encodes and writes frames on a thread of its own while the next frame renders.

    A bounded queue (two frames) keeps memory flat when writing is slower
    than rendering.  Items are handled in the order given.  An error in the
    thread is raised in the caller at its next :meth:`put` or at
    :meth:`close`; :meth:`abort` lets the file being written finish (whole,
    with its digest) and drops the rest.
    """

    def __init__(self, handle, depth=2):
        import queue
        import threading

        self._handle = handle
        self._queue = queue.Queue(maxsize=depth)
        self._error = None
        self._thread = threading.Thread(target=self._run, name="softgl-frame-writer", daemon=True)
        self._thread.start()

    def _run(self):
        while True:
            item = self._queue.get()
            if item is None:
                return
            if self._error is None:
                try:
                    self._handle(*item)
                except BaseException as exc:       # re-raised in the caller
                    self._error = exc

    def _check(self):
        if self._error is not None:
            raise self._error

    def put(self, *item):
        self._check()
        self._queue.put(item)

    def close(self):
        self._queue.put(None)
        self._thread.join()
        self._check()

    def abort(self):
        import queue

        while True:
            try:
                self._queue.get_nowait()
            except queue.Empty:
                break
        self._queue.put(None)
        self._thread.join()


def render_frames(scene, folder: str, times, *, resume=False, progress=True, renderer=None,
                  overwrite=False, png_level=DEFAULT_PNG_LEVEL, on_frame=None) -> list[str]:
    """Render each time of ``times`` to ``folder/frame_NNNNN.png``; return the paths.

    ``resume`` keeps the frames already written for this same animation
    (checked against the folder's record and digests); ``overwrite``
    discards whatever the folder holds first.  ``png_level``: the frames'
    zlib level (0-9).  Frames are converted to 8 bits as they are rendered
    and encoded on a writer thread while the next one renders.
    ``on_frame(i, rgb8)``, if given, is called on that thread with every
    frame of the animation in order, kept frames read back from the folder:
    a video writer takes them from there.
    """
    from .image import check_png_level, to_uint8

    png_level = check_png_level(png_level)
    todo, log = start_frames(scene, folder, times, resume=resume, overwrite=overwrite)
    paths = [os.path.join(folder, frame_name(i)) for i in range(len(times))]
    bar = _progress(len(paths), len(paths) - len(todo), progress)
    rendered = set(todo)

    def write(i, rgb8):
        if rgb8 is None:                       # a kept frame, for on_frame
            import imageio.v2 as iio

            rgb8 = iio.imread(paths[i])
        else:
            # The digest goes into the log before the frame takes its final name:
            # a run killed in between leaves a digest whose frame is missing
            # (rendered again), never a complete frame without its digest.
            save_image(paths[i], rgb8, png_level=png_level,
                       before_replace=lambda tmp: log.add(i, tmp))
        if on_frame is not None:
            on_frame(i, rgb8)
        if bar is not None and i in rendered:
            bar.update(1)

    writer = _FrameWriter(write)
    try:
        if todo:
            renderer = renderer or renderer_for(scene)
        frame = None   # one frame buffer for the whole run: converted before the next render
        for i in range(len(times)) if on_frame is not None else todo:
            if i in rendered:
                frame = renderer.render(float(times[i]), out=frame)
                writer.put(i, to_uint8(frame[..., :3]))
            else:
                writer.put(i, None)
        writer.close()
    except BaseException as exc:
        writer.abort()
        if isinstance(exc, KeyboardInterrupt):
            # Ctrl-C or SIGTERM: each writer removes its own temporary file; this sweeps
            # up any a signal's timing left (the folder is this run's: start_frames swept it)
            remove_partials(folder)
        raise
    finally:
        if bar is not None:
            bar.close()
    return paths


# ----------------------------------------------------------------- video

class _GifWriter:
    """A GIF written by Pillow: each frame quantized as it arrives, the file written at close.

    Pillow's fast octree quantizer (256 colours per frame, no dithering),
    not its default median cut, which a GIF of RGB frames gets: many
    times faster, with a little coarser colours (benchmarks/README.md has
    both measured).  Frames are kept as palette images, a third of their
    RGB size.
    """

    def __init__(self, path, fps):
        self.path = path
        self.duration = 1000.0 / fps
        self.frames = []

    def append_data(self, rgb8):
        from PIL import Image

        rgb = Image.fromarray(np.ascontiguousarray(np.asarray(rgb8, np.uint8)[..., :3]), "RGB")
        self.frames.append(rgb.quantize(256, method=Image.Quantize.FASTOCTREE))

    def close(self):
        frames, self.frames = self.frames, []
        if frames:
            frames[0].save(self.path, format="GIF", save_all=True, append_images=frames[1:],
                           duration=self.duration, loop=0)


def _open_writer(tmp, ext, fps):
    import imageio.v2 as iio

    if ext == ".gif":
        return _GifWriter(tmp, fps)
    # x264's "veryfast" preset: about a third of the default preset's CPU time per frame
    # for a file of about the same size at the same quality setting (the encoder shares
    # the machine with the renderer, so its CPU time is frame rate)
    return iio.get_writer(tmp, format="FFMPEG", mode="I", fps=fps, codec="libx264",
                          quality=8, macro_block_size=1, pixelformat="yuv420p",
                          ffmpeg_params=["-preset", "veryfast"])


def _close_quietly(writer):
    """Close a writer that already failed, so that its ``__del__`` does not try (and print) again."""
    try:
        writer.close()
    except BaseException:
        pass
    for obj in (writer, getattr(writer, "instance", None)):
        if obj is None:
            continue
        try:
            obj.close = _nothing   # imageio's writers and plugins call close() from __del__
            if hasattr(obj, "closed") and not callable(obj.closed) and not isinstance(
                    type(obj).__dict__.get("closed"), property):
                obj.closed = True
        except Exception:
            pass


def _nothing(*args, **kwargs):
    return None


def video_frames(path: str, ext: str, fps: float) -> int:
    """The number of frames ``path`` decodes to (a GIF's merged repeats counted by their duration)."""
    if ext == ".gif":
        from PIL import Image

        with Image.open(path) as im:
            if im.format != "GIF":
                raise ValueError("not a GIF")
            # Pillow merges identical consecutive frames into one longer one, and a
            # GIF's durations are whole centiseconds (1000 / 24 ms is written as 40):
            # each stored frame stands for its duration over the frame time, to the
            # nearest whole frame (the truncation loses under 10 ms per stored frame;
            # summing durations first would lose a frame every 25 at 24 fps)
            frame_ms = 1000.0 / fps
            count = 0
            for k in range(im.n_frames):
                im.seek(k)
                im.load()
                count += max(1, int(round(int(im.info.get("duration", 0) or 0) / frame_ms)))
            return count
    import imageio_ffmpeg

    # ffmpeg decodes the whole file (a run of its own, waited for: no pipe left open when
    # the file does not decode)
    return int(imageio_ffmpeg.count_frames_and_secs(path)[0])


class _WriterFailed(Exception):
    """An error of the video writer itself (not of the rendering around it)."""

    def __init__(self, exc):
        super().__init__(str(exc))
        self.exc = exc


@contextlib.contextmanager
def video_writer(out: str, fps: float, count: int, *, folder: str | None = None):
    """A GIF or MP4 at ``out`` written atomically and verified: yields ``append(rgb8)``.

    The file is read back before it replaces ``out``: it must decode to
    ``count`` frames.  A failure of the writer raises :class:`VideoFailed`
    (one line) and leaves ``out`` as it was (and the frames in ``folder``
    where they are); an exception from the block itself passes unchanged.
    """
    ext = os.path.splitext(out)[1].lower()
    where = f"; the {count} frames are kept in {folder}; rerun with --resume to assemble " \
            f"the video from them" if folder else ""
    state = {"writer": None, "appended": 0, "in_block": False}

    def append(rgb8):
        try:
            state["writer"].append_data(rgb8)
        except BaseException as exc:
            raise _WriterFailed(exc) from exc
        state["appended"] += 1

    try:
        with atomic_path(out) as tmp:
            try:
                state["writer"] = _open_writer(tmp, ext, fps)
            except BaseException as exc:
                raise _WriterFailed(exc) from exc
            writer = state["writer"]
            try:
                state["in_block"] = True
                yield append
                state["in_block"] = False
            except _WriterFailed:
                state["in_block"] = False
                _close_quietly(writer)
                raise
            except BaseException:
                _close_quietly(writer)
                raise
            try:
                writer.close()
            except BaseException as exc:
                _close_quietly(writer)
                raise _WriterFailed(exc) from exc
            try:
                got = video_frames(tmp, ext, fps)
            except Exception as exc:
                raise VideoFailed(f"{out} was not written: the {ext[1:].upper()} writer left a file of "
                                  f"{os.path.getsize(tmp)} bytes that does not read back "
                                  f"({_one_line(exc)}; is the disk full?){where}") from None
            if got != count or state["appended"] != count:
                raise VideoFailed(f"{out} was not written: it reads back with {got} frames, not "
                                  f"{count} (is the disk full?){where}")
    except _WriterFailed as failed:
        exc = failed.exc
        if isinstance(exc, (KeyboardInterrupt, SystemExit)):
            raise exc from None
        if isinstance(exc, OSError):
            raise VideoFailed(f"{out} was not written: {exc.strerror or _one_line(exc)}{where}"
                              ) from None
        raise VideoFailed(f"{out} was not written: {_one_line(exc)}{where}") from None
    except OSError as exc:
        if state["in_block"]:
            raise                                 # the block's own (a frame's disk full, say)
        raise VideoFailed(f"{out} was not written: {exc.strerror or _one_line(exc)}{where}") from None


def assemble_video(paths, out: str, fps: float, *, folder: str | None = None) -> str:
    """Write the frames at ``paths`` in order into a GIF or MP4 at ``out``, atomically, and verify it.

    See :func:`video_writer`: any failure raises :class:`VideoFailed` (one
    line) and leaves ``out`` as it was and the frames where they are.
    """
    import imageio.v2 as iio

    with video_writer(out, fps, len(paths), folder=folder) as append:
        for p in paths:
            try:
                frame = iio.imread(p)
            except BaseException as exc:
                raise _WriterFailed(exc) from exc
            append(frame)
    return out


def _one_line(exc) -> str:
    lines = [s.strip() for s in str(exc).strip().splitlines() if s.strip()]
    text = lines[-1] if lines else ""
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


# ------------------------------------------------------------------ entry

def plan(scene, out, start, frames, fps):
    """Validate an animation request; return ``(times, frame folder, is_video)``.

    ``out`` is a folder (PNG sequence) or a ``.gif`` / ``.mp4`` file, whose
    frames go to the hidden folder ``.NAME.frames/`` beside it.
    """
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer, float)) \
            or not np.isfinite(frames) or int(frames) != frames or frames < 1:
        raise ValueError(f"frames must be a whole number >= 1, got {frames!r}")
    if frames > MAX_FRAMES:
        raise ValueError(f"frames must be at most {MAX_FRAMES}, got {int(frames)}")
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
        name = sibling_name(os.path.basename(out), prefix=".", suffix=".frames", folder=parent)
        return times, os.path.join(parent, name), True
    if ext:
        raise ValueError(f"animate writes a folder of PNGs, a .gif or a .mp4; got {out!r}")
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"{out!r} exists and is not a folder")
    return times, os.path.abspath(out), False


def animate(scene, out: str, *, start: float = 0.0, frames: int = 48, fps: float = 24.0,
            resume: bool = False, progress: bool = True, overwrite: bool = False,
            png_level: int = DEFAULT_PNG_LEVEL) -> str:
    """Render ``frames`` frames from time ``start`` at ``fps`` to ``out``.

    ``out`` is a folder (PNG sequence), or a ``.gif`` / ``.mp4`` file.
    ``png_level``: the zlib level of the PNG frames (0-9).
    Returns ``out``.  Raises :class:`OutputBusy`, :class:`AnimationMismatch`
    or :class:`VideoFailed` as the module docstring describes.
    """
    times, folder, is_video = plan(scene, out, start, frames, fps)
    with output_lock(out):
        if not is_video:
            render_frames(scene, folder, times, resume=resume, progress=progress,
                          overwrite=overwrite, png_level=png_level)
            return out
        # the video is encoded as the frames are written (on the writer thread); the
        # frame folder stays until the video reads back whole, so a rerun can resume
        with video_writer(out, fps, len(times), folder=folder) as append:
            render_frames(scene, folder, times, resume=resume, progress=progress,
                          overwrite=overwrite, png_level=png_level,
                          on_frame=lambda i, rgb8: append(rgb8))
        shutil.rmtree(folder, ignore_errors=True)
    return out
