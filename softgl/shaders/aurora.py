"""The aurora skybox: a port of ``glsl/aurora.frag`` and ``glsl/sky.glsl`` (the paper's §5).

A full-screen fragment stage.  For a view ray (ro, rd) it ray-marches 20
steps with the paper's step ``pt = ((0.8 + i^1.4 * 0.002) - ro.y) / (rd.y * 2
+ 0.4)``, samples ``triNoise2d(bpos.zx, 0.06)``, colours each sample by its
step index, averages (``avgCol = mix(avgCol, col2, 0.5)``) and accumulates
with the weight ``exp2(-i * 0.065 - 2.5) * smoothstep(0, 5, i)``; the result
is composited by its own alpha over a dark blue background above the horizon.

``triNoise2d`` is the triangle noise of the "Auroras" shader (nimitz, 2017),
whose march the paper's listing reproduces (the paper prints only the
call): its formula and constants, written anew.  What the paper does not
print is softgl's and switchable (:class:`AuroraStyle`): the gain, the
smoothstep composite, the horizon fade, the gradient and the violet band;
:data:`PAPER_STYLE` turns them all off.

Scene scale: the march's layer is at y = 0.8 "sky units" and the paper's
formula wants the ray origin well below it, while softgl's scene has its
camera a few world units above y = 0.  The ray origin of the march is
therefore the camera position times ``SKY_SCALE`` (0.02): the layer sits
0.8 / 0.02 = 40 world units up, and moving the camera moves the curtains a
little (parallax of a far layer).  Keep the camera below about 30 units.

Public API
----------
``AuroraStyle``     softgl's additions to the paper's sky, as switches.
``AuroraUniforms``  the camera, time and style, the same values the GLSL
                    gets (``gl_uniforms(width, height)`` gives its uniform dict).
``shade_sky(out, mask, uniforms)``  write the sky into ``out`` where ``mask``.
``render_sky(width, height, uniforms)``  the whole screen, (H, W, 4) float32.
``sky_color(rd, uniforms)``  one direction, from Python or from a kernel.
``sky_colors(dirs, uniforms)``  many directions at once, fast kernel (the
                    water's reflected and refracted rays use its span form).
``warm_up()``       compile or load every kernel before the first frame.

Two kernels compute the same image:

* the **reference** kernel is the obvious scalar port: per pixel, the GLSL's
  loops and built-ins (C library calls) as written, in float64;
* the **fast** kernel (the default) is float32 and restructured so that LLVM
  vectorises it: the pixel loop is innermost over contiguous
  row spans, everything that depends only on the step index, the time and
  the uniforms is a per-frame table (the step heights, the folded weights,
  the displacement's turn), the five octaves are unrolled, the avgCol
  recurrence is folded into per-step weights, the divide by
  ``rd.y * 2 + 0.4`` is done once per pixel, and rows are cut to the part
  above the horizon before the march.  The noise's per-point turn
  (``rot(p.x * 0.06)``) and its ``pow(rz * 29, 1.3)`` are the inline
  polynomials of :mod:`softgl.glsl.fastmath`, so the loops vectorise with
  no libm calls left (``test_the_march_loop_is_vectorised`` checks the
  assembly).

Both agree with llvmpipe running the GLSL far within the project's image
thresholds (``tests/shaders/test_aurora.py`` prints the figures).  The march loop runs
two steps per loop body (two independent noise chains for the out-of-order
core).  Timings are in ``benchmarks/README.md`` (``bench_aurora.py``).
"""

import warnings
from collections import namedtuple

import numpy as np
from numba import prange

from .._jit import kernel, parallel_kernel
from ..config import MAX_FRAMEBUFFER_SIZE
from ..glsl import fastmath
from ..glsl.fastmath import fma
from ..glsl import (
    abs, clamp, exp2, floor, mix, mix4, normalize3, pow, smoothstep, sin, cos,
)
from ..rows import row_stride
from . import glsl_source

#: GLSL source of the original (``softgl/shaders/glsl/aurora.frag``).
GLSL_FILE = "aurora.frag"

# The GLSL's constants; keep them equal to the ones in sky.glsl.
SKY_SCALE = 0.02      # world units -> sky units for the ray origin
NOISE_SPEED = 0.06    # triNoise2d's time factor
STEPS = 20            # ray-march steps
assert STEPS % 2 == 0, "the fast kernel marches two steps per loop body"
OCTAVES = 5           # noise octaves
HORIZON_COLOR = (0.050, 0.045, 0.130)
ZENITH_COLOR = (0.004, 0.008, 0.035)
GLOW_COLOR = (0.10, 0.02, 0.14)   # the violet band above the horizon
# triNoise2d's constants (those of the "Auroras" shader the paper's listing
# comes from): the fixed turn between octaves, its per-point turn, scales
OCTAVE_TURN = (0.95534, 0.29552)  # mat2(c, s, -s, c) with these c, s
POINT_TURN = 0.06
NOISE_FREQ = 1.85
NOISE_POWER = 1.3
NOISE_SCALE = 29.0


def glsl() -> str:
    """The GLSL original, the reference this module is tested against."""
    return glsl_source(GLSL_FILE)


