"""SPIR-V (as :mod:`softgl.compiler.module` reads it) to Python source for Numba.

The generated code is scalar: a ``vec3`` value is three locals, a ``mat4``
sixteen, so LLVM sees straight-line float code.  Each GLSL function becomes
one ``@kernel`` function; every GLSL operation becomes the
:mod:`softgl.glsl` function a hand port calls (``G.fract``, ``G.dot3``,
``G.mat3_mul_vec3``), so compiled shaders and hand ports agree to the bit.

Where values live:

* SSA values and ``Function`` variables indexed only by constants:
  Python locals, one per scalar;
* uniforms: two flat arrays, ``U`` (float32) and ``UI`` (int32; ``uint``
  and ``bool`` as their bits), at offsets the :class:`Layout` assigns;
* everything else (``Private`` globals, shader inputs and outputs,
  ``Function`` variables indexed by a run-time value): two scratch arrays,
  ``S`` and ``SI``, one pair per thread, at static offsets (GLSL forbids
  recursion, so one area per function is enough);
* textures: a tuple ``T`` of texture records, by binding.

Function parameters that SPIR-V passes by pointer (``in``, ``out`` and
``inout`` arguments) are copied in and out: a function returns its result
and then the final value of each pointer parameter, which is GLSL's own
calling convention.  Structured control flow comes from the merge
instructions: selections become ``if``, loops ``while True`` with the
continue construct after an inner one-pass loop, switches an ``if`` chain
with fall-through flags (the cases in the order they fall into each other,
the rest of a case behind a ``break`` from one of its selections guarded by
the switch's exit flag), and ``OpPhi`` an assignment on each incoming edge.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from .module import (FUNCTION, INPUT, OUTPUT, PRIVATE, UNIFORM, UNIFORM_CONSTANT, Module,
                     Type, Unsupported, is_int_class)

# SI[0]: the loop budget; SI[1]: set by a discard
BUDGET_SLOT, KILL_SLOT = 0, 1


def _cls(kind):
    return "i" if is_int_class(kind) else "f"


def _class_counts(t: Type):
    f = i = 0
    for k in t.flat():
        if _cls(k) == "i":
            i += 1
        else:
            f += 1
    return f, i


@dataclass
class Slot:
    """Where a memory-resident variable lives: arrays and base offsets per class."""

    arrays: tuple            # ("S", "SI") or ("U", "UI")
    base_f: int
    base_i: int
    type: Type


class Layout:
    """Static offsets in a pair of arrays (float32, int32), allocated in order."""

    def __init__(self, reserved_i=0):
        self.nf = 0
        self.ni = reserved_i

    def alloc(self, t: Type):
        f, i = _class_counts(t)
        at = (self.nf, self.ni)
        self.nf += f
        self.ni += i
        return at


@dataclass
class Pointer:
    """A pointer known at compile time: a variable and a path into it."""

    var: int
    type: Type                       # the pointee
    flat: int = 0                    # flat scalar offset (constant steps)
    off_f: int = 0                   # per-class constant offsets
    off_i: int = 0
    dyn_f: list = field(default_factory=list)     # (index expr, stride) per dynamic step
    dyn_i: list = field(default_factory=list)

    @property
    def dynamic(self):
        return bool(self.dyn_f or self.dyn_i)


def _py_float(v):
    r = repr(float(v))
    if r in ("inf", "-inf", "nan"):
        return f"np.float32({r!r})"
    return f"np.float32({r})"


def _literal(kind, v):
    if kind == "float":
        return _py_float(v)
    if kind == "int":
        return f"np.int32({int(v)})"
    if kind == "uint":
        return f"np.uint32({int(v)})"
    return "True" if v else "False"


def _ident(name):
    s = re.sub(r"\W", "_", name.split("(")[0])
    return s if s and not s[0].isdigit() else "_" + s


class CodeGen:
    """Translate one module; ``source()`` is the Python module text."""

    def __init__(self, m: Module, filename: str, *, builtins_in=("gl_FragCoord",)):
        self.m = m
        self.filename = filename
        self.lines = []
        self.consts = {}              # id -> [names of module constants]
        self.const_lines = []
        self.scratch = Layout(reserved_i=2)
        self.uniforms = Layout()
        self.slots = {}               # variable id -> Slot
        self.uniform_info = []        # (name, Type, base_f, base_i)
        self.textures = []            # (name, Type, index)
        self.texture_index = {}       # variable id -> index in T
        self.inputs = {}              # input (GLSL or built-in) name -> Slot
        self.input_decorations = {}   # input name -> its decorations (Flat, NoPerspective)
        self.blocks = []              # uniform blocks: (instance name or "", struct type)
        self.position = None          # the vertex stage's gl_Position
        self.frag_depth = None        # the fragment stage's gl_FragDepth, if it writes one
        self.outputs = []             # (location, name, Slot)
        self.fn_names = {}
        self.fn_discards = set()
        self.helpers = []
        self._tmp = 0
        self._prepare()

    # ------------------------------------------------------------ setup
    def _prepare(self):
        m = self.m
        for cid, (t, vals) in m.constants.items():
            names = []
            for k, (kind, v) in enumerate(zip(t.flat(), vals)):
                n = f"K{cid}_{k}"
                self.const_lines.append(f"{n} = {_literal(kind, v)}")
                names.append(n)
            self.consts[cid] = names
        used = set()
        for fid, f in m.functions.items():
            base = "f_" + _ident(f.name)
            name = base
            k = 2
            while name in used:
                name = f"{base}_{k}"
                k += 1
            used.add(name)
            self.fn_names[fid] = name
        for vid, (t, storage, init) in sorted(m.globals.items()):
            name = m.names.get(vid, f"g{vid}")
            dec = m.decorations.get(vid, {})
            if storage == UNIFORM_CONSTANT and t.kind in ("sampled_image", "image", "sampler"):
                if t.kind != "sampled_image":
                    raise Unsupported(f"separate images and samplers ({name})")
                idx = len(self.textures)
                self.textures.append((name, t, idx))
                self.texture_index[vid] = idx
                continue
            if storage in (UNIFORM_CONSTANT, UNIFORM):
                bf, bi = self.uniforms.alloc(t)
                self.slots[vid] = Slot(("U", "UI"), bf, bi, t)
                if storage == UNIFORM and not name:
                    # a uniform block without an instance name: its members are set by
                    # their own names, as the shader reads them
                    if t.kind != "struct":
                        raise Unsupported(f"a uniform block of type {t.kind}")
                    for mn, mt in zip(t.member_names, t.members):
                        self.uniform_info.append((mn, mt, bf, bi))
                        f, i = _class_counts(mt)
                        bf += f
                        bi += i
                    self.blocks.append((name, t))
                    continue
                if storage == UNIFORM:
                    self.blocks.append((name, t))       # an instance: a struct by its name
                self.uniform_info.append((name, t, bf, bi))
                continue
            if storage in (INPUT, OUTPUT, PRIVATE):
                bf, bi = self.scratch.alloc(t)
                slot = Slot(("S", "SI"), bf, bi, t)
                self.slots[vid] = slot
                b = dec.get("BuiltIn")
                io_name = _builtin_name(b[0]) if b else name
                if storage == INPUT:
                    self.inputs[io_name] = slot
                    self.input_decorations[io_name] = dec
                elif storage == OUTPUT:
                    if t.kind == "struct" and "gl_Position" in t.member_names:
                        # the vertex stage's gl_PerVertex block
                        k = t.member_names.index("gl_Position")
                        off = sum(_class_counts(mt)[0] for mt in t.members[:k])
                        self.position = Slot(("S", "SI"), bf + off, bi, t.members[k])
                        continue
                    if io_name == "gl_Position":
                        self.position = slot
                        continue
                    if io_name == "gl_FragDepth":
                        self.frag_depth = slot     # Program.draw tests it after shading
                        continue
                    if io_name.startswith("gl_"):
                        continue                   # gl_PointSize: not used
                    loc = dec.get("Location", [0])[0]
                    self.outputs.append((loc, name, slot))
                continue
            raise Unsupported(f"global variables of storage class {storage} ({name})")
        # function variables: registers unless addressed by a run-time index
        for f in m.functions.values():
            dynamic = self._dynamic_bases(f)
            for v in f.variables:
                t = m.types[v.result_type].elem
                if v.result in dynamic:
                    bf, bi = self.scratch.alloc(t)
                    self.slots[v.result] = Slot(("S", "SI"), bf, bi, t)
            for pid, pt in f.params:
                if pt.kind == "pointer" and pid in dynamic:
                    bf, bi = self.scratch.alloc(pt.elem)
                    self.slots[pid] = Slot(("S", "SI"), bf, bi, pt.elem)
        self._find_discards()

    def _dynamic_bases(self, f):
        out = set()
        for b in f.blocks.values():
            for ins in b.body:
                if ins.op in ("OpAccessChain", "OpInBoundsAccessChain"):
                    ids = ins.ids()
                    base, idx = ids[0], ids[1:]
                    if any(i not in self.m.constants for i in idx):
                        out.add(self._root(f, base))
        return out

    def _root(self, f, vid):
        # access chains of access chains: find the variable
        for b in f.blocks.values():
            for ins in b.body:
                if ins.result == vid and ins.op in ("OpAccessChain", "OpInBoundsAccessChain",
                                                      "OpCopyObject"):
                    return self._root(f, ins.ids()[0])
        return vid

    def _find_discards(self):
        calls = {fid: set() for fid in self.m.functions}
        direct = set()
        for fid, f in self.m.functions.items():
            for b in f.blocks.values():
                if b.terminator.op in ("OpKill", "OpTerminateInvocation"):
                    direct.add(fid)
                for ins in b.body:
                    if ins.op == "OpFunctionCall":
                        calls[fid].add(ins.ids()[0])
        changed = True
        found = set(direct)
        while changed:
            changed = False
            for fid, cs in calls.items():
                if fid not in found and cs & found:
                    found.add(fid)
                    changed = True
        self.fn_discards = found
        self._check_recursion(calls)

    def _check_recursion(self, calls):
        state = {}

        def visit(f, path):
            if state.get(f) == 1:
                names = " -> ".join(self.m.functions[p].name.split("(")[0] for p in path + [f])
                raise Unsupported(f"recursion ({names}): GLSL forbids it")
            if state.get(f) == 2:
                return
            state[f] = 1
            for c in calls[f]:
                visit(c, path + [f])
            state[f] = 2
        for f in calls:
            visit(f, [])

    # ------------------------------------------------------------ emit helpers
    def tmp(self, hint="t"):
        self._tmp += 1
        return f"_{hint}{self._tmp}"

    def emit(self, text):
        self.lines.append("    " * self.indent + text)

    def val(self, vid):
        """The scalar expressions of a value id."""
        if vid in self.consts:
            return self.consts[vid]
        v = self.values.get(vid)
        if v is None:
            raise Unsupported(f"value %{vid} used before it is defined")
        return v

    def define(self, vid, exprs, hint=None):
        """Bind result ``vid`` to fresh locals holding ``exprs``."""
        base = hint or _ident(self.m.names.get(vid, "v"))
        names = [f"{base}_{vid}_{k}" for k in range(len(exprs))]
        for n, e in zip(names, exprs):
            self.emit(f"{n} = {e}")
        self.values[vid] = names
        return names

    def unsupported(self, what, ins=None):
        line = ins.line if ins is not None and ins.line else self.line
        where = f"{self.filename}:{line}: " if line else f"{self.filename}: "
        raise Unsupported(f"{where}{what} is not supported by softgl's GLSL compiler")

    # ------------------------------------------------------------ pointers and memory
    def pointer(self, vid):
        p = self.pointers.get(vid)
        if p is not None:
            return p
        t = self.m.type_of(vid)
        if t.kind != "pointer":
            raise Unsupported(f"%{vid} is not a pointer")
        p = Pointer(vid, t.elem)
        self.pointers[vid] = p
        return p

    def access(self, base: Pointer, indices, ins):
        p = Pointer(base.var, base.type, base.flat, base.off_f, base.off_i, list(base.dyn_f),
                    list(base.dyn_i))
        return self._follow(p, indices, ins)

    def _follow(self, p, indices, ins):
        """An access chain's indices walked from ``p`` (a fresh pointer, moved in place).

        Struct members and constant indices move the pointer's static
        offsets (flat, and per class); a run-time index is the backend's
        (:meth:`_dynamic_index`).  Both backends walk chains here.
        """
        for idx in indices:
            t = p.type
            const = self.m.constants.get(idx)
            if t.kind == "struct":
                k = int(const[1][0])
                for mt in t.members[:k]:
                    p.flat += mt.size
                    f, i = _class_counts(mt)
                    p.off_f += f
                    p.off_i += i
                p.type = t.members[k]
                continue
            if t.kind not in ("vector", "matrix", "array"):
                self.unsupported(f"indexing a {t.kind}", ins)
            elem = t.elem
            f, i = _class_counts(elem)
            if const is not None:
                # out-of-range indices are undefined in GLSL: clamped (here and at run time)
                k = min(max(int(const[1][0]), 0), t.count - 1)
                p.flat += k * elem.size
                p.off_f += k * f
                p.off_i += k * i
            else:
                self._dynamic_index(p, idx, t.count, f, i, ins)
            p.type = elem
        return p

    def _dynamic_index(self, p, idx, count, f, i, ins):
        """A run-time index ``idx`` into ``count`` elements of ``f`` floats and ``i`` ints each."""
        e = self.val(idx)[0]
        ce = f"min(max(np.int64({e}), 0), {count - 1})"
        if f:
            p.dyn_f.append((ce, f))
        if i:
            p.dyn_i.append((ce, i))

    def _slot_of(self, p: Pointer):
        if p.var in self.slots:
            return self.slots[p.var]
        return None

    def _index_expr(self, base, off, dyn, k):
        parts = [str(base + off + k)] + [f"{e} * {s}" for e, s in dyn]
        return " + ".join(parts)

    def load(self, p: Pointer, ins):
        slot = self._slot_of(p)
        kinds = p.type.flat()
        if slot is None:
            regs = self.registers.get(p.var)
            if regs is None:
                self.unsupported("a pointer to an unknown variable", ins)
            return regs[p.flat:p.flat + len(kinds)]
        af, ai = slot.arrays
        out = []
        kf = ki = 0
        for kind in kinds:
            if _cls(kind) == "f":
                out.append(f"{af}[{self._index_expr(slot.base_f, p.off_f, p.dyn_f, kf)}]")
                kf += 1
            else:
                raw = f"{ai}[{self._index_expr(slot.base_i, p.off_i, p.dyn_i, ki)}]"
                ki += 1
                if kind == "uint":
                    raw = f"np.uint32({raw})"
                elif kind == "bool":
                    raw = f"({raw} != 0)"
                out.append(raw)
        return out

    def store(self, p: Pointer, exprs, ins):
        slot = self._slot_of(p)
        kinds = p.type.flat()
        if slot is None:
            regs = self.registers.get(p.var)
            if regs is None:
                self.unsupported("a pointer to an unknown variable", ins)
            # evaluate first, then assign (a value may read the registers it replaces)
            tmps = []
            for e in exprs:
                t = self.tmp("s")
                self.emit(f"{t} = {e}")
                tmps.append(t)
            for r, t in zip(regs[p.flat:p.flat + len(kinds)], tmps):
                self.emit(f"{r} = {t}")
            return
        if slot.arrays[0] == "U":
            self.unsupported("writing to a uniform", ins)
        af, ai = slot.arrays
        kf = ki = 0
        for kind, e in zip(kinds, exprs):
            if _cls(kind) == "f":
                self.emit(f"{af}[{self._index_expr(slot.base_f, p.off_f, p.dyn_f, kf)}] = {e}")
                kf += 1
            else:
                v = f"np.int32({e})" if kind != "int" else e
                if kind == "bool":
                    v = f"(1 if {e} else 0)"
                elif kind == "uint":
                    v = f"G.u2i({e})"
                self.emit(f"{ai}[{self._index_expr(slot.base_i, p.off_i, p.dyn_i, ki)}] = {v}")
                ki += 1

    # ------------------------------------------------------------ functions
    def generate(self):
        out = ["# Generated by softgl.compiler from " + self.filename + "; do not edit.",
               "import numpy as np",
               "import softgl.glsl as G",
               "from softgl._jit import kernel",
               "from softgl.compiler import runtime as R",
               ""]
        out += self.const_lines
        out.append("")
        for fid, f in self.m.functions.items():
            self.lines = []
            self._function(fid, f)
            out += self.lines
            out.append("")
        out += self.helpers
        return "\n".join(out) + "\n"

    def _params(self, f):
        names = []
        for pid, pt in f.params:
            n = _ident(self.m.names.get(pid, f"p{pid}"))
            if pt.kind == "pointer":
                names += [f"{n}_{pid}_{k}" for k in range(pt.elem.size)]
            elif pt.kind == "sampled_image":
                names.append(f"{n}{pid}")
            else:
                names += [f"{n}_{pid}_{k}" for k in range(pt.size)]
        return names

    def _function(self, fid, f: Function):
        self.values = {}
        self.pointers = {}
        self.registers = {}
        self.indent = 0
        self.line = f.line
        self.fn = f
        self.ret_type = f.result_type
        params = self._params(f)
        self.emit("@kernel")
        self.emit(f"def {self.fn_names[fid]}({', '.join(params + ['U', 'UI', 'S', 'SI', 'T'])}):")
        self.indent = 1
        self.emit(f'"""GLSL {f.name.split("(")[0]} ({self.filename}, line {f.line})."""')
        # parameters
        self.ptr_params = []
        k = 0
        for pid, pt in f.params:
            if pt.kind == "pointer":
                n = pt.elem.size
                names = params[k:k + n]
                k += n
                if pid in self.slots:
                    self.store(self.pointer(pid), names, None)
                else:
                    self.registers[pid] = names
                self.ptr_params.append(pid)
            elif pt.kind == "sampled_image":
                self.values[pid] = [params[k]]
                k += 1
            else:
                n = pt.size
                self.values[pid] = params[k:k + n]
                k += n
        # local variables: registers, zero or their initialiser
        for v in f.variables:
            t = self.m.types[v.result_type].elem
            init = v.operands[1][1] if len(v.operands) > 1 else None
            if v.result in self.slots:
                if init is not None:
                    self.store(self.pointer(v.result), self.val(init), v)
                continue
            base = _ident(self.m.names.get(v.result, "w"))
            names = [f"{base}_{v.result}_{j}" for j in range(t.size)]
            inits = self.val(init) if init is not None else [_zero(kd) for kd in t.flat()]
            for n, e in zip(names, inits):
                self.emit(f"{n} = {e}")
            self.registers[v.result] = names
        # phi variables get their names up front
        self.phi_names = {}
        for b in f.blocks.values():
            for ins in b.phis:
                t = self.m.types[ins.result_type]
                names = [f"phi{ins.result}_{j}" for j in range(t.size)]
                self.phi_names[ins.result] = names
                for n, kd in zip(names, t.flat()):
                    self.emit(f"{n} = {_zero(kd)}")
        self._prologue(f)
        self.loops = []
        self.switches = []
        self._seq(f.entry, stops=set())

    def _prologue(self, f):
        """After the parameters and locals, before the body: a hook for variants."""

    def _loop_pass(self, line, count):
        """At the top of each pass through a loop (``count`` from 1): a hook for variants."""

    def _return_exprs(self, value_exprs):
        outs = list(value_exprs)
        for pid in self.ptr_params:
            outs += self.load(self.pointer(pid), None)
        return outs

    def _emit_return(self, value_exprs):
        outs = self._return_exprs(value_exprs)
        if not outs:
            self.emit("return 0")
        else:
            self.emit(f"return ({', '.join(outs)},)")

    def _dummy_return(self):
        kinds = [] if self.ret_type.kind == "void" else self.ret_type.flat()
        for pid in self.ptr_params:
            kinds += self.m.type_of(pid).elem.flat()
        if not kinds:
            return "return 0"
        return f"return ({', '.join(_zero(k) for k in kinds)},)"

    # ------------------------------------------------------------ control flow
    def _edge(self, src, dst):
        """Assignments of dst's phis for the edge src -> dst."""
        block = self.fn.blocks[dst]
        for ins in block.phis:
            ops = ins.ids()
            for k in range(0, len(ops), 2):
                if ops[k + 1] == src:
                    vals = self.val(ops[k])
                    tmps = []
                    for v in vals:
                        t = self.tmp("p")
                        self.emit(f"{t} = {v}")
                        tmps.append(t)
                    for n, t in zip(self.phi_names[ins.result], tmps):
                        self.emit(f"{n} = {t}")

    def _branch(self, src, dst, stops):
        """Follow an edge: break, continue, fall to a merge, or go on inline."""
        self._edge(src, dst)
        for loop in reversed(self.loops):
            if dst == loop["merge"]:
                self.emit(f"{loop['flag']} = True")
                self.emit("break")
                return
            if dst == loop["continue"]:
                self.emit("break")
                return
            if dst == loop["header"]:
                return                       # the back edge: the outer while loops
            break                            # only the innermost loop's targets
        for sw in reversed(self.switches):
            if dst == sw["merge"]:
                self.emit(f"{sw['out']} = True")
                return
            if dst in sw["targets"]:
                return                       # fall-through: the next case runs
            break
        if dst in stops:
            return
        self._seq(dst, stops)

    def _seq(self, label, stops):
        start = len(self.lines)
        block = self.fn.blocks[label]
        for ins in block.body:
            if ins.op != "OpPhi":
                self.line = ins.line or self.line
                self._instruction(ins)
            else:
                self.values[ins.result] = self.phi_names[ins.result]
        term = block.terminator
        self.line = term.line or self.line
        merge = block.merge
        if merge is not None and merge.op == "OpLoopMerge":
            self._loop(block, stops)
            return
        op = term.op
        if op == "OpBranch":
            self._branch(label, term.ids()[0], stops)
        elif op == "OpBranchConditional":
            cond, t_lbl, f_lbl = term.ids()[:3]
            c = self.val(cond)[0]
            mlabel = merge.ids()[0] if merge is not None else None
            inner = stops | ({mlabel} if mlabel is not None else set())
            n_if = len(self.lines)
            self.emit(f"if {c}:")
            self.indent += 1
            n0 = len(self.lines)
            self._branch(label, t_lbl, inner)
            if len(self.lines) == n0:
                self.emit("pass")
            self.indent -= 1
            self.emit("else:")
            self.indent += 1
            n0 = len(self.lines)
            self._branch(label, f_lbl, inner)
            if len(self.lines) == n0:
                self.emit("pass")
            self.indent -= 1
            if mlabel is not None and mlabel not in stops:
                out = self.switches[-1]["out"] if self.switches else None
                if out is not None and any(ln.strip() == f"{out} = True"
                                           for ln in self.lines[n_if:]):
                    # an arm broke out of the switch: the rest of the case is skipped
                    self.emit(f"if not {out}:")
                    self.indent += 1
                    n0 = len(self.lines)
                    self._branch_after_merge(label, mlabel, stops)
                    if len(self.lines) == n0:
                        self.emit("pass")
                    self.indent -= 1
                else:
                    self._branch_after_merge(label, mlabel, stops)
        elif op == "OpSwitch":
            self._switch(block, stops)
        elif op == "OpReturn":
            self._emit_return([])
        elif op == "OpReturnValue":
            self._emit_return(self.val(term.ids()[0]))
        elif op in ("OpKill", "OpTerminateInvocation"):
            self.emit(f"SI[{KILL_SLOT}] = 1")
            self.emit(self._dummy_return())
        elif op == "OpUnreachable":
            self.emit(self._dummy_return())
        else:
            self.unsupported(op, term)
        if len(self.lines) == start:
            self.emit("pass")

    def _branch_after_merge(self, src, mlabel, stops):
        # the merge block runs after the construct (its phis were set on the edges)
        for loop in reversed(self.loops):
            if mlabel in (loop["merge"], loop["continue"], loop["header"]):
                # a selection whose merge is a loop target: nothing to emit here;
                # the arms already emitted the break/continue
                return
            break
        for sw in reversed(self.switches):
            if mlabel == sw["merge"] or mlabel in sw["targets"]:
                return
            break
        self._seq(mlabel, stops)

    def _loop(self, header, stops):
        merge, cont = header.merge.ids()[:2]
        flag = self.tmp("brk")
        count = self.tmp("n")
        line = self.line
        self.emit(f"{flag} = False")
        self.emit(f"{count} = 0")
        self.emit("while True:")
        self.indent += 1
        self.emit(f"{count} += 1")
        self._loop_pass(line, count)
        self.emit(f"if {count} > SI[{BUDGET_SLOT}]:")
        self.emit(f"    raise RuntimeError(\"{self.filename}:{line}: a loop ran past its iteration "
                  f"budget (softgl.compiler.LOOP_BUDGET)\")")
        self.emit("while True:")
        self.indent += 1
        self.loops.append({"header": header.label, "merge": merge, "continue": cont, "flag": flag})
        # the header's own instructions run every iteration; then its terminator
        term = header.terminator
        for ins in header.body:
            if ins.op != "OpPhi":
                self.line = ins.line or self.line
                self._instruction(ins)
            else:
                self.values[ins.result] = self.phi_names[ins.result]
        if term.op == "OpBranch":
            self._branch(header.label, term.ids()[0], stops)
        elif term.op == "OpBranchConditional":
            c, t_lbl, f_lbl = term.ids()[:3]
            self.emit(f"if {self.val(c)[0]}:")
            self.indent += 1
            self._branch(header.label, t_lbl, stops)
            self.emit("pass")
            self.indent -= 1
            self.emit("else:")
            self.indent += 1
            self._branch(header.label, f_lbl, stops)
            self.emit("pass")
            self.indent -= 1
        else:
            self.unsupported(f"a loop header ending in {term.op}", term)
        self.emit("break")
        self.indent -= 1
        self.emit(f"if {flag}:")
        self.emit("    break")
        self.loops.pop()
        # the continue construct, ending in the back edge to the header
        if cont != header.label:
            self.loops.append({"header": header.label, "merge": merge, "continue": None,
                               "flag": flag})
            self._seq(cont, stops | {header.label})
            self.loops.pop()
        self.indent -= 1
        if merge not in stops:
            self._after_loop(merge, stops)

    def _after_loop(self, merge, stops):
        for loop in reversed(self.loops):
            if merge in (loop["merge"], loop["continue"], loop["header"]):
                self._branch(None, merge, stops)
                return
            break
        self._seq(merge, stops)

    def _switch(self, block, stops):
        term = block.terminator
        merge = block.merge.ids()[0]
        ops = term.operands
        sel = self.val(ops[0][1])[0]
        default = ops[1][1]
        cases = {}
        for k in range(2, len(ops), 2):
            cases.setdefault(ops[k + 1][1], []).append(ops[k][1])
        targets = self._case_order(
            self.fn.blocks, [lbl for lbl in self.fn.blocks if lbl in cases or lbl == default],
            merge)
        hit, out = self.tmp("hit"), self.tmp("out")
        self.emit(f"{hit} = False")
        self.emit(f"{out} = False")
        kind = self.m.type_of(ops[0][1]).kind
        all_values = [v for vs in cases.values() for v in vs]

        def lit(v):
            if kind == "int" and v & 0x80000000:
                v -= 1 << 32
            return str(v)
        self.switches.append({"merge": merge, "targets": set(targets), "out": out})
        for lbl in targets:
            if lbl == merge:
                continue
            conds = [f"{sel} == {lit(v)}" for v in cases.get(lbl, [])]
            if lbl == default:
                conds.append("not (" + " or ".join(f"{sel} == {lit(v)}" for v in all_values)
                             + ")" if all_values else "True")
            self.emit(f"if not {out} and ({hit} or {' or '.join(conds)}):")
            self.indent += 1
            self.emit(f"{hit} = True")
            self._edge(block.label, lbl)
            self._seq(lbl, stops | {merge} | set(targets))
            self.indent -= 1
        self.switches.pop()
        if merge not in stops:
            self._after_loop(merge, stops) if self.loops else self._seq(merge, stops)

    @staticmethod
    def _case_order(blocks, targets, merge):
        """The case blocks in the order they run: a case right before the one it falls into."""
        tset = set(targets) - {merge}
        falls = {}
        for t in tset:
            seen, todo = set(), [t]
            while todo:
                lbl = todo.pop()
                if lbl in seen or lbl == merge:
                    continue
                seen.add(lbl)
                b = blocks[lbl]
                term = b.terminator
                if b.merge is not None:          # a nested construct: go on at its merge
                    succ = b.merge.ids()[:1]
                elif term.op == "OpBranch":
                    succ = term.ids()[:1]
                elif term.op == "OpBranchConditional":
                    succ = term.ids()[1:3]
                else:
                    succ = []
                for u in succ:
                    if u in tset and u != t:
                        falls[t] = u
                    elif u in blocks:
                        todo.append(u)
        into = set(falls.values())
        order = []
        for t in targets:
            if t in tset and t not in into and t not in order:
                while t is not None and t not in order:
                    order.append(t)
                    t = falls.get(t)
        order += [t for t in targets if t in tset and t not in order]
        return order

    # ------------------------------------------------------------ instructions
    def _instruction(self, ins):
        op = ins.op
        h = getattr(self, "op_" + op[2:], None)
        if h is None:
            self.unsupported(f"the SPIR-V instruction {op}", ins)
        h(ins)

    # memory
    def op_Load(self, ins):
        src = ins.ids()[0]
        t = self.m.types[ins.result_type]
        if t.kind == "sampled_image":
            self.values[ins.result] = [f"T[{self.texture_index[self.pointer(src).var]}]"
                                       if self.pointer(src).var in self.texture_index
                                       else self.unsupported("samplers passed to functions", ins)]
            return
        self.define(ins.result, self.load(self.pointer(src), ins))

    def op_Store(self, ins):
        dst, src = ins.ids()[:2]
        self.store(self.pointer(dst), self.val(src), ins)

    def op_AccessChain(self, ins):
        ids = ins.ids()
        self.pointers[ins.result] = self.access(self.pointer(ids[0]), ids[1:], ins)

    op_InBoundsAccessChain = op_AccessChain

    def op_CopyObject(self, ins):
        src = ins.ids()[0]
        if self.m.type_of(src).kind == "pointer":
            self.pointers[ins.result] = self.pointer(src)
        else:
            self.define(ins.result, self.val(src))

    def op_Undef(self, ins):
        t = self.m.types[ins.result_type]
        self.define(ins.result, [_zero(k) for k in t.flat()])

    # composites
    def op_CompositeConstruct(self, ins):
        vals = []
        for c in ins.ids():
            vals += self.val(c)
        self.define(ins.result, vals)

    def op_CompositeExtract(self, ins):
        src = ins.ids()[0]
        t = self.m.type_of(src)
        lo, t = _walk(t, ins.literals())
        self.define(ins.result, self.val(src)[lo:lo + t.size])

    def op_CompositeInsert(self, ins):
        obj, comp = ins.ids()[:2]
        t = self.m.type_of(comp)
        lo, leaf = _walk(t, ins.literals())
        vals = list(self.val(comp))
        vals[lo:lo + leaf.size] = self.val(obj)
        self.define(ins.result, vals)

    def op_VectorShuffle(self, ins):
        a, b = ins.ids()[:2]
        va, vb = self.val(a), self.val(b)
        both = va + vb
        kind = self.m.types[ins.result_type].elem.kind
        self.define(ins.result, [both[k] if k != 0xFFFFFFFF else _zero(kind)
                                 for k in ins.literals()])

    def op_VectorExtractDynamic(self, ins):
        vec, idx = ins.ids()[:2]
        v = self.val(vec)
        i = self.val(idx)[0]
        expr = v[-1]
        for k in range(len(v) - 2, -1, -1):
            expr = f"({v[k]} if {i} == {k} else {expr})"
        self.define(ins.result, [expr])

    def op_VectorInsertDynamic(self, ins):
        vec, comp, idx = ins.ids()[:3]
        v = self.val(vec)
        c = self.val(comp)[0]
        i = self.val(idx)[0]
        self.define(ins.result, [f"({c} if {i} == {k} else {v[k]})" for k in range(len(v))])

    def op_Select(self, ins):
        c, a, b = ins.ids()[:3]
        vc, va, vb = self.val(c), self.val(a), self.val(b)
        if len(vc) == 1:
            vc = vc * len(va)
        self.define(ins.result, [f"({x} if {k} else {y})" for k, x, y in zip(vc, va, vb)])

    # arithmetic: component-wise through softgl's functions or native float32 operators
    def _map(self, ins, fmt):
        ids = ins.ids()
        vals = [self.val(i) for i in ids]
        n = max(len(v) for v in vals)
        vals = [v * n if len(v) == 1 else v for v in vals]
        self.define(ins.result, [fmt.format(*[v[k] for v in vals]) for k in range(n)])

    def op_FAdd(self, ins):
        self._map(ins, "({} + {})")

    def op_FSub(self, ins):
        self._map(ins, "({} - {})")

    def op_FMul(self, ins):
        self._map(ins, "({} * {})")

    def op_FDiv(self, ins):
        self._map(ins, "({} / {})")

    def op_FMod(self, ins):
        self._map(ins, "G.mod({}, {})")

    def op_FRem(self, ins):
        self._map(ins, "R.frem({}, {})")

    def op_FNegate(self, ins):
        self._map(ins, "(-{})")

    def op_VectorTimesScalar(self, ins):
        v, s = ins.ids()[:2]
        sc = self.val(s)[0]
        self.define(ins.result, [f"({x} * {sc})" for x in self.val(v)])

    def op_Dot(self, ins):
        a, b = ins.ids()[:2]
        va, vb = self.val(a), self.val(b)
        n = len(va)
        self.define(ins.result, [f"G.dot{n}(({', '.join(va)},), ({', '.join(vb)},))"])

    # integers (GLSL's 32-bit semantics, softgl.glsl.integer)
    def _int2(self, ins, name):
        # SPIR-V lets the operands' signedness differ from the result's (uint ++ adds an
        # int 1): bit-cast each operand to the result's type first, as OpIAdd means
        t = self.m.types[ins.result_type]
        want = t.elem.kind if t.kind == "vector" else t.kind
        conv = []
        for vid in ins.ids()[:2]:
            a = self.m.type_of(vid)
            have = a.elem.kind if a.kind == "vector" else a.kind
            conv.append("G.i2u({})" if (have, want) == ("int", "uint") else
                        "G.u2i({})" if (have, want) == ("uint", "int") else "{}")
        if name in ("shl", "sshr", "ushr"):
            conv[1] = "{}"                   # a shift count may have either signedness
        self._map(ins, f"G.{name}({conv[0]}, {conv[1]})")

    def op_IAdd(self, ins):
        self._int2(ins, "iadd")

    def op_ISub(self, ins):
        self._int2(ins, "isub")

    def op_IMul(self, ins):
        self._int2(ins, "imul")

    def op_SDiv(self, ins):
        self._int2(ins, "sdiv")

    def op_UDiv(self, ins):
        self._int2(ins, "udiv")

    def op_SRem(self, ins):
        self._int2(ins, "srem")

    def op_SMod(self, ins):
        self._int2(ins, "smod")

    def op_UMod(self, ins):
        self._int2(ins, "umod")

    def op_SNegate(self, ins):
        self._map(ins, "G.snegate({})")

    def op_ShiftLeftLogical(self, ins):
        self._int2(ins, "shl")

    def op_ShiftRightArithmetic(self, ins):
        self._int2(ins, "sshr")

    def op_ShiftRightLogical(self, ins):
        self._int2(ins, "ushr")

    def op_BitwiseAnd(self, ins):
        self._int2(ins, "band")

    def op_BitwiseOr(self, ins):
        self._int2(ins, "bor")

    def op_BitwiseXor(self, ins):
        self._int2(ins, "bxor")

    def op_Not(self, ins):
        self._map(ins, "G.bnot({})")

    # comparisons and logic
    def op_FOrdLessThan(self, ins):
        self._map(ins, "({} < {})")

    def op_FOrdGreaterThan(self, ins):
        self._map(ins, "({} > {})")

    def op_FOrdLessThanEqual(self, ins):
        self._map(ins, "({} <= {})")

    def op_FOrdGreaterThanEqual(self, ins):
        self._map(ins, "({} >= {})")

    def op_FOrdEqual(self, ins):
        self._map(ins, "({} == {})")

    def op_FOrdNotEqual(self, ins):
        self._map(ins, "R.ford_ne({}, {})")

    def op_FUnordNotEqual(self, ins):
        self._map(ins, "({} != {})")

    def op_FUnordEqual(self, ins):
        self._map(ins, "R.funord_eq({}, {})")

    def op_FUnordLessThan(self, ins):
        self._map(ins, "(not ({} >= {}))")

    def op_FUnordGreaterThan(self, ins):
        self._map(ins, "(not ({} <= {}))")

    def op_FUnordLessThanEqual(self, ins):
        self._map(ins, "(not ({} > {}))")

    def op_FUnordGreaterThanEqual(self, ins):
        self._map(ins, "(not ({} < {}))")

    def op_IEqual(self, ins):
        self._map(ins, "({} == {})")

    def op_INotEqual(self, ins):
        self._map(ins, "({} != {})")

    for _n, _s in (("SLessThan", "<"), ("SGreaterThan", ">"), ("SLessThanEqual", "<="),
                   ("SGreaterThanEqual", ">="), ("ULessThan", "<"), ("UGreaterThan", ">"),
                   ("ULessThanEqual", "<="), ("UGreaterThanEqual", ">=")):
        locals()["op_" + _n] = (lambda s: lambda self, ins: self._map(ins, f"({{}} {s} {{}})"))(_s)

    def op_LogicalAnd(self, ins):
        self._map(ins, "({} and {})")

    def op_LogicalOr(self, ins):
        self._map(ins, "({} or {})")

    def op_LogicalNot(self, ins):
        self._map(ins, "(not {})")

    def op_LogicalEqual(self, ins):
        self._map(ins, "({} == {})")

    def op_LogicalNotEqual(self, ins):
        self._map(ins, "({} != {})")

    def op_Any(self, ins):
        v = self.val(ins.ids()[0])
        self.define(ins.result, ["(" + " or ".join(v) + ")"])

    def op_All(self, ins):
        v = self.val(ins.ids()[0])
        self.define(ins.result, ["(" + " and ".join(v) + ")"])

    def op_IsNan(self, ins):
        self._map(ins, "G.isnan({})")

    def op_IsInf(self, ins):
        self._map(ins, "G.isinf({})")

    # conversions
    def op_ConvertFToS(self, ins):
        self._map(ins, "G.f2i({})")

    def op_ConvertFToU(self, ins):
        self._map(ins, "G.f2u({})")

    def op_ConvertSToF(self, ins):
        self._map(ins, "G.i2f({})")

    def op_ConvertUToF(self, ins):
        self._map(ins, "G.u2f({})")

    def op_Bitcast(self, ins):
        src = ins.ids()[0]
        a = self.m.type_of(src)
        b = self.m.types[ins.result_type]
        ka = a.elem.kind if a.kind == "vector" else a.kind
        kb = b.elem.kind if b.kind == "vector" else b.kind
        fn = {("float", "int"): "floatBitsToInt", ("float", "uint"): "floatBitsToUint",
              ("int", "float"): "intBitsToFloat", ("uint", "float"): "uintBitsToFloat",
              ("int", "uint"): "i2u", ("uint", "int"): "u2i"}.get((ka, kb))
        if fn is None:
            self.unsupported(f"a bitcast from {ka} to {kb}", ins)
        self._map(ins, f"G.{fn}({{}})")

    def op_SConvert(self, ins):
        self.define(ins.result, self.val(ins.ids()[0]))

    op_UConvert = op_SConvert
    op_FConvert = op_SConvert

    # matrices
    def _mat(self, t):
        c, r = t.count, t.elem.count
        return f"mat{c}" if c == r else f"mat{c}x{r}"

    def _call_tuple(self, ins, fn, *args):
        res = self.tmp("r")
        self.emit(f"{res} = G.{fn}({', '.join('(' + ', '.join(a) + ',)' for a in args)})")
        n = self.m.types[ins.result_type].size
        self.define(ins.result, [f"{res}[{k}]" for k in range(n)])

    def op_MatrixTimesVector(self, ins):
        m, v = ins.ids()[:2]
        mt = self.m.type_of(m)
        self._call_tuple(ins, f"{self._mat(mt)}_mul_vec{mt.count}", self.val(m), self.val(v))

    def op_VectorTimesMatrix(self, ins):
        v, m = ins.ids()[:2]
        mt = self.m.type_of(m)
        self._call_tuple(ins, f"vec{mt.elem.count}_mul_{self._mat(mt)}", self.val(v), self.val(m))

    def op_MatrixTimesMatrix(self, ins):
        a, b = ins.ids()[:2]
        self._call_tuple(ins, f"{self._mat(self.m.type_of(a))}_mul_{self._mat(self.m.type_of(b))}",
                         self.val(a), self.val(b))

    def op_MatrixTimesScalar(self, ins):
        m, s = ins.ids()[:2]
        sc = self.val(s)[0]
        self.define(ins.result, [f"({x} * {sc})" for x in self.val(m)])

    def op_OuterProduct(self, ins):
        a, b = ins.ids()[:2]
        t = self.m.types[ins.result_type]
        self._call_tuple(ins, f"outerProduct{_suffix(t)}", self.val(a), self.val(b))

    def op_Transpose(self, ins):
        m = ins.ids()[0]
        self._call_tuple(ins, f"transpose{_suffix(self.m.type_of(m))}", self.val(m))

    # calls
    def op_FunctionCall(self, ins):
        ids = ins.ids()
        fid, args = ids[0], ids[1:]
        callee = self.m.functions[fid]
        argv = []
        ptr_args = []
        for a, (pid, pt) in zip(args, callee.params):
            if pt.kind == "pointer":
                p = self.pointer(a)
                argv += self.load(p, ins)
                ptr_args.append(p)
            else:
                argv += self.val(a)
        res = self.tmp("c")
        self.emit(f"{res} = {self.fn_names[fid]}({', '.join(argv + ['U', 'UI', 'S', 'SI', 'T'])})")
        if fid in self.fn_discards:
            self.emit(f"if SI[{KILL_SLOT}]:")
            self.emit("    " + self._dummy_return())
        k = 0
        rt = callee.result_type
        if rt.kind != "void":
            n = rt.size
            self.define(ins.result, [f"{res}[{j}]" for j in range(n)])
            k = n
        for p in ptr_args:
            n = p.type.size
            self.store(p, [f"{res}[{j}]" for j in range(k, k + n)], ins)
            k += n

    # GLSL.std.450
    def op_ExtInst(self, ins):
        ops = ins.operands
        if ops[0][1] != self.m.ext_glsl:
            self.unsupported("extended instructions other than GLSL.std.450", ins)
        from .spirv import grammar
        name = grammar().glsl_std_450[ops[1][1]]
        args = [v for k, v in ops[2:] if k == "IdRef"]
        h = _STD450.get(name)
        if h is None:
            self.unsupported(f"the GLSL.std.450 instruction {name}", ins)
        h(self, ins, args)

    # textures (softgl.glsl.sampling); implicit level of detail needs quads
    def op_ImageSampleExplicitLod(self, ins):
        self._sample(ins, proj=False)

    def op_ImageSampleImplicitLod(self, ins):
        self._sample(ins, proj=False)

    def op_ImageSampleProjExplicitLod(self, ins):
        self._sample(ins, proj=True)

    def op_ImageSampleProjImplicitLod(self, ins):
        self._sample(ins, proj=True)

    def _image_operands(self, ins, start):
        ops = ins.operands
        mask = ops[start][1] if len(ops) > start else 0
        ids = [v for k, v in ops[start + 1:] if k == "IdRef"]
        got = {}
        k = 0
        for bit, name, n in ((0x1, "bias", 1), (0x2, "lod", 1), (0x4, "grad", 2),
                             (0x8, "offset", 1), (0x10, "offset", 1), (0x20, "offsets", 1),
                             (0x40, "sample", 1), (0x80, "minlod", 1)):
            if mask & bit:
                got[name] = ids[k:k + n]
                k += n
        if set(got) - {"bias", "lod", "grad", "offset"}:
            self.unsupported("image operands " + ", ".join(sorted(set(got) - {
                "bias", "lod", "grad", "offset"})), ins)
        return got

    def _tup(self, vid, n=None):
        v = self.val(vid)
        v = v if n is None else v[:n]
        return "(" + ", ".join(v) + ",)"

    def _sample(self, ins, proj):
        ops = ins.operands
        img = self.val(ops[0][1])[0]
        t = self.m.type_of(ops[0][1])
        cube = t.dim == 3
        opnd = self._image_operands(ins, 2)
        coord_id = ops[1][1]
        P = self._tup(coord_id, None if proj else (3 if cube else 2))
        off = "Offset" if "offset" in opnd else ""
        pj = "Proj" if proj else ""
        res = self.tmp("x")
        if cube and (proj or off):
            self.unsupported("projective or offset lookups of a samplerCube", ins)
        if "lod" in opnd:
            lod = self.val(opnd["lod"][0])[0]
            if cube:
                call = f"G.textureLodCube({img}, {P}, {lod})"
            else:
                extra = f", {self._tup(opnd['offset'][0])}" if off else ""
                call = f"G.texture{pj}Lod{off}({img}, {P}, {lod}{extra})"
        elif "grad" in opnd:
            n = 3 if cube else 2
            dx, dy = (self._tup(g, n) for g in opnd["grad"])
            if cube:
                call = f"G.textureGradCube({img}, {P}, {dx}, {dy})"
            else:
                extra = f", {self._tup(opnd['offset'][0])}" if off else ""
                call = f"G.texture{pj}Grad{off}({img}, {P}, {dx}, {dy}{extra})"
        else:
            # implicit LOD: exact only where the level of detail cannot matter
            self.emit(f"R.check_implicit_lod({img})")
            if cube:
                call = f"G.textureCube({img}, {P})"
            elif proj or off:
                extra = f", {self._tup(opnd['offset'][0])}" if off else ""
                call = f"G.texture{pj}{off}({img}, {P}{extra})"
            else:
                call = f"G.texture({img}, {P})"
        self.emit(f"{res} = {call}")
        self.define(ins.result, [f"{res}[{k}]" for k in range(4)])

    def op_SampledImage(self, ins):
        self.values[ins.result] = self.val(ins.ids()[0])

    def op_Image(self, ins):
        self.values[ins.result] = self.val(ins.ids()[0])

    def op_ImageFetch(self, ins):
        ops = ins.operands
        img = self.val(ops[0][1])[0]
        opnd = self._image_operands(ins, 2)
        lod = self.val(opnd["lod"][0])[0] if "lod" in opnd else "np.int32(0)"
        res = self.tmp("x")
        P = self._tup(ops[1][1])
        if "offset" in opnd:
            self.emit(f"{res} = G.texelFetchOffset({img}, {P}, {lod}, "
                      f"{self._tup(opnd['offset'][0])})")
        else:
            self.emit(f"{res} = G.texelFetch({img}, {P}, {lod})")
        self.define(ins.result, [f"{res}[{k}]" for k in range(4)])

    def op_ImageQuerySizeLod(self, ins):
        img, lod = ins.ids()[:2]
        t = self.m.type_of(img)
        fn = "textureSizeCube" if t.dim == 3 else "textureSize"
        res = self.tmp("x")
        self.emit(f"{res} = G.{fn}({self.val(img)[0]}, {self.val(lod)[0]})")
        self.define(ins.result, [f"{res}[0]", f"{res}[1]"])

    def op_ImageQueryLevels(self, ins):
        img = ins.ids()[0]
        self.define(ins.result, [f"np.int32({self.val(img)[0]}.n_levels)"])

    def op_DPdx(self, ins):
        # one pixel at a time has no neighbours: the SoA backend runs quads
        # (codegen_soa); here the program compiles, and raises if it gets here
        name = {"DPdx": "dFdx", "DPdy": "dFdy", "Fwidth": "fwidth"}.get(ins.op[2:], ins.op[2:])
        self.emit(f"if SI[{BUDGET_SLOT}] >= 0:")
        self.emit(f"    raise ValueError(\"{self.filename}:{self.line}: {name} needs 2x2 quads: "
                  f"compile with backend='soa'\")")
        t = self.m.types[ins.result_type]
        self.define(ins.result, [_zero(k) for k in t.flat()])

    op_DPdy = op_DPdx
    op_Fwidth = op_DPdx
    op_DPdxFine = op_DPdx
    op_DPdyFine = op_DPdx
    op_DPdxCoarse = op_DPdx
    op_DPdyCoarse = op_DPdx
    op_FwidthFine = op_DPdx
    op_FwidthCoarse = op_DPdx


