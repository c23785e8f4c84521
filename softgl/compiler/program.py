"""``compile_glsl``: GLSL source to a :class:`Program` of softgl kernels.

    prog = softgl.compile_glsl(source)               # a fragment shader
    image = prog.render((320, 180), uniforms={"u_time": 1.5})
    prog.functions.tri(np.linspace(0, 1, 5, dtype=np.float32))

The path: glslang validates the source and lowers it to SPIR-V
(:mod:`.toolchain`), :mod:`.module` reads the SPIR-V, :mod:`.codegen`
writes a Python module of ``@kernel`` functions, and that module is saved
in the kernel cache under the digest of the SPIR-V, so a second process
imports it and Numba loads its compiled code from the cache.
"""

from __future__ import annotations

import concurrent.futures
import hashlib
import importlib.util
import os
import pathlib
import re
import sys
import threading
from typing import NamedTuple

import numpy as np

from .codegen import BUDGET_SLOT, KILL_SLOT, CodeGen
from .module import Type, Unsupported, read_module
from .toolchain import GLSLError, to_spirv

#: Iterations one loop of a compiled shader may run for one pixel before it
#: raises (a loop that never ends must not hang the process).
LOOP_BUDGET = 1_000_000

CODEGEN_VERSION = "14"
_lock = threading.Lock()


class ProgramError(ValueError):
    """Bad use of a compiled program: unknown uniform, wrong shape, unbound sampler."""


def _cache_root() -> pathlib.Path:
    from numba.core import config as nconfig

    base = nconfig.CACHE_DIR or os.environ.get("XDG_CACHE_HOME") or \
        os.path.join(os.path.expanduser("~"), ".cache")
    root = pathlib.Path(base) / "softgl-glsl"
    root.mkdir(parents=True, exist_ok=True)
    return root


def compile_glsl(source: str, vertex_src: str | None = None, *, filename: str = "<shader>",
                 vertex_filename: str = "<vertex shader>", style: str = "auto",
                 stage: str = "frag", backend: str = "scalar",
                 precision: str = "exact") -> "Program":
    """Compile a GLSL fragment shader to a :class:`Program`.

    ``backend``: ``"scalar"`` runs the shader one pixel per call;
    ``"soa"`` (:mod:`.codegen_soa`) runs it on chunks of 16 pixels (four
    2x2 quads) in structure-of-arrays form, vectorised, for
    :meth:`Program.render`; with ``precision="exact"`` (the default) every
    pixel is bit for bit the scalar backend's, ``precision="fast"`` computes
    sin, cos, exp, exp2, log, log2 and pow with the inline polynomials of
    :mod:`softgl.glsl.fastmath` (soa only).  ``precision="mediump"``
    (scalar only; :mod:`.mediump`) computes every ``mediump`` value of a
    GLSL ES shader in IEEE half precision, as a mobile GPU that honours the
    qualifier does; ``precision="spec-minimum"`` (scalar only;
    :mod:`.specmin`) does that and computes every operation GLSL ES 3.00's
    precision table bounds at the least accuracy the table allows, as the
    worst conformant GPU may; ``"highp"`` is ``"exact"``.

    ``style`` (:mod:`.styles`): ``"glsl"`` for a complete shader
    (``#version 330`` or later, ``300 es``, ``310 es``), ``"shadertoy"``
    for a ``mainImage`` shader, ``"book"`` for a GLSL ES 1.00 sketch
    (``gl_FragColor``), or ``"auto"`` to tell from the source.

    Errors: :class:`GLSLError` with glslang's message for invalid GLSL
    (file and line are the user's), :class:`Unsupported` naming a construct
    and its line that softgl cannot run yet.
    """
    from .. import __version__

    if not isinstance(source, str):
        raise TypeError(f"compile_glsl: source must be a str, got {type(source).__name__}")
    if "\0" in source:
        raise GLSLError(f"{filename}: the source contains NUL bytes (not GLSL text)")
    if len(source) > 4_000_000:
        raise GLSLError(f"{filename}: {len(source)} characters is more than a shader can be "
                        "(the limit is 4,000,000)")
    from .styles import wrap

    if backend not in ("scalar", "soa"):
        raise ValueError(f"backend must be 'scalar' or 'soa', got {backend!r}")
    if precision == "highp":
        precision = "exact"
    if precision not in ("exact", "fast", "mediump", "spec-minimum") or \
            (precision == "fast" and backend != "soa") or \
            (precision in ("mediump", "spec-minimum") and backend != "scalar"):
        raise ValueError(f"precision must be 'exact' (or 'highp'), 'mediump' or 'spec-minimum' "
                         f"(scalar backend) or, with backend='soa', 'fast'; got {precision!r}")
    user_source = source
    if vertex_src is not None:
        style = "glsl"
    source, style = wrap(source, style)
    gen, mod, path = _build(source, stage, filename, backend if stage == "frag" else "scalar",
                            precision)
    prog = Program(source, filename, gen, mod, path, style=style, user_source=user_source)
    prog.backend, prog.precision = (backend, precision) if stage == "frag" else \
        ("scalar", precision if precision in ("mediump", "spec-minimum") else "exact")
    if vertex_src is not None:
        vgen, vmod, vpath = _build(vertex_src, "vert", vertex_filename, precision=precision)
        prog._attach_vertex(vertex_src, vertex_filename, vgen, vmod)
    return prog


def _build(source, stage, filename, backend="scalar", precision="exact", variant=None):
    """glslang, the SPIR-V reader and the code generator: (CodeGen, module, path).

    ``variant``: ``"check"`` for the sanitizer's build (:mod:`.sanitize`) of a
    fragment shader, ``("trace", var)`` for the traced build (:mod:`.trace`).
    ``precision="mediump"`` rounds mediump values (:mod:`.mediump`) and
    ``"spec-minimum"`` adds the least accurate built-ins (:mod:`.specmin`), in the
    normal build and in either variant, so a mediump program is checked and
    traced with the values it renders.
    """
    from .. import __version__

    if backend == "scalar" and precision == "fast":
        precision = "exact"                  # "fast" is the SoA backend's (a variant of one)
    spirv_src, _ = _for_spirv(source)
    spv = to_spirv(spirv_src, stage, filename)
    tag = "" if backend == "scalar" and precision == "exact" else f"/{backend}/{precision}"
    tag += f"/{variant!r}" if variant is not None else ""
    digest = hashlib.sha256(spv + f"{CODEGEN_VERSION}/{__version__}/{filename}{tag}".encode()
                            ).hexdigest()[:24]
    m = read_module(spv)
    kw = {}
    if variant == "check":
        from .sanitize import CheckGen as cls
    elif variant is not None:
        from .trace import TraceGen as cls

        kw = dict(var=variant[1])
    else:
        cls = CodeGen
    if precision in ("mediump", "spec-minimum"):
        from .mediump import MediumpGen
        from .specmin import SpecMinGen

        # the variant's own steps first, the precision's arithmetic under them
        base = MediumpGen if precision == "mediump" else SpecMinGen
        cls = base if cls is CodeGen else type(cls.__name__ + base.__name__[:-3], (cls, base), {})
    gen = cls(m, filename, **kw)
    drivers = _driver(gen) if stage == "frag" else _vertex_driver(gen)
    if stage == "frag":
        drivers += _mesh_driver(gen) + _forward_driver(gen)
    # a debugging build is only rendered, its functions are called through the normal build
    text = gen.generate() + drivers + ("" if variant else _function_wrappers(gen))
    if backend == "soa":
        from .codegen_soa import SoACodeGen

        soa = SoACodeGen(m, filename, precision=precision)
        text += "\n" + soa.generate() + soa.driver()
        if stage == "frag":
            text += soa.mesh_driver() + soa.forward_driver() + \
                f"SOA_QUADS = {bool(soa.uses_quads)}\n"
    path = _cache_root() / f"glsl_{digest}.py"
    with _lock:
        if not path.exists() or path.read_text() != text:
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(text)
            os.replace(tmp, path)
        modname = f"softgl_glsl_{digest}"
        mod = sys.modules.get(modname)
        if mod is None:
            spec = importlib.util.spec_from_file_location(modname, path)
            mod = importlib.util.module_from_spec(spec)
            sys.modules[modname] = mod
            spec.loader.exec_module(mod)
    return gen, mod, path


