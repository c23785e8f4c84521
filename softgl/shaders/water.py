"""Water (paper section 2): port of ``glsl/water.vert`` and ``glsl/water.frag``.

Vertex stage: a plane grid at the rest level displaced by four waves,
even ones ``sin``, odd ones ``cos`` of ``k * dot(d, xz) + w * t``.

Fragment stage: the analytic normal of the swell, the reflected ray of
eq. 1 and the refracted ray of eq. 2, and the Fresnel reflectance (eqs.
3-5) mixing the reflected light (the planar reflection target read where
the reflected ray points, the aurora along that ray where it misses the
terrain) and the refracted light (the refraction target, the lake bed, read
where the refracted ray meets it, absorbed along its path through the
water).  ``glsl/water.frag`` says how, and which approximation remains.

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
from ..optics import fresnel_reflectance, reflection3, refraction3
from . import aurora
from ..config import SPAN_CHUNK
from ..raster import interpolate3, vertex_weights
from ..raster.spans import NO_MASK, next_run, row_fragments
from ..rows import row_stride
from ..texture import base_level_linear, bilinear_blend, bilinear_footprint, texture
from .grid import grid_triangles
from .layout import Layout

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
    lookup_distance: float = 6.0      # assumed distance to what a reflected ray meets (world units)
    max_offset: float = 0.03          # largest uv offset of a reflection or refraction lookup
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
    return xz, grid_triangles(n)


def wave_table(params: WaterParams) -> np.ndarray:
    """The waves as a (4, 5) float32 table: dx, dz, k, w, amplitude."""
    waves = np.asarray(params.waves, dtype=np.float32)
    amps = np.asarray(params.amplitudes, dtype=np.float32)
    if waves.shape != (4, 4) or amps.shape != (4,):
        raise ValueError("water: expected 4 waves of (dx, dz, k, w) and 4 amplitudes")
    if not (np.isfinite(waves).all() and np.isfinite(amps).all()):
        raise ValueError("water: wave parameters must be finite")
    return np.ascontiguousarray(np.concatenate([waves, amps[:, None]], axis=1))


def swell_bound(params: WaterParams) -> float:
    """The most the swell can rise above or sink below the rest level: the sum of |amplitude|.

    From the float32 wave table the shaders use, so every user of the bound
    (the refraction view's clip plane, the terrain culling) agrees on it.
    """
    return float(np.abs(wave_table(params)[:, 4].astype(np.float64)).sum())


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


def gl_uniforms(params: WaterParams, view_proj, eye, t, resolution, terrain, *,
                mirror_view_proj=None, sky=None) -> dict:
    """The uniforms of water.vert/water.frag for the same inputs as the port.

    ``terrain`` is the :class:`~softgl.shaders.terrain.TerrainParams` of
    the lake bed; ``mirror_view_proj`` the mirrored camera's matrix (None:
    ``view_proj``); ``sky`` an :class:`~softgl.shaders.aurora.AuroraStyle`
    (None: no sky in the reflections).  Matrices are passed column-major,
    as GLSL stores them.
    """
    table = wave_table(params)
    mvp = view_proj if mirror_view_proj is None else mirror_view_proj
    return {
        "u_view_proj": np.ascontiguousarray(np.asarray(view_proj, np.float32).T),
        "u_mirror_view_proj": np.ascontiguousarray(np.asarray(mvp, np.float32).T),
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
        "u_lookup_distance": float(params.lookup_distance),
        "u_max_offset": float(params.max_offset),
        "u_sky_on": 0.0 if sky is None else 1.0,
        "u_deep_color": tuple(float(x) for x in params.deep_color),
        "u_absorption": tuple(float(x) for x in params.absorption),
        "u_fog_color": tuple(float(x) for x in params.fog_color),
        "u_fog_density": float(params.fog_density),
        **aurora.style_gl_uniforms(aurora.DEFAULT_STYLE if sky is None else sky),
    }


# ------------------------------------------------------------ fragment pass
# The fragment stage's uniforms: one record, packed by uniform_array and read by
# the kernels at these offsets (row-major view-projection matrices).
UNIFORMS = Layout("water", ("eye", 3), ("eta1", 1), ("eta2", 1), ("max_offset", 1), ("level", 1),
                  ("terrain_size", 1), ("height_scale", 1), ("height_offset", 1),
                  ("deep_color", 3), ("absorption", 3), ("fog_color", 3), ("fog_density", 1),
                  ("lookup_distance", 1), ("sky_on", 1), ("mirror_view_proj", 16),
                  ("view_proj", 16))
_U_EYE, _U_ETA1, _U_ETA2, _U_MAXOFF = (UNIFORMS.at(n) for n in ("eye", "eta1", "eta2", "max_offset"))
_U_LEVEL, _U_SIZE, _U_HSCALE, _U_HOFF = (UNIFORMS.at(n) for n in ("level", "terrain_size",
                                                                 "height_scale", "height_offset"))
_U_DEEP, _U_ABS, _U_FOG, _U_FOGD = (UNIFORMS.at(n) for n in ("deep_color", "absorption",
                                                            "fog_color", "fog_density"))
_U_LOOK, _U_SKY, _U_MVP, _U_VP = (UNIFORMS.at(n) for n in ("lookup_distance", "sky_on",
                                                          "mirror_view_proj", "view_proj"))


def uniform_array(params: WaterParams, eye, terrain, view_proj=None, mirror_view_proj=None,
                  sky_on=False) -> np.ndarray:
    """The fragment stage's uniforms packed for the kernel (:data:`UNIFORMS`), float32."""
    vp = np.eye(4) if view_proj is None else np.asarray(view_proj, np.float64)
    mvp = vp if mirror_view_proj is None else np.asarray(mirror_view_proj, np.float64)
    if vp.shape != (4, 4) or mvp.shape != (4, 4):
        raise ValueError("water: view-projection matrices must be (4, 4)")
    a = UNIFORMS.pack(eye=eye, eta1=params.eta1, eta2=params.eta2, max_offset=params.max_offset,
                      level=params.level, terrain_size=terrain.size,
                      height_scale=terrain.height_scale, height_offset=terrain.height_offset,
                      deep_color=params.deep_color, absorption=params.absorption,
                      fog_color=params.fog_color, fog_density=params.fog_density,
                      lookup_distance=params.lookup_distance, sky_on=1.0 if sky_on else 0.0,
                      mirror_view_proj=mvp, view_proj=vp)
    if not (params.eta1 > 0 and params.eta2 > 0):
        raise ValueError(f"water: indices of refraction must be > 0, got eta1={params.eta1!r}, "
                         f"eta2={params.eta2!r}")
    if not (0.0 <= params.max_offset <= 1.0 and params.lookup_distance >= 0.0):
        raise ValueError("water: max_offset must be in [0, 1] and lookup_distance >= 0")
    return a