class AuroraStyle(namedtuple("AuroraStyle", ["gain", "soft", "fade", "gradient", "glow"])):
    """What softgl adds to the paper's sky; each is a uniform of ``sky.glsl``.

    ``gain`` scales the accumulated curtains (the paper: 1; softgl's look
    1.8); ``soft`` passes the aurora through ``smoothstep(0, 1.5, .)``
    before compositing; ``fade`` fades it in over the lowest degrees above
    the horizon; ``gradient`` lightens the dark blue background towards the
    horizon; ``glow`` adds a violet band just above it.  :data:`PAPER_STYLE`
    is the paper's sky (gain 1, everything else off), the default softgl's
    look.
    """

    __slots__ = ()

    def __new__(cls, gain=1.8, soft=True, fade=True, gradient=True, glow=True):
        return super().__new__(cls, gain, soft, fade, gradient, glow)

    def flags(self):
        """(gain, soft, fade, gradient, glow) as the floats the kernels and GLSL get."""
        g = float(self.gain)
        if not np.isfinite(g) or g < 0.0:
            raise ValueError(f"aurora gain must be finite and >= 0, got {self.gain!r}")
        return (g,) + tuple(1.0 if bool(v) else 0.0 for v in self[1:])


PAPER_STYLE = AuroraStyle(gain=1.0, soft=False, fade=False, gradient=False, glow=False)
DEFAULT_STYLE = AuroraStyle()


class AuroraUniforms(namedtuple("AuroraUniforms", [
        "time", "ro", "cam_right", "cam_up", "cam_fwd", "tan_half_fov", "aspect", "style"],
        defaults=(DEFAULT_STYLE.flags(),))):
    """The aurora's uniforms; the GLSL's ``u_<name>`` (plus ``u_resolution``).

    ``ro`` is the camera position in world units (y up); ``cam_right``,
    ``cam_up`` and ``cam_fwd`` are its orthonormal basis in world space;
    ``tan_half_fov`` is tan of half the vertical field of view and
    ``aspect`` is width / height.  A pixel's view ray is
    ``normalize(fwd + ndc.x * aspect * tan_half_fov * right
    + ndc.y * tan_half_fov * up)`` with ``ndc = gl_FragCoord.xy / resolution
    * 2 - 1``.  ``style`` is an :class:`AuroraStyle` or its ``flags()``.
    """

    __slots__ = ()

    @classmethod
    def look_at(cls, eye, target, fov_y_degrees, aspect, time=0.0, up=(0.0, 1.0, 0.0),
                style=DEFAULT_STYLE):
        """Uniforms for a camera at ``eye`` looking at ``target``."""
        eye = np.asarray(eye, np.float64)
        fwd = np.asarray(target, np.float64) - eye
        fwd /= np.linalg.norm(fwd)
        right = np.cross(fwd, np.asarray(up, np.float64))
        right /= np.linalg.norm(right)
        cam_up = np.cross(right, fwd)
        return cls(time, eye, right, cam_up, fwd, np.tan(np.radians(fov_y_degrees) / 2.0),
                   aspect, style).canonical()

    def canonical(self):
        """The same uniforms as Python floats and tuples of floats.

        Kernels are compiled for these types once; other numeric types would
        compile (and cache) another specialisation.
        """
        def vec3(v):
            x, y, z = (float(c) for c in v)
            return (x, y, z)

        style = self.style.flags() if isinstance(self.style, AuroraStyle) else \
            tuple(float(v) for v in self.style)
        if len(style) != 5:
            raise ValueError("aurora style: expected an AuroraStyle")
        return AuroraUniforms(float(self.time), vec3(self.ro), vec3(self.cam_right),
                              vec3(self.cam_up), vec3(self.cam_fwd),
                              float(self.tan_half_fov), float(self.aspect), style)

    def gl_uniforms(self, width, height):
        """The GLSL uniform dict for a (width, height) target."""
        u = self.canonical()
        return {"u_resolution": (float(width), float(height)), "u_time": u.time,
                "u_ro": u.ro, "u_cam_right": u.cam_right, "u_cam_up": u.cam_up,
                "u_cam_fwd": u.cam_fwd, "u_tan_half_fov": u.tan_half_fov,
                "u_aspect": u.aspect, **style_gl_uniforms(u.style)}


def style_gl_uniforms(style) -> dict:
    """The ``u_sky_*`` uniforms of sky.glsl for an :class:`AuroraStyle` (or its flags)."""
    f = style.flags() if isinstance(style, AuroraStyle) else tuple(float(v) for v in style)
    return {"u_sky_gain": f[0], "u_sky_soft": f[1], "u_sky_fade": f[2],
            "u_sky_gradient": f[3], "u_sky_glow": f[4]}


# =====================================================================
# Reference kernel: the GLSL line by line (float64, C library built-ins)
# =====================================================================

@kernel
def tri(x):
    """GLSL ``tri``: ``clamp(abs(fract(x) - 0.5), 0.01, 0.49)``, a clipped triangle wave."""
    return clamp(abs(x - floor(x) - 0.5), 0.01, 0.49)


@kernel
def rot_mul(v, a):
    """GLSL ``v * rot(a)`` (a row vector times ``mat2(c, s, -s, c)``)."""
    c = cos(a)
    s = sin(a)
    return (c * v[0] + s * v[1], -s * v[0] + c * v[1])


