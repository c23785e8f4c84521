"""softgl's GLSL compiler: GLSL source -> SPIR-V (glslang) -> Python -> Numba kernels.

:func:`compile_glsl` is the entry point; see :mod:`softgl.compiler.program`.
"""

from .module import Unsupported
from .program import LOOP_BUDGET, Program, ProgramError, Vertices, compile_glsl
from .toolchain import GLSLError, ToolchainMissing

__all__ = ["compile_glsl", "Program", "ProgramError", "Vertices", "GLSLError", "Unsupported",
           "ToolchainMissing", "LOOP_BUDGET"]
