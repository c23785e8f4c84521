"""Snow: the paper's full-screen post-process (section 4), ported from ``glsl/snow.frag``.

The rest of the scene is rendered into a framebuffer; this pass reads its
colour attachment and, for every pixel, adds the soft discs of falling
particles.  Per pixel (``uv = gl_FragCoord.xy / (rx, ry)``) the GLSL
original does, for ``i = 0 .. count - 1`` (``j = float(i)``)::

    speed  = 0.01 + rnd(i, SALT_SPEED) * (0.7 + 0.5 * cos(j / (210 * 0.25)))
    center = ((0.25 - uv.y) * 0.1 + rnd(i, SALT_X) + 0.1 * cos(time * 0.05 + sin(j)),
              mod(sin(j) - speed * (time * 0.1 * (0.1 + 0.2)), 1.0))
    color += vec4(intensity * drawCircle(center, 0.002 + speed * 0.012))

with ``drawCircle(c, r) = 1 - smoothstep(0, r, length(uv - c))``: 1 at the
centre, a smooth fade, exactly 0 from distance ``r`` on.  ``count`` is 200
and ``intensity`` 0.65 in the paper.  All four channels are added to,
alpha included, as the paper's ``gl_FragColor += vec4(...)`` does.

Random numbers
--------------
The paper's ``rnd(cos(j))`` and ``rnd(j)`` hash floats; ``cos(j)`` may
differ by an ulp between llvmpipe and Numba, and a float hash such as
``fract(sin(x) * 43758.5453)`` turns that ulp into a different number.
Here ``rnd(i, salt)`` hashes the *integer* particle index, xor-ed with a
salt per use, through a 32-bit PCG-style hash (:func:`pcg_hash`), and keeps
the top 24 bits as a float in [0, 1).  It is exact on every platform, so
both sides draw the same particles bit for bit::

    paper rnd(cos(j))  ->  rnd(i, SALT_SPEED)
    paper rnd(j)       ->  rnd(i, SALT_X)

Each is one uniform number per particle and per use, which is what the
paper's calls stand for; the particular values differ from the paper's
(its rnd is not printed), the distribution does not.

Geometry, as in the paper
-------------------------
* Distances are measured in uv space, so on a non-square screen a flake
  is an ellipse stretched along the longer side (at 16:9 it is 1.78 times
  as wide as tall).  The paper's shader does this and its look is tuned
  with it; correcting for the aspect ratio would change every flake's
  size, so the port keeps it.
* ``center.x`` is not wrapped: it lies in about [-0.175, 1.125], so some
  flakes are partly or wholly off screen.  It leans with ``uv.y`` (the
  ``(0.25 - uv.y) * 0.1`` term), so a flake is a slightly sheared ellipse.
* ``center.y`` wraps with ``mod(., 1)``, but the distance does not: a
  flake crossing the bottom edge is cut off there and reappears whole at
  the top once its centre wraps, exactly as the GLSL renders it.

Two kernels, one image
----------------------
Everything that depends only on the uniforms and the particle index
(speed, radius, the centre at ``uv.y = 0.25``) goes into a per-frame
particle table (:func:`snow_particles`).  Per pixel there remains
``center.x = (0.25 - uv.y) * 0.1 + x0`` and the circle.  (The GLSL adds
``rnd`` and the cosine sway to the lean term one after the other; the
table holds their sum ``x0``, a rounding-level regrouping.)

* ``method="reference"``: every pixel loops over all particles, as the
  paper's shader does (rows in parallel, the pixel loop innermost so it
  vectorises).
* ``method="fast"``: each particle touches only the pixels of its own
  rows and columns: the table carries each particle's pixel bounding box
  and the kernel walks, per row, the column span that can lie within the
  radius (one pixel of margin each side).  Outside that, the reference
  adds ``intensity * 0`` = exactly 0, so skipping those pixels changes
  nothing.  Particles are splatted in index order, each row band by one
  thread, so every pixel sums the same terms in the same order as the
  reference; both kernels compile with fast-math off, so the two images
  are bit-identical.

Both kernels compute in float32 (GLSL ``highp``).  ``apply_snow`` copies
the scene into the output inside the fast kernel (each thread its own row
band, splatting while the band is still in cache); pass ``out=scene`` to
work in place and skip the copy.
"""

from collections import namedtuple

import numpy as np
from numba import prange

from .._jit import exact_kernel
from ..buffers import check_size

_F = np.float32

#: Salts of the two random numbers per particle (see the module docstring).
SALT_SPEED = 0x51ED270B   # the paper's rnd(cos(j))
SALT_X = 0xA3C59AC3       # the paper's rnd(j)

