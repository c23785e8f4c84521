"""softgl's frames against golden PNGs (made by tests/scenes/golden.py, checked against llvmpipe)."""

import numpy as np
import pytest
from PIL import Image

from softgl.image import save_image, to_uint8
from tests.scenes import golden


@pytest.mark.parametrize("case", sorted(golden.CASES))
def test_frame_matches_golden(case):
    path = golden.GOLDEN / f"{case}.png"
    expected = np.asarray(Image.open(path).convert("RGB"), dtype=np.int16)
    ours = to_uint8(golden.render(case)).astype(np.int16)
    diff = np.abs(ours - expected)
    # 8-bit files: a float difference of a hair can round to one level.
    bad = (diff > 2).any(-1).mean()
    if diff.mean() > 0.25 or bad > 0.002:
        out = golden.GOLDEN / "failures"
        out.mkdir(exist_ok=True)
        save_image(out / f"{case}_ours.png", ours.astype(np.uint8))
        save_image(out / f"{case}_diff.png", np.clip(diff * 16, 0, 255).astype(np.uint8))
        pytest.fail(f"{case}: mean diff {diff.mean():.3f} levels, {bad:.2%} pixels off by > 2; "
                    f"see {out}; if the change was intended, run python tests/scenes/golden.py")
