"""softgl.load_mesh: OBJ, PLY, STL and glTF files into arrays for draw (through trimesh)."""

import importlib.util
import os

import numpy as np
import pytest

from softgl.mesh import face_weighted_normals, load_mesh

trimesh = pytest.importorskip("trimesh")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# A quad (split into two triangles on reading) and a triangle that uses
# corner 2 with another texture coordinate: a seam.  The normal is not the
# faces' own, so only the file can have given it.
OBJ = """# written for the test
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 2 0 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vt 0.5 0.5
vn 0.6 0 0.8
f 1/1/1 2/2/1 3/3/1 4/4/1
f 2/5/1 5/2/1 3/3/1
"""


def canonical(tri):
    """A triangle's corners rotated to start at the smallest: the same for the same winding."""
    tri = tuple(tuple(float(x) for x in c) for c in tri)
    k = tri.index(min(tri))
    return tri[k:] + tri[:k]


def triangles(mesh):
    """The mesh's triangles as sorted canonical corner tuples (positions rounded to 1e-6)."""
    return sorted(canonical(np.round(mesh.positions[t].astype(np.float64), 6)) for t in mesh.indices)


def box_arrays():
    """A unit cube as 8 vertices and 12 counter-clockwise triangles."""
    v = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], np.float64)
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return v, f


def test_obj_positions_uvs_normals_and_seams(tmp_path):
    path = tmp_path / "quad.obj"
    path.write_text(OBJ)
    mesh = load_mesh(path)
    assert mesh.positions.dtype == mesh.normals.dtype == mesh.uvs.dtype == np.float32
    assert mesh.indices.dtype == np.int32 and mesh.indices.shape == (3, 3)
    assert triangles(mesh) == sorted(map(canonical, [
        ((0, 0, 0), (1, 0, 0), (1, 1, 0)), ((0, 0, 0), (1, 1, 0), (0, 1, 0)),
        ((1, 0, 0), (2, 0, 0), (1, 1, 0))]))
    # each corner keeps the uv the face gave it: (1, 0, 0) has two
    uv_of = {}
    for t in mesh.indices:
        for i in t:
            uv_of.setdefault(tuple(mesh.positions[i]), set()).add(tuple(mesh.uvs[i]))
    assert uv_of[(1.0, 0.0, 0.0)] == {(1.0, 0.0), (0.5, 0.5)}
    assert uv_of[(2.0, 0.0, 0.0)] == {(1.0, 0.0)}
    np.testing.assert_allclose(mesh.normals, np.broadcast_to([0.6, 0, 0.8], mesh.normals.shape),
                               atol=1e-6)
    # counter-clockwise seen from +z, as the file has them
    p = mesh.positions[mesh.indices]
    assert (np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])[:, 2] > 0).all()


@pytest.mark.parametrize("ext", [".ply", ".stl", ".glb", ".gltf", ".obj"])
def test_formats_round_trip_the_triangles(tmp_path, ext):
    v, f = box_arrays()
    path = tmp_path / f"box{ext}"
    trimesh.Trimesh(v, f, process=False).export(path)
    mesh = load_mesh(path)
    # the same triangles, each with its corners in the same cyclic order (winding)
    assert triangles(mesh) == sorted(canonical(v[t]) for t in f)
    assert mesh.uvs is None
    n = np.linalg.norm(mesh.normals, axis=1)
    np.testing.assert_allclose(n, 1.0, atol=1e-6)
    if ext == ".stl":   # one vertex per corner: the normals are the faces'
        p = mesh.positions[mesh.indices].astype(np.float64)
        face = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        face /= np.linalg.norm(face, axis=1, keepdims=True)
        for k in range(3):
            np.testing.assert_allclose(mesh.normals[mesh.indices[:, k]], face, atol=1e-6)


