"""Regenerate the pictures in the README (docs/images/*.png).

    python docs/make_images.py
"""

import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from softgl import Camera, ColdPlace, Renderer, save_image  # noqa: E402
from softgl.shaders.terrain import TerrainShading  # noqa: E402

OUT = os.path.join(ROOT, "docs", "images")


def grid(images, cols):
    h, w = images[0].shape[:2]
    rows = (len(images) + cols - 1) // cols
    canvas = np.zeros((rows * h + (rows - 1) * 4, cols * w + (cols - 1) * 4, 3), np.float32)
    canvas[:] = 1.0
    for i, im in enumerate(images):
        r, c = divmod(i, cols)
        canvas[r * (h + 4):r * (h + 4) + h, c * (w + 4):c * (w + 4) + w] = im[..., :3]
    return canvas


def main():
    os.makedirs(OUT, exist_ok=True)
    t = 2.0
    frame = Renderer(ColdPlace(width=640, height=360)).render(t)
    save_image(os.path.join(OUT, "frame.png"), frame[..., :3])

    effects = []
    for passes in (("terrain",), ("reflection", "refraction", "terrain", "water", "sky"),
                   ("sky",), ("reflection", "refraction", "terrain", "water", "sky", "snow")):
        effects.append(Renderer(ColdPlace(width=320, height=180, passes=passes)).render(t))
    save_image(os.path.join(OUT, "effects.png"), grid(effects, 2))

    # The paper's Figure 1: the normal map and its effect on the lit terrain.
    close = Camera(eye=(6.0, 3.2, 2.0), target=(2.0, 1.6, -4.0), fov_y=40.0)
    flat = ColdPlace(width=320, height=240, camera=close, passes=("terrain",),
                     shading=TerrainShading(bump=0.0))
    bumped = ColdPlace(width=320, height=240, camera=close, passes=("terrain",),
                       shading=TerrainShading(bump=1.0))
    nm = flat.normal_image
    nm_tile = np.asarray(np.tile(nm, (2, 2, 1))[:240, :320], np.float32)
    save_image(os.path.join(OUT, "normal_map.png"),
               grid([nm_tile, Renderer(flat).render(t), Renderer(bumped).render(t)], 3))

    # The paper preset next to softgl's default look, the same frame.
    presets = [Renderer(ColdPlace(width=320, height=180, preset=p)).render(t)
               for p in ("paper", "default")]
    save_image(os.path.join(OUT, "presets.png"), grid(presets, 2))

    # Refraction: looking down into the shallows, the lake bed through the
    # water (left), and the same view without the refraction pass (right).
    down = Camera(eye=(3.0, 1.6, 7.0), target=(1.0, -0.6, 3.0), fov_y=50.0)
    views = [Renderer(ColdPlace(width=320, height=180, camera=down, passes=ps)).render(t)
             for ps in (("reflection", "refraction", "terrain", "water", "sky"),
                        ("reflection", "terrain", "water", "sky"))]
    save_image(os.path.join(OUT, "refraction.png"), grid(views, 2))
    print(f"wrote {OUT}/frame.png, effects.png, normal_map.png, presets.png, refraction.png")


if __name__ == "__main__":
    main()