@kernel
def tri_noise_2d(p, spd, time):
    """GLSL ``triNoise2d(p, spd)`` with ``u_time = time``; in [0, 0.55]."""
    z = 1.8
    z2 = 2.5
    rz = 0.0
    p = rot_mul(p, p[0] * POINT_TURN)
    bp = p
    c, s = OCTAVE_TURN
    for _ in range(OCTAVES):
        ta = tri(bp[0] * NOISE_FREQ)
        tb = tri(bp[1] * NOISE_FREQ)
        dg = rot_mul(((ta + tb) * 0.75, tri(bp[1] * NOISE_FREQ + ta) * 0.75), time * spd)
        p = (p[0] - dg[0] / z2, p[1] - dg[1] / z2)
        bp = (bp[0] * 1.3, bp[1] * 1.3)
        z2 *= 0.45
        z *= 0.42
        m = 1.21 + (rz - 1.0) * 0.02
        p = (p[0] * m, p[1] * m)
        rz += tri(p[0] + tri(p[1])) * z
        # p *= -OCTAVE_TURN
        p = (-(c * p[0] + s * p[1]), -(-s * p[0] + c * p[1]))
    return clamp(1.0 / pow(rz * NOISE_SCALE, NOISE_POWER), 0.0, 0.55)


@kernel
def aurora(ro, rd, time, gain):
    """GLSL ``aurora(ro, rd)``: the paper's 20-step march; a premultiplied vec4."""
    col = (0.0, 0.0, 0.0, 0.0)
    avg_col = (0.0, 0.0, 0.0, 0.0)
    for step in range(STEPS):
        i = float(step)
        pt = ((0.8 + pow(i, 1.4) * 0.002) - ro[1]) / (rd[1] * 2.0 + 0.4)
        bpos = (ro[0] + pt * rd[0], ro[1] + pt * rd[1], ro[2] + pt * rd[2])
        p = (bpos[2], bpos[0])                      # bpos.zx
        rzt = tri_noise_2d(p, NOISE_SPEED, time)
        col2 = ((sin(1.0 - 2.15 + i * 0.043) * 0.5 + 0.5) * rzt,
                (sin(1.0 + 0.5 + i * 0.043) * 0.5 + 0.5) * rzt,
                (sin(1.0 - 1.2 + i * 0.043) * 0.5 + 0.5) * rzt,
                rzt)
        avg_col = mix4(avg_col, col2, 0.5)
        w = exp2(-i * 0.065 - 2.5) * smoothstep(0.0, 5.0, i)
        col = (col[0] + avg_col[0] * w, col[1] + avg_col[1] * w,
               col[2] + avg_col[2] * w, col[3] + avg_col[3] * w)
    return (col[0] * gain, col[1] * gain, col[2] * gain, col[3] * gain)


@kernel
def background(rd, style):
    """GLSL ``background(rd)``: dark blue, with softgl's gradient and violet band."""
    t = smoothstep(-0.05, 0.6, rd[1]) * style[3]
    band = smoothstep(-0.02, 0.08, rd[1]) * (1.0 - smoothstep(0.08, 0.4, rd[1])) * style[4]
    return (mix(HORIZON_COLOR[0], ZENITH_COLOR[0], t) + GLOW_COLOR[0] * band,
            mix(HORIZON_COLOR[1], ZENITH_COLOR[1], t) + GLOW_COLOR[1] * band,
            mix(HORIZON_COLOR[2], ZENITH_COLOR[2], t) + GLOW_COLOR[2] * band)


@kernel
def _shade_unit(rd, cam_pos, time, style):
    """GLSL ``sky_color(eye, rd)`` with alpha 1, for a unit rd."""
    ro = (cam_pos[0] * SKY_SCALE, cam_pos[1] * SKY_SCALE, cam_pos[2] * SKY_SCALE)
    col = background(rd, style)
    if rd[1] > 0.0:
        fade = smoothstep(0.0, 0.1, rd[1]) if style[2] > 0.5 else 1.0
        a = aurora(ro, rd, time, style[0])
        if style[1] > 0.5:
            a = (smoothstep(0.0, 1.5, a[0]), smoothstep(0.0, 1.5, a[1]),
                 smoothstep(0.0, 1.5, a[2]), smoothstep(0.0, 1.5, a[3]))
        aur = (a[0] * fade, a[1] * fade, a[2] * fade, a[3] * fade)
        col = (col[0] * (1.0 - aur[3]) + aur[0], col[1] * (1.0 - aur[3]) + aur[1],
               col[2] * (1.0 - aur[3]) + aur[2])
    return (col[0], col[1], col[2], 1.0)


@kernel
def sky_color(rd, uniforms):
    """The sky's RGBA (alpha 1) along the direction ``rd`` (normalised here).

    The reference port, callable from Python and from other kernels, e.g.
    to look up the sky along a mirrored ray.  ``uniforms`` is an
    :class:`AuroraUniforms` (its camera basis is not used, only ``ro``,
    ``time`` and ``style``).  Many directions at once are faster with
    :func:`sky_colors`.
    """
    return _shade_unit(normalize3(rd), uniforms.ro, uniforms.time, uniforms.style)