#: Rows per band of the fast kernel: the unit of parallel work.
BAND_ROWS = 8

_MASK32 = 0xFFFFFFFF
_INV_2_24 = _F(1.0 / 16777216.0)

SnowUniforms = namedtuple("SnowUniforms", ["time", "count", "intensity"], defaults=(200, 0.65))
SnowUniforms.__doc__ = """Uniforms of the snow pass.

time: seconds (GLSL ``u_time``); count: number of particles (``u_count``,
200 in the paper); intensity: brightness added at a flake's centre
(``u_intensity``, 0.65 in the paper)."""

SnowParticles = namedtuple("SnowParticles", ["center", "radius", "speed", "bbox"])
SnowParticles.__doc__ = """The per-frame particle table (all arrays have one row per particle).

center: (N, 2) float32 uv centre, x taken at ``uv.y = 0.25`` (where the
lean term vanishes; at height ``v`` the centre is at
``x + (0.25 - v) * 0.1``) and y after the wrap; radius: (N,) float32 in uv
units; speed: (N,) float32, the paper's ``speed``; bbox: (N, 4) int32
``(row_begin, row_end, col_begin, col_end)``, half-open pixel ranges
(array rows, row 0 at the top) that hold every pixel the particle can
touch, clipped to the image: empty when it is off screen."""


# ----------------------------------------------------------------- random
@exact_kernel
def pcg_hash(v):
    """GLSL ``uint pcg_hash(uint v)``: a 32-bit integer hash, a bijection on uint.

    One step of a PCG-style linear congruential generator, then the
    data-dependent xorshift-multiply output permutation.  Computed in
    int64 and reduced modulo 2**32 after each multiply-add, which is
    GLSL's wrapping ``uint`` arithmetic exactly.
    """
    state = (v * 747796405 + 2891336453) & _MASK32
    word = (((state >> ((state >> 28) + 4)) ^ state) * 277803737) & _MASK32
    return (word >> 22) ^ word


@exact_kernel
def rnd(i, salt):
    """GLSL ``rnd(int i, uint salt)``: uniform in [0, 1), exact on every platform.

    The top 24 bits of ``pcg_hash(uint(i) ^ salt)``, scaled by 2**-24;
    both steps are exact in float32.  Replaces the paper's float hash
    (``rnd(cos(j))`` is ``rnd(i, SALT_SPEED)``, ``rnd(j)`` is ``rnd(i, SALT_X)``).
    """
    return _F(pcg_hash((i ^ salt) & _MASK32) >> 8) * _INV_2_24


# --------------------------------------------------------- one flake, one pixel
@exact_kernel
def draw_circle(d, radius):
    """The paper's drawCircle at distance ``d = length(uv - center)``.

    ``1 - smoothstep(0, radius, d)`` with GLSL's smoothstep spelled out:
    ``t = clamp(d / radius, 0, 1)``, ``1 - t * t * (3 - 2 t)``.  It is
    exactly 0 for ``d >= radius`` (then ``t`` rounds to no less than 1).
    """
    t = d / radius
    t = _F(0.0) if t < _F(0.0) else t
    t = _F(1.0) if t > _F(1.0) else t
    return _F(1.0) - t * t * (_F(3.0) - _F(2.0) * t)


@exact_kernel
def flake(u, v, lean, x0, cy, radius, intensity):
    """The loop body's ``intensity * drawCircle(center, r)`` at pixel ``uv = (u, v)``.

    ``lean = (0.25 - v) * 0.1``; ``center = (lean + x0, cy)``.  Both kernels
    call this one function, so they round identically.
    """
    dx = u - (lean + x0)
    dy = v - cy
    return intensity * draw_circle(np.sqrt(dx * dx + dy * dy), radius)


@exact_kernel
def _frag_v(row, height):
    # uv.y of array row `row`: gl_FragCoord.y = height - row - 0.5, over ry.
    return (_F(height - 1 - row) + _F(0.5)) / _F(height)


@exact_kernel
def _frag_u(col, width):
    # uv.x of column `col`: gl_FragCoord.x = col + 0.5, over rx.
    return (_F(col) + _F(0.5)) / _F(width)