def _for_spirv(source):
    """The source as glslang's OpenGL SPIR-V target takes it.

    GLSL ES 3.00 becomes ES 3.10 (SPIR-V needs 310 or later for ES; 3.10
    keeps every rule of 3.00 and adds features), on the same line, so
    line numbers do not move.
    """
    out = re.sub(r"^(\s*#\s*version\s+)300(\s+es\b)", r"\g<1>310\2", source, count=1,
                 flags=re.M)
    return out, 0


# ---------------------------------------------------------------- driver

def _driver(gen: CodeGen) -> str:
    main = gen.fn_names[gen.m.entry]
    lines = ["@kernel",
             "def render_rows(r0, r1, width, height, U, UI, T, S, SI, out, budget, MASK, masked):",
             f"    SI[{BUDGET_SLOT}] = budget"]
    fc = gen.inputs.get("gl_FragCoord")
    lines.append("    for r in range(r0, r1):")
    lines.append("        fy = np.float32(height - r) - np.float32(0.5)")
    lines.append("        for c in range(width):")
    # masked: only the pixels where MASK is nonzero run (the others are not written)
    lines.append("            if masked and MASK[r, c] == 0:")
    lines.append("                continue")
    lines.append(f"            SI[{KILL_SLOT}] = 0")
    lines += ["            " + ln for ln in _global_inits(gen)]
    lines += ["            " + ln for ln in _per_pixel(gen)]
    if fc is not None:
        lines.append(f"            S[{fc.base_f}] = np.float32(c) + np.float32(0.5)")
        lines.append(f"            S[{fc.base_f + 1}] = fy")
        lines.append(f"            S[{fc.base_f + 2}] = np.float32(0.5)")
        lines.append(f"            S[{fc.base_f + 3}] = np.float32(1.0)")
    for name in gen.inputs:
        if name != "gl_FragCoord":
            if name == "gl_FrontFacing":
                slot = gen.inputs[name]
                lines.append(f"            SI[{slot.base_i}] = 1")
            # other inputs (varyings) stay zero: render() refuses programs that have them
    lines.append(f"            {main}(U, UI, S, SI, T)")
    lines.append(f"            if SI[{KILL_SLOT}] == 0:")
    lines += output_stores(gen, "                ", "r, c",
                           lambda slot, j: f"S[{slot.base_f + j}]",
                           lambda slot, j: f"SI[{slot.base_i + j}]")
    # the plane after the outputs marks the pixels written (not discarded)
    lines.append(f"                out[{len(gen.outputs)}, r, c, 0] = np.float32(1.0)")
    lines.append("    return 0")
    return "\n".join(lines) + "\n\n"


def _vertex_driver(gen: CodeGen) -> str:
    """``run_vertices``: the vertex stage over N vertices; attributes in, positions and varyings out."""
    main = gen.fn_names[gen.m.entry]
    if gen.position is None:
        raise Unsupported(f"{gen.filename}: a vertex shader that does not write gl_Position")
    # vertices [i0, i0 + n) of the draw; A and OUT hold those rows only
    lines = ["@kernel", "def run_vertices(i0, n, A, U, UI, T, S, SI, OUT, budget):",
             f"    SI[{BUDGET_SLOT}] = budget", "    for i in range(n):",
             f"        SI[{KILL_SLOT}] = 0"]
    lines += ["        " + ln for ln in _global_inits(gen)]
    col = 0
    for name, slot in vertex_attributes(gen):
        flat = slot.type.flat()
        if any(k != "float" for k in flat):
            raise Unsupported(f"{gen.filename}: the integer attribute {name}")
        for j in range(len(flat)):
            lines.append(f"        S[{slot.base_f + j}] = A[i, {col + j}]")
        col += len(flat)
    for name, slot in gen.inputs.items():
        if name in ("gl_VertexID",):
            lines.append(f"        SI[{slot.base_i}] = i0 + i")
        elif name == "gl_InstanceID":
            lines.append(f"        SI[{slot.base_i}] = 0")
    lines.append(f"        {main}(U, UI, S, SI, T)")
    for j in range(4):
        lines.append(f"        OUT[i, {j}] = S[{gen.position.base_f + j}]")
    col = 4
    for loc, name, slot in sorted(gen.outputs, key=lambda o: o[0]):
        flat = slot.type.flat()
        if all(k in ("int", "uint") for k in flat):
            # an integer varying (flat, as GLSL requires) rides in the float32 array as
            # its bits (softgl.glsl.intBitsToFloat), read back bit for bit
            for j in range(len(flat)):
                lines.append(f"        OUT[i, {col + j}] = G.intBitsToFloat(SI[{slot.base_i + j}])")
        elif any(k != "float" for k in flat):
            raise Unsupported(f"{gen.filename}: the varying {name} mixes integer and float "
                              "members")
        else:
            for j in range(len(flat)):
                lines.append(f"        OUT[i, {col + j}] = S[{slot.base_f + j}]")
        col += len(flat)
    lines.append("    return 0")
    return "\n".join(lines) + "\n\n"


def vertex_attributes(gen):
    """The vertex stage's attributes (name, Slot), in location order."""
    out = []
    for name, slot in gen.inputs.items():
        if name.startswith("gl_"):
            continue
        loc = gen.input_decorations.get(name, {}).get("Location", [0])[0]
        out.append((loc, name, slot))
    return [(n, s) for _, n, s in sorted(out, key=lambda o: (o[0], o[1]))]


def fragment_varyings(gen):
    """The fragment stage's inputs from the vertex stage: (name, Slot, mode), mode 0/1/2 =
    smooth/flat/noperspective."""
    out = []
    for name, slot in gen.inputs.items():
        if name.startswith("gl_"):
            continue
        dec = gen.input_decorations.get(name, {})
        mode = 1 if "Flat" in dec else 2 if "NoPerspective" in dec else 0
        out.append((name, slot, mode))
    return out


def barycentric_lines(pad):
    """Pixel (xx, yy) in triangle t of a draw: its indices i0-i2, perspective-correct
    weights f0-f2 (``smooth``) and window-linear ones g0-g2 (``noperspective``).

    The setup's k_i are the window barycentrics over w_i, so sum k_i z_i is z_ndc and
    sum k_i is 1 / w (softgl.raster.interp).  Shared by ``shade_mesh`` and the SoA
    backend's ``soa_shade_mesh``, so both backends interpolate to the same bits.
    """
    return [pad + ln for ln in _BARYCENTRIC]


_BARYCENTRIC = (
    "k0 = setup[t, 0] * xx + setup[t, 1] * yy + setup[t, 2]",
    "k1 = setup[t, 3] * xx + setup[t, 4] * yy + setup[t, 5]",
    "k2 = setup[t, 6] * xx + setup[t, 7] * yy + setup[t, 8]",
    "i0 = indices[t, 0]",
    "i1 = indices[t, 1]",
    "i2 = indices[t, 2]",
    "ks = k0 + k1 + k2",
    "f0 = np.float32(k0 / ks)",
    "f1 = np.float32(k1 / ks)",
    "f2 = np.float32(k2 / ks)",
    "q0 = k0 * CW[i0]",
    "q1 = k1 * CW[i1]",
    "q2 = k2 * CW[i2]",
    "qs = q0 + q1 + q2",
    "g0 = np.float32(q0 / qs)",
    "g1 = np.float32(q1 / qs)",
    "g2 = np.float32(q2 / qs)",
)


