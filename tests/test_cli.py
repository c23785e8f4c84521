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
    assert name == "softgl_48x27_t1.5.png" and (tmp_path / name).exists()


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
    r = run("info", env=env)
    assert "warm" in r.stdout
    r = run("cache-clear", env=env)
    assert r.returncode == 0 and "removed" in r.stdout
    assert "empty" in run("info", env=env).stdout


def test_bench_prints_a_table():
    r = run("bench", "--size", "64x36", "--frames", "1", "--no-gl")
    assert r.returncode == 0, r.stderr
    assert "softgl ms" in r.stdout and "frame" in r.stdout


@pytest.mark.parametrize("cmd", ["render", "animate", "bench", "info", "warmup", "cache-clear"])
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
    (["animate", "x.gif", "--frames", "0"], "--frames must lie in [1, 1000000]"),
    (["animate", "x.gif", "--fps", "-2"], "fps must lie in [0.001, 10000]"),
    (["animate", "x.gif", "--fps", "1e-300"], "fps must lie in [0.001, 10000]"),
    (["animate", "x.gif", "--frames", "10000000000"], "--frames must lie in [1, 1000000]"),
    (["animate", "x.gif", "--duration", "1e300"], "at most 1000000 frames"),
    (["animate", "x.gif", "--duration", "inf"], "finite"),
    (["animate", "x.gif", "--duration", "-1"], "--duration must be positive"),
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
    assert "Traceback" not in r.stderr
    assert msg in r.stderr, r.stderr
    assert os.listdir(tmp_path) == []  # nothing written, not even a partial file


def test_out_of_memory_is_one_line_saying_what_the_request_needs(tmp_path, monkeypatch, capsys):
    """MemoryError anywhere in a command (here: building the renderer) is a one-line error."""
    import softgl.scenes.pipeline as pipeline
    from softgl import cli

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