@kernel(inline="always")
def _lookup(u, o, px, py, pz, fu, fv):
    """GLSL ``lookup``: where the target drawn by the matrix at u[o:o+16] shows p, clamped."""
    qx = u[o] * px + u[o + 1] * py + u[o + 2] * pz + u[o + 3]
    qy = u[o + 4] * px + u[o + 5] * py + u[o + 6] * pz + u[o + 7]
    qw = u[o + 12] * px + u[o + 13] * py + u[o + 14] * pz + u[o + 15]
    m = u[_U_MAXOFF]
    ok = qw > F32(1e-6)
    half = F32(0.5)
    ox = (qx / qw * half + half - fu) if ok else F32(0.0)
    oy = (qy / qw * half + half - fv) if ok else F32(0.0)
    ox = min(max(ox, -m), m)
    oy = min(max(oy, -m), m)
    return fu + ox, fv + oy


@kernel(inline="always")
def _optics(waves, t, x, y, z, u):
    """N, I, R, T and FR at the surface point (x, y, z), flipped for an eye under the water."""
    N = swell_normal(waves, x, z, t)
    I = normalize3((x - u[_U_EYE], y - u[_U_EYE + 1], z - u[_U_EYE + 2]))
    under = u[_U_EYE + 1] < u[_U_LEVEL]
    eta1 = u[_U_ETA2] if under else u[_U_ETA1]
    eta2 = u[_U_ETA1] if under else u[_U_ETA2]
    if under:
        N = (-N[0], -N[1], -N[2])
    R = reflection3(I, N)
    T = refraction3(I, N, eta1, eta2)
    FR = fresnel_reflectance(-dot3(N, I), eta1, eta2)
    return N, I, R, T, FR, under