def varying_expr(mode, col):
    """A varying's interpolated value at the pixel (mode 0/1/2: smooth, flat, noperspective)."""
    if mode == 1:
        return f"VARY[i2, {col}]"              # GL's provoking vertex: the last
    w = "g" if mode == 2 else "f"
    return f"{w}0 * VARY[i0, {col}] + {w}1 * VARY[i1, {col}] + {w}2 * VARY[i2, {col}]"


def varying_stores(kinds, mode, k, pad, float_dst, int_dst):
    """Lines storing varying ``k`` (scalar kinds ``kinds``) at the pixel: float components
    interpolated (:func:`varying_expr`) into ``float_dst(n)``, integer ones (flat, as GLSL
    requires) as the provoking vertex's bits into ``int_dst(n)``, n counting each class."""
    lines, nf, ni = [], 0, 0
    for j, kd in enumerate(kinds):
        if kd in ("int", "uint"):
            lines.append(f"{pad}{int_dst(ni)} = G.floatBitsToInt(VARY[i2, VCOL[{k}] + {j}])")
            ni += 1
        else:
            lines.append(f"{pad}{float_dst(nf)} = {varying_expr(mode, f'VCOL[{k}] + {j}')}")
            nf += 1
    return lines


def output_kinds(gen):
    """The outputs' scalar kind in location order: "float", "int" or "uint"."""
    kinds = []
    for _, name, slot in sorted(gen.outputs, key=lambda o: o[0]):
        flat = set(slot.type.flat())
        if len(flat) != 1 or not flat <= {"float", "int", "uint"}:
            raise Unsupported(f"{gen.filename}: the output {name} ({slot.type.glsl()})")
        kinds.append(flat.pop())
    return kinds


def output_stores(gen, pad, at, float_src, int_src):
    """Lines storing every output into ``out[k, <at>, 0..3]``: vec4, missing components
    (undefined in GLSL) 0, 0, 0, 1 for float outputs and 0 for integer ones, as
    llvmpipe writes them.  An integer output (``ivec4``, ``uint``...) is stored as
    its bits, which :meth:`Program.render_outputs` views as int32 or uint32 again
    (GL's integer attachments: exact)."""
    lines = []
    outs = sorted(gen.outputs, key=lambda o: o[0])
    for k, ((loc, name, slot), kind) in enumerate(zip(outs, output_kinds(gen))):
        n = len(slot.type.flat())
        for j in range(4):
            if kind == "float":
                src = float_src(slot, j) if j < n else (
                    "np.float32(1.0)" if j == 3 else "np.float32(0.0)")
            else:
                src = int_src(slot, j) if j < n else "np.int32(0)"
                src = f"G.intBitsToFloat({src})"
            lines.append(f"{pad}out[{k}, {at}, {j}] = {src}")
    return lines


def _per_pixel(gen: CodeGen):
    """Per pixel (row r, column c), before the shader runs: what a variant build
    (:mod:`.sanitize`, :mod:`.trace`) sets up, such as which pixel this is."""
    per_pixel = getattr(gen, "per_pixel", None)
    return per_pixel() if per_pixel is not None else []


def _mesh_pixel(gen: CodeGen, pad, on_write=(), late_depth=False):
    """The fragment stage at pixel (xx, yy) of triangle t of a draw, written to
    out[:, r, c] unless it discards; ``on_write`` lines follow the stores.

    Shared by ``shade_mesh`` (visibility buffer) and ``forward_mesh``
    (forward shading), so both give a pixel the same inputs and bits.
    """
    main = gen.fn_names[gen.m.entry]
    lines = barycentric_lines(pad)
    lines.append(f"{pad}SI[{KILL_SLOT}] = 0")
    lines += [pad + ln for ln in _global_inits(gen) + _per_pixel(gen)]
    fc = gen.inputs.get("gl_FragCoord")
    if fc is not None:
        lines += [f"{pad}S[{fc.base_f}] = np.float32(xx)",
                  f"{pad}S[{fc.base_f + 1}] = np.float32(yy)",
                  # the setup's k_i are the window barycentrics over w_i: sum k_i z_i is
                  # z_ndc and sum k_i is 1 / w (softgl.raster.interp)
                  f"{pad}S[{fc.base_f + 2}] = np.float32(0.5 * (k0 * CZ[i0] + k1 * CZ[i1] "
                  "+ k2 * CZ[i2]) + 0.5)",
                  f"{pad}S[{fc.base_f + 3}] = np.float32(ks)"]
    ff = gen.inputs.get("gl_FrontFacing")
    if ff is not None:
        lines.append(f"{pad}SI[{ff.base_i}] = FRONT[t]")
    for k, (name, slot, mode) in enumerate(fragment_varyings(gen)):
        lines += varying_stores(slot.type.flat(), mode, k, pad,
                                lambda n, s=slot: f"S[{s.base_f + n}]",
                                lambda n, s=slot: f"SI[{s.base_i + n}]")
    lines.append(f"{pad}{main}(U, UI, S, SI, T)")
    if late_depth:
        # gl_FragDepth, clamped to the depth range as GL does, is tested after shading
        fd = gen.frag_depth.base_f
        lines += [f"{pad}z = min(max(S[{fd}], np.float32(0.0)), np.float32(1.0))",
                  f"{pad}if SI[{KILL_SLOT}] == 0 and RT.depth_passes(z, depth[r, c], "
                  "depth_func):"]
    else:
        lines.append(f"{pad}if SI[{KILL_SLOT}] == 0:")
    lines += output_stores(gen, pad + "    ", "r, c", lambda slot, j: f"S[{slot.base_f + j}]",
                           lambda slot, j: f"SI[{slot.base_i + j}]")
    lines += [f"{pad}    {ln}" for ln in on_write]
    return lines


def _mesh_driver(gen: CodeGen) -> str:
    """``shade_mesh``: the fragment stage on every pixel a triangle covers (visibility buffer)."""
    lines = ["@kernel",
             "def shade_mesh(r0, r1, width, height, tri_id, id_base, setup, indices, CW, CZ, "
             "FRONT, VARY, VCOL, U, UI, T, S, SI, out, budget):",
             f"    SI[{BUDGET_SLOT}] = budget",
             "    n_tri = indices.shape[0]",
             "    for r in range(r0, r1):",
             "        yy = np.float64(height - r) - 0.5",
             "        for c in range(width):",
             "            t = tri_id[r, c] - id_base",
             "            if t < 0 or t >= n_tri:",
             "                continue",
             "            xx = np.float64(c) + 0.5"]
    lines += _mesh_pixel(gen, "            ")
    lines.append("    return 0")
    return "\n".join(lines) + "\n\n"


def _forward_driver(gen: CodeGen) -> str:
    """``forward_mesh``: the fragment stage on every fragment in submission order (GL's).

    For programs that ``discard``: a fragment that passes the depth test is
    shaded at once, and only one that survives writes its outputs, its
    depth and its triangle id, so a discarded fragment leaves what was
    behind it, as in GL.  A program that writes ``gl_FragDepth`` is shaded
    on every covered fragment and tested with that depth afterwards (GL's
    late depth test).  Thread ``part`` of ``nparts`` owns the tiles
    part, part + nparts, ... of the setup's bins (softgl.raster), whose
    coverage and depth are the rasterizer's: a program that discards
    nothing gives the visibility-buffer path's image bit for bit.

    Early depth test per tile as the rasterizer's (``tile.raster_tiles``):
    a piece whose nearest depth in a tile is not nearer than the farthest
    depth the tile held when the tile began is skipped, since every one of
    its fragments would fail the depth test (depths only fall during a
    ``less`` draw).  The bound falls to a piece's farthest depth when the
    piece covers the whole tile and none of its fragments that passed the
    depth test was discarded: every pixel then holds that piece's depth or
    (where the test failed) a nearer one.  Not with ``gl_FragDepth`` (the
    depth is known only after shading).
    """
    late = gen.frag_depth is not None
    early_z = not late
    lines = ["from softgl.raster import tile as RT", ""]
    lines += forward_walk("forward_mesh", early_z, [f"    SI[{BUDGET_SLOT}] = budget"],
                          depth_test=not late)
    lines += ["                    yy = np.float64(height - r) - 0.5",
              "                    xx = np.float64(c) + 0.5"]
    lines += _mesh_pixel(gen, "                    ",
                         on_write=("if depth_write:", "    depth[r, c] = z",
                                   "tri_id[r, c] = id_base + t", "written += 1"),
                         late_depth=late)
    lines += FORWARD_TAIL
    return "\n".join(lines) + "\n\n"


