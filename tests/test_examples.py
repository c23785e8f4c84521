"""The examples run as a user would run them, and produce the images they promise."""

import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run(args, cwd):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (ROOT, env.get("PYTHONPATH")) if p)
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=600)


@pytest.mark.parametrize("name, size", [("shadertoy", (480, 270)), ("textured_mesh", (400, 300)),
                                        ("render_to_texture", (320, 240)), ("mesh_file", (400, 300)),
                                        ("wireframe", (400, 300)),
                                        pytest.param("glsl_shader", (320, 180), marks=pytest.mark.gl)])
def test_shader_examples_render(tmp_path, name, size):
    out = tmp_path / f"{name}.png"
    r = _run([os.path.join(ROOT, "examples", f"{name}.py"), str(out)], tmp_path)
    assert r.returncode == 0, r.stderr
    img = np.asarray(Image.open(out).convert("RGB"), np.float64)
    assert img.shape == (size[1], size[0], 3)
    assert img.std() > 10, "the example should draw something, not a flat image"


def test_textured_cube_faces_are_lit_differently(tmp_path):
    out = tmp_path / "cube.png"
    assert _run([os.path.join(ROOT, "examples", "textured_mesh.py"), str(out)], tmp_path).returncode == 0
    img = np.asarray(Image.open(out).convert("RGB"), np.float64)
    # Top (y), right (+x) and left (+z) faces of the cube, light (0.5, 0.8, 0.3):
    # brightness ambient + n.l = 0.95, 0.65 and 0.45 of the texture's colour.
    top, right, left = img[60:80, 190:210].mean(), img[140:160, 270:290].mean(), img[140:160, 110:130].mean()
    assert top > right > left


def test_wireframe_edges_show_on_the_front_and_hide_behind(tmp_path):
    out = tmp_path / "wireframe.png"
    assert _run([os.path.join(ROOT, "examples", "wireframe.py"), str(out)], tmp_path).returncode == 0
    img = np.asarray(Image.open(out).convert("RGB"), np.int64)
    ink = (np.abs(img - [242, 230, 153]).max(axis=2) <= 2).sum()
    red = (np.abs(img - [255, 89, 51]).max(axis=2) <= 2)
    assert ink > 2000                              # the edges over the lit faces
    # the equator's strip, 3 pixels wide: only its front half, below the sphere's centre
    # (the whole loop, drawn without the depth test, reaches row 115 and has 1525 pixels)
    assert 3 * 200 < red.sum() < 1000
    rows = np.flatnonzero(red.any(axis=1))
    assert rows.min() > 140 and rows.max() - rows.min() < 60


def test_property_test_example_passes(tmp_path):
    r = _run(["-m", "pytest", "-q", "-p", "no:cacheprovider",
              os.path.join(ROOT, "examples", "test_shader_math.py")], tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "6 passed" in r.stdout


def test_check_example_finds_both_bugs_and_the_fix_checks_clean(tmp_path):
    out = tmp_path / "check_shader.png"
    r = _run([os.path.join(ROOT, "examples", "check_shader.py"), str(out)], tmp_path)
    assert r.returncode == 0, r.stderr
    assert "sphere.frag: 2 findings in 320x180 pixels" in r.stdout
    assert "line 9: pow(x, y) with x < 0: 12731 pixels" in r.stdout
    # the sqrt bug's pixels, counted here: those outside the unit disc
    x, y = np.meshgrid(np.arange(320, dtype=np.float32) + 0.5,
                       np.arange(180, dtype=np.float32) + 0.5)
    px, py = (2 * x - 320) / np.float32(180), (2 * y - 180) / np.float32(180)
    outside = int((np.float32(1) - (px * px + py * py) < 0).sum())
    assert f"line 16: sqrt(x) with x < 0: {outside} pixels" in r.stdout
    # the two bugs are what makes the buggy render NaN, no more and no less
    assert "NaN pixels in the buggy render: 44883" in r.stdout
    # the trace at the pow finding's example pixel: the highlight's NaN, made in shade()
    assert "sphere.frag: pixel (151, 179)" in r.stdout
    assert "call shade(n=" in r.stdout and "spec = nan  (float)" in r.stdout
    assert "sphere_fixed.frag: no undefined behaviour found" in r.stdout
    img = np.asarray(Image.open(out).convert("RGB"), np.float64)
    assert img.shape == (180, 320, 3) and img.std() > 10
