"""The aurora skybox: a port of ``glsl/aurora.frag`` (the paper's §5).

A full-screen fragment stage.  For a view ray (ro, rd) it ray-marches 20
steps with the paper's step ``pt = ((0.8 + i^1.4 * 0.002) - ro.y) / (rd.y * 2
+ 0.4)``, samples a 2-D triangle-wave noise at ``bpos.zx``, colours each
sample by its step index, averages (``avgCol = mix(avgCol, col2, 0.5)``) and
accumulates with the weight ``exp2(-i * 0.065 - 2.5) * smoothstep(0, 5, i)``;
the result is composited over a dark blue gradient above the horizon.

Scene scale: the march's layer is at y = 0.8 "sky units" and the paper's
formula wants the ray origin well below it, while softgl's scene has its
camera a few world units above y = 0.  The ray origin of the march is
therefore the camera position times ``SKY_SCALE`` (0.02): the layer sits
0.8 / 0.02 = 40 world units up, and moving the camera moves the curtains a
little (parallax of a far layer).  Keep the camera below about 30 units.

Public API
----------
``AuroraUniforms``  the camera and time, the same values the GLSL gets
                    (``gl_uniforms(width, height)`` gives its uniform dict).
``shade_sky(out, mask, uniforms)``  write the sky into ``out`` where ``mask``.
``render_sky(width, height, uniforms)``  the whole screen, (H, W, 4) float32.
``sky_color(rd, uniforms)``  one direction, from Python or from a kernel
                    (e.g. the reflection pass looking along a mirrored ray).
``sky_colors(dirs, uniforms)``  many directions at once, fast kernel.
``warm_up()``       compile or load every kernel before the first frame.

Two kernels compute the same image:

* the **reference** kernel is the obvious scalar port: per pixel, the GLSL's
  loops and built-ins (C library calls) as written, in float64;
* the **fast** kernel (the default) is float32 and restructured so that LLVM
  vectorises it (DESIGN.md §6): the pixel loop is innermost over contiguous
  row spans, everything that depends only on the step or octave index and
  the uniforms is a per-frame table, the five octaves are unrolled, the
  avgCol recurrence is folded into per-step weights, the divide by
  ``rd.y * 2 + 0.4`` is done once per pixel, and rows are cut to the part
  above the horizon before the march.

Both agree with llvmpipe running the GLSL far within the project's image
thresholds (mean abs error about 4e-8, PSNR above 130 dB at 160x90);
``tests/shaders/test_aurora.py`` prints the figures.  Two places where the
fast kernel computes the GLSL differently, exactly in real arithmetic:
``pow(x, 1.5)`` is ``x * sqrt(x)`` and ``floor(x + 0.5)`` in ``tri`` is
``rint(x)`` (they differ only at half-integers, where ``tri`` is 0.5 either
way).  With the exponent 1.5 no polynomial from :mod:`softgl.glsl.fastmath`
is needed: every other transcendental of the GLSL (``pow(i, 1.4)``,
``exp2``, ``sin`` of the step colours, ``cos``/``sin`` of the octave turns)
depends only on the step or octave index and the time, so it is in the
tables.  The loops vectorise with no libm calls left (LLVM's loop-vectorize
remarks: width 8 on every span loop; ``test_the_march_loop_is_vectorised``
checks the assembly).

Speed (``python benchmarks/bench_aurora.py``, 1280x720, 2 cores, about 2/3
of the screen sky): the fast kernel takes 30 ms with the 512-bit vectors
softgl picks on AVX-512 CPUs (about 1.5x that with 256-bit ones), the
reference kernel 1.7 s and llvmpipe 181 ms.  The march loop runs two
steps per loop body (two independent noise chains for the out-of-order
core: 5-8% faster than one); four spilled registers and gained nothing,
and planar accumulators (no lane shuffles) gained about 3%, so the loop is
bound by its arithmetic, mostly the triangle waves' roundings.
Compiling the fast kernel takes about 5 s once; later processes load it
from Numba's cache in about 0.3 s (:func:`warm_up` does either ahead of
the first frame).
"""

from collections import namedtuple

import numpy as np
from numba import prange