#: The end of a forward driver's piece: the tile's depth bound falls when the piece
#: covered the tile and every fragment of it that passed the depth test was written.
FORWARD_TAIL = ["            if early and depth_write and passed == written and "
                "RT.covers_tile(mask, x0, x1, y0, y1, rect):",
                "                zfar = min(zfar, zhi)",
                "    return 0"]


def forward_walk(name, early_z, setup_lines, depth_test=True):
    """The head of a forward driver ``name`` (``forward_mesh``'s arguments): its tiles,
    their early depth test, each piece's rows and, inside ``for c in range(lo, hi + 1):``,
    the fragment's depth ``z`` and (with ``depth_test``) the test, ``passed`` counting
    those that pass.  Shared by ``forward_mesh`` and the SoA backend's
    ``soa_forward_mesh``; ``setup_lines`` run once, before the tiles.  The caller
    appends the fragment's own lines at the column loop's depth (20 spaces), then
    what ends a piece (:data:`FORWARD_TAIL` at the end)."""
    lines = ["@kernel",
             f"def {name}(part, nparts, tile_start, tile_items, edges, bbox, zplane, ids, "
             "tile, ntx, width, height, tri_id, depth, depth_func, depth_write, id_base, setup, "
             "indices, CW, CZ, FRONT, VARY, VCOL, U, UI, T, S, SI, out, budget):",
             *setup_lines,
             "    ntiles = tile_start.shape[0] - 1",
             f"    early = {early_z} and depth_func == RT.DEPTH_LESS",
             "    zfar_bits = np.zeros(1, np.int32)",
             "    zfar_f32 = zfar_bits.view(np.float32)",
             "    depth_bits = depth.reshape(-1).view(np.int32)",
             "    for k in range(part, ntiles, nparts):",
             "        rect = RT.tile_rect(k, ntx, tile, width, height)",
             "        c_lo = rect[0]",
             "        zfar = 1.0",
             "        if early:",
             "            zfar_bits[0] = RT.tile_max_depth_bits(depth_bits, rect[0], rect[1], rect[2], "
             "rect[3], width, height)",
             "            zfar = np.float64(zfar_f32[0])",
             "        for j in range(tile_start[k], tile_start[k + 1]):",
             "            p = tile_items[j]",
             "            drawn, x0, x1, y0, y1, zhi = RT.piece_in_tile(bbox, zplane, p, rect, early, "
             "zfar, False)",
             "            if not drawn:",
             "                continue",
             "            mask = RT.classify_rect(edges, p, x0, x1, y0, y1)",
             "            if mask < 0:",
             "                continue",
             "            passed = 0",
             "            written = 0",
             "            t = ids[p]",
             "            zc = zplane[p, 0]",
             "            zx = zplane[p, 1]",
             "            zy = zplane[p, 2]",
             "            zx32 = np.float32(zx)",
             "            walk = RT.row_walk(edges, p, mask, y0)",
             "            for py in range(y0, y1 + 1):",
             "                lo, hi, walk = RT.walk_row(walk, x0, x1)",
             "                r = height - 1 - py",
             "                zb = RT.row_depth_base(zc, zx, zy, py, c_lo)",
             "                for c in range(lo, hi + 1):"]
    if depth_test:
        lines += ["                    z = RT.piece_depth(zb, zx32, c - c_lo)",
                  "                    if not RT.depth_passes(z, depth[r, c], depth_func):",
                  "                        continue",
                  "                    passed += 1"]
    return lines


def _global_inits(gen: CodeGen):
    """Per pixel: private globals and outputs to their initialisers or zero."""
    from .codegen import _literal
    from .module import OUTPUT, PRIVATE

    out = []
    for vid, (t, storage, init) in sorted(gen.m.globals.items()):
        if storage not in (PRIVATE, OUTPUT):
            continue
        slot = gen.slots[vid]
        kinds = t.flat()
        vals = gen.m.constants[init][1] if init is not None else [0] * len(kinds)
        kf = ki = 0
        for kind, v in zip(kinds, vals):
            if kind == "float":
                out.append(f"S[{slot.base_f + kf}] = {_literal('float', v)}")
                kf += 1
            else:
                iv = int(bool(v)) if kind == "bool" else int(v)
                if kind == "uint" and iv >= 1 << 31:
                    iv -= 1 << 32
                out.append(f"SI[{slot.base_i + ki}] = {iv}")
                ki += 1
    return out


def _function_wrappers(gen: CodeGen) -> str:
    lines = []
    for fid, f in gen.m.functions.items():
        if fid == gen.m.entry:
            continue
        params = []
        ok = True
        for pid, pt in f.params:
            t = pt.elem if pt.kind == "pointer" else pt
            flat = t.flat() if t.kind not in ("sampled_image",) else None
            if not flat or len(set(flat)) != 1:
                ok = False
                break
            params.append(t)
        if not ok:
            continue
        name = gen.fn_names[fid]
        args = [f"A{k}" for k in range(len(params))]
        lines.append("@kernel")
        lines.append(f"def call_{name}({', '.join(args + ['OUT', 'U', 'UI', 'S', 'SI', 'T'])}):")
        lines.append(f"    SI[{BUDGET_SLOT}] = {LOOP_BUDGET}")
        lines.append("    for i in range(OUT.shape[0]):")
        call_args = []
        for k, t in enumerate(params):
            call_args += [f"A{k}[i, {j}]" for j in range(t.size)]
        lines.append(f"        r = {name}({', '.join(call_args + ['U', 'UI', 'S', 'SI', 'T'])})")
        n = (0 if f.result_type.kind == "void" else f.result_type.size) + \
            sum(pt.elem.size for _, pt in f.params if pt.kind == "pointer")
        for j in range(n):
            lines.append(f"        OUT[i, {j}] = r[{j}]")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------- program

_NP = {"float": np.float32, "int": np.int32, "uint": np.uint32, "bool": np.bool_}


class Vertices(NamedTuple):
    """A mesh through a program's vertex stage (:meth:`Program.vertices`).

    ``pos_clip`` (N, 4) float32, ``gl_Position`` of each vertex;
    ``outputs`` (N, 4 + K) float32, ``gl_Position`` then the vertex stage's
    ``out`` variables in location order; ``indices`` (T, 3) int32, the
    triangles.
    """

    pos_clip: np.ndarray
    outputs: np.ndarray
    indices: np.ndarray