# ------------------------------------------------------------ particle table
@exact_kernel
def _particle_table(count, time, width, height, center, radius, speed, bbox):
    t = _F(time)
    for i in range(count):
        j = _F(i)
        # float(210) * 0.25 is 52.5 exactly.
        spd = _F(0.01) + rnd(i, SALT_SPEED) * (_F(0.7) + _F(0.5) * np.cos(j / _F(52.5)))
        sin_j = np.sin(j)
        # x at uv.y = 0.25, where the lean term (0.25 - uv.y) * 0.1 is 0.
        x0 = rnd(i, SALT_X) + _F(0.1) * np.cos((t * _F(0.05)) + sin_j)
        y = sin_j - spd * (t * _F(0.1) * _F(0.3))   # 0.1 + 0.2 is 0.3 in float32
        cy = y - np.floor(y)                          # GLSL mod(y, 1.0)
        r = _F(0.002) + spd * _F(0.012)
        center[i, 0] = x0
        center[i, 1] = cy
        radius[i] = r
        speed[i] = spd

        # Pixel bounding box, one pixel of margin beyond the exact bounds
        # (computed in float64; only the kernels' float32 maths must agree).
        # Rows: |uv.y - cy| < r with uv.y = (height - row - 0.5) / height.
        H = float(height)
        W = float(width)
        r64 = float(r)
        row_b = int(np.floor(H - 0.5 - (float(cy) + r64) * H)) - 1
        row_e = int(np.ceil(H - 0.5 - (float(cy) - r64) * H)) + 2
        # Columns: the centre leans from x0 + (0.25 - (cy + r)) * 0.1 at the
        # top of the flake to x0 + (0.25 - (cy - r)) * 0.1 at its bottom.
        x_lo = float(x0) + (0.25 - (float(cy) + r64)) * 0.1 - r64
        x_hi = float(x0) + (0.25 - (float(cy) - r64)) * 0.1 + r64
        col_b = int(np.floor(x_lo * W - 0.5)) - 1
        col_e = int(np.ceil(x_hi * W - 0.5)) + 2
        bbox[i, 0] = min(max(row_b, 0), height)
        bbox[i, 1] = min(max(row_e, 0), height)
        bbox[i, 2] = min(max(col_b, 0), width)
        bbox[i, 3] = min(max(col_e, 0), width)


def snow_particles(width, height, uniforms):
    """The per-frame particle table for a ``width`` x ``height`` target.

    Returns a :class:`SnowParticles`; the fast kernel splats from it, the
    reference kernel reads centres and radii from it.
    """
    width, height = check_size(width, height)
    count = int(uniforms.count)
    if count < 0:
        raise ValueError(f"particle count must be >= 0, got {count}")
    center = np.empty((count, 2), np.float32)
    radius = np.empty(count, np.float32)
    speed = np.empty(count, np.float32)
    bbox = np.empty((count, 4), np.int32)
    _particle_table(count, float(np.float32(uniforms.time)), width, height,
                    center, radius, speed, bbox)
    return SnowParticles(center, radius, speed, bbox)


# ----------------------------------------------------------------- kernels
@exact_kernel(parallel=True)
def _snow_reference(scene, out, copy, center, radius, intensity):
    """Every pixel loops over every particle (float32, fast-math off).

    ``scene`` and ``out`` are (H, W * 4) views of RGBA images (``copy`` is
    unused: each row is read into planar accumulators first, so in place
    works too).  Rows run in parallel; per row and particle the pixel loop
    is innermost and vectorises.
    """
    height = out.shape[0]
    width = out.shape[1] // 4
    count = radius.shape[0]
    u_col = np.empty(width, np.float32)
    for c in range(width):
        u_col[c] = _frag_u(c, width)
    for row in prange(height):
        # frag_color = texture(u_scene, uv), one plane per channel.
        acc = np.empty((4, width), np.float32)
        for c in range(width):
            for k in range(4):
                acc[k, c] = scene[row, 4 * c + k]
        v = _frag_v(row, height)
        lean = (_F(0.25) - v) * _F(0.1)
        for i in range(count):
            x0 = center[i, 0]
            cy = center[i, 1]
            r = radius[i]
            for c in range(width):
                # frag_color += vec4(intensity * drawCircle(center, r))
                a = flake(u_col[c], v, lean, x0, cy, r, intensity)
                acc[0, c] += a
                acc[1, c] += a
                acc[2, c] += a
                acc[3, c] += a
        for c in range(width):
            for k in range(4):
                out[row, 4 * c + k] = acc[k, c]


@exact_kernel
def _splat_row(out, row, width, height, x0, cy, r, intensity):
    # One particle over one row: only the columns whose uv.x can lie within
    # r of this row's centre (one pixel of margin each side).
    v = _frag_v(row, height)
    lean = (_F(0.25) - v) * _F(0.1)
    cx = float(lean + x0)
    c0 = max(int(np.floor((cx - float(r)) * width - 0.5)) - 1, 0)
    c1 = min(int(np.ceil((cx + float(r)) * width - 0.5)) + 2, width)
    for c in range(c0, c1):
        a = flake(_frag_u(c, width), v, lean, x0, cy, r, intensity)
        out[row, 4 * c] += a
        out[row, 4 * c + 1] += a
        out[row, 4 * c + 2] += a
        out[row, 4 * c + 3] += a


