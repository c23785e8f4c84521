"""Terrain (paper section 3): port of ``glsl/terrain.vert`` and ``glsl/terrain.frag``.

Vertex stage: each grid vertex takes the mean of the (2r+1)^2 height-map
texels around its own (smoothing the rugged map, as the paper does) and
the geometric normal from central differences of those means.

Fragment stage: the tangent-space normal map gives the normal (``bump``
below 1 mixes it towards the geometric normal, softgl's option); lighting
is the paper's ``clamp(dot(normal, light), 0, 1)`` with ``light`` the unit
vector from the fragment to the light's position, with ambient and light
colours, then distance fog (softgl's; ``fog_density=0`` turns it off).

Both stages compute in float32 like GLSL ``highp``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import prange

from .._jit import kernel, parallel_kernel
from ..buffers import out_array
from ..glsl import clamp, cross3, dot3, length3, mix, normalize3
from ..glsl import fastmath
from ..config import SPAN_CHUNK
from ..raster import MeshFragments, interpolate3, vertex_weights
from ..raster.spans import NO_MASK, next_run, row_fragments
from ..rows import row_stride
from ..texture import base_level_linear, bilinear_blend, bilinear_footprint, texture
from .grid import grid_triangles
from .layout import Layout

F32 = np.float32
_HALF = F32(0.5)
_ONE = F32(1.0)
_TWO = F32(2.0)


class TerrainParams(NamedTuple):
    """Geometry of the terrain (uniforms of the vertex stage)."""

    size: float = 24.0           # world extent of the square, x and z
    height_scale: float = 5.0    # world height of a map value of 1
    height_offset: float = -0.6  # world height of a map value of 0
    radius: int = 1              # averaging neighbourhood half-size (1 -> 3x3)


class TerrainShading(NamedTuple):
    """Uniforms of the fragment stage: a cold night lit by the aurora."""

    normal_tiling: float = 5.0
    bump: float = 1.0                            # 1: the normal map's normal (the paper)
    light_position: tuple = (-9.0, 12.0, 16.0)   # world position of the light (the paper's "light")
    light_color: tuple = (0.75, 0.90, 0.88)      # pale green-teal aurora glow
    ambient: tuple = (0.16, 0.20, 0.33)          # blue night sky
    albedo: tuple = (0.92, 0.95, 1.0)            # snow
    fog_color: tuple = (0.035, 0.06, 0.14)
    fog_density: float = 0.035


def grid_uv(resolution: int) -> tuple[np.ndarray, np.ndarray]:
    """A (resolution x resolution) vertex grid: uv (N, 2) float32 and indices (T, 3) int32.

    Triangles wind counter-clockwise seen from above (+y).
    """
    n = int(resolution)
    if n < 2:
        raise ValueError(f"terrain resolution must be at least 2, got {resolution!r}")
    s = np.linspace(0.0, 1.0, n, dtype=np.float64)
    vv, uu = np.meshgrid(s, s, indexing="ij")  # row j = v, column i = u
    uv = np.stack([uu.ravel(), vv.ravel()], axis=1).astype(np.float32)
    return uv, grid_triangles(n)       # u -> +x and v -> -z: counter-clockwise from above


@kernel
def _average_height(height, tx, ty, radius):
    # texelFetch rows count from the bottom; the array's row 0 is the top.
    rows, cols = height.shape
    s = F32(0.0)
    for dy in range(-radius, radius + 1):
        y = min(max(ty + dy, 0), rows - 1)
        for dx in range(-radius, radius + 1):
            x = min(max(tx + dx, 0), cols - 1)
            s += height[rows - 1 - y, x]
    n = F32(2 * radius + 1)
    return s / (n * n)


@parallel_kernel
def _terrain_geometry(uv, height, size, h_scale, h_offset, radius, world, normal):
    rows, cols = height.shape
    step_x = size / F32(cols - 1)
    step_z = size / F32(rows - 1)
    for k in prange(uv.shape[0]):
        u = uv[k, 0]
        v = uv[k, 1]
        tx = np.int64(np.floor(u * F32(cols - 1) + _HALF))
        ty = np.int64(np.floor(v * F32(rows - 1) + _HALF))
        h = _average_height(height, tx, ty, radius)
        hx0 = _average_height(height, tx - 1, ty, radius)
        hx1 = _average_height(height, tx + 1, ty, radius)
        hz0 = _average_height(height, tx, ty - 1, radius)
        hz1 = _average_height(height, tx, ty + 1, radius)
        dhdx = h_scale * (hx1 - hx0) / (_TWO * step_x)
        dhdz = -h_scale * (hz1 - hz0) / (_TWO * step_z)
        n = normalize3((-dhdx, _ONE, -dhdz))
        world[k, 0] = (u - _HALF) * size
        world[k, 1] = h_offset + h_scale * h
        world[k, 2] = (_HALF - v) * size
        normal[k, 0] = n[0]
        normal[k, 1] = n[1]
        normal[k, 2] = n[2]


@parallel_kernel
def _to_clip(world, view_proj, pos_clip):
    # gl_Position = u_view_proj * vec4(p, 1.0), in float32 as GLSL does.
    for k in prange(world.shape[0]):
        px = world[k, 0]
        py = world[k, 1]
        pz = world[k, 2]
        for r in range(4):
            pos_clip[k, r] = (view_proj[r, 0] * px + view_proj[r, 1] * py
                              + view_proj[r, 2] * pz + view_proj[r, 3])


def terrain_geometry(uv, height, params: TerrainParams = TerrainParams()):
    """The camera-independent part of the vertex stage: (world (N, 3), normal (N, 3)) float32.

    The displaced positions and normals depend only on the grid and the
    height map, so a renderer computes them once and reuses them for every
    frame and both cameras; only :func:`to_clip` runs per view.
    """
    uv = np.ascontiguousarray(uv, dtype=np.float32)
    height = np.ascontiguousarray(height, dtype=np.float32)
    if uv.ndim != 2 or uv.shape[1] != 2:
        raise ValueError(f"terrain uv: expected (N, 2), got {uv.shape}")
    if height.ndim != 2 or min(height.shape) < 2:
        raise ValueError(f"terrain height map: expected (H, W) with H, W >= 2, got {height.shape}")
    n = uv.shape[0]
    world = np.empty((n, 3), np.float32)
    normal = np.empty((n, 3), np.float32)
    _terrain_geometry(uv, height, F32(params.size), F32(params.height_scale),
                      F32(params.height_offset), int(params.radius), world, normal)
    return world, normal


def to_clip(world, view_proj, out=None):
    """Clip-space positions (N, 4) float32 of world positions (N, 3) for a (4, 4) matrix.

    ``out``, if given, is an (N, 4) float32 C-contiguous array to write into.
    """
    out = out_array(out, (world.shape[0], 4), np.float32, "to_clip")
    _to_clip(world, np.ascontiguousarray(view_proj, dtype=np.float32), out)
    return out


def terrain_vertex(uv, height, view_proj, params: TerrainParams = TerrainParams()):
    """The whole vertex stage, as terrain.vert: (pos_clip (N, 4), world (N, 3), normal (N, 3))."""
    world, normal = terrain_geometry(uv, height, params)
    return to_clip(world, view_proj), world, normal


@kernel(inline="always")   # inlined into the span kernel's SIMD loop
def terrain_shade(world, n_geom_in, n_map_rgb, eye, sh_light_pos, sh_light_color, sh_ambient,
                  sh_albedo, sh_fog_color, fog_density, bump):
    """The fragment stage after the normal-map lookup, as in terrain.frag (float32 tuples)."""
    n_geom = normalize3(n_geom_in)
    t = normalize3((_ONE - n_geom[0] * n_geom[0], -n_geom[1] * n_geom[0], -n_geom[2] * n_geom[0]))
    b = cross3(n_geom, t)
    mx = mix(F32(0.0), n_map_rgb[0] * _TWO - _ONE, bump)
    my = mix(F32(0.0), n_map_rgb[1] * _TWO - _ONE, bump)
    mz = mix(_ONE, n_map_rgb[2] * _TWO - _ONE, bump)
    n = normalize3((t[0] * mx + b[0] * my + n_geom[0] * mz,
                    t[1] * mx + b[1] * my + n_geom[1] * mz,
                    t[2] * mx + b[2] * my + n_geom[2] * mz))
    light = normalize3((sh_light_pos[0] - world[0], sh_light_pos[1] - world[1],
                        sh_light_pos[2] - world[2]))
    diffuse = clamp(dot3(n, light), F32(0.0), _ONE)
    dist = length3((world[0] - eye[0], world[1] - eye[1], world[2] - eye[2]))
    fog = _ONE - fastmath.exp(-fog_density * dist)
    r = sh_albedo[0] * (sh_ambient[0] + sh_light_color[0] * diffuse)
    g = sh_albedo[1] * (sh_ambient[1] + sh_light_color[1] * diffuse)
    bl = sh_albedo[2] * (sh_ambient[2] + sh_light_color[2] * diffuse)
    return (mix(r, sh_fog_color[0], fog), mix(g, sh_fog_color[1], fog), mix(bl, sh_fog_color[2], fog))


def unit(v) -> tuple:
    """A direction normalised in float64, as float32 components."""
    a = np.asarray(v, dtype=np.float64)
    return tuple(F32(x) for x in a / np.linalg.norm(a))


def gl_uniforms(params: TerrainParams, shading: TerrainShading, view_proj, eye) -> dict:
    """The uniforms of terrain.vert/terrain.frag for the same inputs as the port.

    Matrices are passed column-major, as GLSL stores them.
    """
    return {
        "u_view_proj": np.ascontiguousarray(np.asarray(view_proj, np.float32).T),
        "u_radius": int(params.radius),
        "u_size": float(params.size),
        "u_height_scale": float(params.height_scale),
        "u_height_offset": float(params.height_offset),
        "u_normal_tiling": float(shading.normal_tiling),
        "u_bump": float(shading.bump),
        "u_light_pos": tuple(float(x) for x in shading.light_position),
        "u_light_color": tuple(float(x) for x in shading.light_color),
        "u_ambient": tuple(float(x) for x in shading.ambient),
        "u_albedo": tuple(float(x) for x in shading.albedo),
        "u_eye": tuple(float(x) for x in eye),
        "u_fog_color": tuple(float(x) for x in shading.fog_color),
        "u_fog_density": float(shading.fog_density),
    }


# ------------------------------------------------------------ fragment pass

# The fragment stage's uniforms: one record, packed by uniform_array and read by
# _shading_uniforms at these offsets.
UNIFORMS = Layout("terrain shading", ("eye", 3), ("light_position", 3), ("light_color", 3),
                  ("ambient", 3), ("albedo", 3), ("fog_color", 3), ("fog_density", 1), ("bump", 1),
                  ("normal_tiling", 1))
_U_EYE, _U_LPOS, _U_LCOL, _U_AMB, _U_ALB, _U_FOG = (
    UNIFORMS.at(n) for n in ("eye", "light_position", "light_color", "ambient", "albedo",
                             "fog_color"))
_U_FOGD, _U_BUMP, _U_TILING = (UNIFORMS.at(n) for n in ("fog_density", "bump", "normal_tiling"))


def uniform_array(shading: TerrainShading, eye) -> np.ndarray:
    """The fragment stage's uniforms packed for the kernel (:data:`UNIFORMS`), float32."""
    return UNIFORMS.pack(eye=eye, light_position=shading.light_position,
                         light_color=shading.light_color, ambient=shading.ambient,
                         albedo=shading.albedo, fog_color=shading.fog_color,
                         fog_density=shading.fog_density, bump=shading.bump,
                         normal_tiling=shading.normal_tiling)


