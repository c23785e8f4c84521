"""Time the terrain and water fragment stages: span (fast) kernels against their one-fragment twins.

    python benchmarks/bench_shading.py [--size 1280x720] [--repeat 7]

Renders one frame of the default scene, then shades its terrain and water
pixels again with each kernel (``method="fast"``: a row's fragments a chunk
at a time in SIMD loops; ``method="reference"``: one fragment at a time)
and prints the median wall time of each, warm-up excluded, with the number
of pixels, the ratio, and whether the two images agree to the bit.  The
terrain is timed for the main view and for the mirrored (reflection) view,
whose shading is masked to where the water samples it.
"""

import argparse
import pathlib
import sys

import numpy as np

try:
    import softgl  # noqa: F401
except ImportError:   # run from a checkout without installing
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
    import softgl  # noqa: F401  (before Numba: it picks the SIMD width)

from softgl.bench import median_ms  # noqa: E402
from softgl.raster import MeshFragments, VisibilityBuffer, rasterize  # noqa: E402
from softgl.scenes import ColdPlace  # noqa: E402
from softgl.scenes.masks import id_range_mask  # noqa: E402
from softgl.scenes.passes import sky_uniforms  # noqa: E402
from softgl.scenes.pipeline import Renderer  # noqa: E402
from softgl.shaders import terrain, water  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", default="1280x720")
    p.add_argument("--repeat", type=int, default=7)
    p.add_argument("--time", type=float, default=1.9, help="scene time of the frame")
    a = p.parse_args(argv)
    w, h = (int(v) for v in a.size.lower().split("x"))
    r = Renderer(ColdPlace(width=w, height=h))
    s = r.scene
    r.render(a.time)           # the frame's visibility buffers and reflection texture
    fi = s.frame_inputs(a.time)
    eye = fi.camera.world_basis()[0]
    eye_m = fi.mirror.world_basis()[0]
    tidx = r._terrain_triangles(fi.camera, eye, fi.under)
    n_main = tidx["main"].shape[0]

    pos = terrain.to_clip(r.terrain_world, fi.view_proj)
    main = MeshFragments.of(r.vis, pos, tidx["main"])
    wpos, wworld = water.water_vertex(r.water_xz, fi.view_proj, fi.t, s.water)
    wfrags = MeshFragments.of(r.vis, wpos, r.water_idx, n_main)
    sky_u = sky_uniforms(fi.camera, fi.t, w / h, s.sky)
    # the mirrored view, rasterized in full and shaded where the water looks
    rx, ry = r.reflection_margin()
    needed = id_range_mask(r.vis.tri_id, n_main, n_main + r.water_idx.shape[0], rx, ry)
    rvis = VisibilityBuffer(w, h)
    mpos = terrain.to_clip(r.terrain_world, fi.mirror_view_proj)
    rasterize(rvis, mpos, tidx["mirror"])
    mirror = MeshFragments.of(rvis, mpos, tidx["mirror"])

    cases = {
        "terrain (main view)": (
            lambda out, m: terrain.shade_terrain(out, main, r.terrain_world, r.terrain_normal,
                                                 r.uv, r.normal_map, s.shading, eye, method=m),
            ((r.vis.tri_id >= 0) & (r.vis.tri_id < n_main)).sum()),
        "terrain (mirrored, masked)": (
            lambda out, m: terrain.shade_terrain(out, mirror, r.terrain_world, r.terrain_normal,
                                                 r.uv, r.normal_map, s.shading, eye_m, needed,
                                                 method=m),
            ((rvis.tri_id >= 0) & needed).sum()),
        "water": (
            lambda out, m: water.shade_water(out, wfrags, wworld, fi.t, r.water_textures,
                                             s.water, eye, s.terrain,
                                             view_proj=fi.view_proj,
                                             mirror_view_proj=fi.mirror_view_proj,
                                             sky=sky_u, method=m),
            (r.vis.tri_id >= n_main).sum()),
    }
    print(f"# fragment stages at {w}x{h}, t={a.time}, median of {a.repeat}")
    print(f"{'stage':28s} {'pixels':>8s} {'reference ms':>13s} {'fast ms':>8s} {'speed-up':>9s}  same bits")
    for name, (run, pixels) in cases.items():
        outs = {}
        ms = {}
        for m in ("reference", "fast"):
            out = np.zeros((h, w, 4), np.float32)
            ms[m] = median_ms(lambda k: run(out, m), a.repeat)
            outs[m] = out
        same = np.array_equal(outs["fast"], outs["reference"])
        print(f"{name:28s} {int(pixels):8d} {ms['reference']:13.1f} {ms['fast']:8.1f} "
              f"{ms['reference'] / ms['fast']:8.1f}x  {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()