from .._jit import kernel, parallel_kernel
from ..config import MAX_FRAMEBUFFER_SIZE
from ..glsl.fastmath import fma
from ..glsl import (
    abs, clamp, exp2, floor, mix, mix4, normalize3, pow, smoothstep, sin, cos,
)
from ..rows import row_stride
from . import glsl_source

#: GLSL source of the original (``softgl/shaders/glsl/aurora.frag``).
GLSL_FILE = "aurora.frag"

# The GLSL's constants; keep them equal to the ones in aurora.frag.
SKY_SCALE = 0.02      # world units -> sky units for the ray origin
NOISE_SCALE = 2.5     # sky units -> noise units
NOISE_SPEED = 0.06    # triNoise2d's time factor
AURORA_GAIN = 1.8     # brightness of the accumulated curtains
STEPS = 20            # ray-march steps
assert STEPS % 2 == 0, "the fast kernel marches two steps per loop body"
OCTAVES = 5           # noise octaves
HORIZON_COLOR = (0.050, 0.045, 0.130)
ZENITH_COLOR = (0.004, 0.008, 0.035)
GLOW_COLOR = (0.10, 0.02, 0.14)   # the violet band above the horizon


def glsl() -> str:
    """The GLSL original, the reference this module is tested against."""
    return glsl_source(GLSL_FILE)


class AuroraUniforms(namedtuple("AuroraUniforms", [
        "time", "ro", "cam_right", "cam_up", "cam_fwd", "tan_half_fov", "aspect"])):
    """The aurora's uniforms; the GLSL's ``u_<name>`` (plus ``u_resolution``).

    ``ro`` is the camera position in world units (y up); ``cam_right``,
    ``cam_up`` and ``cam_fwd`` are its orthonormal basis in world space;
    ``tan_half_fov`` is tan of half the vertical field of view and
    ``aspect`` is width / height.  A pixel's view ray is
    ``normalize(fwd + ndc.x * aspect * tan_half_fov * right
    + ndc.y * tan_half_fov * up)`` with ``ndc = gl_FragCoord.xy / resolution
    * 2 - 1``.
    """

    __slots__ = ()

    @classmethod
    def look_at(cls, eye, target, fov_y_degrees, aspect, time=0.0, up=(0.0, 1.0, 0.0)):
        """Uniforms for a camera at ``eye`` looking at ``target``."""
        eye = np.asarray(eye, np.float64)
        fwd = np.asarray(target, np.float64) - eye
        fwd /= np.linalg.norm(fwd)
        right = np.cross(fwd, np.asarray(up, np.float64))
        right /= np.linalg.norm(right)
        cam_up = np.cross(right, fwd)
        return cls(time, eye, right, cam_up, fwd, np.tan(np.radians(fov_y_degrees) / 2.0),
                   aspect).canonical()

    def canonical(self):
        """The same uniforms as Python floats and 3-tuples of floats.

        Kernels are compiled for these types once; other numeric types would
        compile (and cache) another specialisation.
        """
        def vec3(v):
            x, y, z = (float(c) for c in v)
            return (x, y, z)

        return AuroraUniforms(float(self.time), vec3(self.ro), vec3(self.cam_right),
                              vec3(self.cam_up), vec3(self.cam_fwd),
                              float(self.tan_half_fov), float(self.aspect))

    def gl_uniforms(self, width, height):
        """The GLSL uniform dict for a (width, height) target."""
        u = self.canonical()
        return {"u_resolution": (float(width), float(height)), "u_time": u.time,
                "u_ro": u.ro, "u_cam_right": u.cam_right, "u_cam_up": u.cam_up,
                "u_cam_fwd": u.cam_fwd, "u_tan_half_fov": u.tan_half_fov,
                "u_aspect": u.aspect}


# =====================================================================
# Reference kernel: the GLSL line by line (float64, C library built-ins)
# =====================================================================

@kernel
def tri(x):
    """Triangle wave of period 1: distance from x to the nearest integer."""
    return abs(x - floor(x + 0.5))


@kernel
def rot2_mul(a, v):
    """GLSL ``rot2(a) * v``: v turned counter-clockwise by the angle a."""
    c = cos(a)
    s = sin(a)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])