@kernel
def _shading_uniforms(u):
    # terrain_shade's uniforms from uniform_array's packing (normal_tiling is read elsewhere)
    return (_vec3(u, _U_EYE), _vec3(u, _U_LPOS), _vec3(u, _U_LCOL), _vec3(u, _U_AMB),
            _vec3(u, _U_ALB), _vec3(u, _U_FOG), u[_U_FOGD], u[_U_BUMP])


@kernel(inline="always")
def _vec3(u, o):
    return (u[o], u[o + 1], u[o + 2])


@parallel_kernel
def _shade_terrain_reference(out, tri_id, id_lo, setup, indices, world, normal, uv, normal_map, u,
                             mask, use_mask):
    # One fragment at a time: the obvious form, which the span kernel below
    # is tested against.
    height = tri_id.shape[0]
    n_tri = indices.shape[0]
    eye, light_pos, light_color, ambient, albedo, fog_color, fog_density, bump = \
        _shading_uniforms(u)
    tiling = u[_U_TILING]
    for r in prange(height):
        y = height - r - 0.5
        cols, tris, n = row_fragments(tri_id, r, id_lo, n_tri, mask, use_mask)
        for i in range(n):
            c = cols[i]
            w = vertex_weights(setup, indices, tris[i], c + 0.5, y)
            p = interpolate3(world, w)
            n = interpolate3(normal, w)
            f0, f1, f2, i0, i1, i2 = w
            tu = f0 * uv[i0, 0] + f1 * uv[i1, 0] + f2 * uv[i2, 0]
            tv = f0 * uv[i0, 1] + f1 * uv[i1, 1] + f2 * uv[i2, 1]
            nm = texture(normal_map, tu * tiling, tv * tiling)
            col = terrain_shade(p, n, (nm[0], nm[1], nm[2]), eye, light_pos, light_color,
                                ambient, albedo, fog_color, fog_density, bump)
            out[r, c, 0] = col[0]
            out[r, c, 1] = col[1]
            out[r, c, 2] = col[2]
            out[r, c, 3] = _ONE


