"""Per-pixel traces: what every named variable was given, in execution order.

:class:`TraceGen` is the scalar code generator with recording compiled in.
After each store to a variable the source names (locals, parameters,
globals, outputs) it records the variable's whole value; at each function
entry the call and its arguments; at each return the value; at the top of
each pass through a loop the pass number.  Records go into a buffer at the
end of the thread's int32 scratch array (floats as their bits), so the
traced build takes the normal build's arguments; :func:`trace` runs it on
one pixel and decodes the buffer into :class:`Event` s.

With ``var=NAME`` the build records nothing but copies the value of every
store to a variable named NAME into two extra outputs (the value's first
four components as floats, and a written flag), so one render gives the
variable's final value at every pixel (:func:`final_values`).

glslang's own temporaries (``param``, its copies of call arguments) are
not shown.  A partial store (``v.x = 1.0``) records the whole of ``v``.
"""

from __future__ import annotations

import dataclasses
import threading

import numpy as np

from .codegen import CodeGen, Pointer, Slot
from .module import Type
from .sanitize import IntConstants

#: int32 words of trace per pixel (4 MiB); a longer trace is cut there and says so
CAPACITY = 1 << 20
HEADER = 6

_SCALARS = ("float", "int", "uint", "bool")


@dataclasses.dataclass(frozen=True)
class _Site:
    kind: str                  # "assign", "call", "return", "pass"
    line: int | None
    name: str                  # the variable, or the function called / returning
    type: Type | None          # the value's type (None for a call and a pass)
    function: str              # the function it happens in
    params: tuple = ()         # a call's ((name, Type), ...)


@dataclasses.dataclass(frozen=True)
class Event:
    """One step of a trace.

    ``kind`` is ``"assign"`` (``name`` given ``value``, of GLSL ``type``),
    ``"call"`` (``name`` called with ``value``, a dict of its arguments),
    ``"return"`` (``name`` returns ``value``, None for void) or ``"pass"``
    (pass ``value`` of the loop at ``line``).  ``depth`` is the call depth,
    0 in ``main``.  Vectors are tuples, matrices tuples of columns, arrays
    lists, structs dicts.
    """

    kind: str
    line: int | None
    name: str
    type: str
    value: object
    function: str
    depth: int


class TraceGen(IntConstants, CodeGen):
    """The scalar code generator, recording stores, calls, returns and loop passes."""

    def __init__(self, m, filename, *, var=None, hidden=("param",)):
        self.sites = []
        self.var = var
        self.var_types = []                  # the types of the variables named var stored to
        self.hidden = set(hidden)
        self._body = False
        self.fn_label = ""
        super().__init__(m, filename)
        self._init_int_constants()
        if var is None:
            # [cursor, value pointer, cut, target row, target column, recording] then records
            self.tr = self.scratch.ni
            self.scratch.ni += HEADER + CAPACITY
        else:
            self.vf = self.scratch.nf
            self.scratch.nf += 5
            top = max([loc for loc, _, _ in self.outputs] + [0])
            self.outputs.append((top + 1, "softgl_value",
                                 Slot(("S", "SI"), self.vf, 0, Type("vector", Type("float"), 4))))
            self.outputs.append((top + 2, "softgl_written",
                                 Slot(("S", "SI"), self.vf + 4, 0, Type("float"))))

    def per_pixel(self):
        if self.var is None:
            tr = self.tr          # record at the target pixel only (every fragment there)
            return [f"SI[{tr + 5}] = 1 if r == SI[{tr + 3}] and c == SI[{tr + 4}] else 0"]
        return [f"S[{self.vf + k}] = np.float32(0.0)" for k in range(5)]

    # ------------------------------------------------------------ recording
    def _record(self, kind, line, name, t, values, kinds, params=()):
        if self.var is not None:
            return
        site = len(self.sites)
        self.sites.append(_Site(kind, line, name, t, self.fn_label, params))
        tr = self._N(self.tr)
        self.emit(f"R.tr_begin(SI, {tr}, {self._N(site)}, {self._N(len(values))})")
        for k, (v, kind_k) in enumerate(zip(values, kinds)):
            fn = "tr_f" if kind_k == "float" else "tr_i"
            self.emit(f"R.{fn}(SI, {tr}, {self._N(k)}, {v})")

    def _whole(self, var):
        t = self.m.type_of(var)
        t = t.elem if t.kind == "pointer" else t
        regs = self.registers.get(var)
        return t, (list(regs) if regs is not None else self.load(Pointer(var, t), None))

    def _function(self, fid, f):
        self._body = False
        self.fn_label = f.name.split("(")[0]
        super()._function(fid, f)

    def _prologue(self, f):
        self._body = True
        params, values, kinds = [], [], []
        if f.id == self.m.entry:             # main's "arguments": the shader's inputs
            for name, slot in self.inputs.items():
                kf = ki = 0
                for kind in slot.type.flat():
                    if kind == "float":
                        values.append(f"S[{slot.base_f + kf}]")
                        kf += 1
                    else:
                        values.append(f"SI[{slot.base_i + ki}]")
                        ki += 1
                    kinds.append(kind)
                params.append((name, slot.type))
        for pid, pt in f.params:
            t = pt.elem if pt.kind == "pointer" else pt
            if t.kind not in _SCALARS + ("vector", "matrix", "array", "struct"):
                continue
            params.append((self.m.names.get(pid, f"p{pid}"), t))
            values += self._whole(pid)[1] if pt.kind == "pointer" else self.values[pid]
            kinds += t.flat()
        self._record("call", f.line, self.fn_label, None, values, kinds, tuple(params))

    def store(self, p, exprs, ins):
        super().store(p, exprs, ins)
        if not self._body:
            return
        name = self.m.names.get(p.var, "")
        if not name or name in self.hidden or name.startswith("gl_"):
            return
        t, vals = self._whole(p.var)
        line = (ins.line if ins is not None and ins.line else None) or self.line
        if self.var is None:
            self._record("assign", line, name, t, vals, t.flat())
        elif name == self.var:
            self.var_types.append(t)
            for k, (v, kind) in enumerate(zip(vals[:4], t.flat())):
                e = v if kind == "float" else (
                    f"(np.float32(1.0) if {v} else np.float32(0.0))" if kind == "bool"
                    else f"np.float32({v})")
                self.emit(f"S[{self.vf + k}] = {e}")
            self.emit(f"S[{self.vf + 4}] = np.float32(1.0)")

    def _emit_return(self, value_exprs):
        rt = self.ret_type
        self._record("return", self.line, self.fn_label, rt if rt.kind != "void" else None,
                     list(value_exprs), rt.flat() if rt.kind != "void" else [])
        super()._emit_return(value_exprs)

    def _loop_pass(self, line, count):
        self._record("pass", line, "", None, [count], ["int"])