class Program:
    """A compiled GLSL program: render it, set its uniforms, call its functions."""

    def __init__(self, source, filename, gen: CodeGen, module, path, *, style="glsl",
                 user_source=None):
        self.source = source                      # the complete GLSL (wrapped for its style)
        self.user_source = user_source or source
        self.style = style
        self.filename = filename
        self.module = module
        self.path = path
        self._gen = gen
        self.uniforms = {name: t for name, t, _, _ in gen.uniform_info}
        self.samplers = {name: t for name, t, _ in gen.textures}
        self.outputs = [name for _, name, _ in sorted(gen.outputs, key=lambda o: o[0])]
        self._out_dtypes = ([_OUT_DTYPES[k] for k in output_kinds(gen)]
                            if module_is_fragment(gen) else [])
        self.functions = _Functions(self)

    def __repr__(self):
        return f"<softgl Program {self.filename}: uniforms {sorted(self.uniforms)}>"

    vertex = None
    backend = "scalar"            # set by compile_glsl
    precision = "exact"

    def _attach_vertex(self, source, filename, gen, module):
        self.vertex = Program(source, filename, gen, module, None, style="glsl")
        self.attributes = {n: s.type for n, s in vertex_attributes(gen)}
        outs = {name: slot for _, name, slot in gen.outputs}
        missing = [n for n, _, _ in fragment_varyings(self._gen) if n not in outs]
        if missing:
            raise GLSLError(f"{self.filename}: the input {missing[0]} is not an output of "
                            f"{filename} (it has {sorted(outs) or 'none'})")
        self.uniforms = {**self.vertex.uniforms, **self.uniforms}

    def draw(self, size, attributes, indices=None, *, uniforms=None, textures=None,
             cull_back=False, depth_test=True, clear=(0.0, 0.0, 0.0, 0.0), threads=None,
             loop_budget=None, target=None, vis=None):
        """Draw a triangle mesh with the vertex and fragment stages: (H, W, 4) float32.

        ``attributes``: the vertex shader's ``in`` variables by name, (N, k)
        float32 arrays; ``indices``: (T, 3) int32 (default: the vertices in
        threes).  Visibility is resolved first (depth test ``less``, or none
        with ``depth_test=False``: the last triangle wins), then every
        covered pixel runs the fragment shader once with its varyings
        interpolated perspective-correct (``smooth``), from the provoking
        (last) vertex (``flat``) or linearly in the window
        (``noperspective``).  No blending.  A program that can ``discard``
        is shaded forward instead, as GL orders fragments: each fragment
        that passes the depth test is shaded in submission order and only
        one that survives writes colour, depth and its triangle id, so what
        lies behind a discarded fragment shows through; one that writes
        ``gl_FragDepth`` is depth-tested with it after shading.  Such a
        program cannot take derivatives on a mesh.

        Several draws share one depth buffer the way GL's draws into one
        framebuffer do: pass the same ``vis`` (a
        :class:`softgl.raster.VisibilityBuffer`, cleared by the caller) and
        ``target`` (an (H, W, 4) float32 array or a Framebuffer, not cleared
        here).  Each draw's triangle ids follow those drawn into ``vis``
        before it (from ``vis.next_id``).  Each draw then writes output 0
        into ``target`` where its own triangles are nearest (and returns
        ``target``); a later draw's nearer triangles overwrite an earlier
        one's pixels, as with ``depth_func less``.
        """
        from ..buffers import check_size
        from ..raster import MeshFragments, VisibilityBuffer, rasterize

        self._need_vertex("draw()")
        forward = self._forward_only()
        if forward and getattr(self.module, "SOA_QUADS", False):
            raise Unsupported(f"{self.filename}: a program that discards (or writes "
                              "gl_FragDepth) and takes derivatives (dFdx, dFdy, fwidth, "
                              "texture's implicit level) is shaded one fragment at a time on a "
                              "mesh, without 2x2 quads: not supported")
        width, height = check_size(*size)
        verts = self.vertices(attributes, indices, uniforms=uniforms, textures=textures,
                              threads=threads, loop_budget=loop_budget)
        pos, indices = verts.pos_clip, verts.indices
        if target is not None:
            self._check_target(target, width, height, "draw(target=...)")
        if vis is None:
            vis = VisibilityBuffer(width, height)
        elif (vis.width, vis.height) != (width, height):
            raise ProgramError(f"vis is {vis.width}x{vis.height}, the draw {width}x{height}")
        id_base = int(vis.next_id)
        if not forward:
            # GL writes no depth with the depth test off
            rasterize(vis, pos, indices, cull_back=cull_back,
                      depth_func="less" if depth_test else "always", depth_write=bool(depth_test),
                      id_base=id_base)
        frags = MeshFragments.of(vis, pos, indices, id_base)
        return self._shade(frags, verts, uniforms, textures, target, clear, threads, loop_budget,
                           forward=(vis, cull_back, depth_test) if forward else None)

    def vertices(self, attributes, indices=None, *, uniforms=None, textures=None, threads=None,
                 loop_budget=None) -> Vertices:
        """Run the vertex stage on a mesh: a :class:`Vertices` (clip positions and outputs).

        ``attributes``, ``indices``, ``uniforms`` (of either stage, by GLSL
        name) and ``textures`` as for :meth:`draw`, which is this,
        :func:`softgl.raster.rasterize` and :meth:`shade_visible`.  A pass
        that rasterizes a mesh itself (into a visibility buffer it shares
        with other meshes) rasterizes ``pos_clip`` and shades the pixels
        with :meth:`shade_visible`.
        """
        self._need_vertex("vertices()")
        vg = self.vertex._gen
        attrs = vertex_attributes(vg)
        given = dict(attributes or {})
        unknown = set(given) - {n for n, _ in attrs}
        if unknown:
            raise ProgramError(f"{self.vertex.filename}: no attribute named {sorted(unknown)[0]!r}; "
                               f"it has {[n for n, _ in attrs]}")
        cols, n = [], None
        for name, slot in attrs:
            if name not in given:
                raise ProgramError(f"{self.vertex.filename}: attribute {name} "
                                   f"({slot.type.glsl()}) has no array")
            a = np.asarray(given[name], np.float32)
            if a.ndim == 1:
                a = a[:, None]
            if a.ndim != 2 or a.shape[1] != slot.type.size:
                raise ProgramError(f"{self.vertex.filename}: attribute {name} is "
                                   f"{slot.type.glsl()}: an (N, {slot.type.size}) array, "
                                   f"got {np.shape(given[name])}")
            if n is not None and a.shape[0] != n:
                raise ProgramError(f"attributes have different lengths ({n} and {a.shape[0]} "
                                   f"for {name})")
            n = a.shape[0]
            cols.append(a)
        if n is None:
            raise ProgramError(f"{self.vertex.filename}: a vertex shader without attributes "
                               "needs a vertex count: not supported yet")
        A = np.ascontiguousarray(np.concatenate(cols, axis=1)) if cols else np.zeros((n, 1),
                                                                                     np.float32)
        if indices is None:
            indices = np.arange(n - n % 3, dtype=np.int32).reshape(-1, 3)
        indices = np.ascontiguousarray(np.asarray(indices, np.int32).reshape(-1, 3))
        if indices.size and (indices.min() < 0 or indices.max() >= n):
            raise ProgramError(f"indices must lie in [0, {n - 1}]")
        self._check_uniform_names(uniforms)
        vu = {k: v for k, v in (uniforms or {}).items() if k in self.vertex.uniforms}
        budget = int(loop_budget or LOOP_BUDGET)
        vouts = sorted(vg.outputs, key=lambda o: o[0])
        width_out = 4 + sum(sl.type.size for _, _, sl in vouts)
        OUT = np.zeros((n, width_out), np.float32)
        U, UI = self.vertex.pack_uniforms(vu)
        T = self.vertex.bind_textures({k: v for k, v in (textures or {}).items()
                                       if k in self.vertex.samplers})
        nthreads = threads or min(os.cpu_count() or 1, 8)
        run_vertices = self.vertex.module.run_vertices

        def run(i0, i1):
            # each range of vertices in its own scratch; row slices stay C-contiguous
            S, SI = self.vertex._scratch()
            run_vertices(i0, i1 - i0, A[i0:i1], U, UI, T, S, SI, OUT[i0:i1], budget)

        vchunks = _chunks(n, nthreads) if n >= 4096 else [(0, n)]
        if len(vchunks) <= 1:
            run(0, n)
        else:
            with concurrent.futures.ThreadPoolExecutor(nthreads) as pool:
                for f in [pool.submit(run, a, b) for a, b in vchunks]:
                    f.result()
        return Vertices(np.ascontiguousarray(OUT[:, :4]), OUT, indices)

    def shade_visible(self, fragments, vertices: Vertices, *, target, uniforms=None,
                      textures=None, threads=None, loop_budget=None):
        """Shade the pixels a mesh drew into a visibility buffer, into ``target``; return it.

        ``fragments`` is a :class:`softgl.raster.MeshFragments` of the mesh
        of ``vertices`` (:meth:`vertices`) as rasterized; ``target`` an
        (H, W, 4) float32 array or a Framebuffer of the buffer's size, whose
        pixels outside the mesh's are left as they are.  A program that
        discards or writes ``gl_FragDepth`` decides its coverage while it
        shades: draw it with :meth:`draw`.
        """
        self._need_vertex("shade_visible()")
        if self._forward_only():
            raise Unsupported(f"{self.filename}: a program that discards (or writes gl_FragDepth) "
                              "is shaded while it is rasterized: use draw()")
        height, width = fragments.tri_id.shape
        self._check_target(target, width, height, "shade_visible(target=...)")
        self._check_uniform_names(uniforms)
        return self._shade(fragments, vertices, uniforms, textures, target, None, threads,
                           loop_budget)

    def _need_vertex(self, what):
        if self.vertex is None:
            raise ProgramError(f"{self.filename}: {what} needs a vertex shader: "
                               "compile_glsl(fragment_src, vertex_src)")

    def _forward_only(self):
        return bool(self._gen.fn_discards) or self._gen.frag_depth is not None \
            or self._force_forward

    def _check_uniform_names(self, uniforms):
        unknown = set(uniforms or {}) - set(self.uniforms)
        if unknown:
            raise ProgramError(f"no uniform named {sorted(unknown)[0]!r}; the program has "
                               f"{sorted(self.uniforms)}")

    def _check_target(self, target, width, height, what):
        self._float_output(what)
        color = getattr(target, "color", target)
        if not (isinstance(color, np.ndarray) and color.dtype == np.float32
                and color.shape == (height, width, 4)):
            raise ProgramError(f"target must be an ({height}, {width}, 4) float32 array or "
                               f"a Framebuffer of that size, got {type(target).__name__} "
                               f"{getattr(color, 'shape', '')}")

    def _shade(self, frags, verts, uniforms, textures, target, clear, threads, loop_budget,
               forward=None):
        """The fragment stage over ``frags`` (or, with ``forward`` = (vis, cull_back,
        depth_test), rasterized and shaded in GL's fragment order)."""
        tri_id, id_base, setup, indices = frags
        height, width = tri_id.shape
        pos, VARY = verts.pos_clip, verts.outputs
        fu = {k: v for k, v in (uniforms or {}).items() if k in self._gen_uniform_names()}
        budget = int(loop_budget or LOOP_BUDGET)
        nthreads = threads or min(os.cpu_count() or 1, 8)
        if "gl_FrontFacing" in self._gen.inputs and len(indices):
            p = pos.astype(np.float64)[indices]                      # (T, 3, 4)
            front = (np.linalg.det(p[:, :, [0, 1, 3]]) > 0).astype(np.int32)
        else:
            front = np.zeros(1, np.int32)                            # not read
        col_of = {}
        k = 4
        for _, name, sl in sorted(self.vertex._gen.outputs, key=lambda o: o[0]):
            col_of[name] = k
            k += sl.type.size
        vcol = np.array([col_of[name] for name, _, _ in fragment_varyings(self._gen)] or [0],
                        np.int64)
        U2, UI2 = self.pack_uniforms(fu)
        T2 = self.bind_textures({k2: v for k2, v in (textures or {}).items()
                                 if k2 in self.samplers})
        k_out = len(self.outputs)
        color = getattr(target, "color", target)
        direct = target is not None and k_out == 1 and color.flags.c_contiguous
        if direct:
            out = color.reshape(1, height, width, 4)         # written in place
        else:
            out = np.empty((k_out, height, width, 4), np.float32)
            out[:] = np.asarray(clear if clear is not None else 0.0, np.float32)
        cw = np.ascontiguousarray(pos[:, 3].astype(np.float64))
        cz = np.ascontiguousarray(pos[:, 2].astype(np.float64))
        mesh = (setup, indices, cw, cz, front, VARY, vcol, U2, UI2, T2)
        if forward is not None:
            vis, cull_back, depth_test = forward
            self._forward(vis, pos, cull_back, depth_test, id_base, mesh, out, budget, nthreads)
            vis.reserve(id_base, len(indices))
            return self._finish_draw(out, target, direct, tri_id, id_base, len(indices))
        run = self.module.shade_mesh
        chunks = _chunks(height, nthreads * 4)
        if self.backend == "soa":
            from .codegen_soa import row_bands

            chunks, run = row_bands(height, nthreads * 4), self.module.soa_shade_mesh

        def part(rows):
            S2, SI2 = self._scratch()
            run(rows[0], rows[1], width, height, tri_id, id_base, *mesh, S2, SI2, out, budget)

        if nthreads <= 1:
            for ch in chunks:
                part(ch)
        else:
            with concurrent.futures.ThreadPoolExecutor(nthreads) as pool:
                for f in [pool.submit(part, ch) for ch in chunks]:
                    f.result()
        return self._finish_draw(out, target, direct, tri_id, id_base, len(indices))

    #: draw() shades forward even when the program never discards (tests compare the paths)
    _force_forward = False

    def _finish_draw(self, out, target, direct, tri_id, id_base, n_tri):
        if target is None:
            return self._typed(0, out[0])
        if not direct:
            color = getattr(target, "color", target)
            ids = tri_id
            won = (ids >= id_base) & (ids < id_base + n_tri)
            np.copyto(color, out[0], where=won[:, :, None])
        return target

    def _forward(self, vis, pos, cull_back, depth_test, id_base, mesh, out, budget, nthreads):
        """Forward shading (``forward_mesh``): GL's per-fragment order, for ``discard`` and
        ``gl_FragDepth``.  ``mesh``: the arrays the mesh kernels take after ``id_base``
        (setup, indices, w and z per vertex, facing, varyings and their columns, the
        fragment stage's uniforms and textures)."""
        import contextlib

        from .. import config
        from ..raster.visibility import _check_geometry, _prepare
        from ..raster.tile import DEPTH_ALWAYS, DEPTH_LESS

        height, width = vis.shape
        pos, indices = _check_geometry(pos, mesh[1])
        pieces = _prepare(pos, indices, width, height, bool(cull_back))   # this call's own arrays
        if not pieces.count:
            return
        func = DEPTH_LESS if depth_test else DEPTH_ALWAYS
        # the SoA backend's lanes where it has them (not with derivatives or gl_FragDepth)
        run = getattr(self.module, "soa_forward_mesh", None) or self.module.forward_mesh
        nparts = max(1, nthreads)

        def part(k):
            S, SI = self._scratch()
            run(k, nparts, pieces.tile_start, pieces.tile_items, pieces.edges, pieces.bbox,
                pieces.zplane, pieces.ids, config.TILE_SIZE, pieces.ntx, width, height,
                vis.tri_id, vis.depth, func, bool(depth_test), id_base, *mesh, S, SI, out, budget)

        lock = getattr(vis, "_lock", None)
        with lock if lock is not None else contextlib.nullcontext():
            if nparts == 1:
                part(0)
            else:
                with concurrent.futures.ThreadPoolExecutor(nparts) as pool:
                    for f in [pool.submit(part, k) for k in range(nparts)]:
                        f.result()

    def _gen_uniform_names(self):
        return {name for name, _, _, _ in self._gen.uniform_info}

    # -- uniforms
    def pack_uniforms(self, values: dict | None):
        g = self._gen
        U = np.zeros(max(g.uniforms.nf, 1), np.float32)
        UI = np.zeros(max(g.uniforms.ni, 1), np.int32)
        values = dict(values or {})
        known = {name: (t, bf, bi) for name, t, bf, bi in g.uniform_info}
        for name, v in values.items():
            if name not in known:
                if name in self.samplers:
                    raise ProgramError(f"{self.filename}: {name} is a sampler: bind it with "
                                       "textures={...}")
                close = [n for n in known if n.lower() == str(name).lower()]
                hint = f" (did you mean {close[0]}?)" if close else ""
                raise ProgramError(f"{self.filename}: no uniform named {name!r}{hint}; the "
                                   f"program has {sorted(known) or 'none'}")
            t, bf, bi = known[name]
            flat = _flatten(name, t, v, self.filename)
            kf = ki = 0
            for kind, x in zip(t.flat(), flat):
                if kind == "float":
                    U[bf + kf] = x
                    kf += 1
                else:
                    UI[bi + ki] = np.array(x, _NP[kind]).astype(np.int64).astype(np.uint32).view(
                        np.int32) if kind == "uint" else int(x)
                    ki += 1
        return U, UI

    def bind_textures(self, textures: dict | None):
        textures = dict(textures or {})
        out = []
        for name, t, _ in self._gen.textures:
            tex = textures.pop(name, None)
            if tex is None:
                raise ProgramError(f"{self.filename}: sampler {name} has no texture: pass "
                                   f"textures={{{name!r}: Texture2D(...)}}")
            data = getattr(tex, "data", tex)
            out.append(data)
        if textures:
            raise ProgramError(f"{self.filename}: no sampler named {sorted(textures)[0]!r}; the "
                               f"program has {sorted(self.samplers) or 'none'}")
        return tuple(out)

    #: a list that collects every scratch pair handed out (the sanitizer reads its sites there)
    _scratch_sink = None
    #: a function called on every new scratch pair (the traced build sets its cursor there)
    _scratch_setup = None

    def _scratch(self):
        g = self._gen
        S, SI = np.zeros(max(g.scratch.nf, 1), np.float32), np.zeros(max(g.scratch.ni, 2), np.int32)
        if self._scratch_sink is not None:
            self._scratch_sink.append((S, SI))
        if self._scratch_setup is not None:
            self._scratch_setup(S, SI)
        return S, SI

    # -- rendering
    def render(self, size, *, uniforms=None, textures=None, threads=None, loop_budget=None,
               mask=None):
        """Run the fragment shader on every pixel of a ``(width, height)`` target.

        Returns the colour output at location 0 as an (H, W, 4) float32 image,
        row 0 at the top.  Discarded pixels are (0, 0, 0, 0).  ``mask``, an
        (H, W) bool array, runs the shader only where it is True (as a
        stencil or depth test would; the other pixels are (0, 0, 0, 0)).
        """
        outs = self.render_outputs(size, uniforms=uniforms, textures=textures, threads=threads,
                                   loop_budget=loop_budget, mask=mask)
        return outs[0]

    def render_outputs(self, size, *, uniforms=None, textures=None, threads=None,
                       loop_budget=None, mask=None):
        """Every output, one (H, W, 4) image per ``layout(location)``: float32, or int32 /
        uint32 for an ``int`` / ``uint`` output (exact, as GL's integer attachments)."""
        planes = self._planes(size, uniforms, textures, threads, loop_budget, mask)
        return [self._typed(k, planes[k]) for k in range(len(self.outputs))]

    def _typed(self, k, plane):
        """Output k's plane in its type: integer outputs are stored as their bits."""
        dt = self._out_dtypes[k]
        return plane if dt == np.float32 else plane.view(dt)

    def _float_output(self, what):
        if self._out_dtypes and self._out_dtypes[0] != np.float32:
            raise ProgramError(f"{self.filename}: output {self.outputs[0]} is an integer "
                               f"output; {what} takes a float colour (use render_outputs or "
                               "draw() without a target)")

    def render_with_mask(self, size, *, uniforms=None, textures=None, threads=None,
                         loop_budget=None, mask=None):
        """``(color, written)``: output 0 and the (H, W) bool mask of the pixels written
        (inside ``mask`` if given, and not discarded)."""
        planes = self._planes(size, uniforms, textures, threads, loop_budget, mask)
        return self._typed(0, planes[0]), planes[-1, :, :, 0] != 0

    def check(self, size, attributes=None, indices=None, *, uniforms=None, textures=None,
              threads=None, loop_budget=None, **draw_options):
        """Render with the undefined-behaviour sanitizer's checks compiled in.

        Returns a :class:`~softgl.compiler.sanitize.CheckReport`: per source
        line, each operation that hit what the GLSL spec leaves undefined or
        that made a NaN or an infinity from finite inputs, with the number of
        pixels and one example pixel and its inputs (``str(report)`` prints
        it).  A fragment-only program runs full screen as :meth:`render`
        does; a vertex + fragment program takes :meth:`draw`'s arguments and
        checks its fragment stage.  The checked build is a separate module,
        compiled on first use; :meth:`render` and :meth:`draw` keep their
        speed.
        """
        from .sanitize import check

        return check(self, size, attributes, indices, uniforms=uniforms, textures=textures,
                     threads=threads, loop_budget=loop_budget, **draw_options)

    def trace(self, pixel, size, attributes=None, indices=None, *, uniforms=None,
              textures=None, loop_budget=None, **draw_options):
        """What the shader did at one pixel: a :class:`~softgl.compiler.trace.Trace`.

        ``pixel`` is ``(x, y)`` in window coordinates (``gl_FragCoord.xy`` is
        ``(x + 0.5, y + 0.5)``, y up from the bottom row).  The trace lists, in
        execution order, every value given to a variable the source names
        (with its line and GLSL type), every call with its arguments, every
        return, and every pass through a loop; ``str(trace)`` is a table.  A
        vertex + fragment program takes :meth:`draw`'s arguments and traces
        each fragment shaded at the pixel.  It runs a separate traced build;
        :meth:`render` and :meth:`draw` keep their speed.
        """
        from .trace import trace

        return trace(self, pixel, size, attributes, indices, uniforms=uniforms,
                     textures=textures, loop_budget=loop_budget, **draw_options)

    def final_values(self, name, size, *, uniforms=None, textures=None, threads=None,
                     loop_budget=None):
        """``(values, written)``: the last value stored to variable ``name`` at every pixel,
        (H, W, k) float32 (k its components, at most 4), and where it was stored at all."""
        from .trace import final_values

        return final_values(self, name, size, uniforms=uniforms, textures=textures,
                            threads=threads, loop_budget=loop_budget)

    def _planes(self, size, uniforms, textures, threads, loop_budget, mask=None):
        # the outputs, then a plane whose channel 0 is 1 where the shader wrote
        from ..buffers import check_size

        width, height = size
        check_size(width, height)
        if not self.outputs:
            raise ProgramError(f"{self.filename}: the shader writes no output")
        varyings = [n for n, _, _ in fragment_varyings(self._gen)]
        if varyings:
            raise ProgramError(f"{self.filename}: the inputs {varyings} come from a vertex "
                               "shader: compile_glsl(fragment_src, vertex_src) and draw()")
        if mask is None:
            M, masked = np.ones((1, 1), np.uint8), 0
        else:
            M = np.asarray(mask)
            if M.shape != (height, width) or M.dtype != np.bool_:
                raise ProgramError(f"mask must be an ({height}, {width}) bool array, got "
                                   f"{M.dtype} {M.shape}")
            M, masked = np.ascontiguousarray(M).view(np.uint8), 1
        U, UI = self.pack_uniforms(uniforms)
        T = self.bind_textures(textures)
        out = np.zeros((len(self.outputs) + 1, height, width, 4), np.float32)
        budget = int(loop_budget or LOOP_BUDGET)
        n = threads or min(os.cpu_count() or 1, 8)
        chunks = _chunks(height, n * 4)
        run = self.module.render_rows
        if self.backend == "soa":
            from .codegen_soa import row_bands

            chunks, run = row_bands(height, n * 4), self.module.soa_render_rows

        def part(rows):
            S, SI = self._scratch()
            run(rows[0], rows[1], width, height, U, UI, T, S, SI, out, budget, M, masked)

        if n <= 1 or len(chunks) <= 1:
            for ch in chunks:
                part(ch)
        else:
            with concurrent.futures.ThreadPoolExecutor(n) as pool:
                for f in [pool.submit(part, ch) for ch in chunks]:
                    f.result()
        return out