def _suffix(t: Type):
    c, r = t.count, t.elem.count
    return f"{c}" if c == r else f"{c}x{r}"


def _zero(kind):
    return {"float": "np.float32(0.0)", "int": "np.int32(0)", "uint": "np.uint32(0)",
            "bool": "False"}[kind]


def _walk(t: Type, literals):
    lo = 0
    for k in literals:
        if t.kind == "struct":
            for mt in t.members[:k]:
                lo += mt.size
            t = t.members[k]
        else:
            lo += k * t.elem.size
            t = t.elem
    return lo, t


_GL_NAMES = {"FragCoord": "gl_FragCoord", "FrontFacing": "gl_FrontFacing",
             "PointCoord": "gl_PointCoord", "VertexId": "gl_VertexID",
             "VertexIndex": "gl_VertexID", "InstanceId": "gl_InstanceID",
             "InstanceIndex": "gl_InstanceID", "Position": "gl_Position",
             "FragDepth": "gl_FragDepth", "PointSize": "gl_PointSize"}


def _builtin_name(b):
    """The GLSL name of a SPIR-V BuiltIn decoration value (from the grammar)."""
    from .spirv import grammar

    spv = grammar().enum_params["BuiltIn"].get(b, (f"builtin{b}", []))[0]
    return _GL_NAMES.get(spv, spv)