# ---------------------------------------------------------------- decoding

def _shape(t: Type, flat):
    if t.kind in _SCALARS:
        return flat[0]
    if t.kind == "vector":
        return tuple(flat)
    if t.kind == "matrix":
        r = t.elem.count
        return tuple(tuple(flat[c * r:(c + 1) * r]) for c in range(t.count))
    if t.kind == "array":
        n = t.elem.size
        return [_shape(t.elem, flat[k * n:(k + 1) * n]) for k in range(t.count)]
    out, at = {}, 0
    for k, mt in enumerate(t.members):
        name = t.member_names[k] if k < len(t.member_names) and t.member_names[k] else str(k)
        out[name] = _shape(mt, flat[at:at + mt.size])
        at += mt.size
    return out


def _scalar(kind, word):
    w = np.int32(word)
    if kind == "float":
        return float(w.view(np.float32))
    if kind == "uint":
        return int(w.view(np.uint32))
    if kind == "bool":
        return bool(w)
    return int(w)


def decode(gen: TraceGen, SI):
    """The events recorded in a thread's scratch array, and whether the trace was cut."""
    events, depth = [], 0
    at, end = gen.tr + HEADER, int(SI[gen.tr])
    while at < end:
        site, n = gen.sites[int(SI[at])], int(SI[at + 1])
        words = SI[at + 2:at + 2 + n]
        at += 2 + n
        if site.kind == "call":
            args, k = {}, 0
            for name, t in site.params:
                args[name] = _shape(t, [_scalar(kd, w) for kd, w in zip(t.flat(), words[k:])])
                k += t.size
            events.append(Event("call", site.line, site.name, "", args, site.function,
                                max(depth - 1, 0)))
            depth += 1
            continue
        if site.kind == "pass":
            events.append(Event("pass", site.line, "", "", int(words[0]), site.function,
                                depth - 1))
            continue
        value = None
        if site.type is not None:
            value = _shape(site.type, [_scalar(kd, w) for kd, w in zip(site.type.flat(), words)])
        kind_depth = depth - 1
        events.append(Event(site.kind, site.line, site.name,
                            site.type.glsl() if site.type is not None else "void", value,
                            site.function, kind_depth))
        if site.kind == "return":
            depth -= 1
    return events, bool(SI[gen.tr + 2])


# ---------------------------------------------------------------- the trace

