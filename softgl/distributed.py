"""Animations rendered across processes and machines with dask.distributed.

Frames of an animation are independent, so :func:`render_animation` hands
one task per frame to a dask.distributed cluster:

* ``workers=N`` starts a :class:`distributed.LocalCluster` of ``N``
  single-threaded worker processes on this machine (and closes it at the
  end);
* ``dask_address="tcp://host:port"`` (or ``client=``) uses a scheduler
  that is already running, with workers on any number of machines;
* with neither, the animation is rendered in this process, exactly as
  :func:`softgl.animate.animate` does.

Each worker process keeps one :class:`~softgl.scenes.pipeline.Renderer`
per scene (keyed by a token of the pickled scene), so its kernels are
compiled, or loaded from Numba's disk cache, once, and its meshes,
textures and framebuffers are built once, however many frames it renders.
A worker writes its frames atomically (temporary name, then rename)
straight into the frame folder, which must then be on a filesystem every
worker sees at the same path; with ``shared_folder=False`` workers send
each encoded frame back instead and this process writes it.

The frame set is resumable: with ``resume=True`` frames already complete
(decodable PNGs of the right size, see :func:`softgl.animate.frame_ok`)
are kept and only the others are sent out.  A frame whose task raises is
retried ``retries`` times; a worker that dies mid-frame has its frames
rescheduled on the others.  A frame that keeps failing does not stop the
rest: once every other frame is written, :class:`FramesFailed` is raised
listing the failed frame numbers with their errors, the frame folder is
left in place, and a rerun with ``resume=True`` renders only those.  A GIF
or MP4 is assembled in frame order (:func:`softgl.animate.assemble_video`)
only when every frame is there.

dask.distributed is an optional dependency: ``pip install
"softgl[distributed]"``.
"""

from __future__ import annotations

import functools
import hashlib
import io
import logging
import os
import pickle
import shutil
import threading
import time
import uuid
import warnings
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .animate import DEFAULT_PNG_LEVEL, assemble_video, frame_name, frame_ok, output_lock, plan, start_frames
from .image import atomic_path, save_image, to_uint8

__all__ = ["FramesFailed", "render_animation", "frames_to_render", "float_frame_name"]

#: How long to wait for a scheduler given by address to have a worker.
WORKER_WAIT_S = 60.0
#: How long connecting to a dask scheduler may take before it is given up
#: (something that is not a scheduler may accept the connection and never answer).
CONNECT_TIMEOUT_S = 30.0
CONNECT_THREAD = "softgl-dask-connect"


_GIVEN_UP = threading.Event()   # set once a connection attempt failed or was abandoned


def connection_pending() -> bool:
    """Whether a connection attempt failed or was given up on in this process.

    dask then leaves a client behind that it cannot close cleanly (its
    close waits for a scheduler that is not there, and reports a
    traceback when it gives up): a command-line run ends with ``os._exit``.
    """
    return _GIVEN_UP.is_set() or any(t.name == CONNECT_THREAD and t.is_alive()
                                     for t in threading.enumerate())


def _client_within(address, timeout):
    """A Client of the scheduler at ``address``, or OSError after ``timeout`` seconds.

    dask's own timeout does not cover a peer that accepts the connection and
    never answers the handshake, so the connection is made in a daemon thread
    the caller stops waiting for.
    """
    from distributed import Client

    box = {}

    def connect():
        try:
            box["client"] = Client(address, set_as_default=False, timeout=timeout)
        except BaseException as exc:    # handed to the caller below
            box["error"] = exc

    th = threading.Thread(target=connect, name=CONNECT_THREAD, daemon=True)
    th.start()
    # dask gives up on a refused connection itself after ``timeout`` (it retries until
    # then) with the better message; the wait here only has to cut off a silent peer,
    # so it lasts a little longer than dask's, which a loaded machine may deliver late
    deadline = time.monotonic() + timeout + 2.0 + 0.2 * timeout
    try:
        while th.is_alive() and time.monotonic() < deadline:
            th.join(0.05)        # short waits: Ctrl-C and SIGTERM get through
    except BaseException:
        _GIVEN_UP.set()
        raise
    if th.is_alive():
        _GIVEN_UP.set()
        raise OSError(f"no dask scheduler answered at {address} within {timeout:g} s")
    if "error" in box:
        _GIVEN_UP.set()
        exc = box["error"]
        if isinstance(exc, (OSError, TimeoutError)):
            raise OSError(f"cannot reach the dask scheduler at {address}: {exc}") from None
        raise OSError(f"what answered at {address} is not a dask scheduler "
                      f"({type(exc).__name__} reading its reply)") from None
    return box["client"]