# -------------------------------------------------- the span (fast) kernel
#
# As in softgl.shaders.water: a row's fragments are gathered a chunk at a
# time into flat runs of float32 (see softgl.config.SPAN_CHUNK), the
# normal-map footprints computed in a SIMD loop, the texel loads done in a
# scalar loop, and the shading (terrain_shade) in a second SIMD loop.
_CHUNK = SPAN_CHUNK
_PX, _PY, _PZ, _NX, _NY, _NZ, _TU, _TV, _MR, _MG, _MB = (j * _CHUNK for j in range(11))
_N_FLOAT = 11
_K0, _K1, _K2, _K3 = (j * _CHUNK for j in range(4))


@kernel
def _terrain_chunk(out, r, cols, n, f, k, texels, tex_dims, u):
    tw, th, ws, wt = tex_dims
    tiling = u[_U_TILING]
    # SIMD: the normal map's footprints (weights into TU, TV)
    for i in range(n):
        a, b, k0, k1, k2, k3 = bilinear_footprint(f[_TU + i] * tiling, f[_TV + i] * tiling,
                                                  tw, th, ws, wt)
        f[_TU + i] = a
        f[_TV + i] = b
        k[_K0 + i] = k0
        k[_K1 + i] = k1
        k[_K2 + i] = k2
        k[_K3 + i] = k3
    # scalar: the texel loads
    for i in range(n):
        a = f[_TU + i]
        b = f[_TV + i]
        f[_MR + i] = bilinear_blend(texels, 0, a, b, k[_K0 + i], k[_K1 + i], k[_K2 + i], k[_K3 + i])
        f[_MG + i] = bilinear_blend(texels, 1, a, b, k[_K0 + i], k[_K1 + i], k[_K2 + i], k[_K3 + i])
        f[_MB + i] = bilinear_blend(texels, 2, a, b, k[_K0 + i], k[_K1 + i], k[_K2 + i], k[_K3 + i])
    # SIMD: the shading, colour into PX, PY, PZ
    eye, light_pos, light_color, ambient, albedo, fog_color, fog_density, bump = \
        _shading_uniforms(u)
    for i in range(n):
        col = terrain_shade((f[_PX + i], f[_PY + i], f[_PZ + i]),
                            (f[_NX + i], f[_NY + i], f[_NZ + i]),
                            (f[_MR + i], f[_MG + i], f[_MB + i]), eye, light_pos, light_color,
                            ambient, albedo, fog_color, fog_density, bump)
        f[_PX + i] = col[0]
        f[_PY + i] = col[1]
        f[_PZ + i] = col[2]
    for i in range(n):
        c = cols[i]
        out[r, c, 0] = f[_PX + i]
        out[r, c, 1] = f[_PY + i]
        out[r, c, 2] = f[_PZ + i]
        out[r, c, 3] = _ONE