# GLSL.std.450 -> softgl.glsl: component-wise ones per scalar, the rest by width
def _cw(fn):
    return lambda self, ins, args: self._map_ids(ins, args, f"G.{fn}(" +
                                                 ", ".join("{}" for _ in args) + ")")


def _geo(fn, tuple_args=None):
    def h(self, ins, args):
        vals = [self.val(a) for a in args]
        n = len(vals[0])
        parts = []
        for k, v in enumerate(vals):
            if tuple_args is not None and k not in tuple_args:
                parts.append(v[0])
            else:
                parts.append(f"({', '.join(v)},)" if n > 1 else v[0])
        rn = self.m.types[ins.result_type].size
        res = self.tmp("g")
        self.emit(f"{res} = G.{fn}{n}({', '.join(parts)})")
        if rn == 1 and (fn in ("length", "distance") or n == 1):
            self.define(ins.result, [res])
        else:
            self.define(ins.result, [f"{res}[{k}]" for k in range(rn)])
    return h


def _map_ids(self, ins, ids, fmt):
    vals = [self.val(i) for i in ids]
    n = max(len(v) for v in vals)
    vals = [v * n if len(v) == 1 else v for v in vals]
    self.define(ins.result, [fmt.format(*[v[k] for v in vals]) for k in range(n)])


