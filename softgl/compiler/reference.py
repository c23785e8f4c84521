"""The same GLSL on Mesa's llvmpipe, for comparing a compiled program with GL."""

from __future__ import annotations

import re

import numpy as np

_VERT = {
    "es": "#version 300 es\nvoid main() {\n    vec2 p = vec2(float((gl_VertexID << 1) & 2), "
          "float(gl_VertexID & 2));\n    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);\n}\n",
}


def _vertex_for(fragment_src):
    m = re.search(r"^\s*#\s*version\s+(\d+)(\s+es)?", fragment_src, re.M)
    if m and m.group(2):
        return _VERT["es"].replace("300 es", f"{m.group(1)} es")
    version = m.group(1) if m else "330"
    return (f"#version {version}\nvoid main() {{\n    vec2 p = vec2(float((gl_VertexID << 1) & 2), "
            "float(gl_VertexID & 2));\n    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);\n}\n")


def _gl_scalar(kind, x):
    return bool(x) if kind == "bool" else int(x) if kind in ("int", "uint") else float(x)


def _gl_values(t, v):
    """A uniform value as moderngl's ``.value`` takes it (ints, uints and bools as such)."""
    arr = np.asarray(v, dtype=np.float64).reshape(-1)
    if t.kind == "array":
        n, kinds = t.elem.size, t.elem.flat()
        return [tuple(_gl_scalar(kd, x) for kd, x in zip(kinds, arr[k * n:(k + 1) * n]))
                if n > 1 else _gl_scalar(kinds[0], arr[k]) for k in range(t.count)]
    kinds = t.flat()
    if arr.size == 1:
        return _gl_scalar(kinds[0], arr[0])
    return tuple(_gl_scalar(kd, x) for kd, x in zip(kinds, arr))


def _std140_layout(t):
    """(base alignment, size) of a type in a std140 uniform block (GL 4.6 §7.6.2.2)."""
    if t.kind in ("float", "int", "uint", "bool"):
        return 4, 4
    if t.kind == "vector":
        return (8 if t.count == 2 else 16), 4 * t.count
    if t.kind == "matrix":                       # C columns, each an array element
        return 16, 16 * t.count
    if t.kind == "array":
        ea, es = _std140_layout(t.elem)
        stride = -(-max(ea, es) // 16) * 16
        return 16, stride * t.count
    if t.kind == "struct":
        off, align = 0, 16
        for mt in t.members:
            a, size = _std140_layout(mt)
            off = -(-off // a) * a + size
        return align, -(-off // 16) * 16
    raise ValueError(f"a {t.kind} in a uniform block")


def _std140_write(t, flat, buf, off):
    """Write the flat scalars of ``t`` (GLSL order) at byte ``off``; returns the rest of ``flat``."""
    if t.kind in ("float", "int", "uint", "bool"):
        x = flat[0]
        dtype = {"float": "<f4", "int": "<i4", "uint": "<u4", "bool": "<u4"}[t.kind]
        buf[off:off + 4] = np.array(int(x) if t.kind != "float" else x, dtype).tobytes()
        return flat[1:]
    if t.kind == "vector":
        for k in range(t.count):
            flat = _std140_write(t.elem, flat, buf, off + 4 * k)
        return flat
    if t.kind in ("matrix", "array"):
        stride = 16 if t.kind == "matrix" else _std140_layout(t)[1] // t.count
        for k in range(t.count):
            flat = _std140_write(t.elem, flat, buf, off + stride * k)
        return flat
    pos = 0
    for mt in t.members:
        a, size = _std140_layout(mt)
        pos = -(-pos // a) * a
        flat = _std140_write(mt, flat, buf, off + pos)
        pos += size
    return flat


def std140_bytes(program, t, value):
    """A uniform block's data as GL's std140 layout stores it (``value``: a dict by member)."""
    from .program import _flatten

    flat = _flatten(t.name or "block", t, value, program.filename)
    buf = bytearray(_std140_layout(t)[1])
    _std140_write(t, list(flat), buf, 0)
    return bytes(buf)


def render_on_llvmpipe(gl, program, size, *, uniforms=None, textures=None, outputs=False):
    """Render ``program`` (a :class:`~softgl.compiler.Program`) with llvmpipe: (H, W, 4) float32.

    ``uniforms`` as for :meth:`Program.render`; ``textures`` maps sampler
    names to moderngl textures (:meth:`softgl.reference.GLReference.texture`).
    Every output location gets its own RGBA32F, RGBA32I or RGBA32UI
    attachment; ``outputs=True`` returns them all, as
    :meth:`Program.render_outputs` does, else output 0.
    """
    ctx = gl.ctx
    prog = ctx.program(vertex_shader=_vertex_for(program.source), fragment_shader=program.source)
    w, h = size
    dtypes = [np.dtype(d) for d in program._out_dtypes] or [np.dtype(np.float32)]
    # zero-filled at creation: glClear on an integer attachment is undefined
    attachments = [ctx.texture((w, h), 4, dtype=d.str[1:], data=bytes(16 * w * h))
                   for d in dtypes]   # "f4", "i4", "u4": moderngl's names
    color = attachments[0]
    fbo = ctx.framebuffer(color_attachments=attachments)
    buffers = []
    try:
        fbo.use()
        ctx.viewport = (0, 0, w, h)
        ctx.disable(ctx.DEPTH_TEST | ctx.BLEND | ctx.CULL_FACE)
        if all(d == np.float32 for d in dtypes):
            fbo.clear(0.0, 0.0, 0.0, 0.0)
        given = dict(uniforms or {})
        in_blocks = set()
        for k, (inst, t) in enumerate(program._gen.blocks):
            names = [inst] if inst else list(t.member_names)
            in_blocks.update(names)
            value = given.get(inst, {}) if inst else {n: given[n] for n in names if n in given}
            if not value:
                continue
            buf = ctx.buffer(std140_bytes(program, t, value))
            buffers.append(buf)
            if t.name in prog:
                prog[t.name].binding = k
                buf.bind_to_uniform_block(k)
        for name, v in given.items():
            if name in in_blocks:
                continue
            t = program.uniforms[name]
            if t.kind == "struct":
                for mn, mt in zip(t.member_names, t.members):
                    key = f"{name}.{mn}"
                    if key in prog and mn in v:
                        prog[key].value = _gl_values(mt, v[mn])
                continue
            if name in prog:
                prog[name].value = _gl_values(t, v)
        for unit, (name, tex) in enumerate((textures or {}).items()):
            tex.use(location=unit)
            if name in prog:
                prog[name].value = unit
        vao = ctx.vertex_array(prog, [])
        vao.render(mode=ctx.TRIANGLES, vertices=3)
        ctx.finish()
        planes = [np.frombuffer(a.read(), dtype=d).reshape(h, w, 4)[::-1].copy()
                  for a, d in zip(attachments, dtypes)]
        vao.release()
        return planes if outputs else planes[0]
    finally:
        for b in buffers:
            b.release()
        fbo.release()
        for a in attachments:
            a.release()
        prog.release()