def _fmt(v):
    if isinstance(v, float):
        return f"{v:.7g}"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, tuple):
        return "(" + ", ".join(_fmt(x) for x in v) + ")"
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_fmt(x)}" for k, x in v.items()) + "}"
    return str(v)


@dataclasses.dataclass
class Trace:
    """The events at one pixel (:class:`Event`, in execution order) and its outputs."""

    filename: str
    pixel: tuple
    events: list
    outputs: dict
    truncated: bool = False

    def __str__(self):
        return self.format()

    def assignments(self, name):
        """The values given to variable ``name``, in order."""
        return [e.value for e in self.events if e.kind == "assign" and e.name == name]

    def format(self, full=False, keep=2):
        """A table; unless ``full``, a loop's passes beyond the first and last ``keep`` are
        summarised in one line."""
        x, y = self.pixel
        if not self.events:
            return (f"{self.filename}: pixel ({x}, {y}): no fragment was shaded there (not "
                    "covered, or masked)")
        out = [f"{self.filename}: pixel ({x}, {y}), gl_FragCoord.xy = ({x + 0.5}, {y + 0.5}): "
               f"{len(self.events)} events" + (" (cut at the trace limit)" if self.truncated
                                               else "")]
        hide = set() if full else _hidden(self.events, keep)
        skipped = None
        for k, e in enumerate(self.events):
            if k in hide:
                if skipped is None:
                    skipped = [e, 0, None]
                skipped[1] += 1
                if e.kind == "pass" and (skipped[0].line, skipped[0].depth) == (e.line, e.depth):
                    skipped[2] = e.value
                continue
            if skipped is not None:
                first = skipped[0]
                out.append(f"{'':>6}  {'  ' * first.depth}... passes {first.value} to "
                           f"{skipped[2]} of the loop at line {first.line}: {skipped[1]} events "
                           "not shown (--full shows them)")
                skipped = None
            out.append(_line(e))
        for name, v in self.outputs.items():
            out.append(f"{'':>6}  output {name} = {_fmt(v)}")
        return "\n".join(out)


def _line(e: Event):
    at = f"{e.line:>6}" if e.line else f"{'':>6}"
    pad = "  " * e.depth
    if e.kind == "call":
        args = ", ".join(f"{k}={_fmt(v)}" for k, v in e.value.items())
        return f"{at}  {pad}call {e.name}({args})"
    if e.kind == "return":
        return f"{at}  {pad}return" + (f" {_fmt(e.value)}" if e.value is not None else "")
    if e.kind == "pass":
        return f"{at}  {pad}loop pass {e.value}"
    return f"{at}  {pad}{e.name} = {_fmt(e.value)}  ({e.type})"


def _hidden(events, keep):
    """Indices of the events inside loop passes keep+1 .. n-keep of each run of a loop."""
    hide = set()
    k, n = 0, len(events)
    while k < n:
        e = events[k]
        if e.kind == "pass" and e.value == 1:
            # this run's passes: markers at the same line and depth, 1, 2, 3 ...
            marks, j, want = [], k, 1
            while j < n:
                f = events[j]
                if f.kind == "pass" and (f.line, f.depth) == (e.line, e.depth):
                    if f.value != want:
                        break
                    marks.append(j)
                    want += 1
                elif f.depth < e.depth:
                    break
                j += 1
            if len(marks) > 2 * keep + 1:
                hide.update(range(marks[keep], marks[len(marks) - keep]))
                k = marks[len(marks) - keep]
                continue
        k += 1
    return hide


_lock = threading.Lock()


def _variant(prog, var):
    from .program import Program, ProgramError, _build, module_is_fragment

    if not module_is_fragment(prog._gen):
        raise ProgramError(f"{prog.filename}: trace() runs fragment shaders")
    builds = prog.__dict__.setdefault("_traced", {})
    with _lock:
        p = builds.get(var)
        if p is None:
            gen, mod, path = _build(prog.source, "frag", prog.filename,
                                    precision=prog.precision, variant=("trace", var))
            p = Program(prog.source, prog.filename, gen, mod, path, style=prog.style)
            if prog.vertex is not None:
                p.vertex, p.attributes, p.uniforms = prog.vertex, prog.attributes, prog.uniforms
            builds[var] = p
    return p