@kernel
def tri_noise_2d(p, spd, time):
    """GLSL ``triNoise2d(p, spd)`` with ``u_time = time``; in [0, 0.55]."""
    px = p[0] * NOISE_SCALE
    py = p[1] * NOISE_SCALE
    rz = 0.0
    amp = 1.0
    bend = 1.0
    for k in range(OCTAVES):
        fk = float(k)
        d = (tri(py * 0.9 + tri(px * 0.6)) - 0.25, tri(px * 0.7 + tri(py * 0.5)) - 0.25)
        d = rot2_mul(time * spd * (1.0 + 0.35 * fk) + fk, d)
        px += d[0] * bend
        py += d[1] * bend
        rz += amp * tri(px + 0.5 * tri(py * 0.8))
        # p = OCTAVE_STEP * p, OCTAVE_STEP = mat2(0.8, 0.6, -0.6, 0.8) * 1.7
        px, py = (0.8 * px - 0.6 * py) * 1.7, (0.6 * px + 0.8 * py) * 1.7
        amp *= 0.5
        bend *= 0.7
    return clamp(1.0 / pow(rz * 16.0, 1.5), 0.0, 0.55)


@kernel
def aurora(ro, rd, time):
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
    return (col[0] * AURORA_GAIN, col[1] * AURORA_GAIN,
            col[2] * AURORA_GAIN, col[3] * AURORA_GAIN)


@kernel
def background(rd):
    """GLSL ``background(rd)``: the dark blue gradient with a violet band."""
    t = smoothstep(-0.05, 0.6, rd[1])
    band = smoothstep(-0.02, 0.08, rd[1]) * (1.0 - smoothstep(0.08, 0.4, rd[1]))
    return (mix(HORIZON_COLOR[0], ZENITH_COLOR[0], t) + GLOW_COLOR[0] * band,
            mix(HORIZON_COLOR[1], ZENITH_COLOR[1], t) + GLOW_COLOR[1] * band,
            mix(HORIZON_COLOR[2], ZENITH_COLOR[2], t) + GLOW_COLOR[2] * band)


@kernel
def _shade_unit(rd, cam_pos, time):
    """GLSL ``main()`` after the view ray: the sky colour along a unit rd."""
    ro = (cam_pos[0] * SKY_SCALE, cam_pos[1] * SKY_SCALE, cam_pos[2] * SKY_SCALE)
    col = background(rd)
    if rd[1] > 0.0:
        fade = smoothstep(0.0, 0.1, rd[1])
        a = aurora(ro, rd, time)
        aur = (smoothstep(0.0, 1.5, a[0]) * fade, smoothstep(0.0, 1.5, a[1]) * fade,
               smoothstep(0.0, 1.5, a[2]) * fade, smoothstep(0.0, 1.5, a[3]) * fade)
        col = (col[0] * (1.0 - aur[3]) + aur[0], col[1] * (1.0 - aur[3]) + aur[1],
               col[2] * (1.0 - aur[3]) + aur[2])
    return (col[0], col[1], col[2], 1.0)


@kernel
def sky_color(rd, uniforms):
    """The sky's RGBA (alpha 1) along the direction ``rd`` (normalised here).

    The reference port, callable from Python and from other kernels, e.g.
    to look up the sky along a mirrored ray.  ``uniforms`` is an
    :class:`AuroraUniforms` (its camera basis is not used, only ``ro`` and
    ``time``).  Many directions at once are faster with :func:`sky_colors`.
    """
    return _shade_unit(normalize3(rd), uniforms.ro, uniforms.time)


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
def _sky_reference(out, mask, full, time, cam_pos, f, r, u, tan_half_fov, aspect):
    # (A namedtuple holding tuples cannot be passed into a prange loop, so the
    # uniforms arrive one by one.)
    height, width = out.shape[0], out.shape[1]
    for row in prange(height):
        frag_y = height - row - 0.5          # gl_FragCoord.y of this row
        for col in range(width):
            if full or mask[row, col] != 0:
                rd = camera_ray(col + 0.5, frag_y, float(width), float(height),
                                f, r, u, tan_half_fov, aspect)
                rgba = _shade_unit(rd, cam_pos, time)
                for ch in range(4):
                    out[row, col, ch] = rgba[ch]


