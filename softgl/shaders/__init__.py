"""The scene's shaders: each module ports one GLSL original in ``glsl/``."""

from importlib import resources


def glsl_source(name: str) -> str:
    """The text of a GLSL original shipped in ``softgl/shaders/glsl/``."""
    return resources.files(__name__).joinpath("glsl", name).read_text()
