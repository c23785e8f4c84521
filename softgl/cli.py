"""The ``softgl`` command line: render, animate, bench, shader, check, debug, info, warmup,
cache-clear.

Every command exits 0 on success (``softgl check``: 1 when it found
something).  Bad input (an unknown pass, a size of
zero, a NaN time, an empty request, an unreadable height map, a missing
output folder), whether argparse or the command finds it, gets one line,
``softgl: error: <what was wrong, what is expected>``, at most one hint
line after it (``try 'softgl render --help'``) and exit status 2, never a
usage block or a traceback.  Messages name the user's paths, never
softgl's temporary names.  No file is left half-written: outputs are
written to a temporary name and renamed into place.  Ctrl-C exits 130,
SIGTERM 143 (128 + the signal's number), after removing what was being
written.

A run that finds the kernel cache cold says so on stderr before it
compiles (one line; a ticking progress line on a terminal; nothing with
``--quiet``).  Default outputs go to ``renders/`` under the current folder
(created when needed).
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
import threading
import time

from . import config
from .animate import DEFAULT_PNG_LEVEL, MAX_FRAMES

EXIT_USAGE = 2
EXIT_INTERRUPTED = 128 + signal.SIGINT     # 130
EXIT_TERMINATED = 128 + signal.SIGTERM     # 143
#: Where outputs go when no --out is given (relative to the current folder).
DEFAULT_FOLDER = "renders"


class UserError(Exception):
    """A problem with what the user asked for: reported in one line (and an optional hint line)."""

    def __init__(self, message, hint=None):
        super().__init__(message)
        self.hint = hint


class _ArgError(Exception):
    """argparse's complaint, raised instead of its usage block and exit."""

    def __init__(self, prog, message):
        super().__init__(message)
        self.prog = prog


def _size(text: str):
    try:
        w, h = text.lower().replace("×", "x").split("x")
        w, h = int(w), int(h)
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 1280x720, got {text!r}") from None
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError(f"size must be at least 1x1, got {text!r}")
    return w, h


def _nonempty(what):
    def parse(text: str) -> str:
        if not text.strip():
            raise argparse.ArgumentTypeError(f"expected {what}, got an empty string")
        return text
    return parse


def _passes(text: str):
    from .scenes import PASSES

    names = [p.strip() for p in text.split(",") if p.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"name at least one pass of {','.join(PASSES)}, got {text!r}")
    unknown = [n for n in names if n not in PASSES]
    if unknown:
        raise argparse.ArgumentTypeError(f"unknown pass {unknown[0]!r}; passes are {', '.join(PASSES)}")
    return tuple(names)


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


def _duration(text: str) -> float:
    v = _finite(text)
    if not v > 0.0:
        raise argparse.ArgumentTypeError(f"the duration must be positive seconds, got {text!r}")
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


def _bit_depth(text: str) -> int:
    if text.strip() not in ("8", "16", "32"):
        raise argparse.ArgumentTypeError(f"bits per sample are 8, 16 or 32 (float32), got {text!r}")
    return int(text)


def _vec3(text: str):
    try:
        parts = [float(p) for p in text.split(",")]
    except ValueError:
        parts = []
    if len(parts) != 3 or not all(math.isfinite(p) for p in parts):
        raise argparse.ArgumentTypeError(f"expected three numbers like 0,1.5,8, got {text!r}")
    return tuple(parts)


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        # One line and a hint, exit 2, as for every other user error (see _main), from the
        # parser of the command whose arguments were wrong.
        raise _ArgError(self.prog, message)

    def _parse_optional(self, arg_string):
        # "-5x10", "-4,1,2", "-.5": a value (a size, a vector, a number), never an option,
        # so that "--size -5x10" says what is wrong with the size.
        if len(arg_string) > 1 and arg_string[0] == "-" and (arg_string[1].isdigit()
                                                             or arg_string[1] == "."):
            return None
        return super()._parse_optional(arg_string)


