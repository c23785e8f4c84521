"""The ``softgl`` command line: render, animate, bench, info, warmup, cache-clear.

Every command exits 0 on success.  Bad input (an unknown pass, a size of
zero, a NaN time, an unreadable height map, a missing output folder) gets
a one-line ``softgl: error: ...`` message and exit status 2, never a
traceback, and no file is left half-written: outputs are written to a
temporary name and renamed into place.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

from . import config
from .animate import MAX_FRAMES

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


class UserError(Exception):
    """A problem with what the user asked for: reported in one line."""


def _size(text: str):
    try:
        w, h = text.lower().replace("×", "x").split("x")
        w, h = int(w), int(h)
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 1280x720, got {text!r}") from None
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError(f"size must be at least 1x1, got {text!r}")
    return w, h


def _finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


#: The largest float32: a time or coordinate beyond it is infinity to the shaders.
FLT_MAX = 3.4028234663852886e38
MAX_TIME = config.MAX_TIME
MAX_SEED = 2 ** 32 - 1
FPS_RANGE = (1e-3, 1e4)


def _time(text: str) -> float:
    v = _finite(text)
    if abs(v) > MAX_TIME:
        raise argparse.ArgumentTypeError(f"time must lie in [-{MAX_TIME:g}, {MAX_TIME:g}] seconds "
                                         f"(float32 precision of the shaders' phases), got {text!r}")
    return v


def _positive_seconds(text: str) -> float:
    v = _finite(text)
    if not 0.0 < v <= 3600.0:
        raise argparse.ArgumentTypeError(f"seconds must lie in (0, 3600], got {text!r}")
    return v


def _fps(text: str) -> float:
    v = _finite(text)
    if not FPS_RANGE[0] <= v <= FPS_RANGE[1]:
        raise argparse.ArgumentTypeError(f"fps must lie in [{FPS_RANGE[0]:g}, {FPS_RANGE[1]:g}], got {text!r}")
    return v


def _whole(lo, hi, what):
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} must be a whole number, got {text!r}") from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"{what} must lie in [{lo}, {hi}], got {text!r}")
        return v
    return parse


def _vec3(text: str):
    try:
        parts = [float(p) for p in text.split(",")]
    except ValueError:
        parts = []
    if len(parts) != 3 or not all(math.isfinite(p) for p in parts):
        raise argparse.ArgumentTypeError(f"expected three numbers like 0,1.5,8, got {text!r}")
    return tuple(parts)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as for every other user error
        self.print_usage(sys.stderr)
        print(f"softgl: error: {message}", file=sys.stderr)
        sys.exit(EXIT_USAGE)


def _scene_args(p):
    g = p.add_argument_group("scene")
    g.add_argument("--size", type=_size, default=(1280, 720), metavar="WxH",
                   help="image size in pixels (default 1280x720)")
    g.add_argument("--passes", default=None,
                   help="comma-separated passes to run: reflection,refraction,terrain,water,sky,snow "
                        "(default all)")
    g.add_argument("--preset", choices=("default", "paper"), default="default",
                   help="paper: only what the paper describes (no fog, the bare aurora march); "
                        "default: softgl's look (README: deviations from the paper)")
    g.add_argument("--snow", choices=("fast", "reference"), default="fast",
                   help="snow kernel: splatted (fast) or the paper's per-pixel loop (reference)")
    g.add_argument("--seed", type=_whole(0, MAX_SEED, "seed"), default=7,
                   help=f"seed of the generated height and normal maps, 0 to {MAX_SEED} (default 7)")
    g.add_argument("--height-map", metavar="PNG", help="your own height map (8- or 16-bit greyscale image)")
    g.add_argument("--normal-map", metavar="PNG", help="your own tangent-space normal map (RGB image)")
    g.add_argument("--terrain-resolution", type=int, default=256, metavar="N",
                   help="terrain grid vertices per side (default 256)")
    g.add_argument("--water-resolution", type=int, default=96, metavar="N",
                   help="water grid vertices per side (default 96)")
    g.add_argument("--eye", type=_vec3, metavar="X,Y,Z", help="a still camera at this position")
    g.add_argument("--target", type=_vec3, metavar="X,Y,Z", help="what a still camera looks at")


def _make_scene(args):
    from .camera import Camera
    from .scenes import PASSES, ColdPlace

    kw = {}
    if args.eye is not None or args.target is not None:
        base = Camera()
        kw["camera"] = Camera(eye=args.eye or base.eye, target=args.target or (0.0, 0.5, -4.0))
    passes = PASSES if args.passes is None else args.passes
    return ColdPlace(width=args.size[0], height=args.size[1], seed=args.seed,
                     height_map=args.height_map, normal_map=args.normal_map,
                     terrain_resolution=args.terrain_resolution,
                     water_resolution=args.water_resolution, passes=passes, snow=args.snow,
                     preset=args.preset, **kw)


def _check_out_path(path: str, suffixes):
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UserError(f"output folder does not exist: {folder}")
    if not os.access(folder, os.W_OK):
        raise UserError(f"output folder is not writable: {folder}")
    ext = os.path.splitext(path)[1].lower()
    if ext not in suffixes:
        raise UserError(f"unsupported output type {ext or '(none)'!r}; use one of {', '.join(suffixes)}")


# ---------------------------------------------------------------- commands

def cmd_render(args):
    from .image import save_image
    from .scenes.pipeline import Renderer

    out = args.out or f"softgl_{args.size[0]}x{args.size[1]}_t{args.time:g}.png"
    _check_out_path(out, (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".npy"))
    scene = _make_scene(args)
    t0 = time.perf_counter()
    frame = Renderer(scene).render(args.time)
    elapsed = time.perf_counter() - t0
    save_image(out, frame if out.lower().endswith(".npy") else frame[..., :3])
    print(out)
    if args.verbose:
        print(f"rendered {scene.width}x{scene.height} at t={args.time:g} in {elapsed:.2f} s", file=sys.stderr)
    return 0


def _frame_count(args) -> int:
    from .animate import MAX_FRAMES

    if args.frames is not None:
        frames = args.frames
    else:
        if args.duration <= 0:
            raise UserError(f"--duration must be positive, got {args.duration:g}")
        n = args.duration * args.fps
        if not n <= MAX_FRAMES:
            raise UserError(f"--duration {args.duration:g} at {args.fps:g} fps is {n:.3g} frames; "
                            f"at most {MAX_FRAMES} frames per animation")
        frames = max(1, int(round(n)))
    last = args.start + (frames - 1) / args.fps
    if not abs(last) <= MAX_TIME:
        raise UserError(f"the last frame's time, {last:g} s, is outside [-{MAX_TIME:g}, "
                        f"{MAX_TIME:g}] seconds: fewer frames, a higher --fps or an earlier --start")
    return frames


def cmd_animate(args):
    from .animate import VideoFailed, animate

    frames = _frame_count(args)
    scene = _make_scene(args)
    try:
        if args.workers is not None or args.dask is not None:
            try:
                from .distributed import FramesFailed, render_animation
            except ImportError as exc:
                raise UserError(f"{exc}; install the extra: pip install 'softgl[distributed]'") from None
            try:
                written = render_animation(scene, args.out, start=args.start, frames=frames, fps=args.fps,
                                           resume=args.resume, progress=not args.quiet,
                                           workers=args.workers, dask_address=args.dask,
                                           retries=args.retries, overwrite=args.overwrite,
                                           connect_timeout=args.connect_timeout)
            except FramesFailed as exc:
                print(f"softgl: error: {exc}", file=sys.stderr)
                return 1
        else:
            written = animate(scene, args.out, start=args.start, frames=frames, fps=args.fps,
                              resume=args.resume, progress=not args.quiet, overwrite=args.overwrite)
    except VideoFailed as exc:
        print(f"softgl: error: {exc}", file=sys.stderr)
        return 1
    print(written)
    return 0


def cmd_bench(args):
    from .bench import run_bench

    run_bench(size=args.size, frames=args.frames, gl=not args.no_gl, still=args.still)
    return 0


def cmd_info(args):
    from .info import info_lines

    for line in info_lines():
        print(line)
    return 0


def cmd_warmup(args):
    from .scenes.pipeline import warm_up

    t0 = time.perf_counter()
    warm_up()
    print(f"kernels compiled or loaded from the cache in {time.perf_counter() - t0:.1f} s")
    return 0


def cmd_cache_clear(args):
    from .info import clear_cache

    n = clear_cache()
    print(f"removed {n} cached kernel files")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="softgl", description="softgl: a CPU software rasterizer and GLSL shader "
                "emulator rendering 'A Really Cold Place'.",
                epilog="Run 'softgl COMMAND --help' for the options of a command.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    r = sub.add_parser("render", help="render one frame to PNG (or .npy for the float data)",
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       description="Render one frame of the scene.",
                       epilog="examples:\n  softgl render\n  softgl render --size 640x360 --time 3.5 "
                              "--out frame.png\n  softgl render --passes terrain,water,sky --out "
                              "nosnow.png\n  softgl render --out frame.npy   # float32 RGBA data")
    _scene_args(r)
    r.add_argument("--time", "-t", type=_time, default=1.5, help="scene time in seconds (default 1.5)")
    r.add_argument("--out", "-o", help="output file (.png, .jpg, .npy, ...); default softgl_WxH_tT.png")
    r.add_argument("--verbose", "-v", action="store_true", help="print the render time")
    r.set_defaults(func=cmd_render)

    a = sub.add_parser("animate", help="render a time range to PNG frames, a GIF or an MP4",
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       description="Render an animation.  OUT is a folder (PNG sequence), "
                                   "a .gif or a .mp4 file.",
                       epilog="examples:\n  softgl animate frames/ --duration 4 --fps 12 --size 640x360\n"
                              "  softgl animate snow.gif --frames 24 --size 320x180\n"
                              "  softgl animate clip.mp4 --duration 10 --fps 24\n"
                              "  softgl animate frames/ --frames 100 --resume   # skip frames already written\n"
                              "  softgl animate long.mp4 --duration 60 --workers 2\n"
                              "  softgl animate long.mp4 --duration 60 --dask tcp://scheduler:8786")
    a.add_argument("out", help="output folder, or a .gif / .mp4 file")
    _scene_args(a)
    a.add_argument("--start", type=_time, default=0.0, help="time of the first frame (default 0)")
    a.add_argument("--fps", type=_fps, default=24.0,
                   help=f"frames per second, {FPS_RANGE[0]:g} to {FPS_RANGE[1]:g} (default 24)")
    g = a.add_mutually_exclusive_group()
    g.add_argument("--duration", type=_finite, default=2.0, help="seconds of animation (default 2)")
    g.add_argument("--frames", type=_whole(1, MAX_FRAMES, "--frames"),
                   help=f"number of frames, 1 to {MAX_FRAMES} (instead of --duration)")
    r_ = a.add_mutually_exclusive_group()
    r_.add_argument("--resume", action="store_true",
                    help="keep the frames already written for this same animation and render the rest")
    r_.add_argument("--overwrite", action="store_true",
                    help="discard frames of another animation in the output and start again")
    a.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    d = a.add_mutually_exclusive_group()
    d.add_argument("--workers", type=int, metavar="N",
                   help="render frames in N local processes (dask.distributed LocalCluster)")
    a.add_argument("--connect-timeout", type=_positive_seconds, default=30.0, metavar="S",
                   help="with --dask: give up when the scheduler has not answered in S seconds "
                        "(default 30)")
    d.add_argument("--dask", metavar="ADDRESS",
                   help="send frames to a running dask scheduler, e.g. tcp://10.0.0.5:8786")
    a.add_argument("--retries", type=int, default=2, metavar="N",
                   help="with --workers/--dask: tries again N times before reporting a frame failed")
    a.set_defaults(func=cmd_animate)

    b = sub.add_parser("bench", help="per-pass timings of softgl and llvmpipe side by side",
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog="examples:\n  softgl bench\n  softgl bench --size 640x360 --frames 3 --no-gl")
    b.add_argument("--size", type=_size, default=(1280, 720), metavar="WxH")
    b.add_argument("--frames", type=int, default=5, help="timed frames per renderer (median reported)")
    b.add_argument("--no-gl", action="store_true", help="skip the llvmpipe reference")
    b.add_argument("--still", action="store_true", help="a still camera (static passes reused)")
    b.set_defaults(func=cmd_bench)

    i = sub.add_parser("info", help="versions, threads, JIT cache location and state")
    i.set_defaults(func=cmd_info)
    w = sub.add_parser("warmup", help="compile every kernel ahead (or load it from the cache)")
    w.set_defaults(func=cmd_warmup)
    c = sub.add_parser("cache-clear", help="delete softgl's compiled kernels from the JIT cache")
    c.set_defaults(func=cmd_cache_clear)
    return p


#: Bytes per pixel a frame needs, roughly: two RGBA float32 framebuffers, two
#: visibility buffers, the returned frame, masks and the snow pass's copy.
BYTES_PER_PIXEL = 100


def _memory_message(args, exc) -> str:
    size = getattr(args, "size", None)
    detail = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    if size:
        need = size[0] * size[1] * BYTES_PER_PIXEL / 2 ** 20
        return (f"out of memory rendering {size[0]}x{size[1]}: a frame of that size needs about "
                f"{need:,.0f} MiB{' (' + detail + ')' if detail else ''}; try a smaller --size")
    return f"out of memory{': ' + detail if detail else ''}"


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    return f"softgl: warning: {message}\n"


def _terminate(signum, frame):
    # SIGTERM unwinds like Ctrl-C, so every temporary file is removed on the way out.
    raise KeyboardInterrupt


def main(argv=None) -> int:
    import warnings

    # A warning to a user is one line too; restored afterwards, for callers in-process.
    old = warnings.formatwarning
    warnings.formatwarning = _one_line_warning
    try:
        return _main(argv)
    finally:
        warnings.formatwarning = old


def _main(argv) -> int:
    import signal

    try:
        signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread (e.g. called from a worker thread)
        pass
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    if getattr(args, "frames", None) is not None and args.command == "animate" and args.frames < 1:
        parser.error(f"--frames must be at least 1, got {args.frames}")
    if args.command == "animate" and args.workers is not None and args.workers < 1:
        parser.error(f"--workers must be at least 1, got {args.workers}")
    if args.command == "animate" and args.retries < 0:
        parser.error(f"--retries must be 0 or more, got {args.retries}")
    try:
        return args.func(args)
    except (UserError, ValueError) as exc:
        print(f"softgl: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:
        print(f"softgl: error: {exc.strerror or exc}: {exc.filename or ''}".rstrip(": "), file=sys.stderr)
        return _leave(EXIT_USAGE)
    except MemoryError as exc:
        print(f"softgl: error: {_memory_message(args, exc)}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("softgl: interrupted; no partial file was left behind", file=sys.stderr)
        return _leave(EXIT_INTERRUPTED)


def _leave(code: int) -> int:
    """``code``, or the process ends now if a dask connection given up on still runs.

    dask's connection thread cannot be cancelled, and the interpreter's exit
    would wait for its client's shutdown (a minute and a traceback): the
    message is out and nothing is being written, so the process ends at once.
    """
    dist = sys.modules.get("softgl.distributed")
    if dist is not None and dist.connection_pending():
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