_INSTALL_HINT = ('rendering on several processes needs dask.distributed: '
                 'pip install "softgl[distributed]" (or "dask[distributed]")')


class FramesFailed(RuntimeError):
    """Some frames could not be rendered; every other frame was written.

    ``failures`` maps each failed frame number to its error message,
    ``folder`` is the frame folder (kept, so ``resume=True`` redoes only
    the failed frames) and ``total`` the number of frames asked for.
    """

    def __init__(self, failures: dict, folder: str, total: int):
        self.failures = dict(sorted(failures.items()))
        self.folder = folder
        self.total = total
        numbers = ", ".join(str(i) for i in self.failures)
        lines = [f"{len(self.failures)} of {total} frames failed (frame {numbers}); the others are "
                 f"in {folder}; rerun with resume to render only the missing frames"]
        lines += [f"  frame {i}: {msg}" for i, msg in self.failures.items()]
        super().__init__("\n".join(lines))


# ------------------------------------------------------------------ planning

def float_frame_name(i: int) -> str:
    """The name of frame ``i``'s float32 RGBA data (``save_float=True``)."""
    return f"frame_{i:05d}.npy"


def _float_ok(path: str, width: int, height: int) -> bool:
    try:
        a = np.load(path, mmap_mode="r")
        return a.shape == (height, width, 4) and a.dtype == np.float32
    except Exception:
        return False


def frames_to_render(folder: str, frames: int, width: int, height: int, *,
                     resume: bool = False, save_float: bool = False) -> list[int]:
    """The frame numbers in ``range(frames)`` still to render into ``folder``.

    Without ``resume`` that is every frame; with it, the frames whose PNG
    (and, with ``save_float``, whose ``.npy``) is missing, truncated or of
    the wrong size.
    """
    if not resume:
        return list(range(frames))
    todo = []
    for i in range(frames):
        ok = frame_ok(os.path.join(folder, frame_name(i)), width, height)
        if ok and save_float:
            ok = _float_ok(os.path.join(folder, float_frame_name(i)), width, height)
        if not ok:
            todo.append(i)
    return todo