def _scene_args(p):
    g = p.add_argument_group("scene")
    g.add_argument("--size", type=_size, default=(1280, 720), metavar="WxH",
                   help="image size in pixels (default 1280x720)")
    from .scenes.passes import SWITCHES

    g.add_argument("--passes", type=_passes, default=None,
                   help=f"comma-separated passes to run: {','.join(SWITCHES)} (default all)")
    g.add_argument("--preset", choices=("default", "paper"), default="default",
                   help="paper: only what the paper describes (no fog, the bare aurora march); "
                        "default: softgl's look (README: deviations from the paper)")
    g.add_argument("--snow", choices=("fast", "reference"), default="fast",
                   help="snow kernel: splatted (fast) or the paper's per-pixel loop (reference)")
    g.add_argument("--shaders", choices=("ports", "glsl"), default="ports",
                   help="ports: the hand-ported kernels (fast); glsl: the paper's GLSL "
                        "originals compiled by softgl (docs/compiler.md)")
    g.add_argument("--seed", type=_whole(0, MAX_SEED, "seed"), default=7,
                   help=f"seed of the generated height and normal maps, 0 to {MAX_SEED} (default 7)")
    g.add_argument("--height-map", metavar="PNG", type=_nonempty("an image file"),
                   help="your own height map (8- or 16-bit greyscale image)")
    g.add_argument("--normal-map", metavar="PNG", type=_nonempty("an image file"),
                   help="your own tangent-space normal map (8- or 16-bit RGB image)")
    g.add_argument("--terrain-resolution", type=_whole(2, 4096, "vertices per side"), default=256,
                   metavar="N", help="terrain grid vertices per side, 2 to 4096 (default 256)")
    g.add_argument("--water-resolution", type=_whole(2, 4096, "vertices per side"), default=96, metavar="N",
                   help="water grid vertices per side, 2 to 4096 (default 96)")
    g.add_argument("--post", action="append", metavar="FILE", type=_nonempty("a shader file"),
                   help="a GLSL full-screen pass after the others, reading the frame so far "
                        "through its one sampler2D (repeatable: run in order)")
    g.add_argument("--eye", type=_vec3, metavar="X,Y,Z", help="a still camera at this position")
    g.add_argument("--target", type=_vec3, metavar="X,Y,Z", help="what a still camera looks at")


def _make_scene(args, **overrides):
    from .camera import Camera
    from .scenes import PASSES, ColdPlace, PostPass

    kw = {}
    if args.eye is not None or args.target is not None:
        base = Camera()
        kw["camera"] = Camera(eye=args.eye or base.eye, target=args.target or (0.0, 0.5, -4.0))
    passes = PASSES if args.passes is None else args.passes
    post = []
    for path in getattr(args, "post", None) or []:
        if os.path.isdir(path):
            raise UserError(f"--post {path} is a folder: give a fragment shader file")
        post.append(PostPass(_read_shader(path), filename=os.path.basename(path)))
    if post:
        kw["post"] = post
    params = dict(width=args.size[0], height=args.size[1], seed=args.seed,
                  height_map=args.height_map, normal_map=args.normal_map,
                  terrain_resolution=args.terrain_resolution,
                  water_resolution=args.water_resolution, passes=passes, snow=args.snow,
                  preset=args.preset, shaders=getattr(args, "shaders", "ports"), **kw)
    params.update(overrides)
    return ColdPlace(**params)


IMAGE_OUTPUTS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp", ".exr", ".npy")


def _out_path(args, default_name):
    """``--out``, or ``renders/NAME`` (the folder is made when the file is saved)."""
    if args.out is not None:
        return args.out, False
    return os.path.join(DEFAULT_FOLDER, default_name), True


def _check_out_path(path: str, suffixes, *, default=False, bit_depth=None):
    if os.path.isdir(path):
        raise UserError(f"{path} is a folder; --out takes a file name, such as "
                        f"{os.path.join(path, 'frame.png')}")
    folder = os.path.dirname(os.path.abspath(path))
    if default and not os.path.exists(folder):
        folder = os.path.dirname(folder)       # renders/ is made when the file is saved
    if not os.path.isdir(folder):
        raise UserError(f"output folder does not exist: {folder}")
    if not os.access(folder, os.W_OK):
        raise UserError(f"output folder is not writable: {folder}")
    ext = os.path.splitext(path)[1].lower()
    if ext not in suffixes:
        raise UserError(f"unsupported output type {ext or '(none)'!r} for {path}; "
                        f"use one of {', '.join(suffixes)}")
    from .image import check_output

    check_output(path, bit_depth)     # the bit depth fits the type; OpenEXR can be written


def _save(out, default, img, bit_depth):
    from .image import save_image

    if default:
        os.makedirs(os.path.dirname(out), exist_ok=True)
    save_image(out, img if out.lower().endswith(".npy") else img[..., :3], bit_depth=bit_depth)


