"""Every CLI command end to end in a subprocess, and every bad input."""

import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SMALL = ["--size", "48x27", "--terrain-resolution", "24", "--water-resolution", "6"]


def run(*args, cwd=None, env=None):
    e = dict(os.environ)
    # The checkout's softgl, whether or not it is installed, from any cwd.
    e["PYTHONPATH"] = os.pathsep.join(p for p in (ROOT, e.get("PYTHONPATH")) if p)
    e.update(env or {})
    return subprocess.run([sys.executable, "-m", "softgl", *args], capture_output=True, text=True,
                          cwd=cwd, env=e, timeout=600)


def test_render_png_and_npy(tmp_path):
    r = run("render", *SMALL, "--time", "2", "--out", str(tmp_path / "f.png"))
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(tmp_path / "f.png")
    assert Image.open(tmp_path / "f.png").size == (48, 27)
    r = run("render", *SMALL, "--out", str(tmp_path / "f.npy"))
    assert r.returncode == 0, r.stderr
    a = np.load(tmp_path / "f.npy")
    assert a.shape == (27, 48, 4) and a.dtype == np.float32


def test_render_bit_depth_16_png_and_float_outputs(tmp_path, capsys):
    """--bit-depth 16 writes a 16-bit RGB PNG (or TIFF) of the frame; .exr and .tiff at 32 bits
    keep its float32 values."""
    import imagecodecs
    import tifffile

    from softgl import cli

    def render(name, *extra):
        assert cli.main(["render", *SMALL, "--time", "2", "-q", "--out", str(tmp_path / name),
                         *extra]) == 0, capsys.readouterr().err
    render("f.npy")
    rgb = np.load(tmp_path / "f.npy")[..., :3]
    render("f.png", "--bit-depth", "16")
    png = (tmp_path / "f.png").read_bytes()
    assert png[24:26] == bytes([16, 2])                      # IHDR: 16-bit RGB
    want16 = np.floor(np.clip(rgb.astype(np.float64), 0, 1) * 65535 + 0.5)
    np.testing.assert_array_equal(imagecodecs.png_decode(png), want16)
    render("f16.tiff", "--bit-depth", "16")
    np.testing.assert_array_equal(tifffile.imread(tmp_path / "f16.tiff"), want16)
    render("f32.tiff", "--bit-depth", "32")
    np.testing.assert_array_equal(tifffile.imread(tmp_path / "f32.tiff"), rgb)
    OpenEXR = pytest.importorskip("OpenEXR")
    render("f.exr")
    with OpenEXR.File(str(tmp_path / "f.exr")) as f:
        np.testing.assert_array_equal(f.channels()["RGB"].pixels, rgb)
    assert capsys.readouterr().err == ""                     # -q: not a word on stderr


def test_render_preset_paper_is_the_apis_paper_frame(tmp_path):
    from softgl import ColdPlace, Renderer
    r = run("render", *SMALL, "--preset", "paper", "--time", "1", "--out", str(tmp_path / "p.npy"))
    assert r.returncode == 0, r.stderr
    scene = ColdPlace(width=48, height=27, terrain_resolution=24, water_resolution=6,
                      preset="paper")
    np.testing.assert_array_equal(np.load(tmp_path / "p.npy"), Renderer(scene).render(1.0))