@kernel(inline="always")
def _path(u, bed_value, ty):
    bed = u[_U_HOFF] + u[_U_HSCALE] * bed_value
    depth = max(u[_U_LEVEL] - bed, F32(0.0))
    return depth / max(-ty, F32(0.05))


@kernel(inline="always")
def _mix_channel(u, ch, FR, under, path, m, ma, b, ba, sky):
    deep = u[_U_DEEP + ch]
    reflected = m + (F32(1.0) - ma) * (deep if under else sky)
    seen = b + (F32(1.0) - ba) * (sky if under else deep)
    refracted = seen if under else mix(deep, seen, fastmath.exp(-u[_U_ABS + ch] * path))
    return FR * reflected + (F32(1.0) - FR) * refracted


@kernel(inline="always")
def _mix_colour(u, FR, under, path, mirrored, beyond, sky, dist):
    """The Fresnel mix of the reflected and refracted light, then fog (water.frag's end)."""
    fog = F32(1.0) - fastmath.exp(-u[_U_FOGD] * dist)
    c0 = _mix_channel(u, 0, FR, under, path, mirrored[0], mirrored[3], beyond[0], beyond[3], sky[0])
    c1 = _mix_channel(u, 1, FR, under, path, mirrored[1], mirrored[3], beyond[1], beyond[3], sky[1])
    c2 = _mix_channel(u, 2, FR, under, path, mirrored[2], mirrored[3], beyond[2], beyond[3], sky[2])
    return mix(c0, u[_U_FOG], fog), mix(c1, u[_U_FOG + 1], fog), mix(c2, u[_U_FOG + 2], fog)


@kernel
def water_color(p, waves, t, frag_x, frag_y, width, height, reflection, refraction, height_map,
                u, sky_tables, sky_scratch):
    """water.frag for one fragment at world ``p``, window ``(frag_x, frag_y)``: an RGB tuple.

    ``sky_tables`` and ``sky_scratch`` are the aurora's fast-kernel tables
    and a scratch buffer (:func:`sky_inputs`).
    """
    N, I, R, T, FR, under = _optics(waves, t, p[0], p[1], p[2], u)
    fu = frag_x / width
    fv = frag_y / height
    bed_value = texture(height_map, p[0] / u[_U_SIZE] + F32(0.5), F32(0.5) - p[2] / u[_U_SIZE])[0]
    path = _path(u, bed_value, T[1])
    look = u[_U_LOOK]
    ru, rv = _lookup(u, _U_MVP, p[0] + R[0] * look, p[1] + R[1] * look, p[2] + R[2] * look, fu, fv)
    reach = look if under else path
    tu, tv = _lookup(u, _U_VP, p[0] + T[0] * reach, p[1] + T[1] * reach, p[2] + T[2] * reach,
                     fu, fv)
    mirrored = texture(reflection, ru, rv)
    beyond = texture(refraction, tu, tv)
    sky = (F32(0.0), F32(0.0), F32(0.0))
    if u[_U_SKY] > F32(0.5):
        d = T if (under and T[1] > F32(0.0)) else R
        dirs = np.empty(3, np.float32)
        rgba = np.empty(4, np.float32)
        dirs[0] = d[0]
        dirs[1] = d[1]
        dirs[2] = d[2]
        aurora._shade_dirs(rgba, dirs, sky_tables, sky_scratch)
        sky = (rgba[0], rgba[1], rgba[2])
    dist = length3((p[0] - u[_U_EYE], p[1] - u[_U_EYE + 1], p[2] - u[_U_EYE + 2]))
    return _mix_colour(u, FR, under, path, mirrored, beyond, sky, dist)


@parallel_kernel
def _shade_water_reference(out, tri_id, id_lo, setup, indices, world, waves, t, reflection,
                           refraction, height_map, u, step_dh, step_w, rot, pa0, pb0, flags):
    # One fragment at a time through water_color: the obvious form, which
    # the span kernel below is tested against.
    height = tri_id.shape[0]
    width = tri_id.shape[1]
    n_tri = indices.shape[0]
    fw = F32(width)
    fh = F32(height)
    for r in prange(height):
        sky_tables = aurora._tables_tuple(step_dh, step_w, rot, pa0, pb0, flags)
        sky_scratch = np.empty(5 + 6 * aurora.MARCH_CHUNK, np.float32)
        y = height - r - 0.5
        cols, tris, n = row_fragments(tri_id, r, id_lo, n_tri, NO_MASK, False)
        for i in range(n):
            c = cols[i]
            p = interpolate3(world, vertex_weights(setup, indices, tris[i], c + 0.5, y))
            col = water_color(p, waves, t, F32(c + 0.5), F32(y), fw, fh, reflection, refraction,
                              height_map, u, sky_tables, sky_scratch)
            out[r, c, 0] = col[0]
            out[r, c, 1] = col[1]
            out[r, c, 2] = col[2]
            out[r, c, 3] = F32(1.0)