class _CompileNotice:
    """Says that the kernels are being compiled, when the cache is cold.

    One line on ``stream`` before compiling; on a terminal, a progress line
    ticking under it (elapsed seconds against the estimate) until the block
    ends, then erased.  Nothing when ``quiet`` or when the cache is warm.
    The time a cold run took is recorded for the next estimate.
    """

    def __init__(self, quiet=False, stream=None, record=True, cold=None):
        self.quiet = quiet
        self.stream = stream if stream is not None else sys.stderr
        self.record = record
        self.cold = cold
        self.active = False
        self._stop = threading.Event()
        self._thread = None

    def __enter__(self):
        from . import info

        if self.quiet:
            return self
        cold = self.cold if self.cold is not None else not info.kernels_cached()
        if not cold:
            return self
        self.active = True
        self.estimate = info.compile_estimate()
        self.t0 = time.monotonic()
        print(f"softgl: compiling kernels once, about {self.estimate:.0f} s; later runs start in "
              "about a second", file=self.stream, flush=True)
        isatty = getattr(self.stream, "isatty", None)
        if isatty is not None and isatty():
            self._thread = threading.Thread(target=self._tick, name="softgl-compile-notice",
                                            daemon=True)
            self._thread.start()
        return self

    def progress_line(self, elapsed):
        done = min(1.0, elapsed / max(self.estimate, 1.0))
        bar = "#" * int(round(20 * done))
        return f"  compiling [{bar:<20}] {elapsed:3.0f} s of about {self.estimate:.0f} s"

    def _tick(self):
        while not self._stop.wait(0.25):
            self.stream.write("\r" + self.progress_line(time.monotonic() - self.t0))
            self.stream.flush()

    def __exit__(self, kind, value, tb):
        if not self.active:
            return False
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self.stream.write("\r\033[K")
            self.stream.flush()
        if kind is None and self.record:
            from . import info

            info.record_compile_time(time.monotonic() - self.t0)
        return False


# ---------------------------------------------------------------- commands

def cmd_render(args):
    from .scenes.pipeline import Renderer

    out, default = _out_path(args, f"softgl_{args.size[0]}x{args.size[1]}_t{args.time:g}.png")
    _check_out_path(out, IMAGE_OUTPUTS, default=default, bit_depth=args.bit_depth)
    scene = _make_scene(args)
    t0 = time.perf_counter()
    with _CompileNotice(args.quiet):
        frame = Renderer(scene).render(args.time)
    elapsed = time.perf_counter() - t0
    _save(out, default, frame, args.bit_depth)
    print(out)
    if args.verbose:
        print(f"rendered {scene.width}x{scene.height} at t={args.time:g} in {elapsed:.2f} s", file=sys.stderr)
    return 0


def _frame_count(args) -> int:
    from .animate import MAX_FRAMES

    if args.frames is not None:
        frames = args.frames
    else:
        n = args.duration * args.fps
        if not n <= MAX_FRAMES:
            raise UserError(f"--duration {args.duration:g} at {args.fps:g} fps is {n:.3g} frames; "
                            f"at most {MAX_FRAMES} frames per animation")
        frames = int(round(n))
        if frames < 1:
            raise UserError(f"--duration {args.duration:g} at {args.fps:g} fps is less than one frame "
                            f"({n:.2g}); give at least {0.5 / args.fps:.3g} s, or --frames N",
                            hint="try 'softgl animate --help'")
    last = args.start + (frames - 1) / args.fps
    if not abs(last) <= MAX_TIME:
        raise UserError(f"the last frame's time, {last:g} s, is outside [-{MAX_TIME:g}, "
                        f"{MAX_TIME:g}] seconds: fewer frames, a higher --fps or an earlier --start")
    return frames


def _shader_scene(args):
    from .shadertoy import ShaderScene

    try:
        with open(args.shader, encoding="utf-8") as f:
            source = f.read()
    except UnicodeDecodeError:
        raise UserError(f"{args.shader}: not a text file (GLSL source is UTF-8 text)") from None
    scene = ShaderScene(source, os.path.basename(args.shader), args.size[0], args.size[1],
                        fps=args.fps, style=args.style, mouse=args.mouse,
                        channels=tuple(getattr(args, f"channel{k}") for k in range(4)),
                        uniforms=tuple(args.set or ()))
    scene.make_renderer()           # compile now: a bad shader is an error before any frame
    return scene


def _check_output(args, scene, frames):
    """The output is one animate can write (before anything compiles or renders), and
    --resume of a GIF or MP4 has its kept frames to resume from: a finished video keeps none."""
    from .animate import plan

    _, folder, is_video = plan(scene, args.out, args.start, frames, args.fps)
    if args.resume and is_video and os.path.exists(args.out) and not os.path.isdir(folder):
        raise UserError(f"--resume: {args.out} is finished, so nothing is left to resume (a video's "
                        f"frames are kept only until it is written); run without --resume to "
                        f"render it again")


def _precompile(args, scene):
    """With a cold cache, compile the scene's kernels on a tiny frame of the same scene first,
    under the compile notice (the animation's own progress bar follows)."""
    from .scenes.pipeline import Renderer

    with _CompileNotice(args.quiet) as notice:
        if notice.active:
            tiny = _make_scene(args, width=32, height=18, terrain_resolution=8, water_resolution=4)
            Renderer(tiny).render(args.start)


