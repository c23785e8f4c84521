"""``kill -9`` in the middle of ``softgl animate``: nothing lost, nothing half-written.

SIGKILL cannot be caught, so no clean-up runs: what must hold comes from
writing every frame to a temporary name and renaming it into place.  After
each kill only complete frames exist under final names (temporary files
may remain); the next run with ``--resume`` removes the temporary files,
keeps the complete frames untouched and renders only the missing ones.
The run is killed twice (once in the first run, once while resuming)
before a last ``--resume`` completes it.
"""

import os
import re
import signal
import subprocess
import sys
import time

import pytest

from softgl.animate import DIGESTS_NAME, RECORD_NAME, frame_ok

RECORD = (RECORD_NAME, DIGESTS_NAME)

from .common import subprocess_env

W, H = 48, 27
ARGS = ["--size", f"{W}x{H}", "--terrain-resolution", "24", "--water-resolution", "6", "-q"]
FRAMES = 120
FINAL = re.compile(r"^frame_\d{5}\.png$")


def _start(folder, *extra):
    return subprocess.Popen([sys.executable, "-m", "softgl", "animate", str(folder), "--frames",
                             str(FRAMES), *ARGS, *extra], env=subprocess_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _finals(folder):
    return sorted(n for n in os.listdir(folder) if FINAL.match(n)) if folder.exists() else []


def _kill_after(folder, proc, more, timeout=300):
    """SIGKILL ``proc`` once ``more`` frames beyond those on disk now have appeared.

    Then, for up to a second, it waits for a temporary file to show up, so
    that the kill lands in the middle of a write as often as possible.
    """
    target = len(_finals(folder)) + more
    t0 = time.time()
    while len(_finals(folder)) < target:
        if proc.poll() is not None:
            pytest.fail(f"animate ended before it could be killed: {proc.stderr.read()}")
        if time.time() - t0 > timeout:
            proc.kill()
            pytest.fail("no frames appeared")
        time.sleep(0.002)
    t1 = time.time()
    while time.time() - t1 < 1.0 and not any(".partial" in n for n in os.listdir(folder)):
        pass
    os.kill(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL


def _check_after_kill(folder):
    """Every file under a final name is a complete frame; anything else is a temporary file."""
    names = os.listdir(folder)
    finals = [n for n in names if FINAL.match(n)]
    others = [n for n in names if not FINAL.match(n)]
    assert finals
    for n in finals:
        assert frame_ok(os.path.join(folder, n), W, H), f"{n} is not a complete frame"
    for n in others:   # the animation's record, or a temporary file
        assert n in RECORD or (n.startswith(".") and ".partial" in n), f"unexpected file {n}"
    return {n: os.stat(os.path.join(folder, n)).st_mtime_ns for n in finals}, \
        [n for n in others if ".partial" in n]


def test_sigkill_leaves_only_complete_frames_and_resume_completes(tmp_path):
    folder = tmp_path / "frames"
    kept = {}
    partials_seen = 0
    for run, extra in enumerate([(), ("--resume",)]):
        _kill_after(folder, _start(folder, *extra), 3)
        done, partials = _check_after_kill(folder)
        partials_seen += len(partials)
        # frames that were complete before this run were not rewritten by it
        for name, mtime in kept.items():
            assert done[name] == mtime, f"{name} was rendered again"
        kept = done
        assert 3 * (run + 1) <= len(done) < FRAMES
    # a temporary file as a kill in mid-write leaves it, in case neither kill hit one
    (folder / ".frame_00119.x1y2z3.partial.png").write_bytes(b"\x89PNG\r\n\x1a\n half")
    proc = _start(folder, "--resume")
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    names = sorted(n for n in os.listdir(folder) if n not in RECORD)
    assert names == [f"frame_{i:05d}.png" for i in range(FRAMES)], "temporary files left"
    for name in names:
        assert frame_ok(os.path.join(folder, name), W, H)
    for name, mtime in kept.items():
        assert os.stat(folder / name).st_mtime_ns == mtime, f"{name} was rendered again"
    print(f"killed twice; {len(kept)} frames survived; {partials_seen} temporary files "
          "caught mid-write and removed by --resume")