# -------------------------------------------------- the span (fast) kernel
#
# The same arithmetic as water_color, laid out so that LLVM vectorises it:
# a row's water fragments are first gathered into flat float32 runs (world
# position and window x), then branch-free loops over the run compute the
# optics and the texture footprints (softgl.texture.bilinear_footprint),
# scalar loops do the texel loads between them, the sky along each
# fragment's ray is the aurora's span kernel on a run of directions, and a
# last loop mixes the colours, which are finally scattered back into the row.

_CHUNK = SPAN_CHUNK
(_PX, _PY, _PZ, _FX, _FR, _UNDER, _TX, _TY, _TZ, _DIST, _RA, _RB, _HA, _HB, _BED, _PATH,
 _MR, _MG, _MB, _MA, _BR, _BG, _BB, _BA) = (j * _CHUNK for j in range(24))
_N_FLOAT = 24
_N_INT = 8
_K0, _K1, _K2, _K3, _K4, _K5, _K6, _K7 = (j * _CHUNK for j in range(_N_INT))


@kernel(inline="always")
def _put_footprint(f, k, fa, ka, i, fp):
    """Store a bilinear footprint (a, b, k0..k3) for fragment i at field fa and index run ka."""
    f[fa + i] = fp[0]
    f[fa + _CHUNK + i] = fp[1]
    k[ka + i] = fp[2]
    k[ka + _CHUNK + i] = fp[3]
    k[ka + 2 * _CHUNK + i] = fp[4]
    k[ka + 3 * _CHUNK + i] = fp[5]


@kernel
def _water_optics(n, f, k, dirs, frag_y, screen_w, screen_h, waves, t, refl_dims, hmap_dims, u):
    """Vectorised stage 1: the optics, the sky direction, the reflection and height footprints."""
    half = F32(0.5)
    fv = frag_y / screen_h
    look = u[_U_LOOK]
    size = u[_U_SIZE]
    for i in range(n):
        x = f[_PX + i]
        y = f[_PY + i]
        z = f[_PZ + i]
        N, I, R, T, FR, under = _optics(waves, t, x, y, z, u)
        f[_FR + i] = FR
        f[_UNDER + i] = F32(1.0) if under else F32(0.0)
        f[_TX + i] = T[0]
        f[_TY + i] = T[1]
        f[_TZ + i] = T[2]
        f[_DIST + i] = length3((x - u[_U_EYE], y - u[_U_EYE + 1], z - u[_U_EYE + 2]))
        up = under and T[1] > F32(0.0)
        dirs[3 * i] = T[0] if up else R[0]
        dirs[3 * i + 1] = T[1] if up else R[1]
        dirs[3 * i + 2] = T[2] if up else R[2]
        fu = f[_FX + i] / screen_w
        ru, rv = _lookup(u, _U_MVP, x + R[0] * look, y + R[1] * look, z + R[2] * look, fu, fv)
        _put_footprint(f, k, _RA, _K0, i, bilinear_footprint(
            ru, rv, refl_dims[0], refl_dims[1], refl_dims[2], refl_dims[3]))
        _put_footprint(f, k, _HA, _K4, i, bilinear_footprint(
            x / size + half, half - z / size, hmap_dims[0], hmap_dims[1], hmap_dims[2],
            hmap_dims[3]))


@kernel
def _water_first_loads(n, f, k, refl, hmap):
    """Stage 2, scalar (indirect loads): the reflection texels and the bed's height."""
    for i in range(n):
        a = f[_RA + i]
        b = f[_RB + i]
        for ch in range(4):
            f[_MR + ch * _CHUNK + i] = bilinear_blend(refl, ch, a, b, k[_K0 + i], k[_K1 + i],
                                                      k[_K2 + i], k[_K3 + i])
        f[_BED + i] = bilinear_blend(hmap, 0, f[_HA + i], f[_HB + i], k[_K4 + i], k[_K5 + i],
                                     k[_K6 + i], k[_K7 + i])