def cmd_animate(args):
    from .animate import VideoFailed, animate

    frames = _frame_count(args)
    parallel = args.workers is not None or args.dask is not None
    if parallel:
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise UserError("--workers and --dask need dask.distributed: "
                            "pip install 'softgl[distributed]'") from None
    scene = _shader_scene(args) if args.shader else _make_scene(args)
    _check_output(args, scene, frames)
    if not args.shader and args.dask is None:
        _precompile(args, scene)      # workers on this machine load the kernels from the cache
    try:
        if parallel:
            from .distributed import FramesFailed, render_animation

            try:
                written = render_animation(scene, args.out, start=args.start, frames=frames, fps=args.fps,
                                           resume=args.resume, progress=not args.quiet,
                                           workers=args.workers, dask_address=args.dask,
                                           retries=args.retries, overwrite=args.overwrite,
                                           connect_timeout=args.connect_timeout,
                                           png_level=args.png_level)
            except FramesFailed as exc:
                print(f"softgl: error: {exc}", file=sys.stderr)     # one line per failed frame
                return 1
        else:
            written = animate(scene, args.out, start=args.start, frames=frames, fps=args.fps,
                              resume=args.resume, progress=not args.quiet, overwrite=args.overwrite,
                              png_level=args.png_level)
    except VideoFailed as exc:
        print(f"softgl: error: {exc}", file=sys.stderr)
        return 1
    print(written)
    return 0


def _set_value(text):
    name, sep, value = text.partition("=")
    if not sep or not name.strip():
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    try:
        nums = [float(v) for v in value.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{name}: values are numbers separated by commas, "
                                         f"got {value!r}") from None
    return name.strip(), nums[0] if len(nums) == 1 else nums


def _mouse(text):
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        v = []
    if len(v) not in (2, 4):
        raise argparse.ArgumentTypeError(f"expected X,Y or X,Y,Z,W, got {text!r}")
    return tuple(v + [0.0, 0.0][: 4 - len(v)])


def cmd_shader(args):
    from .shadertoy import render

    name = os.path.splitext(os.path.basename(os.path.normpath(args.file)))[0] or "shader"
    out, default = _out_path(args, name + ".png")
    _check_out_path(out, IMAGE_OUTPUTS, default=default, bit_depth=args.bit_depth)
    if os.path.isdir(args.file) or args.file.lower().endswith(".json"):
        from .shadertoy import MultiPass

        if args.precision != "highp":
            raise UserError(f"--precision {args.precision} is for one shader file; a "
                            "multi-pass folder or manifest renders at highp")
        t0 = time.perf_counter()
        mp = MultiPass.from_path(args.file)
        fps = 60.0
        img = mp.render(args.frame, size=args.size, fps=fps, start=args.time - args.frame / fps,
                        mouse=args.mouse, uniforms=dict(args.set or []))
        _save(out, default, img, args.bit_depth)
        print(out)
        if args.verbose:
            print(f"{args.frame + 1} frames of {len(mp.order)} passes in "
                  f"{time.perf_counter() - t0:.2f} s", file=sys.stderr)
        return 0
    source = _read_shader(args.file)
    channels = [getattr(args, f"channel{k}") for k in range(4)]
    t0 = time.perf_counter()
    img = render(source, t=args.time, size=args.size, frame=args.frame, mouse=args.mouse,
                 channels=channels, uniforms=dict(args.set or []),
                 filename=os.path.basename(args.file), style=args.style,
                 precision=args.precision)
    elapsed = time.perf_counter() - t0
    _save(out, default, img, args.bit_depth)
    print(out)
    if args.verbose:
        print(f"compiled and rendered {args.size[0]}x{args.size[1]} in {elapsed:.2f} s",
              file=sys.stderr)
    return 0


def _read_shader(path):
    try:
        with open(path, encoding="utf-8") as f:
            source = f.read()
    except UnicodeDecodeError:
        raise UserError(f"{path}: not a text file (GLSL source is UTF-8 text)") from None
    if not source.strip():
        raise UserError(f"{path} is empty: expected a GLSL fragment shader")
    return source


def _shader_program(args, command):
    """``(program, uniforms, textures)`` of ``softgl check`` / ``debug``'s shader file, with
    the inputs ``softgl shader`` would give it."""
    from .shadertoy import host_inputs
    from .compiler import compile_glsl

    if os.path.isdir(args.file):
        raise UserError(f"{args.file} is a folder: softgl {command} takes one fragment shader "
                        "file")
    source = _read_shader(args.file)
    prog = compile_glsl(source, filename=os.path.basename(args.file), style=args.style,
                        precision=args.precision)
    channels = [getattr(args, f"channel{k}") for k in range(4)]
    values, textures = host_inputs(prog, t=args.time, size=args.size, frame=args.frame,
                                   mouse=args.mouse, channels=channels,
                                   uniforms=dict(args.set or []))
    return prog, values, textures


def cmd_check(args):
    prog, values, textures = _shader_program(args, "check")
    report = prog.check(args.size, uniforms=values, textures=textures)
    print(report.format())
    return 0 if report.clean else 1


