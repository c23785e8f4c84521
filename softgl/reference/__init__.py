"""Run GLSL on a real GL implementation (Mesa llvmpipe) for comparison.

softgl's ports are checked against their GLSL originals rendered here.  This
package needs the optional ``moderngl`` dependency and an EGL driver
(Debian: libegl1, libegl-mesa0, libgl1-mesa-dri); nothing else in softgl
imports it.
"""

from .gl import GLUnavailable, GLReference, open_reference

__all__ = ["GLUnavailable", "GLReference", "open_reference"]