@kernel
def _water_refraction_footprint(n, f, k, frag_y, screen_w, screen_h, refr_dims, u):
    """Vectorised stage 3: the refracted path and where the refraction target is read."""
    fv = frag_y / screen_h
    look = u[_U_LOOK]
    for i in range(n):
        ty = f[_TY + i]
        path = _path(u, f[_BED + i], ty)
        f[_PATH + i] = path
        reach = look if f[_UNDER + i] > F32(0.5) else path
        tu, tv = _lookup(u, _U_VP, f[_PX + i] + f[_TX + i] * reach, f[_PY + i] + ty * reach,
                         f[_PZ + i] + f[_TZ + i] * reach, f[_FX + i] / screen_w, fv)
        _put_footprint(f, k, _RA, _K0, i, bilinear_footprint(
            tu, tv, refr_dims[0], refr_dims[1], refr_dims[2], refr_dims[3]))


@kernel
def _water_second_loads(n, f, k, refr):
    """Stage 4, scalar: the refraction texels."""
    for i in range(n):
        a = f[_RA + i]
        b = f[_RB + i]
        for ch in range(4):
            f[_BR + ch * _CHUNK + i] = bilinear_blend(refr, ch, a, b, k[_K0 + i], k[_K1 + i],
                                                      k[_K2 + i], k[_K3 + i])


@kernel
def _water_color_chunk(n, f, sky, u):
    """Vectorised stage 5: the Fresnel mix and fog; RGB into fields PX, PY, PZ."""
    for i in range(n):
        mirrored = (f[_MR + i], f[_MG + i], f[_MB + i], f[_MA + i])
        beyond = (f[_BR + i], f[_BG + i], f[_BB + i], f[_BA + i])
        s = (sky[4 * i], sky[4 * i + 1], sky[4 * i + 2])
        c0, c1, c2 = _mix_colour(u, f[_FR + i], f[_UNDER + i] > F32(0.5), f[_PATH + i],
                                 mirrored, beyond, s, f[_DIST + i])
        f[_PX + i] = c0
        f[_PY + i] = c1
        f[_PZ + i] = c2


@kernel
def _water_chunk(out, r, cols, n, f, k, dirs, sky, sky_scratch, sky_tables, frag_y, screen_w,
                 screen_h, waves, t, refl, refl_dims, refr, refr_dims, hmap, hmap_dims, u):
    _water_optics(n, f, k, dirs, frag_y, screen_w, screen_h, waves, t, refl_dims, hmap_dims, u)
    _water_first_loads(n, f, k, refl, hmap)
    _water_refraction_footprint(n, f, k, frag_y, screen_w, screen_h, refr_dims, u)
    _water_second_loads(n, f, k, refr)
    if u[_U_SKY] > F32(0.5):
        aurora._shade_dirs(sky[:4 * n], dirs[:3 * n], sky_tables, sky_scratch)
    else:
        sky[:4 * n] = F32(0.0)
    _water_color_chunk(n, f, sky, u)
    for i in range(n):
        c = cols[i]
        out[r, c, 0] = f[_PX + i]
        out[r, c, 1] = f[_PY + i]
        out[r, c, 2] = f[_PZ + i]
        out[r, c, 3] = F32(1.0)