def _pixel(text):
    try:
        v = [int(x) for x in text.split(",")]
    except ValueError:
        v = []
    if len(v) != 2 or min(v) < 0:
        raise argparse.ArgumentTypeError(f"expected X,Y (whole numbers from 0), got {text!r}")
    return tuple(v)


def _identifier(text):
    import re

    if not re.fullmatch(r"[A-Za-z_]\w*", text):
        raise argparse.ArgumentTypeError(f"expected a GLSL variable name, got {text!r}")
    return text


def cmd_debug(args):
    if (args.pixel is None) == (args.var is None):
        raise UserError("softgl debug takes --pixel X,Y (a trace of one pixel) or --var NAME "
                        "(a variable's final value over the image)",
                        "try 'softgl debug --help'")
    if args.var is not None and args.full:
        raise UserError("--full is for --pixel traces")
    if args.pixel is not None and args.out is not None:
        raise UserError("--out is for --var images; a --pixel trace is printed")
    name = os.path.splitext(os.path.basename(os.path.normpath(args.file)))[0] or "shader"
    if args.var is not None:
        out, default = _out_path(args, f"{name}_{args.var}.png")
        _check_out_path(out, IMAGE_OUTPUTS, default=default)
    prog, values, textures = _shader_program(args, "debug")
    if args.pixel is not None:
        print(prog.trace(args.pixel, args.size, uniforms=values, textures=textures)
              .format(full=args.full))
        return 0
    import numpy as np

    from .compiler.trace import false_colour

    vals, written = prog.final_values(args.var, args.size, uniforms=values, textures=textures)
    img, ranges = false_colour(vals, written)
    n = int(written.sum())
    for j, (lo, hi) in enumerate(ranges):
        comp = f"{args.var}" + (f"[{j}]" if len(ranges) > 1 else "")
        bad = int((written & ~np.isfinite(vals[..., j])).sum())
        print(f"{comp}: {lo:.7g} to {hi:.7g} over {n} written pixels"
              + (f", {bad} NaN or infinite" if bad else ""))
    _save(out, default, img, None)
    print(out)
    return 0


def cmd_bench(args):
    from .bench import run_bench

    # Not recorded for the estimate: a bench run's time is mostly frames.
    if args.glsl is not None:
        from .bench_glsl import AURORA, SCENE, run_glsl_bench, run_scene_bench

        if args.glsl == SCENE:
            run_scene_bench(size=args.size, repeat=args.frames, time_s=args.time,
                            gl=not args.no_gl)
            return 0
        if args.glsl != AURORA and not os.path.isfile(args.glsl):
            raise UserError(f"--glsl: no such file: {args.glsl}",
                            f"'--glsl {AURORA}' times the paper's aurora beside its hand port, "
                            f"'--glsl {SCENE}' the whole frame from the GLSL originals")
        # GLSL errors are ValueErrors: one line, exit 2, as for `softgl shader`
        run_glsl_bench(args.glsl, size=args.size, repeat=args.frames, time_s=args.time,
                       scalar=not args.no_scalar, gl=not args.no_gl)
        return 0
    if args.animate:
        from .bench_animate import run_animate_bench

        with _CompileNotice(record=False):
            run_animate_bench(sizes=[args.size], frames=args.animate, png_level=args.png_level)
        return 0
    with _CompileNotice(record=False):
        run_bench(size=args.size, frames=args.frames, gl=not args.no_gl, still=args.still)
    return 0


def cmd_info(args):
    from .info import info_lines

    if args.builtins:
        from .glsl.builtins import coverage_lines

        for line in coverage_lines():
            print(line)
        return 0
    for line in info_lines():
        print(line)
    return 0


def cmd_warmup(args):
    from .scenes.pipeline import warm_up

    t0 = time.perf_counter()
    with _CompileNotice(args.quiet):
        warm_up()
    print(f"kernels compiled or loaded from the cache in {time.perf_counter() - t0:.1f} s")
    return 0


def cmd_cache_clear(args):
    from .info import clear_cache

    n = clear_cache()
    print(f"removed {n} cached kernel files")
    return 0