@kernel
def camera_ray(frag_x, frag_y, width, height, f, r, u, tan_half_fov, aspect):
    """GLSL ``rd`` of the fragment at ``gl_FragCoord.xy = (frag_x, frag_y)``.

    ``f``, ``r``, ``u``: the camera's forward, right and up vectors.
    """
    ndc_x = frag_x / width * 2.0 - 1.0
    ndc_y = frag_y / height * 2.0 - 1.0
    sx = ndc_x * aspect * tan_half_fov
    sy = ndc_y * tan_half_fov
    return normalize3((f[0] + sx * r[0] + sy * u[0], f[1] + sx * r[1] + sy * u[1],
                       f[2] + sx * r[2] + sy * u[2]))


@parallel_kernel
def _sky_reference(out, mask, full, time, cam_pos, f, r, u, tan_half_fov, aspect, style):
    # (A namedtuple holding tuples cannot be passed into a prange loop, so the
    # uniforms arrive one by one.)
    height, width = out.shape[0], out.shape[1]
    for row in prange(height):
        frag_y = height - row - 0.5          # gl_FragCoord.y of this row
        for col in range(width):
            if full or mask[row, col] != 0:
                rd = camera_ray(col + 0.5, frag_y, float(width), float(height),
                                f, r, u, tan_half_fov, aspect)
                rgba = _shade_unit(rd, cam_pos, time, style)
                for ch in range(4):
                    out[row, col, ch] = rgba[ch]


# =====================================================================
# Fast kernel: float32, vectorised over contiguous pixel spans
# =====================================================================
#
# Per-frame tables (see _frame_tables), index i = step:
#   step_dh[i]     0.8 + i^1.4 * 0.002 - ro.y: the distance along
#                  q = rd.zx / (rd.y * 2 + 0.4) of step i, so
#                  p_i = ro.zx + step_dh[i] * q
#   step_w[i, ch]  the weight of step i's noise value in channel ch of the
#                  final colour.  With w_i = exp2(-i * 0.065 - 2.5) *
#                  smoothstep(0, 5, i), avgCol_i = sum_{j <= i} 0.5^(i-j+1) col2_j
#                  and col = sum_i w_i avgCol_i = sum_j W_j col2_j with
#                  W_j = 0.5 * (w_j + W_{j+1}), W_20 = 0 (exact in real
#                  arithmetic).  col2_j = (c_j * rzt_j, rzt_j), so step_w[j] =
#                  W_j * (c_j, 1) * gain, divided by 1.5 with the soft
#                  composite (smoothstep(0, 1.5, x)'s scale, leaving
#                  clamp(x, 0, 1)).
#   rot            (cos, sin) of time * NOISE_SPEED, the displacement's turn
#   flags          the style's soft, fade, gradient and glow switches (0 or 1)

_F0 = np.float32(0.0)
_F1 = np.float32(1.0)
_F2 = np.float32(2.0)
_F3 = np.float32(3.0)
_F05 = np.float32(0.5)
_F04 = np.float32(0.4)
_TRI_LO = np.float32(0.01)
_TRI_HI = np.float32(0.49)
_TURN_C = np.float32(OCTAVE_TURN[0])
_TURN_S = np.float32(OCTAVE_TURN[1])
_POINT_TURN = np.float32(POINT_TURN)
_FREQ = np.float32(NOISE_FREQ)
_F13 = np.float32(1.3)
_F075 = np.float32(0.75)
_F121 = np.float32(1.21)
_F002 = np.float32(0.02)
_RZ_SCALE = np.float32(NOISE_SCALE)
_RZ_POWER = np.float32(NOISE_POWER)
_RZT_MAX = np.float32(0.55)


def _octave_constants():
    # z2 before and z after each octave's update, as GLSL's float32 loop
    # computes them (z2 *= 0.45, z *= 0.42 from 2.5 and 1.8)
    f32 = np.float32
    z, z2, divisor, amp = f32(1.8), f32(2.5), [], []
    for _ in range(OCTAVES):
        divisor.append(z2)
        z2 = f32(z2 * f32(0.45))
        z = f32(z * f32(0.42))
        amp.append(z)
    return tuple(divisor), tuple(amp)


_Z2, _AMP = _octave_constants()
_BG_LO = np.float32(-0.05)                 # background smoothstep(-0.05, 0.6, rd.y)
_BG_INV = np.float32(1.0 / 0.65)
_FADE_INV = np.float32(1.0 / 0.1)          # fade smoothstep(0, 0.1, rd.y)
_BAND_LO = np.float32(-0.02)               # band smoothstep(-0.02, 0.08, rd.y)
_BAND_LO_INV = np.float32(1.0 / 0.1)
_BAND_HI = np.float32(0.08)                # ... * (1 - smoothstep(0.08, 0.4, rd.y))
_BAND_HI_INV = np.float32(1.0 / 0.32)
_HORIZON = tuple(np.float32(c) for c in HORIZON_COLOR)
_ZENITH = tuple(np.float32(c) for c in ZENITH_COLOR)
_GLOW = tuple(np.float32(c) for c in GLOW_COLOR)


@kernel(inline="always")
def _tri_f(x):
    # clamp(abs(fract(x) - 0.5), 0.01, 0.49); x - floor(x) is exact in float32
    d = np.abs(x - np.floor(x) - _F05)
    d = _TRI_LO if d < _TRI_LO else d
    return _TRI_HI if d > _TRI_HI else d


