"""Triangle meshes from files: OBJ, PLY, STL and glTF, through trimesh (``pip install 'softgl[mesh]'``).

:func:`load_mesh` reads a file into a :class:`Mesh` of plain arrays ready
for :func:`softgl.draw` and for a compiled program's ``draw``: positions
(N, 3), normals (N, 3) and texture coordinates (N, 2) float32, and indices
(T, 3) int32 into them::

    mesh = softgl.load_mesh("bunny.ply")
    img = program.draw((640, 480), {"a_pos": mesh.positions, "a_normal": mesh.normals},
                       mesh.indices, uniforms={...})

What it does with the file (trimesh's reading, softgl's choices):

* Polygons are split into triangles; vertices are kept in the file's order
  and not merged (``process=False``), except that a vertex used with two
  texture coordinates or normals (an OBJ seam) becomes two vertices.
* A file with several meshes (a glTF scene, an OBJ with groups) gives one
  mesh, each part moved by its node's transform.
* ``normals`` are the file's vertex normals, or where it has none (STL,
  most PLY) the area-weighted average of the face normals around each
  vertex, softgl's (an STL file's vertices are one per corner, so its
  normals come out flat per face).
* ``uvs`` is None when the file has no texture coordinates.  OBJ's and
  glTF's ``v`` runs up the image as GL's does, as softgl's textures read it.

Errors: a missing file is FileNotFoundError; an unknown extension, a file
trimesh cannot read, or one with no triangles is a ValueError naming the
file; without trimesh installed, an ImportError that says how to get it.
"""

from __future__ import annotations

import dataclasses
import os

import numpy as np

#: File extensions load_mesh reads.
FORMATS = (".obj", ".ply", ".stl", ".glb", ".gltf")


@dataclasses.dataclass(frozen=True)
class Mesh:
    """A triangle mesh as arrays: ``positions`` (N, 3), ``normals`` (N, 3), ``uvs`` (N, 2)
    or None, float32; ``indices`` (T, 3) int32."""

    positions: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray | None
    indices: np.ndarray

    @property
    def bounds(self):
        """(lo, hi): the corners of the axis-aligned box around the positions, float64."""
        return self.positions.min(axis=0).astype(np.float64), \
            self.positions.max(axis=0).astype(np.float64)

    def __repr__(self):
        return (f"Mesh({self.positions.shape[0]} vertices, {self.indices.shape[0]} triangles, "
                f"uvs={'yes' if self.uvs is not None else 'no'})")


def load_mesh(path) -> Mesh:
    """Read an OBJ, PLY, STL or glTF (.gltf, .glb) file into a :class:`Mesh` (see the module)."""
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext not in FORMATS:
        raise ValueError(f"{path}: load_mesh reads {', '.join(FORMATS)} files, not {ext or 'this'}")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no mesh file {path}")
    try:
        import trimesh
    except ImportError as exc:
        raise ImportError("load_mesh needs trimesh: pip install 'softgl[mesh]' "
                          f"(or pip install trimesh) ({exc})") from exc
    try:
        loaded = trimesh.load(path, process=False)
        parts = loaded.dump(concatenate=False) if hasattr(loaded, "dump") else [loaded]
        parts = [p for p in parts if hasattr(p, "faces") and len(p.faces)]
        arrays = [_arrays(p) for p in parts]
    except Exception as exc:      # trimesh raises many kinds on bad files
        raise ValueError(f"{path}: not a readable {ext[1:].upper()} mesh ({type(exc).__name__}: "
                         f"{exc})") from None
    if not arrays:
        raise ValueError(f"{path}: no triangles in the file")
    positions = np.concatenate([a[0] for a in arrays])
    normals = np.concatenate([a[1] for a in arrays])
    uvs = np.concatenate([a[2] for a in arrays]) if all(a[2] is not None for a in arrays) else None
    starts = np.cumsum([0] + [a[0].shape[0] for a in arrays[:-1]])
    faces = np.concatenate([a[3] + k for a, k in zip(arrays, starts)])
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise ValueError(f"{path}: no triangles in the file")
    if not np.isfinite(positions).all():
        raise ValueError(f"{path}: a vertex position is not finite")
    if faces.min() < 0 or faces.max() >= positions.shape[0]:
        raise ValueError(f"{path}: a face refers to a vertex the file does not have")
    return Mesh(np.ascontiguousarray(positions, np.float32),
                np.ascontiguousarray(normals, np.float32),
                None if uvs is None else np.ascontiguousarray(uvs, np.float32),
                np.ascontiguousarray(faces, np.int32))


def _arrays(part):
    """(positions, normals, uvs or None, faces) of one trimesh part, float64 / int64."""
    positions = np.asarray(part.vertices, np.float64)
    faces = np.asarray(part.faces, np.int64)
    known = getattr(getattr(part, "_cache", None), "cache", {})   # what trimesh read or computed
    if "vertex_normals" in known:                      # the file's own
        normals = np.asarray(part.vertex_normals, np.float64)
    else:
        normals = face_weighted_normals(positions, faces)
    uvs = getattr(getattr(part, "visual", None), "uv", None)
    if uvs is not None:
        uvs = np.asarray(uvs, np.float64)
        if uvs.shape != (positions.shape[0], 2):
            uvs = None              # not one per vertex: not texture coordinates softgl can use
    return positions, normals, uvs, faces


def face_weighted_normals(positions, faces):
    """Unit vertex normals: the sum of the face normals around each vertex, each weighted
    by its face's area (a vertex on no face, or whose faces cancel, gets (0, 0, 0))."""
    p = positions[faces]
    area_normals = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])    # 2 x area x unit normal
    summed = np.zeros_like(positions)
    for k in range(3):
        np.add.at(summed, faces[:, k], area_normals)
    length = np.linalg.norm(summed, axis=1, keepdims=True)
    return np.divide(summed, length, out=np.zeros_like(summed), where=length > 0)