def _shader_inputs(sh):
    """The options that give a shader file its inputs (softgl shader, softgl check)."""
    sh.add_argument("--size", type=_size, default=(640, 360), metavar="WxH")
    sh.add_argument("--time", type=_time, default=0.0, help="iTime / u_time in seconds")
    sh.add_argument("--frame", type=_whole(0, 10 ** 6, "the frame"), default=0, help="iFrame")
    sh.add_argument("--mouse", type=_mouse, default=(0.0, 0.0, 0.0, 0.0), metavar="X,Y[,Z,W]",
                    help="iMouse (u_mouse takes X,Y)")
    for k in range(4):
        sh.add_argument(f"--channel{k}", metavar="IMAGE", type=_nonempty("an image file"),
                        help=f"the image bound to iChannel{k}")
    sh.add_argument("--set", type=_set_value, action="append", metavar="NAME=VALUE",
                    help="any other uniform, e.g. --set u_color=1,0.5,0 (repeatable)")
    sh.add_argument("--style", choices=("auto", "glsl", "shadertoy", "book"), default="auto",
                    help="how to read the source (default: tell from it)")
    sh.add_argument("--precision", choices=("highp", "mediump", "spec-minimum"), default="highp",
                    help="mediump: a GLSL ES shader's mediump values in half precision, as a "
                         "phone GPU computes them; spec-minimum: that, and every built-in at the "
                         "least accuracy GLSL ES 3.00 allows (default highp: float32)")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="softgl", description="softgl: a CPU software rasterizer and GLSL shader "
                "emulator rendering 'A Really Cold Place'.",
                epilog="Run 'softgl COMMAND --help' for the options of a command.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    p.commands = sub.choices      # name -> the command's parser

    r = sub.add_parser("render", help="render one frame to PNG (or .npy for the float data)",
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       description="Render one frame of the scene.",
                       epilog="examples:\n  softgl render                  # renders/softgl_1280x720_t1.5.png\n"
                              "  softgl render --size 640x360 --time 3.5 --out frame.png\n"
                              "  softgl render --passes terrain,water,sky --out nosnow.png\n"
                              "  softgl render --out frame.png --bit-depth 16   # 16 bits per channel\n"
                              "  softgl render --out frame.exr   # float32 (also: .tiff --bit-depth 32)\n"
                              "  softgl render --out frame.npy   # float32 RGBA data")
    _scene_args(r)
    r.add_argument("--time", "-t", type=_time, default=1.5, help="scene time in seconds (default 1.5)")
    r.add_argument("--out", "-o", type=_nonempty("a file name"),
                   help=f"output file (.png, .jpg, .tiff, .exr, .npy, ...); default "
                        f"{DEFAULT_FOLDER}/softgl_WxH_tT.png")
    r.add_argument("--bit-depth", type=_bit_depth, default=None, metavar="{8,16,32}",
                   help="bits per channel: 8 (default), 16 (.png, .tiff) or 32, float32 "
                        "(.tiff, .exr; .npy is always float32)")
    r.add_argument("--verbose", "-v", action="store_true", help="print the render time")
    r.add_argument("--quiet", "-q", action="store_true",
                   help="say nothing on stderr, not even that kernels are being compiled")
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
                              "  softgl animate long.mp4 --duration 60 --dask tcp://scheduler:8786\n"
                              "  softgl animate waves.gif --shader waves.glsl --frames 48 --size 320x180")
    a.add_argument("out", type=_nonempty("an output folder, .gif or .mp4"),
                   help="output folder, or a .gif / .mp4 file")
    _scene_args(a)
    a.add_argument("--start", type=_time, default=0.0, help="time of the first frame (default 0)")
    a.add_argument("--fps", type=_fps, default=24.0,
                   help=f"frames per second, {FPS_RANGE[0]:g} to {FPS_RANGE[1]:g} (default 24)")
    g = a.add_mutually_exclusive_group()
    g.add_argument("--duration", type=_duration, default=2.0, help="seconds of animation (default 2)")
    g.add_argument("--frames", type=_whole(1, MAX_FRAMES, "frames"),
                   help=f"number of frames, 1 to {MAX_FRAMES} (instead of --duration)")
    r_ = a.add_mutually_exclusive_group()
    r_.add_argument("--resume", action="store_true",
                    help="keep the frames already written for this same animation and render the rest")
    r_.add_argument("--overwrite", action="store_true",
                    help="discard frames of another animation in the output and start again")
    a.add_argument("--quiet", "-q", action="store_true",
                   help="no progress bar, no word that kernels are being compiled")
    a.add_argument("--png-level", type=_whole(0, 9, "the level"), default=DEFAULT_PNG_LEVEL,
                   metavar="N", help="zlib level of the PNG frames, 0 (fastest) to 9 (smallest); "
                                     f"the pixels are the same (default {DEFAULT_PNG_LEVEL})")
    d = a.add_mutually_exclusive_group()
    d.add_argument("--workers", type=_whole(1, 1024, "workers"), metavar="N",
                   help="render frames in N local processes (dask.distributed LocalCluster)")
    a.add_argument("--connect-timeout", type=_positive_seconds, default=30.0, metavar="S",
                   help="with --dask: give up when the scheduler has not answered in S seconds "
                        "(default 30)")
    d.add_argument("--dask", metavar="ADDRESS", type=_nonempty("a scheduler address"),
                   help="send frames to a running dask scheduler, e.g. tcp://10.0.0.5:8786")
    a.add_argument("--retries", type=_whole(0, 100, "retries"), default=2, metavar="N",
                   help="with --workers/--dask: tries again N times before reporting a frame failed")
    sa = a.add_argument_group("a shader file instead of the scene (as softgl shader)")
    sa.add_argument("--shader", metavar="FILE", type=_nonempty("a shader file"), help="animate this fragment shader (Shadertoy, "
                    "Book of Shaders or plain GLSL): iTime / u_time is the frame's time")
    sa.add_argument("--mouse", type=_mouse, default=(0.0, 0.0, 0.0, 0.0), metavar="X,Y[,Z,W]")
    for k in range(4):
        sa.add_argument(f"--channel{k}", metavar="IMAGE", type=_nonempty("an image file"),
                        help=f"the image bound to iChannel{k}")
    sa.add_argument("--set", type=_set_value, action="append", metavar="NAME=VALUE",
                    help="any other uniform (repeatable)")
    sa.add_argument("--style", choices=("auto", "glsl", "shadertoy", "book"), default="auto")
    a.set_defaults(func=cmd_animate)

    b = sub.add_parser("bench", help="per-pass timings of softgl and llvmpipe side by side",
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog="examples:\n  softgl bench\n  softgl bench --size 640x360 --frames 3 --no-gl\n"
                              "  softgl bench --glsl aurora\n"
                              "  softgl bench --glsl scene --size 640x360\n"
                              "  softgl bench --glsl sea.glsl --size 640x360 --no-scalar\n"
                              "  softgl bench --animate 24")
    b.add_argument("--size", type=_size, default=(1280, 720), metavar="WxH")
    b.add_argument("--frames", type=_whole(1, 1000, "frames"), default=5,
                   help="timed frames per renderer (median reported)")
    b.add_argument("--no-gl", action="store_true", help="skip the llvmpipe reference")
    b.add_argument("--still", action="store_true", help="a still camera (static passes reused)")
    b.add_argument("--glsl", metavar="FILE", default=None,
                   help="time a fragment shader file compiled by softgl (scalar and SoA "
                        "backends) beside llvmpipe running it; 'aurora' for the paper's "
                        "aurora with its hand port; 'scene' for the whole frame from the "
                        "four GLSL originals, pass by pass, beside llvmpipe and the hand ports")
    b.add_argument("--time", type=float, default=3.0, help="with --glsl: the shader's time")
    b.add_argument("--no-scalar", action="store_true",
                   help="with --glsl: skip the slow one-pixel-per-call backend")
    b.add_argument("--animate", type=_whole(1, 1000, "--animate"), default=None, metavar="N",
                   help="frames per second of rendering N frames alone and of softgl animate "
                        "writing them to PNGs, a GIF and an MP4")
    b.add_argument("--png-level", type=_whole(0, 9, "the level"), default=None, metavar="L",
                   help=f"with --animate: the PNG zlib level (default {DEFAULT_PNG_LEVEL})")
    b.set_defaults(func=cmd_bench)

    sh = sub.add_parser("shader", help="render a GLSL fragment shader file (Shadertoy, Book of "
                        "Shaders or plain GLSL)", formatter_class=argparse.RawDescriptionHelpFormatter,
                        epilog="examples:\n  softgl shader sea.glsl --time 3 --size 640x360\n"
                               "  softgl shader sketch.frag --set u_speed=2 --out sketch.npy\n"
                               "  softgl shader tex.glsl --channel0 rock.png --mouse 100,80")
    sh.add_argument("file", type=_nonempty("a shader file or folder"), help="the fragment shader source, or a Shadertoy multi-pass folder "
                    "(common.glsl, buffer_a.glsl ... image.glsl) or JSON manifest: frames 0 to "
                    "--frame run in order at 60 fps, ending at --time")
    _shader_inputs(sh)
    sh.add_argument("--out", "-o", type=_nonempty("a file name"),
                    help=f"output image (.png, ..., .exr, or .npy for the float32 RGBA image); "
                         f"default {DEFAULT_FOLDER}/NAME.png")
    sh.add_argument("--bit-depth", type=_bit_depth, default=None, metavar="{8,16,32}",
                    help="bits per channel: 8 (default), 16 (.png, .tiff) or 32, float32 (.tiff, .exr)")
    sh.add_argument("-v", "--verbose", action="store_true")
    sh.set_defaults(func=cmd_shader)

    ck = sub.add_parser("check", help="render a GLSL fragment shader with undefined-behaviour "
                        "checks and report each line that hit one (exit 1 if any)",
                        formatter_class=argparse.RawDescriptionHelpFormatter,
                        epilog="examples:\n  softgl check sea.glsl --time 3\n"
                               "  softgl check sketch.frag --size 320x180 --set u_speed=2\n\n"
                               "exit status: 0 nothing found, 1 findings, 2 bad input")
    ck.add_argument("file", type=_nonempty("a shader file"), help="the fragment shader source")
    _shader_inputs(ck)
    ck.set_defaults(func=cmd_check)

    dg = sub.add_parser("debug", help="trace what a GLSL fragment shader did at one pixel, or "
                        "picture a variable's final value over the image",
                        formatter_class=argparse.RawDescriptionHelpFormatter,
                        epilog="examples:\n  softgl debug sea.glsl --pixel 120,40 --time 3\n"
                               "  softgl debug sea.glsl --var h --out h.png\n\n"
                               "pixels are in window coordinates: x from the left, y from the "
                               "bottom\n(gl_FragCoord.xy = x + 0.5, y + 0.5)")
    dg.add_argument("file", type=_nonempty("a shader file"), help="the fragment shader source")
    dg.add_argument("--pixel", type=_pixel, metavar="X,Y",
                    help="print every assignment, call and loop pass at this pixel")
    dg.add_argument("--full", action="store_true",
                    help="with --pixel: every loop pass (default: the first and last two)")
    dg.add_argument("--var", metavar="NAME", type=_identifier,
                    help="write a false-colour image of this variable's final value")
    dg.add_argument("--out", "-o", type=_nonempty("a file name"),
                    help=f"with --var: the image (default {DEFAULT_FOLDER}/FILE_NAME.png)")
    _shader_inputs(dg)
    dg.set_defaults(func=cmd_debug)

    i = sub.add_parser("info", help="versions, threads, JIT cache location and state",
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog="examples:\n  softgl info\n  softgl info --builtins")
    i.add_argument("--builtins", action="store_true",
                   help="every GLSL built-in: its kernels, array form and llvmpipe test")
    i.set_defaults(func=cmd_info)
    w = sub.add_parser("warmup", help="compile every kernel ahead (or load it from the cache)")
    w.add_argument("--quiet", "-q", action="store_true", help="no word that kernels are being compiled")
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


