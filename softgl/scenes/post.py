"""A user's own passes after the paper's: ``ColdPlace(post=[...])``.

Each :class:`PostPass` is a full-screen pass over the frame so far (after
the snow, or after the last pass that runs), reading that frame as a
texture, as the paper's snow pass reads the main framebuffer's colour.
The shader is either

* GLSL source, compiled by softgl (:func:`softgl.compile_glsl`, any style:
  a ``#version 330`` / ``300 es`` shader, a Shadertoy ``mainImage``, a Book
  of Shaders sketch).  Its one ``sampler2D`` gets the frame (linear
  filtering, clamped at the edges, ``uv = gl_FragCoord.xy / resolution``
  on the pixel itself); the uniforms the style's host sets (``u_time``,
  ``u_resolution``, ``u_frame`` or ``iTime``, ``iResolution``, ``iFrame``,
  ``iChannelResolution``) get the frame's time, its size and ``round(60 t)``,
  and ``uniforms`` sets any other by name.  Pixels it discards keep the
  frame's colour.
* an ``@njit`` function ``fragment(x, y, uniforms) -> (r, g, b, a)``, as
  :func:`softgl.shade_fullscreen` runs, called with ``uniforms = (frame,
  t) + uniforms``: ``frame`` the frame's texture (a
  :class:`~softgl.texture.Texture2D`'s ``data``, for ``softgl.texture.texture``
  and the other lookups), ``t`` the time as float32.

The passes run in order, each reading the one before.  A scene with post
passes pickles (for ``softgl animate --workers`` and dask) when its njit
functions are importable module-level functions; GLSL passes are source
text and compile once per process.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np


@functools.lru_cache(maxsize=32)
def _program(source, filename):
    from ..compiler import compile_glsl

    return compile_glsl(source, filename=filename)


@dataclass(frozen=True, eq=False)
class PostPass:
    """A full-screen pass over the frame: GLSL source or an ``@njit`` fragment function."""

    shader: object
    uniforms: object = ()
    filename: str = "post.frag"

    def __post_init__(self):
        if isinstance(self.shader, str):
            if not isinstance(self.uniforms, dict) and self.uniforms != ():
                raise ValueError("a GLSL post pass takes its uniforms as a dict by GLSL name, "
                                 f"got {type(self.uniforms).__name__}")
            prog = self.program                        # compile now: errors before rendering
            prog._float_output("a post pass")
            if len(prog.samplers) != 1:
                raise ValueError(f"{self.filename}: a post pass reads the frame through one "
                                 f"sampler2D; this shader has {len(prog.samplers)}"
                                 + (f" ({', '.join(sorted(prog.samplers))})" if prog.samplers else ""))
        elif callable(self.shader):
            if not isinstance(self.uniforms, tuple):
                raise ValueError("an @njit post pass takes its extra uniforms as a tuple, "
                                 f"got {type(self.uniforms).__name__}")
        else:
            raise ValueError("a post pass is GLSL source (str) or an @njit fragment function, "
                             f"got {type(self.shader).__name__}")

    @property
    def program(self):
        """The compiled program of a GLSL pass (None for a function)."""
        if not isinstance(self.shader, str):
            return None
        return _program(self.shader, self.filename)

    def __repr__(self):
        # what animate's record of a scene shows: the source by its digest, a function by
        # its name and a digest of its code
        import hashlib
        import marshal

        if isinstance(self.shader, str):
            what = f"{self.filename} sha256 {hashlib.sha256(self.shader.encode()).hexdigest()[:16]}"
        else:
            fn = getattr(self.shader, "py_func", self.shader)
            code = getattr(fn, "__code__", None)
            digest = "" if code is None else \
                f" code sha256 {hashlib.sha256(marshal.dumps(code)).hexdigest()[:16]}"
            what = f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', fn)}{digest}"
        return f"PostPass({what}, uniforms={self.uniforms!r})"

    @property
    def name(self):
        return self.filename if isinstance(self.shader, str) else \
            getattr(self.shader, "__name__", "post")

    def run(self, frame, t):
        """This pass over ``frame`` ((H, W, 4) float32, row 0 at the top): a new array."""
        from ..raster import shade_fullscreen
        from ..texture import Texture2D

        frame = np.ascontiguousarray(frame, np.float32)
        tex = Texture2D(frame, filter="linear", wrap="clamp_to_edge")
        out = frame.copy()                             # discarded pixels keep the frame
        prog = self.program
        if prog is None:
            shade_fullscreen(out, self.shader, (tex.data, np.float32(t)) + tuple(self.uniforms))
            return out
        from ..compiler.styles import host_uniforms

        h, w = frame.shape[:2]
        values = host_uniforms(prog.style, prog.uniforms, size=(w, h), time=t,
                               frame=int(round(60.0 * t)), channel_sizes=[(w, h)] * 4)
        values.update(self.uniforms or {})
        shade_fullscreen(out, prog, values, textures={next(iter(prog.samplers)): tex})
        return out


def as_post_passes(post):
    """``ColdPlace.post`` as a tuple of :class:`PostPass` (one item, a list, or None)."""
    if post is None:
        return ()
    if isinstance(post, (str, PostPass)) or callable(post):
        post = (post,)
    try:
        items = tuple(post)
    except TypeError:
        raise ValueError("post must be a list of post passes (GLSL source, @njit functions "
                         f"or softgl.PostPass), got {type(post).__name__}") from None
    return tuple(p if isinstance(p, PostPass) else PostPass(p) for p in items)


def run_post(passes, frame, t, out=None):
    """The frame after every pass of ``passes``, in order; into ``out`` if given."""
    for p in passes:
        frame = p.run(frame, t)
    if out is not None and frame is not out:
        np.copyto(out, frame)
        return out
    return frame