CodeGen._map_ids = _map_ids


def _by_kind(f_name, i_name, u_name):
    def h(self, ins, args):
        t = self.m.types[ins.result_type]
        k = t.elem.kind if t.kind == "vector" else t.kind
        fn = {"float": f_name, "int": i_name, "uint": u_name}[k]
        self._map_ids(ins, args, f"G.{fn}(" + ", ".join("{}" for _ in args) + ")")
    return h


def _modf_struct(self, ins, args):
    v = self.val(args[0])
    fr, wh = [], []
    for x in v:
        r = self.tmp("m")
        self.emit(f"{r} = G.modf({x})")
        fr.append(f"{r}[0]")
        wh.append(f"{r}[1]")
    self.define(ins.result, fr + wh)


def _modf_ptr(self, ins, args):
    v = self.val(args[0])
    fr, wh = [], []
    for x in v:
        r = self.tmp("m")
        self.emit(f"{r} = G.modf({x})")
        fr.append(f"{r}[0]")
        wh.append(f"{r}[1]")
    self.store(self.pointer(args[1]), wh, ins)
    self.define(ins.result, fr)


def _mat_fn(prefix):
    def h(self, ins, args):
        t = self.m.type_of(args[0])
        self._call_tuple(ins, f"{prefix}{t.count}", self.val(args[0]))
    return h