def test_a_scene_of_two_meshes_is_one_with_their_transforms(tmp_path):
    v, f = box_arrays()
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.Trimesh(v, f, process=False), node_name="a")
    scene.add_geometry(trimesh.Trimesh(v, f, process=False), node_name="b",
                       transform=trimesh.transformations.translation_matrix([5.0, 0.0, -2.0]))
    path = tmp_path / "two.glb"
    scene.export(path)
    mesh = load_mesh(path)
    assert mesh.indices.shape == (24, 3)
    lo, hi = mesh.bounds
    np.testing.assert_allclose(lo, [0, 0, -2])
    np.testing.assert_allclose(hi, [6, 1, 1])
    assert mesh.indices.max() < mesh.positions.shape[0]


def test_face_weighted_normals():
    # two faces at a shared vertex: a big one facing +z, a small one facing +x
    pos = np.array([[0, 0, 0], [4, 0, 0], [0, 4, 0], [0, 0, -1], [0, 1, 0]], np.float64)
    faces = np.array([[0, 1, 2], [0, 3, 4]])
    n = face_weighted_normals(pos, faces)
    want = np.array([1 * 1 / 2, 0, 16 / 2]) * np.array([1, 0, 1])   # areas 0.5 (x) and 8 (z)
    np.testing.assert_allclose(n[0], want / np.linalg.norm(want))
    np.testing.assert_allclose(n[1], [0, 0, 1])
    np.testing.assert_allclose(n[3], [1, 0, 0])
    lonely = face_weighted_normals(np.zeros((4, 3)), np.array([[0, 1, 2]]))
    assert (lonely == 0).all()


@pytest.mark.parametrize("name, content, error, match", [
    ("none.obj", None, FileNotFoundError, "no mesh file"),
    ("mesh.xyz", b"1 2 3\n", ValueError, r"reads \.obj"),
    ("noext", b"v 0 0 0\n", ValueError, "reads"),
    ("junk.ply", b"\x00garbage" * 20, ValueError, "not a readable PLY"),
    ("junk.glb", b"\x00\xff" * 40, ValueError, "not a readable GLB"),
    ("junk.stl", b"solid x\n facet nonsense\n", ValueError, "junk.stl"),
    ("empty.obj", b"", ValueError, "no triangles"),
    ("points.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n", ValueError, "no triangles"),
    ("nan.obj", b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", ValueError, "not finite"),
])
def test_bad_files_are_clear_errors(tmp_path, name, content, error, match):
    path = tmp_path / name
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(error, match=match):
        load_mesh(path)


def _example():
    spec = importlib.util.spec_from_file_location("mesh_file", os.path.join(ROOT, "examples",
                                                                           "mesh_file.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.gl
def test_the_example_renders_the_mesh_as_llvmpipe_does(gl, tmp_path):
    import softgl

    ex = _example()
    mesh = load_mesh(ex.write_torus_obj(tmp_path / "torus.obj", rings=24, sides=12))
    size = (160, 120)
    attributes, uniforms = ex.inputs(mesh, size)
    prog = softgl.compile_glsl(ex.FRAGMENT, ex.VERTEX, backend="soa")
    clear = (0.08, 0.1, 0.14, 1.0)
    img = prog.draw(size, attributes, mesh.indices, uniforms=uniforms, cull_back=True, clear=clear)
    ref = gl.render_mesh(ex.VERTEX, ex.FRAGMENT, size, attributes, mesh.indices, uniforms=uniforms,
                         cull_back=True, clear=clear)
    err = np.abs(img - ref)[..., :3]
    mse = float((err ** 2).mean())
    psnr = 10 * np.log10(1.0 / mse) if mse else np.inf
    print(f"mesh example vs llvmpipe: MAE {err.mean():.2e}, PSNR {psnr:.1f} dB")
    assert err.mean() <= 1 / 255 and psnr >= 40
    assert (np.abs(img - np.float32(clear)).max(axis=2) > 0.05).mean() > 0.12  # the torus (17%)