@parallel_kernel
def _shade_terrain(out, tri_id, id_lo, setup, indices, world, normal, uv, texels, tw, th, ws, wt,
                   u, mask, use_mask, stride):
    height = tri_id.shape[0]
    width = tri_id.shape[1]
    n_tri = indices.shape[0]
    for j in prange(height):
        r = (j * stride) % height   # rows spread over the threads (softgl.rows)
        tex_dims = (tw, th, ws, wt)
        y = height - r - 0.5
        f = np.empty(_N_FLOAT * _CHUNK, np.float32)
        k = np.empty(4 * _CHUNK, np.int32)
        cols = np.empty(_CHUNK, np.int64)
        tris = np.empty(_CHUNK, np.int64)
        c = 0
        while c < width:
            n, c = next_run(tri_id, r, c, id_lo, n_tri, mask, use_mask, cols, tris)
            for i in range(n):
                w = vertex_weights(setup, indices, tris[i], cols[i] + 0.5, y)
                p = interpolate3(world, w)
                nn = interpolate3(normal, w)
                f0, f1, f2, i0, i1, i2 = w
                f[_PX + i] = p[0]
                f[_PY + i] = p[1]
                f[_PZ + i] = p[2]
                f[_NX + i] = nn[0]
                f[_NY + i] = nn[1]
                f[_NZ + i] = nn[2]
                f[_TU + i] = f0 * uv[i0, 0] + f1 * uv[i1, 0] + f2 * uv[i2, 0]
                f[_TV + i] = f0 * uv[i0, 1] + f1 * uv[i1, 1] + f2 * uv[i2, 1]
            if n > 0:   # one call site with plain int64 arguments: one compiled chunk kernel
                _terrain_chunk(out, np.int64(r), cols, np.int64(n), f, k, texels, tex_dims, u)


