"""Framebuffers: an RGBA float32 colour attachment and a float32 depth attachment.

A :class:`Framebuffer` is what a pass renders into (GL's FBO with an
RGBA32F colour texture and a depth texture, three.js's
``WebGLRenderTarget``).  Conventions:

* ``color`` is (H, W, 4) float32, **linear**, row 0 at the **top**; GL's
  bottom-left window origin is handled by the rasterizer's viewport
  transform, so array pixel (r, c) is ``gl_FragCoord.xy = (c + 0.5,
  H - r - 0.5)``.  Values are not clamped (a float target).
* ``depth`` is (H, W) float32 window depth in [0, 1], cleared to 1.0.
* ``stencil`` (with ``stencil=True``) is (H, W) uint8, GL's 8-bit stencil
  buffer, cleared to 0; :class:`softgl.raster.RenderState`'s ``stencil``
  tests and writes it.
* :meth:`read` returns a float copy, :meth:`read_u8` 8-bit RGBA, top row
  first, clamped to [0, 1] and rounded to nearest; the colour space is the
  data's own (linear values written as they are) unless ``srgb=True``
  applies the sRGB transfer function on the way out.
* :meth:`color_texture` makes a :class:`softgl.texture.Texture2D` that
  samples the colour attachment (render-to-texture): like a GL texture
  attached to an FBO it *is* the attachment, not a copy, so it sees what
  later draws write; ``uv = gl_FragCoord.xy / resolution`` lands on the
  same pixel as in GL.  (With ``mipmaps=True`` the levels are built from
  the attachment at that moment: call it again after re-rendering, as one
  calls glGenerateMipmap.)

Threads: a Framebuffer may be shared between threads.  It carries a lock
that :func:`softgl.raster.draw`, :func:`softgl.raster.shade_fullscreen` and
:meth:`Framebuffer.clear` hold for the whole call, so those calls on one
framebuffer run one after another and each is applied whole.
"""

from __future__ import annotations

import threading

import numpy as np

from .buffers import check_size


def clear_attachments(color_att, depth_att, stencil_att, color, depth, stencil):
    """glClear's fills of the attachments given (None: absent), values checked first."""
    c = np.asarray(color, dtype=np.float32).reshape(-1)
    if c.shape != (4,):
        raise ValueError(f"clear color must be 4 numbers (RGBA), got {color!r}")
    if stencil is not None and (isinstance(stencil, (bool, np.bool_))
                                or not isinstance(stencil, (int, np.integer))):
        raise ValueError(f"clear stencil must be a whole number or None, got {stencil!r}")
    color_att[...] = c
    if depth_att is not None and depth is not None:
        depth_att.fill(depth)
    if stencil_att is not None and stencil is not None:
        stencil_att.fill(int(stencil) & 0xFF)


class Locked:
    """A target with a lock that pickling leaves behind and makes anew."""

    def __getstate__(self):
        state = self.__dict__.copy()
        state.pop("_lock", None)
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self._lock = threading.RLock()


class Framebuffer(Locked):
    """Colour (H, W, 4) float32 and optional depth (H, W) float32 attachments."""

    def __init__(self, width: int, height: int, depth: bool = True, stencil: bool = False):
        w, h = check_size(width, height, what="Framebuffer size")
        self.width = w
        self.height = h
        self.color = np.zeros((h, w, 4), np.float32)
        self.depth = np.ones((h, w), np.float32) if depth else None
        self.stencil = np.zeros((h, w), np.uint8) if stencil else None
        self._lock = threading.RLock()

    @property
    def shape(self):
        return (self.height, self.width)

    @property
    def resolution(self):
        """(width, height) as GLSL's ``resolution`` uniform usually holds it."""
        return (float(self.width), float(self.height))

    def clear(self, color=(0.0, 0.0, 0.0, 0.0), depth: float | None = 1.0,
              stencil: int | None = 0):
        """glClear: fill colour with ``color`` (RGBA), depth with ``depth`` and the stencil
        buffer with ``stencil`` (its low 8 bits, as GL masks glClearStencil); None keeps one."""
        with self._lock:
            clear_attachments(self.color, self.depth, self.stencil, color, depth, stencil)

    def read(self) -> np.ndarray:
        """The colour attachment as a (H, W, 4) float32 copy, top row first."""
        return self.color.copy()

    def read_u8(self, srgb: bool = False) -> np.ndarray:
        """The colour attachment as (H, W, 4) uint8, top row first.

        Clamped to [0, 1] and rounded to nearest (GL's float-to-unorm8
        conversion); ``srgb=True`` encodes linear values with the sRGB curve
        first (alpha stays linear).  NaN becomes 0.
        """
        from .image import to_uint8

        return to_uint8(self.color, srgb=srgb)

    def color_texture(self, filter="linear", wrap="clamp_to_edge", mipmaps=False):
        """A Texture2D over the colour attachment (render-to-texture); see the module docstring."""
        from .texture import Texture2D

        return Texture2D(self.color, filter=filter, wrap=wrap, mipmaps=mipmaps, _share=not mipmaps)

    def __repr__(self):
        return (f"Framebuffer({self.width}, {self.height}, depth={self.depth is not None}, "
                f"stencil={getattr(self, 'stencil', None) is not None})")