@exact_kernel(parallel=True)
def _snow_fast(scene, out, copy, center, radius, bbox, intensity):
    """Each particle splats over its own pixels only (float32, fast-math off).

    Row bands run in parallel; within a band the particles go in index
    order, so each pixel adds the same terms in the same order as
    :func:`_snow_reference`.
    """
    height = out.shape[0]
    width = out.shape[1] // 4
    count = radius.shape[0]
    n_bands = (height + BAND_ROWS - 1) // BAND_ROWS
    for band in prange(n_bands):
        r_begin = band * BAND_ROWS
        r_end = min(r_begin + BAND_ROWS, height)
        if copy:
            for row in range(r_begin, r_end):
                for k in range(4 * width):
                    out[row, k] = scene[row, k]
        for i in range(count):
            if bbox[i, 2] >= bbox[i, 3]:
                continue   # wholly left or right of the screen
            lo = max(r_begin, bbox[i, 0])
            hi = min(r_end, bbox[i, 1])
            for row in range(lo, hi):
                _splat_row(out, row, width, height, center[i, 0], center[i, 1],
                           radius[i], intensity)


# ----------------------------------------------------------------- wrapper
def apply_snow(scene_rgba, uniforms, *, method="fast", out=None):
    """Snow over a scene image: the paper's post-process.

    ``scene_rgba``: (H, W, 4) float32, the colour attachment of the scene's
    framebuffer (row 0 at the top).  ``uniforms``: a :class:`SnowUniforms`.
    ``method``: ``"fast"`` (each particle splats over its own pixels) or
    ``"reference"`` (every pixel loops over all particles); the two give
    the same image bit for bit.  Returns a new (H, W, 4) float32 array, or
    writes into ``out`` (same shape, float32, C-contiguous) and returns it;
    ``out=scene_rgba`` works in place and skips the copy of the scene.
    """
    if method not in ("fast", "reference"):
        raise ValueError(f"method must be 'fast' or 'reference', got {method!r}")
    scene = np.asarray(scene_rgba)
    if scene.ndim != 3 or scene.shape[2] != 4:
        raise ValueError(f"scene must be (H, W, 4), got shape {scene.shape}")
    height, width = scene.shape[:2]
    if height < 1 or width < 1:
        raise ValueError(f"scene must not be empty, got shape {scene.shape}")
    if scene.dtype != np.float32 or not scene.flags.c_contiguous:
        scene = np.ascontiguousarray(scene, dtype=np.float32)
    if out is None:
        out = np.empty_like(scene)
    elif (out.shape != scene.shape or out.dtype != np.float32 or not out.flags.c_contiguous
          or not out.flags.writeable):
        raise ValueError("out must be a writeable C-contiguous float32 array of shape "
                         f"{scene.shape}, got {out.dtype} {out.shape}")
    in_place = out.ctypes.data == scene.ctypes.data
    if not in_place and np.shares_memory(out, scene):
        scene = scene.copy()   # partial overlap: read from a private copy
    table = snow_particles(width, height, uniforms)
    scene2 = scene.reshape(height, width * 4)
    out2 = out.reshape(height, width * 4)
    intensity = _F(uniforms.intensity)
    if method == "fast":
        _snow_fast(scene2, out2, not in_place, table.center, table.radius, table.bbox, intensity)
    else:
        _snow_reference(scene2, out2, not in_place, table.center, table.radius, intensity)
    return out


def gl_uniforms(uniforms, width, height):
    """The uniforms of ``glsl/snow.frag`` for a ``width`` x ``height`` target.

    For ``GLReference.render_fullscreen(..., uniforms=gl_uniforms(...),
    textures={"u_scene": ...})``.
    """
    return {
        "u_resolution": (float(width), float(height)),
        "u_time": float(uniforms.time),
        "u_count": int(uniforms.count),
        "u_intensity": float(uniforms.intensity),
    }


def warm_up():
    """Compile (or load from the cache) both kernels on a tiny image."""
    scene = np.zeros((3, 5, 4), np.float32)
    for method in ("fast", "reference"):
        apply_snow(scene, SnowUniforms(time=0.0, count=2), method=method)


glsl_uniforms = gl_uniforms   # the old name (the other shaders' helper is gl_uniforms)
