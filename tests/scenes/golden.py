"""Golden frames: small renders of the scene, checked against llvmpipe when made.

Regenerate after an intended change to the scene (from the repository root)::

    python tests/scenes/golden.py

which renders each case with softgl *and* with the GLSL originals on Mesa
llvmpipe, refuses to write a golden frame unless the two agree (mean
absolute error <= 1/255, PSNR >= 40 dB), and writes ``tests/golden/*.png``.
So a golden frame is never just softgl's own output: it was checked
against the GLSL reference first.
"""

from __future__ import annotations

import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden"
SIZE = (96, 54)
CASES = {
    "frame_t0": dict(t=0.0),
    "frame_t2": dict(t=2.0),
    "frame_t5": dict(t=5.0),
}


def scene():
    from softgl.scenes import ColdPlace

    return ColdPlace(width=SIZE[0], height=SIZE[1], terrain_resolution=128)


def render(case):
    from softgl.scenes.pipeline import Renderer

    return Renderer(scene()).render(CASES[case]["t"])[..., :3]


def main() -> int:
    sys.path.insert(0, str(ROOT))
    from softgl.image import save_image
    from softgl.reference import open_reference
    from softgl.reference.scene import GLColdPlace
    from tests.conftest import image_report

    ref = GLColdPlace(open_reference(), scene())
    GOLDEN.mkdir(exist_ok=True)
    for case, spec in CASES.items():
        ours = render(case)
        theirs = ref.render(spec["t"])[..., :3]
        mae, _, psnr = image_report(case, ours, theirs)
        if mae > 1 / 255 or psnr < 40:
            print(f"{case}: softgl and llvmpipe disagree; golden frame not written")
            return 1
        save_image(GOLDEN / f"{case}.png", ours)
        print(f"wrote {GOLDEN / (case + '.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
