"""softgl: a tile-based CPU software rasterizer and GLSL shader emulator.

Images are (H, W, C) float32 NumPy arrays, linear, row 0 at the top; see
``docs/conventions.md``.  ``SOFTGL_CACHE_DIR`` (read before Numba is
imported) moves the on-disk cache of compiled kernels; it sets
``NUMBA_CACHE_DIR`` unless that is already set.  ``SOFTGL_VECTOR_WIDTH``
(``auto``, ``256`` or ``512``) picks the SIMD width of the kernels; see
:mod:`softgl._cpu`.
"""

import os as _os

if _os.environ.get("SOFTGL_CACHE_DIR") and not _os.environ.get("NUMBA_CACHE_DIR"):
    _os.environ["NUMBA_CACHE_DIR"] = _os.environ["SOFTGL_CACHE_DIR"]

from ._cpu import choose_vector_width as _choose_vector_width  # noqa: E402

VECTOR_WIDTH = _choose_vector_width()

__version__ = "0.1.0"

# The public API, imported on first use so that ``import softgl`` stays cheap.
_EXPORTS = {
    "render_frame": "softgl.scenes.pipeline",
    "Renderer": "softgl.scenes.pipeline",
    "warm_up": "softgl.scenes.pipeline",
    "ColdPlace": "softgl.scenes",
    "OrbitPath": "softgl.scenes",
    "StillCamera": "softgl.scenes",
    "PostPass": "softgl.scenes",
    "Camera": "softgl.camera",
    "save_image": "softgl.image",
    "to_uint8": "softgl.image",
    "Framebuffer": "softgl.framebuffer",
    "MultisampleFramebuffer": "softgl.raster",
    "Texture2D": "softgl.texture",
    "TextureCube": "softgl.texture",
    "VisibilityBuffer": "softgl.raster",
    "rasterize": "softgl.raster",
    "triangle_setup": "softgl.raster",
    "barycentrics": "softgl.raster",
    "draw": "softgl.raster",
    "shade_fullscreen": "softgl.raster",
    "RenderState": "softgl.raster",
    "StencilFace": "softgl.raster",
    "load_mesh": "softgl.mesh",
    "Mesh": "softgl.mesh",
    "animate": "softgl.animate",
    "show": "softgl.notebook",
    "compile_glsl": "softgl.compiler",
    "Program": "softgl.compiler",
}
_MODULES = ("glsl", "optics", "raster", "texture", "scenes", "shaders", "reference", "camera",
            "compiler", "shadertoy", "mesh")

__all__ = sorted(_EXPORTS) + list(_MODULES)


def __getattr__(name):
    import importlib

    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    if name in _MODULES:
        return importlib.import_module(f"softgl.{name}")
    raise AttributeError(f"module 'softgl' has no attribute {name!r}")


def __dir__():
    return __all__