# =====================================================================
# Fast kernel: float32, vectorised over contiguous pixel spans
# =====================================================================
#
# Per-frame tables (see _frame_tables), index i = step, k = octave:
#   step_dh[i]     (0.8 + i^1.4 * 0.002 - ro.y) * NOISE_SCALE: the noise-space
#                  distance along q = rd.zx / (rd.y * 2 + 0.4) of step i, so
#                  p_i = NOISE_SCALE * ro.zx + step_dh[i] * q
#   step_w[i, ch]  the weight of step i's noise value in channel ch of the
#                  final colour.  With w_i = exp2(-i * 0.065 - 2.5) *
#                  smoothstep(0, 5, i), avgCol_i = sum_{j <= i} 0.5^(i-j+1) col2_j
#                  and col = sum_i w_i avgCol_i = sum_j W_j col2_j with
#                  W_j = 0.5 * (w_j + W_{j+1}), W_20 = 0 (exact in real
#                  arithmetic).  col2_j = (c_j * rzt_j, rzt_j), so step_w[j] =
#                  W_j * (c_j, 1) * AURORA_GAIN / 1.5; the 1 / 1.5 is
#                  smoothstep(0, 1.5, x)'s scale, leaving clamp(x, 0, 1).
#   rot[2k:2k+2]   (cos a_k, sin a_k) * bend_k with a_k = time * NOISE_SPEED *
#                  (1 + 0.35 k) + k, the time-dependent turn of octave k's
#                  displacement times its strength.

_F0 = np.float32(0.0)
_F1 = np.float32(1.0)
_F2 = np.float32(2.0)
_F3 = np.float32(3.0)
_F025 = np.float32(0.25)
_F05 = np.float32(0.5)
_F06 = np.float32(0.6)
_F07 = np.float32(0.7)
_F08 = np.float32(0.8)
_F09 = np.float32(0.9)
_F04 = np.float32(0.4)
# OCTAVE_STEP = mat2(0.8, 0.6, -0.6, 0.8) * 1.7, entries in row-major maths order
_OCT_A = np.float32(0.8 * 1.7)
_OCT_B = np.float32(0.6 * 1.7)
_RZ_SCALE = np.float32(16.0)
_RZT_MAX = np.float32(0.55)
_AMP = tuple(np.float32(0.5 ** k) for k in range(OCTAVES))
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
    # |x - round(x)|; rint rounds halves to even where GLSL's floor(x + 0.5)
    # rounds them up, which gives the same distance 0.5.
    return np.abs(x - np.rint(x))


@kernel(inline="always")
def _unit_smoothstep(t):
    # smoothstep's Hermite step on an already scaled t
    t = _F0 if t < _F0 else t
    t = _F1 if t > _F1 else t
    return t * t * (_F3 - _F2 * t)


@kernel(inline="always")
def _octave_f(pa, pb, rz, amp, rc, rs):
    # one triNoise2d octave on p = (pa, pb); rc, rs = (cos, sin) * bend
    # (multiply-adds fused explicitly: fewer instructions in the hottest
    # loop of the frame, and the same rounding in every lane and process)
    d0 = _tri_f(fma(pb, _F09, _tri_f(pa * _F06))) - _F025
    d1 = _tri_f(fma(pa, _F07, _tri_f(pb * _F05))) - _F025
    pa = fma(rc, d0, fma(-rs, d1, pa))
    pb = fma(rs, d0, fma(rc, d1, pb))
    rz = fma(amp, _tri_f(fma(_F05, _tri_f(pb * _F08), pa)), rz)
    return pa, pb, rz


@kernel(inline="always")
def _octave_step(pa, pb):
    return fma(_OCT_A, pa, -_OCT_B * pb), fma(_OCT_B, pa, _OCT_A * pb)