@kernel(inline="always")
def _unit_smoothstep(t):
    # smoothstep's Hermite step on an already scaled t
    t = _F0 if t < _F0 else t
    t = _F1 if t > _F1 else t
    return t * t * (_F3 - _F2 * t)


@kernel(inline="always")
def _octave_f(pa, pb, ba, bb, rz, z2, amp, rc, rs):
    # one triNoise2d octave; (rc, rs) = (cos, sin) of the displacement's turn
    ta = _tri_f(ba * _FREQ)
    tb = _tri_f(bb * _FREQ)
    ga = (ta + tb) * _F075
    gb = _tri_f(bb * _FREQ + ta) * _F075
    # dg *= rot(a): (c ga + s gb, -s ga + c gb)
    pa = pa - (rc * ga + rs * gb) / z2
    pb = pb - (-rs * ga + rc * gb) / z2
    m = _F121 + (rz - _F1) * _F002
    pa = pa * m
    pb = pb * m
    rz = rz + _tri_f(pa + _tri_f(pb)) * amp
    # p *= -OCTAVE_TURN
    na = -(_TURN_C * pa + _TURN_S * pb)
    nb = -(-_TURN_S * pa + _TURN_C * pb)
    return na, nb, ba * _F13, bb * _F13, rz


@kernel(inline="always")
def _tri_noise_f(pa, pb, rot):
    """triNoise2d at p = (pa, pb), its five octaves unrolled (float32)."""
    a = pa * _POINT_TURN
    c = fastmath.cos(a)
    s = fastmath.sin(a)
    pa, pb = c * pa + s * pb, -s * pa + c * pb
    ba, bb = pa, pb
    rz = _F0
    rc, rs = rot
    pa, pb, ba, bb, rz = _octave_f(pa, pb, ba, bb, rz, _Z2[0], _AMP[0], rc, rs)
    pa, pb, ba, bb, rz = _octave_f(pa, pb, ba, bb, rz, _Z2[1], _AMP[1], rc, rs)
    pa, pb, ba, bb, rz = _octave_f(pa, pb, ba, bb, rz, _Z2[2], _AMP[2], rc, rs)
    pa, pb, ba, bb, rz = _octave_f(pa, pb, ba, bb, rz, _Z2[3], _AMP[3], rc, rs)
    pa, pb, ba, bb, rz = _octave_f(pa, pb, ba, bb, rz, _Z2[4], _AMP[4], rc, rs)
    # clamp(1 / pow(rz * 29, 1.3), 0, 0.55); rz >= 0.01 * sum(z) > 0
    v = _F1 / fastmath.pow(rz * _RZ_SCALE, _RZ_POWER)
    return v if v < _RZT_MAX else _RZT_MAX


# ------------------------------------------------------------- span loops
# Each loop writes exactly one array, so LLVM vectorises it without
# a pile of runtime alias checks.

@kernel(inline="always")
def _ray_y(dx, dy, dz):
    # rd.y of the unit ray along d
    return dy / np.sqrt(dx * dx + dy * dy + dz * dz)


@kernel(inline="always")
def _ray_q(dx, dy, dz, axis):
    # rd[axis] / (max(rd.y, 0) * 2 + 0.4) of the unit ray along d: the march
    # reaches p = ro.zx + pt * rd.zx = ro.zx + (layer height - ro.y) * q.
    # (max: below the horizon the divisor could reach 0; those pixels are
    # faded out anyway, as the GLSL skips them.)
    inv_len = _F1 / np.sqrt(dx * dx + dy * dy + dz * dz)
    ry = dy * inv_len
    ry = ry if ry > _F0 else _F0
    da = dz if axis == 2 else dx
    return da * inv_len / (ry * _F2 + _F04)


@kernel
def _span_rdy(rdy, ndc_x, base, side):
    # rd.y for the pixels of a row span: d = base + ndc_x * side
    for k in range(rdy.shape[0]):
        x = ndc_x[k]
        rdy[k] = _ray_y(base[0] + x * side[0], base[1] + x * side[1], base[2] + x * side[2])


@kernel
def _span_q(q, ndc_x, base, side, axis):
    # q.z (axis 2) or q.x (axis 0) for the pixels of a row span
    for k in range(q.shape[0]):
        x = ndc_x[k]
        q[k] = _ray_q(base[0] + x * side[0], base[1] + x * side[1], base[2] + x * side[2], axis)


@kernel
def _dirs_rdy(rdy, dirs):
    # rd.y for a flat (n, 3) array of directions
    for k in range(rdy.shape[0]):
        rdy[k] = _ray_y(dirs[3 * k], dirs[3 * k + 1], dirs[3 * k + 2])


@kernel
def _dirs_q(q, dirs, axis):
    for k in range(q.shape[0]):
        q[k] = _ray_q(dirs[3 * k], dirs[3 * k + 1], dirs[3 * k + 2], axis)