_received = None      # the signal that interrupted this run, if any


def _in_ctypes_callback(frame) -> bool:
    """Whether Python code called back from C through ctypes is running (llvmlite's, as
    Numba compiles): an exception raised there is printed and dropped by ctypes."""
    while frame is not None:
        if frame.f_globals.get("__name__", "").startswith("llvmlite."):
            return True
        frame = frame.f_back
    return False


def _terminate(signum, frame):
    # SIGTERM unwinds like Ctrl-C, so every temporary file is removed on the way out; the
    # exit status says which signal it was.
    global _received
    _received = signum
    if _in_ctypes_callback(frame):
        # Raised here it would be lost (the compile, and the run, would go on): the signal
        # is delivered again a moment later, once the callback has returned.
        import _thread

        again = threading.Timer(0.2, _thread.interrupt_main, (signum,))
        again.daemon = True
        again.start()
        return
    raise KeyboardInterrupt


def _one_line(text) -> str:
    return " ".join(line.strip() for line in str(text).strip().splitlines() if line.strip())


def _user_error(message, hint=None) -> int:
    print(f"softgl: error: {_one_line(message)}", file=sys.stderr)
    if hint:
        print(hint, file=sys.stderr)
    return EXIT_USAGE


def main(argv=None) -> int:
    import warnings

    global _received
    _received = None
    # A warning to a user is one line too; restored afterwards, for callers in-process,
    # as is the SIGTERM handler.
    old = warnings.formatwarning
    warnings.formatwarning = _one_line_warning
    try:
        old_term = signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not the main thread (e.g. called from a worker thread)
        old_term = None
    try:
        return _main(argv)
    finally:
        warnings.formatwarning = old
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)


def _main(argv) -> int:
    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(argv)
        if extra:     # said by the command's parser, whose options they are not
            command = parser.commands.get(getattr(args, "command", None), parser)
            command.error(f"unrecognized arguments: {' '.join(extra)}")
    except _ArgError as exc:
        message = str(exc)
        if message.startswith("argument "):       # "argument --size: ..." -> "--size: ..."
            message = message[len("argument "):]
        return _user_error(message, f"try '{exc.prog} --help'")
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return args.func(args)
    except UserError as exc:
        return _user_error(exc, exc.hint)
    except ValueError as exc:
        return _user_error(exc)
    except OSError as exc:
        _user_error(f"{exc.strerror or exc}: {exc.filename or ''}".rstrip(": "))
        return _leave(EXIT_USAGE)
    except ImportError as exc:            # an optional dependency missing
        return _user_error(exc)
    except MemoryError as exc:
        return _user_error(_memory_message(args, exc))
    except KeyboardInterrupt:
        by = " by SIGTERM" if _received == signal.SIGTERM else ""
        print(f"softgl: interrupted{by}; no partial file was left behind", file=sys.stderr)
        return _leave(EXIT_TERMINATED if _received == signal.SIGTERM else EXIT_INTERRUPTED)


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