def _pack(fn):
    def h(self, ins, args):
        self.define(ins.result, [f"G.{fn}(({', '.join(self.val(args[0]))},))"])
    return h


def _unpack(fn):
    def h(self, ins, args):
        res = self.tmp("u")
        self.emit(f"{res} = G.{fn}({self.val(args[0])[0]})")
        self.define(ins.result, [f"{res}[0]", f"{res}[1]"])
    return h


def _det(self, ins, args):
    t = self.m.type_of(args[0])
    self.define(ins.result, [f"G.determinant{t.count}(({', '.join(self.val(args[0]))},))"])


_STD450 = {
    "Round": _cw("round"), "RoundEven": _cw("roundEven"), "Trunc": _cw("trunc"),
    "FAbs": _cw("abs"), "SAbs": _cw("iabs"), "FSign": _cw("sign"), "SSign": _cw("isign"),
    "Floor": _cw("floor"), "Ceil": _cw("ceil"), "Fract": _cw("fract"),
    "Radians": _cw("radians"), "Degrees": _cw("degrees"), "Sin": _cw("sin"), "Cos": _cw("cos"),
    "Tan": _cw("tan"), "Asin": _cw("asin"), "Acos": _cw("acos"), "Atan": _cw("atan"),
    "Sinh": _cw("sinh"), "Cosh": _cw("cosh"), "Tanh": _cw("tanh"), "Asinh": _cw("asinh"),
    "Acosh": _cw("acosh"), "Atanh": _cw("atanh"), "Atan2": _cw("atan2"), "Pow": _cw("pow"),
    "Exp": _cw("exp"), "Log": _cw("log"), "Exp2": _cw("exp2"), "Log2": _cw("log2"),
    "Sqrt": _cw("sqrt"), "InverseSqrt": _cw("inversesqrt"),
    "FMin": _cw("min"), "UMin": _cw("umin"), "SMin": _cw("imin"),
    "FMax": _cw("max"), "UMax": _cw("umax"), "SMax": _cw("imax"),
    "FClamp": _cw("clamp"), "UClamp": _cw("uclamp"), "SClamp": _cw("iclamp"),
    "FMix": _cw("mix"), "Step": _cw("step"), "SmoothStep": _cw("smoothstep"),
    "NMin": _cw("min"), "NMax": _cw("max"), "NClamp": _cw("clamp"),
    "Length": _geo("length"), "Distance": _geo("distance"), "Normalize": _geo("normalize"),
    "FaceForward": _geo("faceforward"), "Reflect": _geo("reflect"),
    "Refract": _geo("refract", tuple_args=(0, 1)),
    "Cross": lambda self, ins, args: self._call_tuple(ins, "cross3", *[self.val(a) for a in args]),
    "Determinant": _det, "MatrixInverse": _mat_fn("inverse"),
    "ModfStruct": _modf_struct, "Modf": _modf_ptr,
    "PackSnorm2x16": _pack("packSnorm2x16"), "PackUnorm2x16": _pack("packUnorm2x16"),
    "PackHalf2x16": _pack("packHalf2x16"), "UnpackSnorm2x16": _unpack("unpackSnorm2x16"),
    "UnpackUnorm2x16": _unpack("unpackUnorm2x16"), "UnpackHalf2x16": _unpack("unpackHalf2x16"),
}