@kernel
def _span_composite(out, acc, rdy, flags):
    # background, fade and aurora over it; out and acc are flat RGBA spans;
    # flags: the style's soft, fade, gradient and glow switches
    soft = flags[0] > _F05
    use_fade = flags[1] > _F05
    gradient = flags[2]
    glow = flags[3]
    for k in range(rdy.shape[0]):
        y = rdy[k]
        t = _unit_smoothstep((y - _BG_LO) * _BG_INV) * gradient
        band = _unit_smoothstep((y - _BAND_LO) * _BAND_LO_INV) \
            * (_F1 - _unit_smoothstep((y - _BAND_HI) * _BAND_HI_INV)) * glow
        up = _F1 if y > _F0 else _F0
        fade = _unit_smoothstep(y * _FADE_INV) if use_fade else up
        a0 = acc[4 * k]
        a1 = acc[4 * k + 1]
        a2 = acc[4 * k + 2]
        a3 = acc[4 * k + 3]
        if soft:
            a0 = _unit_smoothstep(a0)
            a1 = _unit_smoothstep(a1)
            a2 = _unit_smoothstep(a2)
            a3 = _unit_smoothstep(a3)
        a = a3 * fade
        keep = _F1 - a
        out[4 * k] = (_HORIZON[0] * (_F1 - t) + _ZENITH[0] * t + _GLOW[0] * band) * keep \
            + a0 * fade
        out[4 * k + 1] = (_HORIZON[1] * (_F1 - t) + _ZENITH[1] * t + _GLOW[1] * band) * keep \
            + a1 * fade
        out[4 * k + 2] = (_HORIZON[2] * (_F1 - t) + _ZENITH[2] * t + _GLOW[2] * band) * keep \
            + a2 * fade
        out[4 * k + 3] = _F1


# The march works on chunks of at most MARCH_CHUNK pixels in one flat
# buffer: q.z, q.x and the four accumulator channels, each at a fixed
# offset (k, CH + k, 2 CH + k, ...).  Fixed offsets tell LLVM that the
# streams cannot overlap, so the loop vectorises with no run-time alias
# checks; planar channels need no shuffles to split RGBA lanes in the
# hottest loop (11% fewer instructions than an interleaved accumulator, the
# same arithmetic and bits).
MARCH_CHUNK = 256
_CH = MARCH_CHUNK


@kernel
def _span_march_two_steps(buf, m, pa0, pb0, dh, dh2, w, w2, rot):
    # march steps i and i + 1 for the m pixels of a chunk: two independent
    # noise chains in one loop body, so the out-of-order core overlaps their
    # latencies; the accumulation keeps the order of two single steps (same
    # bits)
    for k in range(m):
        z = buf[k]
        x = buf[_CH + k]
        rzt = _tri_noise_f(fma(dh, z, pa0), fma(dh, x, pb0), rot)
        rzt2 = _tri_noise_f(fma(dh2, z, pa0), fma(dh2, x, pb0), rot)
        buf[2 * _CH + k] = fma(rzt2, w2[0], fma(rzt, w[0], buf[2 * _CH + k]))
        buf[3 * _CH + k] = fma(rzt2, w2[1], fma(rzt, w[1], buf[3 * _CH + k]))
        buf[4 * _CH + k] = fma(rzt2, w2[2], fma(rzt, w[2], buf[4 * _CH + k]))
        buf[5 * _CH + k] = fma(rzt2, w2[3], fma(rzt, w[3], buf[5 * _CH + k]))


@kernel
def _march(buf, m, tables):
    """All STEPS march steps for the m pixels of a chunk buffer, two at a time."""
    step_dh, step_w, rot, pa0, pb0, flags = tables
    for c in range(2 * _CH, 6 * _CH):
        buf[c] = _F0
    for i in range(0, STEPS, 2):
        w = (step_w[i, 0], step_w[i, 1], step_w[i, 2], step_w[i, 3])
        w2 = (step_w[i + 1, 0], step_w[i + 1, 1], step_w[i + 1, 2], step_w[i + 1, 3])
        _span_march_two_steps(buf, m, pa0, pb0, step_dh[i], step_dh[i + 1], w, w2, rot)


@kernel
def _unpack_acc(acc, buf, m):
    # the chunk's planar accumulator into the span's flat RGBA one
    for k in range(m):
        acc[4 * k] = buf[2 * _CH + k]
        acc[4 * k + 1] = buf[3 * _CH + k]
        acc[4 * k + 2] = buf[4 * _CH + k]
        acc[4 * k + 3] = buf[5 * _CH + k]


@kernel
def _scratch_views(scratch, n):
    # rd.y (n) and the RGBA accumulator (4n) of a span, and the march's
    # chunk buffer (6 MARCH_CHUNK), in one flat per-thread buffer of
    # 5 * capacity + 6 * MARCH_CHUNK floats
    cap = (scratch.shape[0] - 6 * _CH) // 5
    return scratch[:n], scratch[cap:cap + 4 * n], scratch[5 * cap:5 * cap + 6 * _CH]


