"""softgl: a tile-based CPU software rasterizer and GLSL shader emulator.

Images are (H, W, C) float32 NumPy arrays, linear, row 0 at the top.
"""

__version__ = "0.1.0"
