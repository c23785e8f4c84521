"""The scene's shaders: each module ports one GLSL original in ``glsl/``."""

import re
from importlib import resources

_INCLUDE = re.compile(r'^[ \t]*#include[ \t]+"([A-Za-z0-9_.]+)"[ \t]*$', re.M)


def glsl_source(name: str) -> str:
    """The text of a GLSL original shipped in ``softgl/shaders/glsl/``.

    A line ``#include "file.glsl"`` is replaced by that file's text (GLSL
    has no include of its own; one level, which is all the shaders use):
    ``sky.glsl`` holds the aurora sky that both the skybox and the water's
    reflections evaluate.
    """
    folder = resources.files(__name__).joinpath("glsl")
    text = folder.joinpath(name).read_text()
    return _INCLUDE.sub(lambda m: folder.joinpath(m.group(1)).read_text(), text)