@kernel
def _shade_span(out, ndc_x, base, side, tables, scratch):
    """Shade one contiguous span of a camera row (flat RGBA ``out``)."""
    n = ndc_x.shape[0]
    rdy, acc, buf = _scratch_views(scratch, n)
    _span_rdy(rdy, ndc_x, base, side)
    acc[:] = _F0
    # rd.y's sign is monotone along a row (d.y is linear in ndc.x), so the
    # pixels above the horizon are one sub-span [lo, hi): march only those.
    lo = 0
    while lo < n and not rdy[lo] > _F0:
        lo += 1
    hi = n
    while hi > lo and not rdy[hi - 1] > _F0:
        hi -= 1
    c = lo
    while c < hi:
        e = min(c + _CH, hi)
        m = e - c
        _span_q(buf[:m], ndc_x[c:e], base, side, 2)
        _span_q(buf[_CH:_CH + m], ndc_x[c:e], base, side, 0)
        _march(buf, m, tables)
        _unpack_acc(acc[4 * c:4 * e], buf, m)
        c = e
    _span_composite(out, acc, rdy, tables[5])


@kernel
def _tables_tuple(step_dh, step_w, rot_table, pa0, pb0, flags_table):
    # (built inside each prange iteration: a tuple holding tuples cannot be
    # passed into the loop)
    rot = (rot_table[0], rot_table[1])
    flags = (flags_table[0], flags_table[1], flags_table[2], flags_table[3])
    return (step_dh, step_w, rot, pa0, pb0, flags)


@parallel_kernel
def _sky_fast(out, mask, full, row_stride, ndc_x_table, base_rows, side,
              step_dh, step_w, rot_table, pa0, pb0, flags_table):
    height, width = out.shape[0], out.shape[1]
    flat = out.reshape(-1)
    # Rows in a strided order (row_stride is coprime with height) so that
    # each thread's share mixes sky-heavy and ground rows.
    for j in prange(height):
        row = (j * row_stride) % height
        tables = _tables_tuple(step_dh, step_w, rot_table, pa0, pb0, flags_table)
        scratch = np.empty(5 * width + 6 * _CH, np.float32)
        base = (base_rows[row, 0], base_rows[row, 1], base_rows[row, 2])
        start = row * width
        c = 0
        while c < width:
            if not full:
                while c < width and mask[row, c] == 0:
                    c += 1
                if c == width:
                    break
            c_end = width
            if not full:
                c_end = c
                while c_end < width and mask[row, c_end] != 0:
                    c_end += 1
            _shade_span(flat[4 * (start + c):4 * (start + c_end)], ndc_x_table[c:c_end],
                        base, side, tables, scratch)
            c = c_end


@kernel
def _shade_dirs(out, dirs, tables, scratch):
    """Shade a span of arbitrary directions (flat (n, 3) in, flat RGBA out)."""
    n = dirs.shape[0] // 3
    rdy, acc, buf = _scratch_views(scratch, n)
    _dirs_rdy(rdy, dirs)
    c = 0
    while c < n:
        e = min(c + _CH, n)
        m = e - c
        _dirs_q(buf[:m], dirs[3 * c:3 * e], 2)
        _dirs_q(buf[_CH:_CH + m], dirs[3 * c:3 * e], 0)
        _march(buf, m, tables)
        _unpack_acc(acc[4 * c:4 * e], buf, m)
        c = e
    _span_composite(out, acc, rdy, tables[5])


_DIRS_CHUNK = 512


@parallel_kernel
def _sky_dirs_fast(out, dirs, step_dh, step_w, rot_table, pa0, pb0, flags_table):
    n = dirs.shape[0] // 3
    chunks = (n + _DIRS_CHUNK - 1) // _DIRS_CHUNK
    for j in prange(chunks):
        tables = _tables_tuple(step_dh, step_w, rot_table, pa0, pb0, flags_table)
        k0 = j * _DIRS_CHUNK
        k1 = min(k0 + _DIRS_CHUNK, n)
        scratch = np.empty(5 * _DIRS_CHUNK + 6 * _CH, np.float32)
        _shade_dirs(out[4 * k0:4 * k1], dirs[3 * k0:3 * k1], tables, scratch)


# ------------------------------------------------------------- per frame

def _frame_tables(uniforms):
    """The per-frame tables of the fast kernel (see the comment above _F0)."""
    u = uniforms
    f32 = np.float32
    gain, soft, fade, gradient, glow = u.style
    i = np.arange(STEPS, dtype=np.float64)
    ro = np.asarray(u.ro, np.float64) * SKY_SCALE
    step_dh = (0.8 + i ** 1.4 * 0.002) - ro[1]
    t = np.clip(i / 5.0, 0.0, 1.0)
    w = np.exp2(-i * 0.065 - 2.5) * (t * t * (3.0 - 2.0 * t))
    big_w = np.zeros(STEPS + 1)
    for j in range(STEPS - 1, -1, -1):
        big_w[j] = 0.5 * (w[j] + big_w[j + 1])
    colour = np.sin(1.0 - np.array([2.15, -0.5, 1.2])[None, :] + i[:, None] * 0.043) * 0.5 + 0.5
    step_w = np.empty((STEPS, 4))
    step_w[:, :3] = colour * big_w[:STEPS, None]
    step_w[:, 3] = big_w[:STEPS]
    step_w *= gain / (1.5 if soft > 0.5 else 1.0)
    # the displacement's turn as GLSL evaluates its angle, in float32
    ang = float(f32(u.time) * f32(NOISE_SPEED))
    rot = np.array([np.cos(ang), np.sin(ang)], f32)
    flags = np.array([soft, fade, gradient, glow], f32)
    pa0 = f32(ro[2])     # ro.zx
    pb0 = f32(ro[0])
    return (step_dh.astype(f32), np.ascontiguousarray(step_w, f32), rot, pa0, pb0, flags)


