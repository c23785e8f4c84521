"""Multisampling: framebuffers of 2, 4 or 8 samples per pixel, and their resolve.

A :class:`MultisampleFramebuffer` is GL's multisample FBO: per sample a
colour, a depth and (optionally) a stencil value.  :func:`softgl.raster.draw`
and :func:`softgl.raster.shade_fullscreen` draw into it as GL does without
sample shading:

* **coverage per sample**: a sample is covered when its position lies
  inside the primitive, by the triangles' fill rule (the same edge
  equations, moved to the sample in exact fixed point);
* **the fragment is shaded at the pixel centre** (GL's default, non-centroid
  interpolation), whichever samples it covers, and its colour goes to each
  covered sample;
* **depth and stencil per sample**: the depth is the primitive's at the
  sample position; the depth and stencil tests, the stencil operations and
  blending run per sample.

Sample positions (in a pixel, from its lower left corner, GL window
coordinates) are GL's standard ones, as Direct3D defines them and llvmpipe
uses for its 4 samples (:data:`SAMPLE_POSITIONS`).  With multisampling GL
rasterizes a line segment as a rectangle of the (unrounded) line width
centred on it (GL 3.3 section 3.5.4), not by the diamond-exit rule, and a
point as its square; both are drawn as two triangles.

:meth:`MultisampleFramebuffer.resolve` is glBlitFramebuffer's resolve: the
mean of each pixel's samples, into a single-sample
:class:`softgl.framebuffer.Framebuffer` (or a given one).

This first version draws the primitive once per sample, each time with
the edges and depth moved to that sample: the fragment function runs at
the pixel centre each time and gives the same colour, so the image is
GL's, at the cost of shading each covered pixel once per sample.
"""

from __future__ import annotations

import threading

import numpy as np

from ..buffers import check_size
from ..framebuffer import Locked, clear_attachments
from .primitives import quad_triangles
from .setup import SUBPIXEL_SCALE

#: GL's standard sample positions, (x, y) in [0, 1) from a pixel's lower left corner.
SAMPLE_POSITIONS = {
    1: ((0.5, 0.5),),
    2: ((0.75, 0.75), (0.25, 0.25)),
    4: ((0.375, 0.125), (0.875, 0.375), (0.125, 0.625), (0.625, 0.875)),
    8: ((0.5625, 0.3125), (0.4375, 0.6875), (0.8125, 0.5625), (0.3125, 0.1875),
        (0.1875, 0.8125), (0.0625, 0.4375), (0.6875, 0.9375), (0.9375, 0.0625)),
}


def sample_offsets(samples):
    """Each sample's offset from the pixel centre in fixed point (whole 1/256 pixels)."""
    return [(int(round((x - 0.5) * SUBPIXEL_SCALE)), int(round((y - 0.5) * SUBPIXEL_SCALE)))
            for x, y in SAMPLE_POSITIONS[samples]]


def _check_samples(samples):
    if isinstance(samples, (bool, np.bool_)) or not isinstance(samples, (int, np.integer)) \
            or int(samples) not in SAMPLE_POSITIONS:
        raise ValueError(f"samples must be one of {sorted(SAMPLE_POSITIONS)}, got {samples!r}")
    return int(samples)


class SamplePlane:
    """One sample of every pixel of a multisample framebuffer: (H, W) views that draw
    writes as it writes a single-sample framebuffer's attachments."""

    def __init__(self, color, depth, stencil):
        self.color = color
        self.depth = depth
        self.stencil = stencil