@parallel_kernel
def _shade_water(out, tri_id, id_lo, setup, indices, world, waves, t, refl, rw, rh, rws, rwt,
                 refr, tw, th, tws, twt, hmap, hw, hh, hws, hwt, u, stride,
                 step_dh, step_w, rot, pa0, pb0, flags):
    height = tri_id.shape[0]
    width = tri_id.shape[1]
    n_tri = indices.shape[0]
    sw = F32(width)
    sh = F32(height)
    for j in prange(height):
        r = (j * stride) % height   # rows spread over the threads (softgl.rows)
        refl_dims = (rw, rh, rws, rwt)
        refr_dims = (tw, th, tws, twt)
        hmap_dims = (hw, hh, hws, hwt)
        sky_tables = aurora._tables_tuple(step_dh, step_w, rot, pa0, pb0, flags)
        y = height - r - 0.5
        f = np.empty(_N_FLOAT * _CHUNK, np.float32)
        k = np.empty(_N_INT * _CHUNK, np.int32)
        dirs = np.empty(3 * _CHUNK, np.float32)
        sky = np.empty(4 * _CHUNK, np.float32)
        sky_scratch = np.empty(5 * _CHUNK + 6 * aurora.MARCH_CHUNK, np.float32)
        cols = np.empty(_CHUNK, np.int64)
        tris = np.empty(_CHUNK, np.int64)
        c = 0
        while c < width:
            n, c = next_run(tri_id, r, c, id_lo, n_tri, NO_MASK, False, cols, tris)
            for i in range(n):
                p = interpolate3(world, vertex_weights(setup, indices, tris[i], cols[i] + 0.5, y))
                f[_PX + i] = p[0]
                f[_PY + i] = p[1]
                f[_PZ + i] = p[2]
                f[_FX + i] = F32(cols[i] + 0.5)
            if n > 0:   # one call site with plain int64 arguments: one compiled chunk kernel
                _water_chunk(out, np.int64(r), cols, np.int64(n), f, k, dirs, sky, sky_scratch,
                             sky_tables, F32(y), sw, sh, waves, t, refl, refl_dims, refr,
                             refr_dims, hmap, hmap_dims, u)


def sky_inputs(sky_uniforms):
    """The aurora's fast-kernel tables for the water's sky lookups (None: no sky)."""
    if sky_uniforms is None:
        sky_uniforms = aurora.AuroraUniforms(0.0, (0.0, 0.0, 0.0), (1.0, 0.0, 0.0),
                                             (0.0, 1.0, 0.0), (0.0, 0.0, -1.0), 1.0, 1.0)
    return aurora._frame_tables(aurora._check_uniforms(sky_uniforms))


class WaterTextures(NamedTuple):
    """What the water's fragment stage reads: its two targets and the terrain's heights.

    ``reflection`` and ``refraction`` are the mirrored and the refraction
    targets' colours as Texture2D (bilinear, clamp to edge; rgb
    premultiplied, alpha the terrain's coverage); ``height_map`` the
    terrain heights (bilinear, clamp).
    """

    reflection: object
    refraction: object
    height_map: object


def shade_water(out, fragments, world, t, textures: WaterTextures, params: WaterParams, eye,
                terrain, *, view_proj, mirror_view_proj, sky=None, method="fast"):
    """Shade the water mesh's ``fragments`` into ``out`` (H, W, 4).

    ``fragments`` (:class:`~softgl.raster.MeshFragments`) says which
    pixels of a visibility buffer the mesh drew; ``world`` is its vertex
    stage's world positions per vertex, ``t`` the time of the swell;
    ``textures`` (:class:`WaterTextures`) the targets and the height map,
    ``params`` the water's uniforms, ``terrain`` the terrain's geometry
    (for the bed's heights); ``view_proj`` and
    ``mirror_view_proj`` the camera's and the mirrored camera's matrices;
    ``sky`` the :class:`~softgl.shaders.aurora.AuroraUniforms` of the sky
    the rays that miss the terrain see (``ro`` the camera's eye; None: no
    sky, black).  All textures must filter linearly (the fast kernel's
    lookups are :func:`~softgl.texture.bilinear_footprint`).
    ``method="reference"`` shades one fragment at a time through
    :func:`water_color`; ``"fast"`` (the default) runs the same arithmetic
    over each row's span of water fragments.
    """
    waves = wave_table(params)
    u = uniform_array(params, eye, terrain, view_proj, mirror_view_proj, sky is not None)
    tables = sky_inputs(sky)
    tri_id, id_base, setup, indices = fragments
    reflection, refraction, height_map = textures
    if method == "reference":
        _shade_water_reference(out, tri_id, int(id_base), setup, indices, world, waves, F32(t),
                               reflection.data, refraction.data, height_map.data, u, *tables)
    elif method == "fast":
        refl = base_level_linear(reflection, "water: the reflection texture")
        refr = base_level_linear(refraction, "water: the refraction texture")
        hmap = base_level_linear(height_map, "water: the height map")
        _shade_water(out, tri_id, int(id_base), setup, indices, world, waves, F32(t),
                     *refl, *refr, *hmap, u, row_stride(tri_id.shape[0]), *tables)
    else:
        raise ValueError(f"water: method must be 'fast' or 'reference', got {method!r}")