def trace(prog, pixel, size, attributes=None, indices=None, *, uniforms=None, textures=None,
          loop_budget=None, **draw_options):
    """Run ``prog`` with recording compiled in at one pixel: a :class:`Trace`.  A vertex +
    fragment program takes :meth:`Program.draw`'s arguments and traces every fragment
    shaded at the pixel, in order."""
    from ..buffers import check_size
    from .program import ProgramError

    width, height = check_size(*size)
    try:
        x, y = (int(v) for v in pixel)
    except (TypeError, ValueError):
        raise ProgramError(f"pixel must be (x, y), got {pixel!r}") from None
    if not (0 <= x < width and 0 <= y < height):
        raise ProgramError(f"pixel ({x}, {y}) is outside the {width}x{height} image")
    if prog.vertex is None and (attributes is not None or indices is not None or draw_options):
        raise ProgramError(f"{prog.filename}: attributes, indices and draw options are for "
                           "a vertex + fragment program; this one runs full screen")
    traced = _variant(prog, None)
    tr, r = traced._gen.tr, height - 1 - y
    scratches = []

    def setup(S, SI):                      # the cursor, and which pixel to record
        SI[tr], SI[tr + 3], SI[tr + 4] = tr + HEADER, r, x
        scratches.append(SI)

    with _lock:                            # the hook is the traced program's, one at a time
        traced._scratch_setup = setup
        try:
            if prog.vertex is None:
                mask = np.zeros((height, width), bool)
                mask[r, x] = True
                planes = traced._planes(size, uniforms, textures, 1, loop_budget, mask)
                outputs = {name: tuple(float(v) for v in traced._typed(k, planes[k])[r, x])
                           for k, name in enumerate(traced.outputs)}
            else:
                img = traced.draw(size, attributes, indices, uniforms=uniforms,
                                  textures=textures, loop_budget=loop_budget, **draw_options)
                color = getattr(img, "color", img)
                outputs = {traced.outputs[0]: tuple(float(v) for v in color[r, x])}
        finally:
            traced._scratch_setup = None
    events, cut = [], False
    for SI in scratches:                   # one scratch per part: the target's holds the records
        e, c = decode(traced._gen, SI)
        events += e
        cut |= c
    return Trace(prog.filename, (x, y), events, outputs, cut)


def final_values(prog, name, size, *, uniforms=None, textures=None, threads=None,
                 loop_budget=None):
    """``(values, written)``: variable ``name``'s last value at every pixel, an (H, W, k)
    float32 array (k its components, at most 4; ints and bools as floats), and the (H, W)
    bool mask of the pixels where something was stored to it."""
    from .program import ProgramError

    if prog.vertex is not None:
        raise ProgramError(f"{prog.filename}: final_values() runs full-screen programs; "
                           "trace() a pixel of a draw")
    p = _variant(prog, str(name))
    if not p._gen.var_types:
        raise ProgramError(f"{prog.filename}: no variable named {name!r} is assigned in the "
                           "shader")
    planes = p._planes(size, uniforms, textures, threads, loop_budget)
    k = min(max(t.size for t in p._gen.var_types), 4)
    n = len(p.outputs)
    return planes[n - 2][..., :k].copy(), planes[n - 1][..., 0] != 0


# a ramp from dark blue through teal and orange to pale yellow (softgl's own stops)
_RAMP = np.array([[0.05, 0.03, 0.25], [0.0, 0.45, 0.55], [0.55, 0.75, 0.3], [0.95, 0.6, 0.15],
                  [1.0, 0.97, 0.75]], np.float32)


def false_colour(values, written):
    """An (H, W, 3) float32 picture of :func:`final_values`: one component through a colour
    ramp over its finite range, two to four as red, green, blue, each over its own range;
    NaN magenta, infinities white, pixels never written black.  Also returns each
    component's finite (min, max)."""
    h, w, k = values.shape
    img = np.zeros((h, w, 3), np.float32)
    ranges = []
    chans = []
    for j in range(k):
        v = values[..., j].astype(np.float64)
        ok = written & np.isfinite(v)
        lo, hi = (float(v[ok].min()), float(v[ok].max())) if ok.any() else (0.0, 0.0)
        ranges.append((lo, hi))
        chans.append(np.clip((v - lo) / (hi - lo), 0, 1) if hi > lo else np.where(ok, 0.5, 0))
    if k == 1:
        t = chans[0] * (len(_RAMP) - 1)
        i = np.minimum(t.astype(np.int64), len(_RAMP) - 2)
        f = (t - i)[..., None]
        img[:] = _RAMP[i] * (1 - f) + _RAMP[i + 1] * f
    else:
        for j in range(min(k, 3)):
            img[..., j] = chans[j]
    v = values[..., :min(k, 3)]
    img[np.isinf(v).any(axis=2)] = 1.0
    img[np.isnan(v).any(axis=2)] = (1.0, 0.0, 1.0)
    img[~written] = 0.0
    return img, ranges