def shade_terrain(out, fragments: MeshFragments, world, normal, uv, normal_map,
                  shading: TerrainShading, eye, mask=None, *, method="fast"):
    """Shade the terrain mesh's ``fragments`` into ``out`` (H, W, 4).

    ``fragments`` (:class:`~softgl.raster.MeshFragments`) says which
    pixels of a visibility buffer the mesh drew; ``world``, ``normal`` and
    ``uv`` are its vertex stage's outputs per vertex; ``normal_map`` is a
    :class:`~softgl.texture.Texture2D` (bilinear, repeat).
    ``mask`` (H, W) bool or uint8, if given, limits shading to its pixels.
    ``method="reference"`` shades one fragment at a time; ``"fast"`` (the
    default) runs the same arithmetic a chunk of a row at a time, in SIMD
    loops (the normal map must then filter linearly).
    """
    m = NO_MASK if mask is None else np.ascontiguousarray(mask).view(np.uint8)
    u = uniform_array(shading, eye)
    tri_id, id_base, setup, indices = fragments
    if method == "reference":
        _shade_terrain_reference(out, tri_id, int(id_base), setup, indices, world, normal, uv,
                                 normal_map.data, u, m, mask is not None)
    elif method == "fast":
        tex = base_level_linear(normal_map, "terrain: the normal map")
        _shade_terrain(out, tri_id, int(id_base), setup, indices, world, normal, uv, *tex, u, m,
                       mask is not None, row_stride(tri_id.shape[0]))
    else:
        raise ValueError(f"terrain: method must be 'fast' or 'reference', got {method!r}")