def test_render_with_no_out_prints_the_file_name(tmp_path):
    r = run("render", *SMALL, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    name = r.stdout.strip()
    # into renders/ (made for it), which .gitignore covers, never the current folder itself
    assert name == os.path.join("renders", "softgl_48x27_t1.5.png") and (tmp_path / name).exists()
    assert os.listdir(tmp_path) == ["renders"]


def test_animate_folder_gif_mp4_and_resume(tmp_path):
    r = run("animate", str(tmp_path / "frames"), *SMALL, "--frames", "3", "--fps", "6", "-q")
    assert r.returncode == 0, r.stderr
    names = sorted(os.listdir(tmp_path / "frames"))
    assert names == [".softgl-animation.json", ".softgl-digests",
                     "frame_00000.png", "frame_00001.png", "frame_00002.png"]
    # Resume: a corrupt frame is redone, good ones are kept untouched.
    (tmp_path / "frames" / "frame_00001.png").write_bytes(b"truncated")
    before = os.stat(tmp_path / "frames" / "frame_00000.png").st_mtime_ns
    r = run("animate", str(tmp_path / "frames"), *SMALL, "--frames", "3", "--fps", "6", "-q", "--resume")
    assert r.returncode == 0, r.stderr
    assert Image.open(tmp_path / "frames" / "frame_00001.png").size == (48, 27)
    assert os.stat(tmp_path / "frames" / "frame_00000.png").st_mtime_ns == before
    for name in ("a.gif", "a.mp4"):
        size = ["--size", "48x28"] if name.endswith("mp4") else []
        r = run("animate", str(tmp_path / name), *SMALL, *size, "--frames", "3", "--fps", "6", "-q")
        assert r.returncode == 0, r.stderr
        assert (tmp_path / name).stat().st_size > 100
    assert sorted(os.listdir(tmp_path)) == ["a.gif", "a.mp4", "frames"]


def test_info_warmup_and_cache_clear(tmp_path):
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    r = run("info", env=env)
    assert r.returncode == 0, r.stderr
    assert "JIT cache" in r.stdout and "empty" in r.stdout and "numba" in r.stdout
    r = run("warmup", env=env)
    assert r.returncode == 0, r.stderr
    # a cold cache says so, in one line (stderr is not a terminal here: no progress line)
    notice = [x for x in r.stderr.splitlines() if "compiling kernels once" in x]
    assert len(notice) == 1 and "\r" not in r.stderr, r.stderr
    assert notice[0].startswith("softgl: compiling kernels once, about ")
    assert notice[0].endswith(" s; later runs start in about a second")
    assert float((tmp_path / "cache" / "softgl-compile-seconds").read_text()) > 0.5  # next estimate
    r = run("warmup", env=env)                       # warm: silent
    assert r.returncode == 0 and "compiling" not in r.stderr, r.stderr
    r = run("info", env=env)
    assert "warm" in r.stdout
    r = run("cache-clear", env=env)
    assert r.returncode == 0 and "removed" in r.stdout
    assert "empty" in run("info", env=env).stdout


def test_bench_prints_a_table():
    r = run("bench", "--size", "64x36", "--frames", "1", "--no-gl")
    assert r.returncode == 0, r.stderr
    assert "softgl ms" in r.stdout and "frame" in r.stdout


@pytest.mark.parametrize("cmd", ["render", "animate", "bench", "shader", "info", "warmup", "cache-clear"])
def test_help(cmd):
    r = run(cmd, "--help")
    assert r.returncode == 0 and "usage: softgl" in r.stdout


@pytest.mark.parametrize("args, msg", [
    (["render", "--passes", "terrain,clouds"], "unknown pass 'clouds'"),
    (["render", "--size", "0x10"], "at least 1x1"),
    (["render", "--size=-4x10"], "at least 1x1"),
    (["render", "--size", "big"], "size must look like"),
    (["render", "--size", "99999x99999"], "too large"),
    (["render", "--time", "nan"], "finite"),
    (["render", "--time", "inf"], "finite"),
    (["render", "--height-map", "NOFILE.png"], "no such file"),
    (["render", "--out", "/nonexistent-dir/x.png"], "does not exist"),
    (["render", "--out", "x.xyz"], "unsupported output type"),
    (["animate", "x.gif", "--frames", "0"], "frames must lie in [1, 1000000]"),
    (["animate", "x.gif", "--fps", "-2"], "fps must lie in [0.001, 10000]"),
    (["animate", "x.gif", "--fps", "1e-300"], "fps must lie in [0.001, 10000]"),
    (["animate", "x.gif", "--frames", "10000000000"], "frames must lie in [1, 1000000]"),
    (["animate", "x.gif", "--duration", "1e300"], "at most 1000000 frames"),
    (["animate", "x.gif", "--duration", "inf"], "finite"),
    (["animate", "x.gif", "--duration", "-1"], "the duration must be positive"),
    (["animate", "x.gif", "--duration", "0"], "the duration must be positive"),
    (["animate", "x.gif", "--duration", "0.001"], "less than one frame"),
    (["render", "--passes", ""], "name at least one pass"),
    (["render", "--out", "."], "is a folder; --out takes a file name"),
    (["render", "--out", "x.jpg", "--bit-depth", "16"], "cannot write .jpg at 16 bits"),
    (["animate", "x", "--resume", "--overwrite"], "not allowed with argument"),
    (["animate", "x.gif", "--start", "1e39"], "time must lie in [-1e+06, 1e+06] seconds"),
    (["render", "--time", "1e39"], "time must lie in [-1e+06, 1e+06] seconds"),
    (["render", "--time=-1e39"], "time must lie in [-1e+06, 1e+06] seconds"),
    (["animate", "x.gif", "--start", "999999", "--frames", "100"], "the last frame's time"),
    (["render", "--preset", "photo"], "invalid choice"),
    (["render", "--seed", "99999999999999999999999"], "seed must lie in [0, 4294967295]"),
    (["render", "--seed", "-1"], "seed must lie in [0, 4294967295]"),
    (["animate", "/nonexistent-dir/clip.mp4"], "does not exist"),
    (["frobnicate"], "invalid choice"),
])
def test_bad_input_gets_one_line_and_exit_2(tmp_path, args, msg):
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and "usage:" not in r.stderr
    assert msg in r.stderr, r.stderr
    lines = r.stderr.strip().splitlines()
    assert lines[0].startswith("softgl: error: ") and len(lines) <= 2, r.stderr
    assert len(lines) == 1 or lines[1].startswith("try 'softgl"), r.stderr
    assert os.listdir(tmp_path) == []  # nothing written, not even a partial file


def test_out_of_memory_is_one_line_saying_what_the_request_needs(tmp_path, monkeypatch, capsys):
    """MemoryError anywhere in a command (here: building the renderer) is a one-line error."""
    import softgl.scenes.pipeline as pipeline
    from softgl import cli, info

    monkeypatch.setattr(info, "kernels_cached", lambda: True)    # no compile notice line

    def no_memory(*a, **k):
        raise MemoryError("Unable to allocate 1.00 GiB for an array with shape (8192, 8192, 4)")
    monkeypatch.setattr(pipeline, "Renderer", no_memory)
    code = cli.main(["render", "--size", "8192x8192", "--out", str(tmp_path / "o.png")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "out of memory rendering 8192x8192" in err and "6,400 MiB" in err
    assert os.listdir(tmp_path) == []


def test_unreadable_height_map(tmp_path):
    bad = tmp_path / "h.png"
    bad.write_bytes(b"\x89PNG garbage")
    r = run("render", "--height-map", str(bad), "--out", str(tmp_path / "o.png"))
    assert r.returncode == 2 and "not a readable image" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "o.png").exists()


# ------------------------------------------- one line for every user error, per command

ARGPARSE_ERRORS = [
    # (argv, the command whose --help the hint names, what the line says)
    (["render", "--size", "0x0"], "render", "--size: size must be at least 1x1, got '0x0'"),
    (["render", "--size", "abc"], "render", "size must look like 1280x720"),
    (["render", "--size", "-5x10"], "render", "size must be at least 1x1, got '-5x10'"),
    (["render", "--eye", "-4,1"], "render", "expected three numbers"),
    (["render", "--time", "nan"], "render", "--time/-t: expected a finite number, got 'nan'"),
    (["render", "--snow", "bogus"], "render", "--snow: invalid choice: 'bogus'"),
    (["render", "--passes", ""], "render", "--passes: name at least one pass of reflection,"),
    (["render", "--passes", " , "], "render", "name at least one pass"),
    (["render", "--out", ""], "render", "expected a file name, got an empty string"),
    (["render", "--height-map", ""], "render", "expected an image file, got an empty string"),
    (["render", "--bit-depth", "12"], "render", "bits per sample are 8, 16 or 32"),
    (["render", "--terrain-resolution", "1"], "render", "vertices per side must lie in [2, 4096]"),
    (["render", "--bogus"], "render", "unrecognized arguments: --bogus"),
    (["animate", "x.gif", "--fps", "nan"], "animate", "--fps: expected a finite number"),
    (["animate", "x.gif", "--fps", "0"], "animate", "fps must lie in [0.001, 10000]"),
    (["animate", "x.gif", "--frames", "0"], "animate", "--frames: frames must lie in [1, 1000000]"),
    (["animate", "x.gif", "--workers", "0"], "animate", "--workers: workers must lie in [1, 1024]"),
    (["animate", "x.gif", "--retries", "-1"], "animate", "retries must lie in [0, 100]"),
    (["animate", "x.gif", "--duration", "0"], "animate", "the duration must be positive seconds"),
    (["animate", "x.gif", "--shader", ""], "animate", "expected a shader file"),
    (["animate", "", "--frames", "1"], "animate", "expected an output folder"),
    (["animate"], "animate", "the following arguments are required: out"),
    (["bench", "--frames", "0"], "bench", "frames must lie in [1, 1000]"),
    (["shader"], "shader", "the following arguments are required: file"),
    (["shader", ""], "shader", "expected a shader file or folder"),
    (["shader", "x.glsl", "--set", "novalue"], "shader", "expected NAME=VALUE"),
    (["shader", "x.glsl", "--frame", "-1"], "shader", "the frame must lie in [0, 1000000]"),
    (["info", "--nope"], "info", "unrecognized arguments: --nope"),
    (["frobnicate"], None, "COMMAND: invalid choice: 'frobnicate'"),
]


@pytest.mark.parametrize("argv, command, msg", ARGPARSE_ERRORS,
                         ids=[" ".join(a) or "(empty)" for a, _, _ in ARGPARSE_ERRORS])
def test_argparse_errors_are_one_line_and_a_hint_from_their_command(argv, command, msg, capsys,
                                                                    tmp_path, monkeypatch):
    from softgl import cli

    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == 2
    out, err = capsys.readouterr()
    assert out == ""
    line, hint = err.splitlines()
    assert line.startswith("softgl: error: ") and msg in line, err
    assert hint == f"try 'softgl {command} --help'" if command else hint == "try 'softgl --help'"
    assert os.listdir(tmp_path) == []


def test_errors_found_after_parsing_are_one_line(tmp_path, capsys, monkeypatch):
    from softgl import cli

    monkeypatch.chdir(tmp_path)
    cases = [
        (["animate", "x.gif", "--duration", "0.01", "--fps", "24"],
         "--duration 0.01 at 24 fps is less than one frame (0.24); give at least 0.0208 s, or --frames N"),
        (["render", "--out", str(tmp_path)], f"{tmp_path} is a folder; --out takes a file name"),
        (["render", "--out", "x.exr", "--bit-depth", "16"], "x.exr: cannot write .exr at 16 bits"),
        (["render", "--out", "/nonexistent-dir/x.png"], "output folder does not exist: /nonexistent-dir"),
    ]
    for argv, msg in cases:
        assert cli.main(argv) == 2, argv
        err = capsys.readouterr().err
        lines = err.splitlines()
        assert lines[0].startswith("softgl: error: ") and msg in lines[0], err
        assert len(lines) == 1 or lines[1].startswith("try 'softgl "), err
    assert os.listdir(tmp_path) == []


def test_write_errors_name_the_users_path(tmp_path, capsys):
    """The save failing (here /proc, which holds no new files) names -o's path, not a temporary."""
    from softgl import cli

    code = cli.main(["render", *SMALL, "-q", "--out", "/proc/x.png"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert "/proc" in err and "partial" not in err and "/proc/." not in err, err


def test_missing_dask_is_one_line_with_the_hint_once(tmp_path, capsys, monkeypatch):
    from softgl import cli

    monkeypatch.setitem(sys.modules, "distributed", None)       # import distributed fails
    code = cli.main(["animate", str(tmp_path / "a.gif"), *SMALL, "--frames", "2", "--workers", "2"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert err.count("softgl[distributed]") == 1 and "--workers and --dask need" in err
    assert os.listdir(tmp_path) == []                            # no frame folder begun


def test_resume_of_a_finished_video_is_an_error(tmp_path, capsys):
    from softgl import cli

    gif = str(tmp_path / "a.gif")
    assert cli.main(["animate", gif, *SMALL, "--frames", "2", "-q"]) == 0
    capsys.readouterr()
    before = os.stat(gif).st_mtime_ns
    assert cli.main(["animate", gif, *SMALL, "--frames", "2", "-q", "--resume"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"softgl: error: --resume: {gif} is finished, so nothing is left to resume")
    assert os.stat(gif).st_mtime_ns == before and os.listdir(tmp_path) == ["a.gif"]


# ------------------------------------------------------------ signals: 130 and 143

def _run_command(monkeypatch, body):
    """cli.main on a command whose work is ``body()``; returns (exit status, stderr)."""
    import signal as _signal

    from softgl import cli

    monkeypatch.setattr(cli, "cmd_info", lambda args: body() or 0)
    before = _signal.getsignal(_signal.SIGTERM)
    code = cli.main(["info"])
    assert _signal.getsignal(_signal.SIGTERM) == before      # the caller's handler is back
    return code


def _sleep(seconds):
    import time

    t0 = time.monotonic()
    while time.monotonic() - t0 < seconds:
        time.sleep(0.01)


@pytest.mark.parametrize("sig, code, says", [("SIGINT", 130, "interrupted;"),
                                              ("SIGTERM", 143, "interrupted by SIGTERM;")])
def test_sigint_exits_130_and_sigterm_143(monkeypatch, capsys, sig, code, says):
    import signal as _signal

    def body():
        os.kill(os.getpid(), getattr(_signal, sig))
        _sleep(5)
        raise AssertionError("the signal did not interrupt the command")
    assert _run_command(monkeypatch, body) == code
    err = capsys.readouterr().err
    assert err == f"softgl: {says} no partial file was left behind\n"


def test_sigterm_inside_a_ctypes_callback_is_delivered_after_it(monkeypatch, capsys):
    """A KeyboardInterrupt raised in Python code that C called through ctypes (llvmlite's
    callbacks while Numba compiles) is printed and dropped by ctypes: SIGTERM waits for the
    callback to return, then ends the command."""
    import signal as _signal
    import time

    done = []
    callback = {"__name__": "llvmlite.binding.fake", "os": os, "_signal": _signal, "_sleep": _sleep,
                "done": done}
    exec("def callback():\n    os.kill(os.getpid(), _signal.SIGTERM)\n    _sleep(0.5)\n"
         "    done.append(True)\n", callback)
    t0 = time.monotonic()

    def body():
        callback["callback"]()
        _sleep(5)
        raise AssertionError("SIGTERM was lost")
    assert _run_command(monkeypatch, body) == 143
    assert done == [True] and time.monotonic() - t0 < 3
    assert "interrupted by SIGTERM" in capsys.readouterr().err


def test_sigterm_during_animate_exits_143(tmp_path):
    import signal as _signal
    import time

    e = dict(os.environ)
    e["PYTHONPATH"] = os.pathsep.join(p for p in (ROOT, e.get("PYTHONPATH")) if p)
    folder = tmp_path / "frames"
    proc = subprocess.Popen([sys.executable, "-m", "softgl", "animate", str(folder), *SMALL,
                             "--frames", "500", "-q"], env=e, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while not list(folder.glob("frame_*.png")) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    proc.send_signal(_signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 143, err
    assert err.strip().splitlines()[-1] == "softgl: interrupted by SIGTERM; no partial file was left behind"
    assert not [n for n in os.listdir(folder) if "partial" in n]


# ---------------------------------------------------------- the first run's notice

class _Terminal:
    def __init__(self, tty):
        self.tty, self.text = tty, ""

    def isatty(self):
        return self.tty

    def write(self, s):
        self.text += s

    def flush(self):
        pass


@pytest.mark.parametrize("tty", [False, True])
def test_compile_notice_is_one_line_and_a_progress_line_on_a_terminal(tty, monkeypatch):
    import time

    from softgl import cli, info

    monkeypatch.setattr(info, "compile_estimate", lambda: 25.0)
    recorded = []
    monkeypatch.setattr(info, "record_compile_time", recorded.append)
    stream = _Terminal(tty)
    with cli._CompileNotice(stream=stream, cold=True) as notice:
        assert notice.active
        time.sleep(0.6)
    first, _, rest = stream.text.partition("\n")
    assert first == "softgl: compiling kernels once, about 25 s; later runs start in about a second"
    if tty:
        assert "\r  compiling [" in rest and "s of about 25 s" in rest and rest.endswith("\r\033[K")
    else:
        assert rest == ""
    assert len(recorded) == 1 and 0.5 < recorded[0] < 5
    for quiet, cold in ((True, True), (False, False)):     # --quiet, or a warm cache: nothing
        stream = _Terminal(tty)
        with cli._CompileNotice(quiet=quiet, stream=stream, cold=cold):
            pass
        assert stream.text == ""


def test_render_says_it_compiles_when_the_cache_is_cold(tmp_path, monkeypatch, capsys):
    from softgl import cli, info

    monkeypatch.setattr(info, "kernels_cached", lambda: False)
    monkeypatch.setattr(info, "_record_path", lambda: tmp_path / "record")
    (tmp_path / "record").write_text("42.0\n")           # what the last cold run measured
    assert cli.main(["render", *SMALL, "--out", str(tmp_path / "a.png")]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == ["softgl: compiling kernels once, about 42 s; later runs start in about a second"]
    # rewritten with this run's time (0.0 with a warm cache), for the next estimate
    assert float((tmp_path / "record").read_text()) != 42.0
    assert cli.main(["render", *SMALL, "-q", "--out", str(tmp_path / "b.png")]) == 0
    assert capsys.readouterr().err == ""