_OUT_DTYPES = {"float": np.float32, "int": np.int32, "uint": np.uint32}


def module_is_fragment(gen):
    return gen.m.model == 4           # SPIR-V ExecutionModel Fragment


def _chunks(height, k):
    k = max(1, min(k, height))
    edges = np.linspace(0, height, k + 1).astype(int)
    return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:]) if b > a]


def _flatten(name, t: Type, v, filename):
    """A uniform value as the flat scalar list of its GLSL type (column-major matrices).

    Structs take a dict of their members, arrays a sequence of elements;
    a matrix takes C*R numbers in GLSL constructor order or a (C, R) array
    indexed ``[column, row]``.
    """
    if t.kind == "struct":
        if not isinstance(v, dict):
            raise ProgramError(f"{filename}: uniform {name} is a struct {t.name}: pass a dict "
                               f"of its members {list(t.member_names)}")
        extra = set(v) - set(t.member_names)
        if extra:
            raise ProgramError(f"{filename}: struct {t.name} ({name}) has no member "
                               f"{sorted(extra)[0]!r}; it has {list(t.member_names)}")
        out = []
        for mn, mt in zip(t.member_names, t.members):
            out += _flatten(f"{name}.{mn}", mt, v[mn], filename) if mn in v else [0] * mt.size
        return out
    if t.kind == "array" and t.elem.kind == "struct":
        if len(v) != t.count:
            raise ProgramError(f"{filename}: uniform {name} is {t.glsl()}, got {len(v)} elements")
        out = []
        for k, item in enumerate(v):
            out += _flatten(f"{name}[{k}]", t.elem, item, filename)
        return out
    try:
        arr = np.asarray(v, dtype=np.float64 if all(k == "float" for k in t.flat()) else None)
    except (TypeError, ValueError):
        arr = np.asarray(v, dtype=object)
    want = t.size
    if arr.dtype == object or arr.size != want:
        raise ProgramError(f"{filename}: uniform {name} is {t.glsl()} ({want} value"
                           f"{'s' if want > 1 else ''}), got {np.shape(v)}")
    return arr.reshape(-1).tolist()