class MultisampleFramebuffer(Locked):
    """GL's multisample framebuffer: ``color`` (S, H, W, 4) float32, ``depth`` (S, H, W)
    float32 (or None), ``stencil`` (S, H, W) uint8 (with ``stencil=True``), sample s of
    pixel (r, c) at ``[s, r, c]``, row 0 at the top.  See the module docstring."""

    def __init__(self, width: int, height: int, samples: int = 4, depth: bool = True,
                 stencil: bool = False):
        w, h = check_size(width, height, what="MultisampleFramebuffer size")
        self.samples = _check_samples(samples)
        self.width = w
        self.height = h
        s = self.samples
        self.color = np.zeros((s, h, w, 4), np.float32)
        self.depth = np.ones((s, h, w), np.float32) if depth else None
        self.stencil = np.zeros((s, h, w), np.uint8) if stencil else None
        self._lock = threading.RLock()

    @property
    def shape(self):
        return (self.height, self.width)

    def planes(self):
        """The :class:`SamplePlane` of each sample, in sample order."""
        return [SamplePlane(self.color[s], None if self.depth is None else self.depth[s],
                            None if self.stencil is None else self.stencil[s])
                for s in range(self.samples)]

    def clear(self, color=(0.0, 0.0, 0.0, 0.0), depth: float | None = 1.0,
              stencil: int | None = 0):
        """glClear of every sample (see :meth:`softgl.framebuffer.Framebuffer.clear`)."""
        with self._lock:
            clear_attachments(self.color, self.depth, self.stencil, color, depth, stencil)

    def resolve(self, target=None):
        """The mean of each pixel's samples (float32, summed in sample order), as GL's
        resolving blit: into ``target`` (a Framebuffer of this size, its colour only) or a
        new :class:`softgl.framebuffer.Framebuffer` without depth; returns it."""
        from ..framebuffer import Framebuffer

        if target is None:
            target = Framebuffer(self.width, self.height, depth=False)
        color = getattr(target, "color", None)
        if not isinstance(color, np.ndarray) or color.shape != (self.height, self.width, 4) \
                or color.dtype != np.float32:
            raise ValueError(f"resolve target must be a {self.width}x{self.height} Framebuffer")
        with self._lock, np.errstate(over="ignore", invalid="ignore"):   # float targets
            total = self.color[0].copy()
            for s in range(1, self.samples):
                total += self.color[s]
            color[...] = total * np.float32(1.0 / self.samples)
        return target

    def __repr__(self):
        return (f"MultisampleFramebuffer({self.width}, {self.height}, samples={self.samples}, "
                f"depth={self.depth is not None}, stencil={self.stencil is not None})")


def at_sample(edges, zplane, offset):
    """The pieces' edges and depth planes moved to the sample at ``offset`` (fixed point
    from the pixel centre): copies, exact (A and B are multiples of 256)."""
    ox, oy = offset
    e = edges.copy()
    for k in range(3):
        a = edges[:, 3 * k]
        b = edges[:, 3 * k + 1]
        e[:, 3 * k + 2] += (a * ox + b * oy) // SUBPIXEL_SCALE
    z = zplane.copy()
    with np.errstate(all="ignore"):     # slots no piece uses hold anything
        z[:, 0] += (zplane[:, 1] * ox + zplane[:, 2] * oy) / SUBPIXEL_SCALE
    return e, z


def line_rectangles(pos, varyings, pairs, width, height, line_width, depth_clamp):
    """Segments as GL's multisample lines: rectangles of ``line_width`` centred on them.

    Returns ``(pos, varyings, indices)``: clip positions of the corners (each
    with its end's ``w``), the ends' varyings, two counter-clockwise
    triangles per kept segment.
    """
    from .lines import clip_segments

    p, vary, _ = clip_segments(pos, varyings, pairs, depth_clamp)
    with np.errstate(all="ignore"):
        w = p[:, :, 3].astype(np.float64)
        ndc = p[:, :, :3].astype(np.float64) / w[:, :, None]
        win = np.stack([(ndc[..., 0] + 1) * (width / 2), (ndc[..., 1] + 1) * (height / 2)], -1)
        d = win[:, 1] - win[:, 0]
        length = np.hypot(d[:, 0], d[:, 1])
        ok = (w > 0).all(1) & np.isfinite(win).all((1, 2)) & (length > 0)
        n = np.stack([-d[:, 1], d[:, 0]], -1) / length[:, None] * (line_width / 2)
    k = np.flatnonzero(ok)
    win, n, w, ndc, vary = win[k], n[k], w[k], ndc[k], vary[k]
    # corners a-, b-, b+, a+ (n points left of a -> b: counter-clockwise)
    corner_win = np.stack([win[:, 0] - n, win[:, 1] - n, win[:, 1] + n, win[:, 0] + n], 1)
    end = np.array([0, 1, 1, 0])
    cw = w[:, end]
    out = np.empty((k.shape[0], 4, 4), np.float32)
    out[..., 0] = (corner_win[..., 0] / (width / 2) - 1) * cw
    out[..., 1] = (corner_win[..., 1] / (height / 2) - 1) * cw
    out[..., 2] = ndc[:, end, 2] * cw
    out[..., 3] = cw
    vary4 = vary[:, end]
    return (out.reshape(-1, 4), vary4.reshape(4 * k.shape[0], vary.shape[2]).astype(np.float32),
            quad_triangles(k.shape[0]))