def _scene_payload(scene) -> tuple[bytes, str]:
    """The pickled scene and a token naming it (a hash of the bytes)."""
    try:
        data = pickle.dumps(scene, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception:
        try:   # a camera path given as a lambda or a local function
            import cloudpickle
            data = cloudpickle.dumps(scene, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as exc:
            raise ValueError(f"the scene must be picklable to be sent to other processes: {exc}") from None
    return data, hashlib.sha1(data).hexdigest()[:16]


# ------------------------------------------------------------- worker side

# One Renderer per scene per process (the two most recent scenes), and one
# frame at a time per process: a Renderer owns its framebuffers, and the
# kernels' parallel loops already use every thread Numba is given.
_RENDERERS: "OrderedDict[str, object]" = OrderedDict()
_RENDER_LOCK = threading.Lock()
_MAX_RENDERERS = 2
#: Renderers this process has built (a process renders many frames with one).
renderers_built = 0


def _renderer_for(token: str, payload: bytes):
    global renderers_built
    r = _RENDERERS.get(token)
    if r is None:
        from .animate import renderer_for

        r = renderer_for(pickle.loads(payload))
        _RENDERERS[token] = r
        renderers_built += 1
        while len(_RENDERERS) > _MAX_RENDERERS:
            _RENDERERS.popitem(last=False)
    else:
        _RENDERERS.move_to_end(token)
    return r


def _scene_data(payload: bytes) -> bytes:
    """The scene's task: its result is the payload, kept on the workers that use it."""
    return payload


def _png_bytes(rgb: np.ndarray, level: int) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(to_uint8(rgb), "RGB").save(buf, format="PNG", compress_level=level)
    return buf.getvalue()


def _npy_bytes(frame: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, frame)
    return buf.getvalue()


def render_one(payload: bytes, token: str, index: int, t: float, folder: str, *,
               save_float: bool = False, write: bool = True, numba_threads: int | None = None,
               frame_hook=None, png_level: int = DEFAULT_PNG_LEVEL):
    """Render frame ``index`` (time ``t``) of the pickled scene: the task each worker runs.

    With ``write`` the PNG (and ``.npy``) go atomically into ``folder`` and
    ``None`` is returned; otherwise the encoded ``(png, npy or None)`` bytes
    are returned for the caller to write.
    """
    with _RENDER_LOCK:
        if numba_threads:
            import numba

            numba.set_num_threads(max(1, min(int(numba_threads), numba.config.NUMBA_NUM_THREADS)))
        renderer = _renderer_for(token, payload)
        if frame_hook is not None:
            frame_hook(index, t)
        frame = renderer.render(t)
    if write:
        if save_float:
            save_image(os.path.join(folder, float_frame_name(index)), frame)
        save_image(os.path.join(folder, frame_name(index)), frame[..., :3], png_level=png_level)
        return None
    return _png_bytes(frame[..., :3], png_level), (_npy_bytes(frame) if save_float else None)


# ------------------------------------------------------------- client side

def _write_bytes(path: str, data: bytes):
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(data)


def _error_text(fut) -> str:
    try:
        exc = fut.exception()
    except Exception as e:   # cancelled, or the scheduler lost it
        exc = e
    if exc is None:
        return f"task {fut.status}"
    name = type(exc).__name__
    msg = str(exc).strip().splitlines()
    return f"{name}: {msg[0]}" if msg else name


def _connect(workers, dask_address, client, numba_threads, connect_timeout=CONNECT_TIMEOUT_S):
    """(client, cluster to close or None, own client?, numba threads per worker)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise ImportError(_INSTALL_HINT) from None
    if client is not None:
        return client, None, False, numba_threads
    if dask_address is not None:
        c = _client_within(dask_address, float(connect_timeout))
        try:
            c.wait_for_workers(1, timeout=WORKER_WAIT_S)
        except (TimeoutError, OSError):
            c.close()
            raise OSError(f"the dask scheduler at {dask_address} has no workers "
                          f"(waited {WORKER_WAIT_S:g} s)") from None
        return c, None, True, numba_threads
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise ValueError(f"workers must be a whole number >= 1, got {workers!r}")
    with warnings.catch_warnings():
        # On a busy machine dask warns that making its scratch folders was slow.
        warnings.filterwarnings("ignore", message="Creating scratch directories", category=UserWarning)
        cluster = LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.CRITICAL,
                               # no dashboard, and its health/metrics server on a free port
                               scheduler_kwargs={"dashboard_address": ":0"})
    try:
        c = Client(cluster, set_as_default=False)
    except BaseException:
        cluster.close()
        raise
    if numba_threads is None:
        numba_threads = max(1, (os.cpu_count() or 1) // int(workers))
    return c, cluster, True, numba_threads


def render_animation(scene, out, *, start: float = 0.0, frames: int = 48, fps: float = 24.0,
                     resume: bool = False, workers: int | None = None, dask_address: str | None = None,
                     client=None, progress: bool = True, retries: int = 2, shared_folder: bool = True,
                     save_float: bool = False, numba_threads: int | None = None,
                     frame_hook=None, overwrite: bool = False,
                     connect_timeout: float = CONNECT_TIMEOUT_S,
                     png_level: int = DEFAULT_PNG_LEVEL) -> str:
    """Render ``frames`` frames of ``scene`` from time ``start`` at ``fps`` to ``out``, in parallel.

    ``out`` is a folder (PNG sequence), or a ``.gif`` / ``.mp4`` file whose
    frames go to ``.NAME.frames/`` beside it, as for
    :func:`softgl.animate.animate`.  Returns ``out``.

    Where the frames are rendered: ``workers=N`` on a local cluster of N
    single-threaded processes; ``dask_address="tcp://host:port"`` on the
    workers of a running scheduler; ``client=`` on an existing
    :class:`distributed.Client` (left open).  With none of them the frames
    are rendered in this process.

    ``resume`` keeps frames already complete; ``retries`` is how many
    times a failing frame is tried again; ``progress`` shows a bar over all
    frames.  ``shared_folder=False`` has workers send encoded frames back
    to be written here (for workers that cannot see the output folder).
    ``save_float`` also writes each frame's float32 RGBA data as
    ``frame_NNNNN.npy`` (kept only for a folder output).  ``numba_threads``
    caps each worker's Numba threads (default for a local cluster: the
    cores divided by ``workers``; for a scheduler, the workers' own
    setting).  ``frame_hook(index, time)``, a picklable callable, runs on
    the worker before each frame (instrumentation, fault injection).

    ``connect_timeout``: seconds to wait for the scheduler at
    ``dask_address`` to answer (OSError after that; for a peer that accepts the
    connection and never answers, a few seconds after that).

    Raises :class:`FramesFailed` after all other frames are written if
    some frames failed every try.
    """
    out = os.fspath(out)
    given = sum(x is not None for x in (workers, dask_address, client))
    if given > 1:
        raise ValueError("give at most one of workers, dask_address and client")
    if isinstance(retries, bool) or not isinstance(retries, (int, np.integer)) or retries < 0:
        raise ValueError(f"retries must be a whole number >= 0, got {retries!r}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, (int, np.integer))
                                or workers < 1):
        raise ValueError(f"workers must be a whole number >= 1, got {workers!r}")
    if numba_threads is not None and (isinstance(numba_threads, bool) or numba_threads < 1
                                      or not isinstance(numba_threads, (int, np.integer))):
        raise ValueError(f"numba_threads must be a whole number >= 1, got {numba_threads!r}")
    times, folder, video = plan(scene, out, start, frames, fps)
    if given == 0 and not save_float and frame_hook is None:
        from .animate import animate

        return animate(scene, out, start=start, frames=frames, fps=fps, resume=resume, progress=progress,
                       overwrite=overwrite, png_level=png_level)

    payload, token = _scene_payload(scene)
    job = _Job(scene, out, payload, token, times, folder, video, fps, resume, overwrite, retries,
               shared_folder, save_float, frame_hook, png_level)
    connect = functools.partial(_connect, workers, dask_address, client, numba_threads,
                                connect_timeout) if given else None
    with output_lock(out):
        return _render_locked(job, connect, progress)


@dataclass(frozen=True)
class _Job:
    """One render_animation call: the scene and its frames, and how they are written."""

    scene: object
    out: str
    payload: bytes          # the pickled scene
    token: str              # its digest (workers keep a renderer per token)
    times: np.ndarray       # every frame's time
    folder: str             # where the PNG frames go
    video: bool             # out is a GIF or MP4 assembled from the folder
    fps: float
    resume: bool
    overwrite: bool
    retries: int
    shared_folder: bool
    save_float: bool
    frame_hook: object
    png_level: int


def _render_locked(job, connect, progress):
    # The frame folder is checked against this animation (and stale temporary
    # files of a killed run removed) before any worker starts.  ``connect``:
    # None (render here) or a function that opens the cluster.
    scene, folder, times = job.scene, job.folder, job.times
    todo, log = start_frames(scene, folder, times, resume=job.resume, overwrite=job.overwrite)
    n = len(times)
    if job.save_float and job.resume:   # a kept PNG also needs its float data
        todo = sorted(set(todo) | set(frames_to_render(folder, n, scene.width, scene.height,
                                                       resume=True, save_float=True)))
    conn = None
    if connect is not None and todo:
        conn = connect()
    try:
        failures: dict[int, str] = {}
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=n, initial=n - len(todo), unit="frame", dynamic_ncols=True)
        try:
            if todo and conn is None:
                _run_here(job, todo, failures, bar, log)
            elif todo:
                _run_on_cluster(job, conn[0], conn[3], todo, failures, bar, log)
        finally:
            if bar is not None:
                bar.close()
    finally:
        if conn is not None:
            c, cluster, own, _ = conn
            if own:
                c.close()
            if cluster is not None:
                cluster.close()
    if failures:
        raise FramesFailed(failures, folder, n)
    if job.video:
        assemble_video([os.path.join(folder, frame_name(i)) for i in range(n)], job.out, job.fps,
                       folder=folder)
        shutil.rmtree(folder, ignore_errors=True)
    return job.out


def _run_here(job, todo, failures, bar, log):
    """The same tasks, one after another in this process (no cluster)."""
    folder = job.folder
    for i in todo:
        for _ in range(job.retries + 1):
            try:
                render_one(job.payload, job.token, i, float(job.times[i]), folder,
                           save_float=job.save_float, frame_hook=job.frame_hook,
                           png_level=job.png_level)
                log.add(i, os.path.join(folder, frame_name(i)))
                failures.pop(i, None)
                break
            except Exception as exc:
                failures[i] = f"{type(exc).__name__}: {exc}"
        if bar is not None:
            bar.update(1)


def _run_on_cluster(job, c, numba_threads, todo, failures, bar, log):
    from distributed import as_completed

    token, folder, scene = job.token, job.folder, job.scene

    run = uuid.uuid4().hex[:8]
    futures = {}
    try:
        # The scene travels once, as a task result the workers fetch from each
        # other (and the scheduler can recompute if every holder dies).
        scene_fut = c.submit(_scene_data, job.payload, key=f"softgl-scene-{token}-{run}",
                             pure=False)
        for i in todo:
            f = c.submit(render_one, scene_fut, token, i, float(job.times[i]), folder,
                         save_float=job.save_float, write=job.shared_folder,
                         numba_threads=numba_threads, frame_hook=job.frame_hook,
                         png_level=job.png_level, key=(f"softgl-frame-{run}", i), pure=False,
                         retries=job.retries)
            futures[f] = i
        w, h = scene.width, scene.height
        for f in as_completed(list(futures), loop=c.loop):
            i = futures.pop(f)
            if f.status == "finished":
                try:
                    result = f.result()
                    if result is not None:
                        png, npy = result
                        if npy is not None:
                            _write_bytes(os.path.join(folder, float_frame_name(i)), npy)
                        _write_bytes(os.path.join(folder, frame_name(i)), png)
                    if not frame_ok(os.path.join(folder, frame_name(i)), w, h):
                        failures[i] = (f"the frame was written by a worker but {folder} does not show it "
                                       f"complete here; is the folder on a filesystem all workers "
                                       f"share? (else use shared_folder=False)")
                    else:
                        log.add(i, os.path.join(folder, frame_name(i)))
                except Exception as exc:
                    failures[i] = f"{type(exc).__name__}: {exc}"
            else:
                failures[i] = _error_text(f)
            f.release()
            if bar is not None:
                bar.update(1)
                if failures:
                    bar.set_postfix(failed=len(failures))
        scene_fut.release()
    finally:
        if futures:   # interrupted: drop the frames not yet done
            c.cancel(list(futures))
