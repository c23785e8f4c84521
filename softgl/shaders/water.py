"""Water (paper section 2): port of ``glsl/water.vert`` and ``glsl/water.frag``.

Vertex stage: a plane grid at the rest level displaced by four waves,
even ones ``sin``, odd ones ``cos`` of ``k * dot(d, xz) + w * t``.

Fragment stage: the analytic normal of the swell, reflection (eq. 1),
refraction (eq. 2) and the Fresnel reflectance (eqs. 3-5) mixing the
reflected light (a planar reflection target sampled in screen space with
a ripple offset) and the refracted light (a depth-tinted water colour:
the bed colour absorbed along the refracted path down to the terrain).

Speed: the sines, cosines and exponentials are the inline float32
polynomials of :mod:`softgl.glsl.fastmath` (within 2 ulp of the C library,
far inside GLSL's tolerance), which cost a few multiply-adds where a C
library call costs tens of nanoseconds per pixel.

Constants (indices of refraction, swell amplitudes and frequencies,
colours) are the fields of :class:`WaterParams`, all adjustable.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import prange

from .._jit import kernel, parallel_kernel
from ..glsl import dot3, length3, mix, normalize3
from ..glsl import fastmath
from ..optics import fresnel_reflectance, refraction3
from ..config import SPAN_CHUNK
from ..raster import interpolate3, vertex_weights
from ..rows import row_stride
from ..texture import base_level_linear, bilinear_blend, bilinear_footprint, texture

F32 = np.float32


class WaterParams(NamedTuple):
    """Uniforms of both water stages, with the values of the default scene."""

    level: float = 0.0                # rest height of the water plane
    # per wave: direction x, direction z, wavenumber k (rad / world unit), angular speed w (rad / s)
    waves: tuple = ((0.96, 0.28, 1.9, 1.1),
                    (-0.45, 0.89, 2.7, 1.6),
                    (0.71, -0.71, 4.3, 2.3),
                    (0.2, 0.98, 7.1, 3.1))
    amplitudes: tuple = (0.030, 0.020, 0.010, 0.005)
    eta1: float = 1.000293            # air
    eta2: float = 1.333               # water
    distortion: float = 0.045         # screen-space ripple of the reflection lookup
    bed_color: tuple = (0.10, 0.16, 0.22)
    deep_color: tuple = (0.005, 0.025, 0.05)
    absorption: tuple = (0.9, 0.45, 0.3)  # per world unit of path, red goes first
    fog_color: tuple = (0.035, 0.06, 0.14)
    fog_density: float = 0.035


def water_grid(size: float, resolution: int) -> tuple[np.ndarray, np.ndarray]:
    """A square grid of world (x, z) positions (N, 2) float32 and CCW (from above) triangles."""
    n = int(resolution)
    if n < 2:
        raise ValueError(f"water resolution must be at least 2, got {resolution!r}")
    s = np.linspace(-0.5 * size, 0.5 * size, n)
    zz, xx = np.meshgrid(s[::-1], s, indexing="ij")  # row j runs from +z (south) to -z (north)
    xz = np.stack([xx.ravel(), zz.ravel()], axis=1).astype(np.float32)
    j, i = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = (j * n + i).ravel()
    b, c, d = a + 1, a + n, a + n + 1
    idx = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)], axis=0)
    return xz, idx.astype(np.int32)


def wave_table(params: WaterParams) -> np.ndarray:
    """The waves as a (4, 5) float32 table: dx, dz, k, w, amplitude."""
    waves = np.asarray(params.waves, dtype=np.float32)
    amps = np.asarray(params.amplitudes, dtype=np.float32)
    if waves.shape != (4, 4) or amps.shape != (4,):
        raise ValueError("water: expected 4 waves of (dx, dz, k, w) and 4 amplitudes")
    if not (np.isfinite(waves).all() and np.isfinite(amps).all()):
        raise ValueError("water: wave parameters must be finite")
    return np.ascontiguousarray(np.concatenate([waves, amps[:, None]], axis=1))


@kernel
def swell(waves, x, z, t):
    """Height of the swell above the rest level at world (x, z), time t (water.vert)."""
    y = F32(0.0)
    for i in range(4):
        phase = waves[i, 2] * (waves[i, 0] * x + waves[i, 1] * z) + waves[i, 3] * t
        y += waves[i, 4] * (fastmath.sin(phase) if i % 2 == 0 else fastmath.cos(phase))
    return y


@kernel
def swell_normal(waves, x, z, t):
    """The analytic unit normal ``normalize(-dy/dx, 1, -dy/dz)`` of the swell (water.frag)."""
    gx = F32(0.0)
    gz = F32(0.0)
    for i in range(4):
        phase = waves[i, 2] * (waves[i, 0] * x + waves[i, 1] * z) + waves[i, 3] * t
        dphase = fastmath.cos(phase) if i % 2 == 0 else -fastmath.sin(phase)
        s = waves[i, 4] * dphase * waves[i, 2]
        gx += s * waves[i, 0]
        gz += s * waves[i, 1]
    return normalize3((-gx, F32(1.0), -gz))


@parallel_kernel
def _water_vertex(xz, waves, level, t, view_proj, pos_clip, world):
    for k in prange(xz.shape[0]):
        px = xz[k, 0]
        pz = xz[k, 1]
        py = level + swell(waves, px, pz, t)
        world[k, 0] = px
        world[k, 1] = py
        world[k, 2] = pz
        for r in range(4):
            pos_clip[k, r] = (view_proj[r, 0] * px + view_proj[r, 1] * py
                              + view_proj[r, 2] * pz + view_proj[r, 3])


def water_vertex(xz, view_proj, t, params: WaterParams = WaterParams()):
    """Run the vertex stage: (pos_clip (N, 4), world (N, 3)) float32."""
    xz = np.ascontiguousarray(xz, dtype=np.float32)
    if xz.ndim != 2 or xz.shape[1] != 2:
        raise ValueError(f"water grid: expected (N, 2) positions, got {xz.shape}")
    n = xz.shape[0]
    pos_clip = np.empty((n, 4), np.float32)
    world = np.empty((n, 3), np.float32)
    _water_vertex(xz, wave_table(params), F32(params.level), F32(t),
                  np.ascontiguousarray(view_proj, dtype=np.float32), pos_clip, world)
    return pos_clip, world


def gl_uniforms(params: WaterParams, view_proj, eye, t, resolution, terrain) -> dict:
    """The uniforms of water.vert/water.frag for the same inputs as the port.

    ``terrain`` is the :class:`~softgl.shaders.terrain.TerrainParams` of
    the lake bed.  Matrices are passed column-major, as GLSL stores them.
    """
    table = wave_table(params)
    return {
        "u_view_proj": np.ascontiguousarray(np.asarray(view_proj, np.float32).T),
        "u_time": float(t),
        "u_level": float(params.level),
        "u_waves": np.ascontiguousarray(table[:, :4]),
        "u_wave_amp": tuple(float(a) for a in table[:, 4]),
        "u_resolution": (float(resolution[0]), float(resolution[1])),
        "u_eye": tuple(float(x) for x in eye),
        "u_terrain_size": float(terrain.size),
        "u_height_scale": float(terrain.height_scale),
        "u_height_offset": float(terrain.height_offset),
        "u_eta1": float(params.eta1),
        "u_eta2": float(params.eta2),
        "u_distortion": float(params.distortion),
        "u_bed_color": tuple(float(x) for x in params.bed_color),
        "u_deep_color": tuple(float(x) for x in params.deep_color),
        "u_absorption": tuple(float(x) for x in params.absorption),
        "u_fog_color": tuple(float(x) for x in params.fog_color),
        "u_fog_density": float(params.fog_density),
    }


# ------------------------------------------------------------ fragment pass

def uniform_array(params: WaterParams, eye, terrain) -> np.ndarray:
    """The fragment stage's uniforms packed for the kernel, (23,) float32.

    eye (3), eta1, eta2, distortion, level, terrain size, height scale,
    height offset, bed_color (3), deep_color (3), absorption (3),
    fog_color (3), fog_density.
    """
    vals = [*eye, params.eta1, params.eta2, params.distortion, params.level, terrain.size,
            terrain.height_scale, terrain.height_offset, *params.bed_color, *params.deep_color,
            *params.absorption, *params.fog_color, params.fog_density]
    a = np.asarray(vals, dtype=np.float32)
    if a.shape != (23,) or not np.isfinite(a).all():
        raise ValueError("water: expected finite 3-vectors and scalars")
    return a


@kernel
def water_color(p, waves, t, frag_x, frag_y, width, height, reflection, height_map, u):
    """water.frag for one fragment at world ``p``, window ``(frag_x, frag_y)``: an RGB tuple."""
    eye = (u[0], u[1], u[2])
    eta1 = u[3]
    eta2 = u[4]
    N = swell_normal(waves, p[0], p[2], t)
    I = normalize3((p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]))
    T = refraction3(I, N, eta1, eta2)
    FR = fresnel_reflectance(-dot3(N, I), eta1, eta2)
    # Reflected light: the mirrored scene in screen space, rippled by N.
    ru = frag_x / width + N[0] * u[5]
    rv = frag_y / height + N[2] * u[5]
    refl = texture(reflection, ru, rv)
    # Refracted light: absorbed along the refracted path to the lake bed.
    size = u[7]
    hu = p[0] / size + F32(0.5)
    hv = F32(0.5) - p[2] / size
    bed = u[9] + u[8] * texture(height_map, hu, hv)[0]
    depth = max(u[6] - bed, F32(0.0))
    path = depth / max(-T[1], F32(0.05))
    fr = F32(1.0) - FR
    c0 = FR * refl[0] + fr * mix(u[13], u[10], fastmath.exp(-u[16] * path))
    c1 = FR * refl[1] + fr * mix(u[14], u[11], fastmath.exp(-u[17] * path))
    c2 = FR * refl[2] + fr * mix(u[15], u[12], fastmath.exp(-u[18] * path))
    dist = length3((p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]))
    fog = F32(1.0) - fastmath.exp(-u[22] * dist)
    return (mix(c0, u[19], fog), mix(c1, u[20], fog), mix(c2, u[21], fog))


@parallel_kernel
def _shade_water_reference(out, tri_id, id_lo, setup, indices, world, waves, t, reflection,
                           height_map, u):
    # One fragment at a time through water_color: the obvious form, which
    # the span kernel below is tested against.
    height = tri_id.shape[0]
    width = tri_id.shape[1]
    n_tri = indices.shape[0]
    fw = F32(width)
    fh = F32(height)
    for r in prange(height):
        y = height - r - 0.5
        for c in range(width):
            k = tri_id[r, c] - id_lo
            if k < 0 or k >= n_tri:
                continue
            p = interpolate3(world, vertex_weights(setup, indices, k, c + 0.5, y))
            col = water_color(p, waves, t, F32(c + 0.5), F32(y), fw, fh, reflection, height_map, u)
            out[r, c, 0] = col[0]
            out[r, c, 1] = col[1]
            out[r, c, 2] = col[2]
            out[r, c, 3] = F32(1.0)


# -------------------------------------------------- the span (fast) kernel
#
# The same arithmetic as water_color, laid out so that LLVM vectorises it:
# a row's water fragments are first gathered into flat float32 spans
# (world position and window x), then one branch-free loop over the span
# shades them all, with every uniform read into a local before the loop
# and the two texture lookups in texture()'s span form
# (softgl.texture.bilinear_footprint in the SIMD loops, the loads in a
# scalar loop between them), and the colours are finally scattered back
# into the row.

# Scratch for a chunk of up to _CHUNK fragments of one row: float fields
# and int32 texel indices, each field a run of _CHUNK values in one flat
# array (see softgl.config.SPAN_CHUNK).
_CHUNK = SPAN_CHUNK
_PX, _PY, _PZ, _FX, _FR, _TY, _DIST, _RA, _RB, _HA, _HB = (j * _CHUNK for j in range(11))
_N_FLOAT = 11
_N_INT = 8
_K0, _K1, _K2, _K3, _K4, _K5, _K6, _K7 = (j * _CHUNK for j in range(_N_INT))

@kernel
def _water_geometry(n, f, k, frag_y, screen_w, screen_h, waves, t, refl_dims, hmap_dims, u):
    """Vectorised stage 1: normal, incidence, refraction and Fresnel terms, lookup texels."""
    ex = u[0]
    ey = u[1]
    ez = u[2]
    eta1 = u[3]
    eta2 = u[4]
    distortion = u[5]
    size = u[7]
    w0 = (waves[0, 0], waves[0, 1], waves[0, 2], waves[0, 3], waves[0, 4])
    w1 = (waves[1, 0], waves[1, 1], waves[1, 2], waves[1, 3], waves[1, 4])
    w2 = (waves[2, 0], waves[2, 1], waves[2, 2], waves[2, 3], waves[2, 4])
    w3 = (waves[3, 0], waves[3, 1], waves[3, 2], waves[3, 3], waves[3, 4])
    half = F32(0.5)
    v_frag = frag_y / screen_h
    for i in range(n):
        x = f[_PX + i]
        y = f[_PY + i]
        z = f[_PZ + i]
        # swell_normal with the four waves written out, in the same order
        ph0 = w0[2] * (w0[0] * x + w0[1] * z) + w0[3] * t
        ph1 = w1[2] * (w1[0] * x + w1[1] * z) + w1[3] * t
        ph2 = w2[2] * (w2[0] * x + w2[1] * z) + w2[3] * t
        ph3 = w3[2] * (w3[0] * x + w3[1] * z) + w3[3] * t
        s0 = w0[4] * fastmath.cos(ph0) * w0[2]
        s1 = w1[4] * -fastmath.sin(ph1) * w1[2]
        s2 = w2[4] * fastmath.cos(ph2) * w2[2]
        s3 = w3[4] * -fastmath.sin(ph3) * w3[2]
        gx = F32(0.0) + s0 * w0[0]
        gz = F32(0.0) + s0 * w0[1]
        gx += s1 * w1[0]
        gz += s1 * w1[1]
        gx += s2 * w2[0]
        gz += s2 * w2[1]
        gx += s3 * w3[0]
        gz += s3 * w3[1]
        N = normalize3((-gx, F32(1.0), -gz))
        dx = x - ex
        dy = y - ey
        dz = z - ez
        I = normalize3((dx, dy, dz))
        T = refraction3(I, N, eta1, eta2)
        f[_FR + i] = fresnel_reflectance(-dot3(N, I), eta1, eta2)
        f[_TY + i] = T[1]
        f[_DIST + i] = length3((dx, dy, dz))
        ra, rb, k0, k1, k2, k3 = bilinear_footprint(f[_FX + i] / screen_w + N[0] * distortion,
                                                    v_frag + N[2] * distortion, refl_dims[0],
                                                    refl_dims[1], refl_dims[2], refl_dims[3])
        f[_RA + i] = ra
        f[_RB + i] = rb
        k[_K0 + i] = k0
        k[_K1 + i] = k1
        k[_K2 + i] = k2
        k[_K3 + i] = k3
        ha, hb, k0, k1, k2, k3 = bilinear_footprint(x / size + half, half - z / size, hmap_dims[0],
                                                    hmap_dims[1], hmap_dims[2], hmap_dims[3])
        f[_HA + i] = ha
        f[_HB + i] = hb
        k[_K4 + i] = k0
        k[_K5 + i] = k1
        k[_K6 + i] = k2
        k[_K7 + i] = k3


@kernel
def _water_lookups(n, f, k, refl, hmap):
    """Stage 2, scalar (indirect loads): the bilinear lookups.

    The reflected colour goes to fields PX, PY, PZ (no longer needed), the
    bed's height-map value to field FX.
    """
    for i in range(n):
        a = f[_RA + i]
        b = f[_RB + i]
        f[_PX + i] = bilinear_blend(refl, 0, a, b, k[_K0 + i], k[_K1 + i], k[_K2 + i], k[_K3 + i])
        f[_PY + i] = bilinear_blend(refl, 1, a, b, k[_K0 + i], k[_K1 + i], k[_K2 + i], k[_K3 + i])
        f[_PZ + i] = bilinear_blend(refl, 2, a, b, k[_K0 + i], k[_K1 + i], k[_K2 + i], k[_K3 + i])
        f[_FX + i] = bilinear_blend(hmap, 0, f[_HA + i], f[_HB + i], k[_K4 + i], k[_K5 + i],
                                    k[_K6 + i], k[_K7 + i])


@kernel
def _water_colour(n, f, u):
    """Vectorised stage 3: refracted light, the Fresnel mix and fog; RGB into rows PX, PY, PZ."""
    level = u[6]
    h_scale = u[8]
    h_offset = u[9]
    bed0, bed1, bed2 = u[10], u[11], u[12]
    deep0, deep1, deep2 = u[13], u[14], u[15]
    ab0, ab1, ab2 = u[16], u[17], u[18]
    fog0, fog1, fog2 = u[19], u[20], u[21]
    fog_density = u[22]
    one = F32(1.0)
    for i in range(n):
        FR = f[_FR + i]
        bed = h_offset + h_scale * f[_FX + i]
        depth = max(level - bed, F32(0.0))
        path = depth / max(-f[_TY + i], F32(0.05))
        fr = one - FR
        c0 = FR * f[_PX + i] + fr * mix(deep0, bed0, fastmath.exp(-ab0 * path))
        c1 = FR * f[_PY + i] + fr * mix(deep1, bed1, fastmath.exp(-ab1 * path))
        c2 = FR * f[_PZ + i] + fr * mix(deep2, bed2, fastmath.exp(-ab2 * path))
        fog = one - fastmath.exp(-fog_density * f[_DIST + i])
        f[_PX + i] = mix(c0, fog0, fog)
        f[_PY + i] = mix(c1, fog1, fog)
        f[_PZ + i] = mix(c2, fog2, fog)


@kernel
def _water_chunk(out, r, cols, n, f, k, frag_y, screen_w, screen_h, waves, t, refl, refl_dims,
                 hmap, hmap_dims, u):
    _water_geometry(n, f, k, frag_y, screen_w, screen_h, waves, t, refl_dims, hmap_dims, u)
    _water_lookups(n, f, k, refl, hmap)
    _water_colour(n, f, u)
    for i in range(n):
        c = cols[i]
        out[r, c, 0] = f[_PX + i]
        out[r, c, 1] = f[_PY + i]
        out[r, c, 2] = f[_PZ + i]
        out[r, c, 3] = F32(1.0)


@parallel_kernel
def _shade_water(out, tri_id, id_lo, setup, indices, world, waves, t, refl, rw, rh, rws, rwt,
                 hmap, hw, hh, hws, hwt, u, stride):
    height = tri_id.shape[0]
    width = tri_id.shape[1]
    n_tri = indices.shape[0]
    sw = F32(width)
    sh = F32(height)
    for j in prange(height):
        r = (j * stride) % height   # rows spread over the threads (softgl.rows)
        refl_dims = (rw, rh, rws, rwt)
        hmap_dims = (hw, hh, hws, hwt)
        y = height - r - 0.5
        f = np.empty(_N_FLOAT * _CHUNK, np.float32)
        k = np.empty(_N_INT * _CHUNK, np.int32)
        cols = np.empty(_CHUNK, np.int64)
        n = 0
        for c in range(width):
            kt = tri_id[r, c] - id_lo
            if kt >= 0 and kt < n_tri:
                p = interpolate3(world, vertex_weights(setup, indices, kt, c + 0.5, y))
                f[_PX + n] = p[0]
                f[_PY + n] = p[1]
                f[_PZ + n] = p[2]
                f[_FX + n] = F32(c + 0.5)
                cols[n] = c
                n += 1
            # one call site with plain int64 arguments: one compiled chunk kernel
            if n == _CHUNK or (n > 0 and c == width - 1):
                _water_chunk(out, np.int64(r), cols, np.int64(n), f, k, F32(y), sw, sh, waves, t,
                             refl, refl_dims, hmap, hmap_dims, u)
                n = 0


def shade_water(out, tri_id, id_base, setup, indices, world, t, reflection, height_map,
                params: WaterParams, eye, terrain, *, method="fast"):
    """Shade the pixels of ``tri_id`` drawn by the water mesh into ``out`` (H, W, 4).

    ``reflection`` is the mirrored pass's colour as a Texture2D (bilinear,
    clamp to edge in the scene); ``height_map`` the terrain heights
    (bilinear, clamp).  Both must filter linearly (the fast kernel's
    lookups are :func:`~softgl.texture.bilinear_footprint`).
    ``method="reference"`` shades one fragment at a time through
    :func:`water_color`; ``"fast"`` (the default) runs the same arithmetic
    over each row's span of water fragments.
    """
    waves = wave_table(params)
    u = uniform_array(params, eye, terrain)
    if method == "reference":
        _shade_water_reference(out, tri_id, int(id_base), setup, indices, world, waves, F32(t),
                               reflection.data, height_map.data, u)
    elif method == "fast":
        refl = base_level_linear(reflection, "water: the reflection texture")
        hmap = base_level_linear(height_map, "water: the height map")
        _shade_water(out, tri_id, int(id_base), setup, indices, world, waves, F32(t),
                     *refl, *hmap, u, row_stride(tri_id.shape[0]))
    else:
        raise ValueError(f"water: method must be 'fast' or 'reference', got {method!r}")