@kernel(inline="always")
def _tri_noise_f(pa, pb, rot):
    """triNoise2d on a noise-space point (already times NOISE_SCALE), unrolled."""
    rz = _F0
    pa, pb, rz = _octave_f(pa, pb, rz, _AMP[0], rot[0], rot[1])
    pa, pb = _octave_step(pa, pb)
    pa, pb, rz = _octave_f(pa, pb, rz, _AMP[1], rot[2], rot[3])
    pa, pb = _octave_step(pa, pb)
    pa, pb, rz = _octave_f(pa, pb, rz, _AMP[2], rot[4], rot[5])
    pa, pb = _octave_step(pa, pb)
    pa, pb, rz = _octave_f(pa, pb, rz, _AMP[3], rot[6], rot[7])
    pa, pb = _octave_step(pa, pb)
    pa, pb, rz = _octave_f(pa, pb, rz, _AMP[4], rot[8], rot[9])
    # clamp(1 / pow(x, 1.5), 0, 0.55) with x = rz * 16 >= 0; pow(x, 1.5) is
    # x * sqrt(x) exactly, and 1 / 0 = inf clamps to 0.55 as in GLSL.
    x = rz * _RZ_SCALE
    v = _F1 / (x * np.sqrt(x))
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
def _span_composite(out, acc, rdy):
    # background, fade and aurora over it; out and acc are flat RGBA spans
    for k in range(rdy.shape[0]):
        y = rdy[k]
        t = _unit_smoothstep((y - _BG_LO) * _BG_INV)
        band = _unit_smoothstep((y - _BAND_LO) * _BAND_LO_INV) \
            * (_F1 - _unit_smoothstep((y - _BAND_HI) * _BAND_HI_INV))
        fade = _unit_smoothstep(y * _FADE_INV)
        a = _unit_smoothstep(acc[4 * k + 3]) * fade
        keep = _F1 - a
        out[4 * k] = (_HORIZON[0] * (_F1 - t) + _ZENITH[0] * t + _GLOW[0] * band) * keep \
            + _unit_smoothstep(acc[4 * k]) * fade
        out[4 * k + 1] = (_HORIZON[1] * (_F1 - t) + _ZENITH[1] * t + _GLOW[1] * band) * keep \
            + _unit_smoothstep(acc[4 * k + 1]) * fade
        out[4 * k + 2] = (_HORIZON[2] * (_F1 - t) + _ZENITH[2] * t + _GLOW[2] * band) * keep \
            + _unit_smoothstep(acc[4 * k + 2]) * fade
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
    step_dh, step_w, rot, pa0, pb0 = tables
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
    _span_composite(out, acc, rdy)


@kernel
def _tables_tuple(step_dh, step_w, rot_table, pa0, pb0):
    # (built inside each prange iteration: a tuple holding tuples cannot be
    # passed into the loop)
    rot = (rot_table[0], rot_table[1], rot_table[2], rot_table[3], rot_table[4],
           rot_table[5], rot_table[6], rot_table[7], rot_table[8], rot_table[9])
    return (step_dh, step_w, rot, pa0, pb0)


@parallel_kernel
def _sky_fast(out, mask, full, row_stride, ndc_x_table, base_rows, side,
              step_dh, step_w, rot_table, pa0, pb0):
    height, width = out.shape[0], out.shape[1]
    flat = out.reshape(-1)
    # Rows in a strided order (row_stride is coprime with height) so that
    # each thread's share mixes sky-heavy and ground rows.
    for j in prange(height):
        row = (j * row_stride) % height
        tables = _tables_tuple(step_dh, step_w, rot_table, pa0, pb0)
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
    _span_composite(out, acc, rdy)


_DIRS_CHUNK = 512


@parallel_kernel
def _sky_dirs_fast(out, dirs, step_dh, step_w, rot_table, pa0, pb0):
    n = dirs.shape[0] // 3
    chunks = (n + _DIRS_CHUNK - 1) // _DIRS_CHUNK
    for j in prange(chunks):
        tables = _tables_tuple(step_dh, step_w, rot_table, pa0, pb0)
        k0 = j * _DIRS_CHUNK
        k1 = min(k0 + _DIRS_CHUNK, n)
        scratch = np.empty(5 * _DIRS_CHUNK + 6 * _CH, np.float32)
        _shade_dirs(out[4 * k0:4 * k1], dirs[3 * k0:3 * k1], tables, scratch)


