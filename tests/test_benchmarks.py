"""The benchmark scripts still run (on tiny frames; their timings are not checked)."""

import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_bench_shading_runs_and_the_span_kernels_match_their_twins():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_shading.py"),
                          "--size", "96x54", "--repeat", "1"],
                         capture_output=True, text=True, check=True, cwd=ROOT).stdout
    rows = [line for line in out.splitlines() if line.startswith(("terrain", "water"))]
    assert len(rows) == 3
    assert all(line.rstrip().endswith("yes") for line in rows), out


def test_bench_still_runs_and_the_kept_layers_give_the_same_bits():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_still.py"),
                          "--size", "96x54", "--frames", "3"],
                         capture_output=True, text=True, check=True, cwd=ROOT).stdout
    assert "same bits: yes" in out, out


def test_bench_animate_runs_and_prints_every_format():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_animate.py"),
                          "--size", "48x28", "--frames", "2", "--rounds", "1"],
                         capture_output=True, text=True, check=True, cwd=ROOT).stdout
    rows = [line.split() for line in out.splitlines() if line.strip().startswith("48x28")]
    assert [r[1] for r in rows] == ["render", "png", "gif", "mp4"], out
    assert all(float(r[2]) > 0 for r in rows), out


def test_bench_discard_runs_and_hidden_leaves_leave_the_wall():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_discard.py"),
                          "--size", "160x96", "--repeat", "1", "--leaves", "6", "--no-gl"],
                         capture_output=True, text=True, check=True, cwd=ROOT).stdout
    rows = [line.split() for line in out.splitlines()
            if line.startswith(("hidden", "in front")) and "image" not in line]
    assert len(rows) == 2 and all(float(r[-1]) > 0 for r in rows), out
    assert "hidden leaves leave the wall's image: yes" in out, out


def test_bench_lines_runs_every_case():
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "bench_lines.py"),
                          "--size", "96x54", "--repeat", "1", "--no-gl"],
                         capture_output=True, text=True, check=True, cwd=ROOT).stdout
    rows = [line.split() for line in out.splitlines()
            if line.startswith(("wireframe", "scatter"))]
    assert len(rows) == 3 and all(float(r[-1]) > 0 for r in rows), out