def _camera_tables(width, height, uniforms):
    """Per-column ndc.x, per-row ``fwd + ndc.y * tan * up`` and ``aspect * tan * right``."""
    u = uniforms
    ndc_x = ((np.arange(width) + 0.5) / width * 2.0 - 1.0).astype(np.float32)
    ndc_y = (height - np.arange(height) - 0.5) / height * 2.0 - 1.0
    base_rows = (np.asarray(u.cam_fwd)[None, :]
                 + ndc_y[:, None] * u.tan_half_fov * np.asarray(u.cam_up)[None, :])
    side = np.asarray(u.cam_right) * (u.aspect * u.tan_half_fov)
    return ndc_x, np.ascontiguousarray(base_rows, np.float32), tuple(np.float32(v) for v in side)


def _check_target(out):
    if not isinstance(out, np.ndarray) or out.dtype != np.float32 or out.ndim != 3 \
            or out.shape[2] != 4 or not out.flags.c_contiguous:
        raise ValueError("out must be a C-contiguous (H, W, 4) float32 array")
    h, w = out.shape[:2]
    if not (1 <= h <= MAX_FRAMEBUFFER_SIZE and 1 <= w <= MAX_FRAMEBUFFER_SIZE):
        raise ValueError(f"framebuffer size {w}x{h} out of range")


def _check_uniforms(uniforms):
    if not isinstance(uniforms, AuroraUniforms):
        raise TypeError("uniforms must be an AuroraUniforms")
    u = uniforms.canonical()
    values = (u.time, u.tan_half_fov, u.aspect) + u.ro + u.cam_right + u.cam_up + u.cam_fwd \
        + u.style
    if not all(np.isfinite(values)):
        raise ValueError("uniforms must be finite")
    return u


def _method(method, kernel):
    # ``kernel=`` is the old spelling of ``method=`` (the other shaders' name)
    if kernel is not None:
        warnings.warn("aurora: kernel= is now method=, as in the other shaders",
                      DeprecationWarning, stacklevel=3)
        return kernel
    return method


def shade_sky(out, mask, uniforms, *, method="fast", kernel=None):
    """Write the sky into ``out`` (H, W, 4) float32 where ``mask`` (H, W) is true.

    Pixels where the mask is false are left untouched; ``mask=None`` shades
    every pixel.  Alpha is 1.  ``method`` is ``"fast"`` (float32, vectorised)
    or ``"reference"`` (the scalar float64 port); ``kernel`` its old name.
    """
    kernel = _method(method, kernel)
    _check_target(out)
    u = _check_uniforms(uniforms)
    h, w = out.shape[:2]
    full = mask is None
    if full:
        mask8 = np.ones((1, 1), np.uint8)
    else:
        mask = np.asarray(mask)
        if mask.shape != (h, w) or mask.dtype not in (np.bool_, np.uint8):
            raise ValueError(f"mask must be a ({h}, {w}) bool or uint8 array")
        mask8 = np.ascontiguousarray(mask).view(np.uint8)
    if kernel == "reference":
        _sky_reference(out, mask8, full, u.time, u.ro, u.cam_fwd, u.cam_right, u.cam_up,
                       u.tan_half_fov, u.aspect, u.style)
    elif kernel == "fast":
        ndc_x, base_rows, side = _camera_tables(w, h, u)
        _sky_fast(out, mask8, full, row_stride(h), ndc_x, base_rows, side, *_frame_tables(u))
    else:
        raise ValueError(f"method must be 'fast' or 'reference', got {kernel!r}")
    return out


def render_sky(width, height, uniforms, *, method="fast", kernel=None):
    """The sky over a whole (width, height) screen: (H, W, 4) float32, row 0 at the top."""
    out = np.empty((int(height), int(width), 4), np.float32)
    return shade_sky(out, None, uniforms, method=_method(method, kernel))


def sky_colors(dirs, uniforms):
    """The sky's RGBA along each direction of ``dirs`` (..., 3): (..., 4) float32.

    The fast kernel of :func:`render_sky` on arbitrary (not necessarily
    unit) directions, e.g. the mirrored view rays of the water's reflection.
    """
    u = _check_uniforms(uniforms)
    d = np.ascontiguousarray(dirs, np.float32)
    if d.shape[-1] != 3:
        raise ValueError("dirs must have shape (..., 3)")
    out = np.empty(d.shape[:-1] + (4,), np.float32)
    if d.size:
        _sky_dirs_fast(out.reshape(-1), d.reshape(-1), *_frame_tables(u))
    return out


def warm_up():
    """Compile (or load from the cache) every kernel of this module now."""
    u = AuroraUniforms.look_at((0.0, 3.0, 0.0), (0.0, 7.0, -20.0), 60.0, 2.0)
    render_sky(4, 2, u)
    render_sky(4, 2, u, method="reference")
    shade_sky(np.zeros((2, 4, 4), np.float32), np.ones((2, 4), bool), u)
    sky_colors(np.ones((1, 3)), u)
    sky_color((0.0, 1.0, 0.0), u)