# ------------------------------------------------------------- per frame

def _frame_tables(uniforms):
    """The per-frame tables of the fast kernel (see the comment above _F0)."""
    u = uniforms
    f32 = np.float32
    i = np.arange(STEPS, dtype=np.float64)
    ro = np.asarray(u.ro, np.float64) * SKY_SCALE
    step_dh = ((0.8 + i ** 1.4 * 0.002) - ro[1]) * NOISE_SCALE
    t = np.clip(i / 5.0, 0.0, 1.0)
    w = np.exp2(-i * 0.065 - 2.5) * (t * t * (3.0 - 2.0 * t))
    big_w = np.zeros(STEPS + 1)
    for j in range(STEPS - 1, -1, -1):
        big_w[j] = 0.5 * (w[j] + big_w[j + 1])
    colour = np.sin(1.0 - np.array([2.15, -0.5, 1.2])[None, :] + i[:, None] * 0.043) * 0.5 + 0.5
    step_w = np.empty((STEPS, 4))
    step_w[:, :3] = colour * big_w[:STEPS, None]
    step_w[:, 3] = big_w[:STEPS]
    step_w *= AURORA_GAIN / 1.5
    # the octave angles as GLSL evaluates them, in float32
    k = np.arange(OCTAVES)
    ang = (f32(u.time) * f32(NOISE_SPEED)) * (1.0 + 0.35 * k).astype(f32) + k.astype(f32)
    bend = 0.7 ** k
    rot = np.empty(2 * OCTAVES)
    rot[0::2] = np.cos(ang.astype(np.float64)) * bend
    rot[1::2] = np.sin(ang.astype(np.float64)) * bend
    pa0 = f32(ro[2] * NOISE_SCALE)     # NOISE_SCALE * ro.zx
    pb0 = f32(ro[0] * NOISE_SCALE)
    return (step_dh.astype(f32), np.ascontiguousarray(step_w, f32), rot.astype(f32), pa0, pb0)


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
    values = (u.time, u.tan_half_fov, u.aspect) + u.ro + u.cam_right + u.cam_up + u.cam_fwd
    if not all(np.isfinite(values)):
        raise ValueError("uniforms must be finite")
    return u


def shade_sky(out, mask, uniforms, *, kernel="fast"):
    """Write the sky into ``out`` (H, W, 4) float32 where ``mask`` (H, W) is true.

    Pixels where the mask is false are left untouched; ``mask=None`` shades
    every pixel.  Alpha is 1.  ``kernel`` is ``"fast"`` (float32, vectorised)
    or ``"reference"`` (the scalar float64 port).
    """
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
                       u.tan_half_fov, u.aspect)
    elif kernel == "fast":
        step_dh, step_w, rot, pa0, pb0 = _frame_tables(u)
        ndc_x, base_rows, side = _camera_tables(w, h, u)
        _sky_fast(out, mask8, full, row_stride(h), ndc_x, base_rows, side,
                  step_dh, step_w, rot, pa0, pb0)
    else:
        raise ValueError(f"kernel must be 'fast' or 'reference', got {kernel!r}")
    return out


def render_sky(width, height, uniforms, *, kernel="fast"):
    """The sky over a whole (width, height) screen: (H, W, 4) float32, row 0 at the top."""
    out = np.empty((int(height), int(width), 4), np.float32)
    return shade_sky(out, None, uniforms, kernel=kernel)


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
        step_dh, step_w, rot, pa0, pb0 = _frame_tables(u)
        _sky_dirs_fast(out.reshape(-1), d.reshape(-1), step_dh, step_w, rot, pa0, pb0)
    return out


def warm_up():
    """Compile (or load from the cache) every kernel of this module now."""
    u = AuroraUniforms.look_at((0.0, 3.0, 0.0), (0.0, 7.0, -20.0), 60.0, 2.0)
    render_sky(4, 2, u)
    render_sky(4, 2, u, kernel="reference")
    shade_sky(np.zeros((2, 4, 4), np.float32), np.ones((2, 4), bool), u)
    sky_colors(np.ones((1, 3)), u)
    sky_color((0.0, 1.0, 0.0), u)