class _Functions:
    """The shader's own functions on NumPy arrays: ``program.functions.name(*arrays)``."""

    def __init__(self, prog: Program):
        self._prog = prog
        self._by_name = {}
        g = prog._gen
        for fid, f in g.m.functions.items():
            if fid == g.m.entry:
                continue
            short = f.name.split("(")[0]
            self._by_name.setdefault(short, []).append(fid)

    def __dir__(self):
        return sorted(self._by_name)

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        fids = self._by_name.get(name)
        if not fids:
            raise AttributeError(f"{self._prog.filename} defines no function {name!r}; it has "
                                 f"{sorted(self._by_name)}")

        def call(*args, uniforms=None, textures=None):
            return self._call(name, fids, args, uniforms, textures)
        call.__name__ = name
        return call

    def _call(self, name, fids, args, uniforms, textures):
        prog = self._prog
        g = prog._gen
        for fid in fids:
            f = g.m.functions[fid]
            qual = _qualifiers(prog.source, name, len(f.params))
            if sum(q != "out" for q in qual) == len(args):
                break
        else:
            raise ProgramError(f"{name}: takes {[len(g.m.functions[i].params) for i in fids]} "
                               f"arguments (out parameters are results), got {len(args)}")
        # out parameters start as zero; the caller gives the others
        it = iter(args)
        full = []
        for q, (_, pt) in zip(qual, f.params):
            t = pt.elem if pt.kind == "pointer" else pt
            if q == "out":
                full.append(np.zeros(t.size if t.size > 1 else (), _NP[t.flat()[0]]))
            else:
                full.append(next(it))
        args = full
        wrapper = getattr(prog.module, "call_" + g.fn_names[fid], None)
        if wrapper is None:
            raise Unsupported(f"{name}: functions with struct, mixed or sampler parameters are "
                              "not callable from Python yet")
        types = [pt.elem if pt.kind == "pointer" else pt for _, pt in f.params]
        arrays, shape = [], None
        lead = []
        for a, t in zip(args, types):
            kinds = t.flat()
            dt = _NP[kinds[0]]
            x = np.asarray(a)
            if t.size == 1:
                lead.append(x.shape)
            else:
                if x.shape[-1:] != (t.size,):
                    raise ProgramError(f"{name}: argument of type {t.glsl()} needs a last axis "
                                       f"of {t.size}, got shape {x.shape}")
                lead.append(x.shape[:-1])
        shape = np.broadcast_shapes(*lead) if lead else ()
        count = int(np.prod(shape)) if shape else 1
        for a, t in zip(args, types):
            dt = _NP[t.flat()[0]]
            x = np.asarray(a).astype(dt, copy=False)
            full = shape + ((t.size,) if t.size > 1 else ())
            x = np.broadcast_to(x, full).reshape(count, t.size)
            arrays.append(np.ascontiguousarray(x))
        rt = f.result_type
        pieces = ([] if rt.kind == "void" else [rt]) + \
            [pt.elem for _, pt in f.params if pt.kind == "pointer"]
        width = sum(p.size for p in pieces)
        kinds = [k for p in pieces for k in p.flat()]
        if len(set(kinds)) > 1:
            OUT = np.zeros((count, max(width, 1)), np.float64)
        else:
            OUT = np.zeros((count, max(width, 1)), _NP[kinds[0]] if kinds else np.float32)
        U, UI = prog.pack_uniforms(uniforms)
        T = prog.bind_textures(textures) if prog.samplers else ()
        S, SI = prog._scratch()
        with np.errstate(all="ignore"):
            wrapper(*arrays, OUT, U, UI, S, SI, T)
        results = []
        k = 0
        for p in pieces:
            r = OUT[:, k:k + p.size].astype(_NP[p.flat()[0]])
            k += p.size
            results.append(r.reshape(shape + ((p.size,) if p.size > 1 else ())))
        if rt.kind != "void":
            ret, outs = results[0], results[1:]
        else:
            ret, outs = None, results
        outs = [o for o, q in zip(outs, [q for q, (_, pt) in zip(qual, f.params)
                                         if pt.kind == "pointer"]) if q in ("out", "inout")]
        if not outs:
            return ret
        return tuple(([ret] if ret is not None else []) + outs)


def _qualifiers(source, name, nparams):
    """in/out/inout per parameter of ``name``'s definition in the source (in when unsure)."""
    for m in re.finditer(rf"\b{re.escape(name)}\s*\(([^()]*)\)\s*\{{", source):
        params = [p for p in m.group(1).split(",") if p.strip() and p.strip() != "void"]
        if len(params) == nparams:
            out = []
            for p in params:
                w = p.split()
                out.append("inout" if "inout" in w else "out" if "out" in w else "in")
            return out
    return ["in"] * nparams


__all__ = ["compile_glsl", "Program", "ProgramError", "GLSLError", "Unsupported", "LOOP_BUDGET"]
