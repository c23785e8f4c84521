"""SPIR-V to structure-of-arrays Python: one call shades a chunk of pixels, lane by lane.

The scalar backend (:mod:`.codegen`) runs the shader once per pixel; this
one runs it once per *chunk* of ``lanes`` pixels, the way llvmpipe does
(``compile_glsl(src, backend="soa")``):

* **Lanes.** A chunk is ``lanes // 4`` 2x2 quads side by side: lane ``l``
  is the pixel ``(cx + 2 (l >> 2) + (l & 1), 2 p + ((l >> 1) & 1))`` in GL
  window coordinates, so the quad a later step needs for ``dFdx`` /
  ``dFdy`` is four consecutive lanes (``l ^ 1``, ``l ^ 2`` the neighbours).
  16 lanes (8 x 2 pixels) is two AVX2 vectors per slot and keeps divergent
  chunks small (the measured choice: benchmarks/README.md).  Pixels
  outside the target (odd sizes) are lanes that compute but are never
  written and never keep a loop running.
* **Uniform and varying values.** Every SSA value component is either
  *uniform* (the same in every active lane: constants, uniforms and what
  only they compute, the counter of a loop every lane runs alike) and a
  plain Python local computed once per chunk, or *varying* and computed
  per lane.  Uniforms are read once at the kernel's entry, so LLVM hoists
  what they compute out of the shader's loops (the aurora's
  ``rot(u_time * spd)`` runs once per chunk, not once per octave per pixel).
* **Lane loops.** Consecutive varying instructions of a block form one
  ``for l in range(n)`` loop (a *region*) whose values are loop locals;
  only values used in another region go through the per-thread workspace
  ``W`` (float32) / ``WI`` (int32, also ``uint`` bits, ``bool`` and masks),
  one slot of ``lanes`` elements per scalar at a constant offset, so the
  loop vectoriser sees independent unit-stride streams with no alias
  checks.  ``n`` is opaque to LLVM (:func:`opaque`): a loop with a known
  trip count of 16 is fully unrolled and, Numba running no SLP vectoriser,
  stays scalar.  Variables a region stores are kept in registers until the
  region ends and stored once then (not at all for the variables of an
  inlined call that has returned); copies of immutable names are not emitted.
* **Masks.** Control flow whose condition is uniform is Python control
  flow, as in the scalar backend.  A varying condition splits the current
  execution mask; an arm runs only if a lane takes it (:func:`any_lane`),
  except small arms (at most :data:`IF_CONVERT` instructions, no loops),
  which run under their mask in the same lane loop; phis merge by masked
  stores; loops with varying exits run while a lane is still in them,
  ``break`` / ``continue`` / ``return`` clear lanes from the loop,
  iteration and function masks, a ``break`` out of a ``switch`` from the
  switch's mask; ``discard`` clears the lane from ``ALIVE`` (the chunk
  returns once no lane is alive).  Stores under a partial mask are masked
  (``W[i] = v if m else W[i]``); a variable stored under a partial mask or
  with a varying value is varying.  Which values, variables, phis, loops
  and switches are varying is found by generating the code again until the
  classification stops changing (it only grows).
* **Calls** are inlined, each with its own frame (values, variables,
  return mask); ``in``/``out``/``inout`` parameters are copied in and out,
  GLSL's calling convention, as in the scalar backend.

What vectorises (checked in the assembly, ``tests/compiler/test_soa.py``):
the lane loops' float and integer arithmetic, comparisons, selects and
masks, and the :mod:`softgl.glsl` kernels that inline to them (``fract``,
``floor``, ``abs``, ``clamp``, ``mix``: the aurora's noise loop is packed
code).
C library calls (``sinf``, ``powf``, ``exp2f`` in ``"exact"``) do not
vectorise: LLVM scalarises them inside the vectorised loop (one call per
lane, the arithmetic around them packed).  Per lane gathers and scatters (an array indexed by a varying
index) and the texture lookups are per lane code.

Precision: ``"exact"`` (the default) calls the same :mod:`softgl.glsl`
kernels with the same float32 expressions as the scalar backend, so each
lane is bit for bit the scalar backend's pixel (the corpus, the aurora,
a shader diverging in every construct and one breaking out of ``switch``
cases in every way are compared bit for bit in the tests).  ``"fast"`` maps ``sin``, ``cos``, ``exp``,
``exp2``, ``log``, ``log2`` and ``pow`` to the inline polynomials of
:mod:`softgl.glsl.fastmath` (their error bounds are in that module), which
vectorise; both are compared with llvmpipe in ``tests/compiler/test_soa.py``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np
from llvmlite import ir
from numba import config as _numba_config
from numba.core import types
from numba.extending import intrinsic

from .._jit import kernel
from .codegen import CodeGen, Layout, _class_counts, _cls, _ident, _literal, _zero
from .module import INPUT, OUTPUT, PRIVATE, Function, Type, Unsupported

#: Lanes per chunk: 4 quads of 2x2 pixels (8 columns, 2 rows).
LANES = 16
PRECISIONS = ("exact", "fast")
#: A varying selection whose arms have at most this many instructions (no
#: loops, no control flow in calls) runs both arms under their masks in the
#: current lane loop instead of testing whether any lane takes each.
IF_CONVERT = 24
ALIVE = 0                        # WI slot: lanes on the target and not discarded

# ------------------------------------------------------------------ runtime


@intrinsic
def _opaque_intrinsic(typingctx, x):
    if x != types.int64:
        return None

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.IntType(64), [ir.IntType(64)])
        return builder.asm(fnty, "", "=r,0", [args[0]], side_effect=False)

    return types.int64(types.int64), codegen


if _numba_config.DISABLE_JIT:
    def opaque(x):
        """The lane count, as is (pure-Python mode)."""
        return x
else:
    @kernel(inline="always")
    def opaque(x):
        """``x`` through an empty inline-assembly statement: a value LLVM cannot fold.

        The lane loops run ``range(n)`` with ``n`` from here, so LLVM vectorises
        them instead of unrolling a known trip count into scalar code.
        """
        return _opaque_intrinsic(np.int64(x))


@kernel(inline="always")
def any_lane(WI, off, n):
    """Whether any of the ``n`` mask lanes at ``WI[off:off + n]`` is set."""
    for k in range(n):
        if WI[off + k] != 0:
            return True
    return False


# ------------------------------------------------------------------ records

@dataclass(eq=False)
class _Var:
    """A variable instance: Python locals, scratch-array scalars, or lane slots."""

    key: tuple
    type: Type
    mode: str                     # "reg" | "arr" | "lane" | "U"
    scope: str = "local"          # "local" (its frame) or "global"
    names: list = None
    base_f: int = 0
    base_i: int = 0


@dataclass(eq=False)
class _Ptr:
    var: _Var
    type: Type
    flat: int = 0
    off_f: int = 0
    off_i: int = 0
    dyn: list = field(default_factory=list)      # (index name, stride_f, stride_i)


@dataclass(eq=False)
class _Name:
    """What the generator knows of a Python name it defined."""

    lane: bool
    region: object = None
    kind: str = "float"
    vkey: tuple = None
    loops: tuple = ()             # divergent loops it was defined in
    mask: int = ALIVE             # the execution mask when it was defined
    slot: int = None
    masked: bool = False          # escapes a divergent loop: its spill is masked
    ssa: bool = False             # assigned once: a copy of it can be the name itself
    orig: str = None              # a reload's name: the value it reloads


class _Region:
    """One lane loop: preloads of values from earlier regions, then the body."""

    def __init__(self, indent, number):
        self.indent = indent
        self.number = number      # its loop variable is l<number>, its reloads <name>_r<number>
        self.pre = []
        self.lines = []
        self.spills = {}          # line index -> names defined by that line
        self.preloaded = {}       # name -> the name of its reload in this loop
        # lane-variable slots stored in this loop and not yet written to the
        # workspace: ("W" | "WI", slot) -> (name holding the value, kind)
        self.pending = {}


@dataclass(eq=False)
class _Loop:
    key: tuple
    mode: str                     # "uni" (Python control) or "div" (masks)
    header: int
    merge: int
    cont: int
    flag: str = None              # uni: the break flag
    lm: int = None                # div: lanes still in the loop
    bm: int = None                # div: lanes that did not continue in this iteration
    frame: object = None


@dataclass(eq=False)
class _Frame:
    key: tuple
    fid: int
    f: Function
    entry_mask: int
    values: dict = field(default_factory=dict)
    pointers: dict = field(default_factory=dict)
    vars: dict = field(default_factory=dict)
    fdiv: bool = False            # the mask may be narrower than at the frame's entry
    ret: _Var = None
    rt: int = None                # lanes that returned (divergent returns)
    done: str = None              # set by a uniform return inside a construct
    conv_returns: int = 0
    depth: int = 0                # constructs open in this frame
    loops: list = field(default_factory=list)
    switches: list = field(default_factory=list)
    prefix: str = ""
    tex: dict = field(default_factory=dict)      # sampler parameter -> index in T


_IDENT = re.compile(r"[A-Za-z_]\w*")
_IMMUTABLE = re.compile(r"^(K\d+_\d+|True|False|np\.(float32|int32|uint32)\([-+0-9.e]+\))$")
_LANE_VAR = re.compile(r"\bl\b")
_ASSIGN = re.compile(r"^([A-Za-z_]\w*) = ")

_FAST = {"Sin": "FM.sin", "Cos": "FM.cos", "Exp2": "FM.exp2", "Log2": "FM.log2",
         "Pow": "FM.pow", "Exp": "FM.exp"}


class SoACodeGen(CodeGen):
    """Translate one fragment module into a chunk kernel and its row driver."""

    def __init__(self, m, filename, *, lanes=LANES, precision="exact"):
        if lanes < 4 or lanes % 4:
            raise ValueError(f"lanes must be a positive multiple of 4, got {lanes}")
        if precision not in PRECISIONS:
            raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
        super().__init__(m, filename)
        self.L = lanes
        self.precision = precision
        # classification found so far (grows monotonically over passes)
        self.st_varying = set()      # variable / phi / return keys stored varying
        self.st_div_loops = set()    # loops with varying exits or continues
        self.st_forced = set()       # uniform values used outside a divergent loop
        self.st_rt = set()           # frames with divergent returns
        self.st_div_switches = set() # uniform switches left by some lanes only
        self.passes = 0
        self.dyn_cache = {}

    # ------------------------------------------------------------ generation
    def generate(self):
        """The chunk kernel ``soa_shade`` (text); ``driver()`` gives ``render_rows``."""
        for _ in range(50):
            self.changed = False
            self.passes += 1
            body = self._generate_once()
            if not self.changed:
                break
        else:  # pragma: no cover - the classification only grows
            raise Unsupported(f"{self.filename}: the SoA classification did not settle")
        head = ["# SoA chunk kernel generated by softgl.compiler.codegen_soa from "
                f"{self.filename}; do not edit.",
                "import numpy as np",
                "import softgl.glsl as G",
                "from softgl.glsl import fastmath as FM",
                "from softgl._jit import kernel",
                "from softgl.compiler import runtime as R",
                "from softgl.compiler import codegen_soa as RS",
                ""]
        return "\n".join(head + self.const_lines + [""] + body) + "\n"

    def _generate_once(self):
        self.out = []
        self.region = None
        self.region_pos = None
        self.indent = 1
        self.names = {}
        self.nw = 0
        self.nwi = 1                 # WI slot 0: ALIVE
        self.uscr = Layout()
        self._tmp = 0
        self.frames = []
        self.loop_stack = []
        self.exit_count = 0
        self.kill_count = 0
        self.nframes = 0
        self.nregions = 0
        self.div_return = False
        self.mcur = ALIVE
        self.line = None
        self.fc_slot = None
        self.ff_slot = None
        self.gvars = {}
        self.uniform_loads = {}
        self.uniform_names = set()
        self._globals()
        main = self.m.functions[self.m.entry]
        frame = _Frame((), self.m.entry, main, ALIVE, prefix="m_")
        self._frame_body(frame, [], [])
        self.flush()
        lines = ["@kernel",
                 "def soa_shade(n, W, WI, U, UI, S, SI, T, budget):",
                 f'    """The chunk kernel of {self.filename}: {self.L} lanes (4 per 2x2 quad)."""']
        lines += [f"    {name} = {raw}" for raw, name in self.uniform_loads.items()]
        lines += self._render(self.out)
        lines.append("    return 0")
        self._shade_lines = lines
        return lines

    def _render(self, items):
        out = []
        for it in items:
            if isinstance(it, _Region):
                if not it.lines and not it.pre:
                    continue
                self._check_region(it)
                pad = "    " * it.indent
                # one loop variable and one name per definition: Numba's SSA
                # reconstruction is quadratic in names assigned more than once
                lv = f"l{it.number}"
                body = list(it.pre)
                for k, ln in enumerate(it.lines):
                    body.append(ln)
                    for name in it.spills.get(k, ()):
                        info = self.names[name]
                        if info.slot is not None:
                            body.append(self._spill_line(name, info))
                out.append(f"{pad}for {lv} in range(n):")
                for ln in body:
                    out.append(f"{pad}    {_LANE_VAR.sub(lv, ln)}")
                if not it.lines:
                    out.append(f"{pad}    pass")
            else:
                ind, text = it
                out.append("    " * ind + text)
        return out

    def _check_region(self, r):
        """Every lane value a lane loop reads is defined or preloaded in that loop."""
        known = set(r.preloaded.values()) | {"l"}
        for ln in r.lines:
            m = _ASSIGN.match(ln)
            rhs = ln[m.end():] if m else ln
            for ident in _IDENT.findall(rhs):
                info = self.names.get(ident)
                if info is not None and info.lane and ident not in known:
                    raise AssertionError(f"{self.filename}: lane value {ident} read in a lane "
                                         f"loop that neither defines nor loads it: {ln}")
            if m:
                known.add(m.group(1))

    # ------------------------------------------------------------ emission
    def _is_lane_text(self, text):
        for ident in _IDENT.findall(text):
            if ident == "l":
                return True
            info = self.names.get(ident)
            if info is not None and info.lane:
                return True
        return False

    def _open_region(self):
        if self.region is None or self.region.indent != self.indent:
            self.flush()
            self.nregions += 1
            self.region = _Region(self.indent, self.nregions)
            self.region_pos = len(self.out)
            self.out.append(self.region)
        return self.region

    def flush(self):
        """Close the open lane loop (its variable stores written): what comes next runs after it."""
        r = self.region
        if r is not None:
            self._write_back(r, list(r.pending))
        self.region = None
        self.region_pos = None

    def _write_back(self, r, keys):
        for key in keys:
            name, kind = r.pending.pop(key)
            arr, slot = key
            r.lines.append(f"{arr}[{slot * self.L} + l] = {self._store_conv(kind, name)}")

    @staticmethod
    def _var_keys(var):
        if var is None or var.mode != "lane":
            return []
        nf, ni = _class_counts(var.type)
        return [("W", var.base_f + k) for k in range(nf)] + \
            [("WI", var.base_i + k) for k in range(ni)]

    def chunk(self, text):
        """A chunk-level line, in order after every lane loop closed so far."""
        self.flush()
        self.out.append((self.indent, text))

    def lane(self, text):
        r = self._open_region()
        r.lines.append(text)
        m = _ASSIGN.match(text)
        if m:
            name = m.group(1)
            info = self.names.get(name)
            if info is None or not info.lane:
                self.names[name] = _Name(True, r)
            else:
                info.region = r
        return len(r.lines) - 1

    def emit(self, text):
        """A line from an instruction: into the lane loop if it reads a lane value."""
        if self._is_lane_text(text):
            self.lane(text)
            return
        m = _ASSIGN.match(text)
        if m and m.group(1) in self.names:
            del self.names[m.group(1)]
        # uniform: before the open lane loop (it reads nothing the loop writes)
        if self.region is not None and self.region.indent == self.indent:
            self.out.insert(self.region_pos, (self.indent, text))
            self.region_pos += 1
        else:
            self.out.append((self.indent, text))

    def tmp(self, hint="t"):
        self._tmp += 1
        return f"_{hint}{self._tmp}"

    def _mark(self, s, key):
        if key not in s:
            s.add(key)
            self.changed = True

    # ------------------------------------------------------------ values
    @property
    def frame(self):
        return self.frames[-1]

    @property
    def values(self):
        return self.frame.values

    @property
    def pointers(self):
        return self.frame.pointers

    def _div_loops_now(self):
        return tuple(lp.key for lp in self.loop_stack if lp.mode == "div")

    def define(self, vid, exprs, hint=None):
        fr = self.frame
        base = hint or _ident(self.m.names.get(vid, "v"))
        names = [f"{fr.prefix}{base}{vid}_{k}" for k in range(len(exprs))]
        try:
            kinds = self.m.type_of(vid).flat()
        except (KeyError, Unsupported):
            kinds = ["float"] * len(exprs)
        if len(kinds) != len(exprs):
            kinds = (kinds * len(exprs))[:len(exprs)]
        vkey = (fr.key, vid)
        forced = vkey in self.st_forced
        names = [self._def_name(n, e, kd, vkey, force_lane=forced)
                 for n, e, kd in zip(names, exprs, kinds)]
        fr.values[vid] = names
        return names

    def _ssa_ref(self, e):
        """The immutable name (or literal) ``e`` is, or None: a copy of it need not be made."""
        if _IMMUTABLE.match(e) or e in self.uniform_names:
            return e
        info = self.names.get(e)
        if info is None or not info.ssa:
            return None
        return info.orig or e

    def _def_name(self, name, expr, kind, vkey=None, force_lane=False):
        """Bind ``name`` to ``expr`` (in a lane loop if it reads lanes); returns the name to use,
        which is the name ``expr`` already is when it is an immutable one."""
        ref = self._ssa_ref(expr)
        if ref is not None:
            info = self.names.get(ref)
            if not force_lane or (info is not None and info.lane):
                return ref
        text = f"{name} = {expr}"
        if force_lane or self._is_lane_text(expr):
            idx = self.lane(text)
            info = _Name(True, self.region, kind, vkey, self._div_loops_now(), self.mcur,
                         ssa=True)
            self.names[name] = info
            self.region.spills.setdefault(idx, []).append(name)
        else:
            self.emit(text)
            self.names[name] = _Name(False, None, kind, vkey, self._div_loops_now(), self.mcur,
                                     ssa=True)
        return name

    def val(self, vid):
        if vid in self.consts:
            return self.consts[vid]
        v = self.values.get(vid)
        if v is None:
            raise Unsupported(f"value %{vid} used before it is defined")
        return [self._use(n) for n in v]

    def _use(self, name):
        info = self.names.get(name)
        if info is None:
            return name
        if info.loops:
            live = {lp.key for lp in self.loop_stack}
            if any(k not in live for k in info.loops):
                if not info.lane:
                    if info.vkey is not None:
                        self._mark(self.st_forced, info.vkey)
                else:
                    info.masked = True
        if info.lane:
            r = self._open_region()
            if info.region is r:
                return name
            alias = r.preloaded.get(name)
            if alias is None:
                if info.slot is None:
                    if _cls(info.kind) == "f":
                        info.slot = self.nw
                        self.nw += 1
                    else:
                        info.slot = self.nwi
                        self.nwi += 1
                alias = f"{name}_r{r.number}"
                r.pre.append(f"{alias} = {self._slot_load(info.kind, info.slot)}")
                r.preloaded[name] = alias
                self.names[alias] = _Name(True, r, info.kind, ssa=True, orig=name)
            return alias
        return name

    # slots: element slot * L + l
    def _wi(self, slot):
        return f"WI[{slot * self.L} + l]"

    def _slot_load(self, kind, slot, dyn=None):
        if _cls(kind) == "f":
            return f"W[{self._lane_index(slot, dyn)}]"
        raw = f"WI[{self._lane_index(slot, dyn)}]"
        if kind == "uint":
            return f"np.uint32({raw})"
        if kind == "bool":
            return f"({raw} != 0)"
        return raw

    def _lane_index(self, slot, dyn=None):
        if not dyn:
            return f"{slot * self.L} + l"
        return f"({slot} + {' + '.join(dyn)}) * {self.L} + l"

    def _store_conv(self, kind, e):
        if kind == "bool":
            return f"(1 if {e} else 0)"
        if kind == "uint":
            return f"G.u2i({e})"
        if kind == "int":
            return f"np.int32({e})"
        return e

    def _spill_line(self, name, info):
        arr = "W" if _cls(info.kind) == "f" else "WI"
        dst = f"{arr}[{info.slot * self.L} + l]"
        v = self._store_conv(info.kind, name)
        if info.masked:
            return f"{dst} = {v} if WI[{info.mask * self.L} + l] != 0 else {dst}"
        return f"{dst} = {v}"

    # ------------------------------------------------------------ masks
    def _new_mask(self):
        s = self.nwi
        self.nwi += 1
        return s

    def _mask_ref(self, m):
        return f"WI[{m * self.L} + l]"

    def _if_any(self, m, negate=False):
        """``if`` (``not``) any lane of mask slot ``m`` is set.

        (A separate early-exit pass, not an OR reduction inside the lane loop
        that computes the mask: that reduction keeps the loop from vectorising.)
        """
        self.chunk(f"if {'not ' if negate else ''}RS.any_lane(WI, {m * self.L}, n):")

    def _active_terms(self):
        """Mask slots (and negated ones) every active lane must be in, here."""
        pos, neg = [ALIVE], []
        fr = self.frame
        if fr.rt is not None:
            neg.append(fr.rt)
        if fr.loops and fr.loops[-1].mode == "div":
            lp = fr.loops[-1]
            pos += [lp.lm] + ([lp.bm] if lp.bm is not None else [])
        if fr.switches and fr.switches[-1]["mode"] == "div":
            neg.append(fr.switches[-1]["out"])
        return pos, neg

    def _recompute_mask(self, base):
        """A new current mask: ``base`` and every active-lane condition."""
        pos, neg = self._active_terms()
        m = self._new_mask()
        terms = [self._mask_ref(base)] + [self._mask_ref(p) for p in pos if p != base] + \
            [f"({self._mask_ref(q)} ^ 1)" for q in neg]
        self.lane(f"{self._mask_ref(m)} = {' & '.join(terms)}")
        return m

    def _gdiv(self):
        return any(fr.fdiv for fr in self.frames)

    # ------------------------------------------------------------ variables
    def _globals(self):
        m = self.m
        for vid, (t, storage, init) in sorted(m.globals.items()):
            if vid in self.texture_index:
                continue
            slot = self.slots.get(vid)
            if slot is None:
                continue
            if slot.arrays[0] == "U":
                self.gvars[vid] = _Var(("g", vid), t, "U", "global", base_f=slot.base_f,
                                       base_i=slot.base_i)
                continue
            name = m.names.get(vid, f"g{vid}")
            dec = m.decorations.get(vid, {})
            lane = storage in (INPUT, OUTPUT)
            var = self._new_var(("g", vid), t, dynamic=self._global_dynamic(vid),
                                scope="global", name=name, force_lane=lane)
            self.gvars[vid] = var
            if storage == INPUT:
                b = dec.get("BuiltIn")
                if b and b[0] == 15:
                    self.fc_slot = var.base_f
                elif b and b[0] == 17:
                    self.ff_slot = var.base_i
            if storage in (PRIVATE, OUTPUT):
                kinds = t.flat()
                vals = m.constants[init][1] if init is not None else [0] * len(kinds)
                exprs = [_literal(kd, v) if kd != "uint" else f"np.uint32({int(v)})"
                         for kd, v in zip(kinds, vals)]
                self.store(_Ptr(var, t), exprs, None, init=True)
        self.flush()

    def _global_dynamic(self, vid):
        for f in self.m.functions.values():
            if vid in self._dyn(f):
                return True
        return False

    def _dyn(self, f):
        d = self.dyn_cache.get(f.id)
        if d is None:
            d = self.dyn_cache[f.id] = self._dynamic_bases(f)
        return d

    def _new_var(self, key, t, *, dynamic, scope, name, force_lane=False):
        if force_lane or key in self.st_varying:
            nf, ni = _class_counts(t)
            v = _Var(key, t, "lane", scope, base_f=self.nw, base_i=self.nwi)
            self.nw += nf
            self.nwi += ni
            return v
        if dynamic:
            bf, bi = self.uscr.alloc(t)
            return _Var(key, t, "arr", scope, base_f=bf, base_i=bi)
        pref = self.frame.prefix if self.frames else "g_"
        base = _ident(name)
        names = [f"{pref}{base}{key[-1]}_{k}" for k in range(t.size)]
        return _Var(key, t, "reg", scope, names=names)

    def pointer(self, vid):
        p = self.pointers.get(vid)
        if p is not None:
            return p
        var = self.frame.vars.get(vid) or self.gvars.get(vid)
        if var is None:
            raise Unsupported(f"%{vid} is not a pointer softgl knows")
        p = _Ptr(var, var.type)
        self.pointers[vid] = p
        return p

    def access(self, base: _Ptr, indices, ins):
        p = _Ptr(base.var, base.type, base.flat, base.off_f, base.off_i, list(base.dyn))
        return self._follow(p, indices, ins)

    def _dynamic_index(self, p, idx, count, f, i, ins):
        if p.var.mode == "reg":
            self.unsupported("a run-time index into a register variable", ins)
        e = self.val(idx)[0]
        # clamped, as the scalar backend: one lane-wise temporary
        name = self._def_name(self.tmp("ix"), f"min(max(np.int64({e}), 0), {count - 1})", "int")
        p.dyn.append((name, f, i))

    def _ptr_index(self, p, cls, base, k):
        off = p.off_f if cls == "f" else p.off_i
        parts = [str(base + off + k)]
        dyn = []
        for name, sf, si in p.dyn:
            s = sf if cls == "f" else si
            if s:
                dyn.append(f"{self._use(name)} * {s}")
        return parts[0], dyn

    def load(self, p: _Ptr, ins):
        var = p.var
        kinds = p.type.flat()
        if var.mode == "reg":
            return var.names[p.flat:p.flat + len(kinds)]
        if var.mode == "lane" and p.dyn and self.region is not None and \
                self.region.indent == self.indent:
            r = self.region
            self._write_back(r, [k for k in self._var_keys(var) if k in r.pending])
        out = []
        kf = ki = 0
        for kind in kinds:
            cls = _cls(kind)
            if cls == "f":
                base, dyn = self._ptr_index(p, "f", var.base_f, kf)
                kf += 1
            else:
                base, dyn = self._ptr_index(p, "i", var.base_i, ki)
                ki += 1
            if var.mode == "lane":
                r = self.region if self.region is not None and \
                    self.region.indent == self.indent else None
                key = ("W" if cls == "f" else "WI", int(base))
                if not dyn and r is not None and key in r.pending:
                    out.append(r.pending[key][0])
                else:
                    out.append(self._slot_load(kind, int(base), dyn))
                continue
            arr = {"U": ("U", "UI"), "arr": ("S", "SI")}[var.mode][0 if cls == "f" else 1]
            raw = f"{arr}[{' + '.join([base] + dyn)}]"
            if var.mode == "U" and not dyn:
                # read once at the kernel's entry: a value LLVM knows no store changes
                # (so what is computed from it can leave the loops)
                raw = self.uniform_loads.setdefault(raw, f"{arr.lower()}_{base}")
                self.uniform_names.add(raw)
            if kind == "uint":
                raw = f"np.uint32({raw})"
            elif kind == "bool":
                raw = f"({raw} != 0)"
            out.append(raw)
        return out

    def store(self, p: _Ptr, exprs, ins, init=False):
        var = p.var
        kinds = p.type.flat()
        div = False if init else (self._gdiv() if var.scope == "global" else self.frame.fdiv)
        exprs = [self._use(e) if e in self.names else e for e in exprs]
        if var.mode == "U":
            self.unsupported("writing to a uniform", ins)
        if var.mode in ("reg", "arr"):
            lane_vals = any(self._is_lane_text(e) for e in exprs)
            lane_idx = any(self.names.get(n) is not None and self.names[n].lane
                           for n, _, _ in p.dyn)
            if lane_vals or lane_idx or div:
                self._mark(self.st_varying, var.key)
                return                   # regenerated with lane storage
            if var.mode == "reg":
                tmps = []
                for e in exprs:
                    if self._ssa_ref(e) is not None:
                        tmps.append(e)           # immutable: no copy needed before assigning
                        continue
                    t = self.tmp("s")
                    self.emit(f"{t} = {e}")
                    tmps.append(t)
                for r, t in zip(var.names[p.flat:p.flat + len(kinds)], tmps):
                    self.emit(f"{r} = {t}")
                return
            kf = ki = 0
            for kind, e in zip(kinds, exprs):
                cls = _cls(kind)
                if cls == "f":
                    base, dyn = self._ptr_index(p, "f", var.base_f, kf)
                    kf += 1
                    self.emit(f"S[{' + '.join([base] + dyn)}] = {e}")
                else:
                    base, dyn = self._ptr_index(p, "i", var.base_i, ki)
                    ki += 1
                    self.emit(f"SI[{' + '.join([base] + dyn)}] = {self._store_conv(kind, e)}")
            return
        # lane storage: evaluate every value, then store (masked under a partial mask)
        tmps = []
        for e, kind in zip(exprs, kinds):
            if self._ssa_ref(e) is not None:
                tmps.append(e)
                continue
            t = self.tmp("s")
            self.lane(f"{t} = {e}")
            tmps.append(t)
        r = self._open_region()
        if not p.dyn:
            # into this loop's cache: written once when the loop closes
            kf = ki = 0
            for kind, t in zip(kinds, tmps):
                if _cls(kind) == "f":
                    key = ("W", var.base_f + p.off_f + kf)
                    kf += 1
                else:
                    key = ("WI", var.base_i + p.off_i + ki)
                    ki += 1
                if div:
                    cur = r.pending[key][0] if key in r.pending else \
                        self._slot_load(kind, key[1])
                    t2 = self.tmp("m")
                    self.lane(f"{t2} = {t} if {self._mask_ref(self.mcur)} != 0 else {cur}")
                    t = t2
                r.pending[key] = (t, kind)
            return
        self._write_back(r, [k for k in self._var_keys(var) if k in r.pending])
        kf = ki = 0
        for kind, t in zip(kinds, tmps):
            cls = _cls(kind)
            if cls == "f":
                base, dyn = self._ptr_index(p, "f", var.base_f, kf)
                kf += 1
                dst = f"W[{self._lane_index(int(base), dyn)}]"
            else:
                base, dyn = self._ptr_index(p, "i", var.base_i, ki)
                ki += 1
                dst = f"WI[{self._lane_index(int(base), dyn)}]"
            v = self._store_conv(kind, t)
            if div:
                self.lane(f"{dst} = {v} if {self._mask_ref(self.mcur)} != 0 else {dst}")
            else:
                self.lane(f"{dst} = {v}")

    # ------------------------------------------------------------ frames
    def _frame_body(self, fr: _Frame, args, ptr_args):
        """Emit one (inlined) function; returns (result exprs, final pointer param values)."""
        self.frames.append(fr)
        f = fr.f
        saved_mask = self.mcur
        saved_div_return = self.div_return
        self.div_return = False
        self.mcur = fr.entry_mask
        self.line = f.line
        dynamic = self._dyn(f)
        k = 0
        pi = 0
        ptr_params = []
        for pid, pt in f.params:
            if pt.kind == "pointer" and pt.elem.kind == "sampled_image":
                continue
            if pt.kind == "pointer":
                var = self._new_var((fr.key, pid), pt.elem, dynamic=pid in dynamic, scope="local",
                                    name=self.m.names.get(pid, f"p{pid}"))
                fr.vars[pid] = var
                self.store(_Ptr(var, pt.elem), ptr_args[pi], None, init=True)
                pi += 1
                ptr_params.append(pid)
            else:
                fr.values[pid] = args[k]
                k += 1
        for v in f.variables:
            t = self.m.types[v.result_type].elem
            init = v.operands[1][1] if len(v.operands) > 1 else None
            var = self._new_var((fr.key, v.result), t, dynamic=v.result in dynamic,
                                scope="local", name=self.m.names.get(v.result, "w"))
            fr.vars[v.result] = var
            vals = self.val(init) if init is not None else [_zero(kd) for kd in t.flat()]
            self.store(_Ptr(var, t), vals, v, init=True)
        if f.result_type.kind != "void":
            fr.ret = self._new_var((fr.key, "ret"), f.result_type, dynamic=False, scope="local",
                                   name="ret")
            self.store(_Ptr(fr.ret, f.result_type), [_zero(kd) for kd in f.result_type.flat()],
                       None, init=True)
        if fr.key in self.st_rt:
            fr.rt = self._new_mask()
            self.lane(f"{self._mask_ref(fr.rt)} = 0")
        fr.done = self.tmp("done")
        self.emit(f"{fr.done} = False")
        # phis: storage up front
        fr.phis = {}
        for b in f.blocks.values():
            for ins in b.phis:
                t = self.m.types[ins.result_type]
                var = self._new_var((fr.key, "phi", ins.result), t, dynamic=False,
                                    scope="local", name=f"phi{ins.result}")
                fr.phis[ins.result] = var
                self.store(_Ptr(var, t), [_zero(kd) for kd in t.flat()], ins, init=True)
        self._seq(f.entry, set())
        ret = self.load(_Ptr(fr.ret, f.result_type), None) if fr.ret is not None else []
        outs = [self.load(_Ptr(fr.vars[pid], fr.vars[pid].type), None) for pid in ptr_params]
        # the values read here must be snapshots: copy into fresh names
        snap = []
        for e, kd in zip(ret, f.result_type.flat() if fr.ret is not None else []):
            snap.append(self._def_name(self.tmp("rv"), e, kd))
        osnap = []
        for pid, vals in zip(ptr_params, outs):
            kinds = fr.vars[pid].type.flat()
            osnap.append([self._def_name(self.tmp("ov"), e, kd) for e, kd in zip(vals, kinds)])
        # the frame's variables are dead now: drop their unwritten stores
        r = self.region
        if r is not None and r.pending:
            for var in list(fr.vars.values()) + [fr.ret] + list(fr.phis.values()):
                for key in self._var_keys(var):
                    r.pending.pop(key, None)
        self.frames.pop()
        self.mcur = saved_mask
        self.div_return = saved_div_return
        return snap, osnap

    def op_FunctionCall(self, ins):
        ids = ins.ids()
        fid, args = ids[0], ids[1:]
        callee = self.m.functions[fid]
        vals, ptrs, ptr_vals = [], [], []
        texs = {}
        for a, (pid, pt) in zip(args, callee.params):
            if pt.kind == "pointer" and pt.elem.kind == "sampled_image":
                texs[pid] = self._texture(a, ins)
            elif pt.kind == "sampled_image":
                self.unsupported("samplers passed by value", ins)
            elif pt.kind == "pointer":
                p = self.pointer(a)
                ptrs.append(p)
                ptr_vals.append([self._use(e) for e in self.load(p, ins)])
            else:
                vals.append(self.val(a))
        caller = self.frame
        self.nframes += 1
        fr = _Frame(caller.key + (ins.result,), fid, callee, self.mcur,
                    prefix=f"c{self.nframes}_", tex=texs)
        kills = self.kill_count
        line = self.line
        ret, outs = self._frame_body(fr, vals, ptr_vals)
        self.line = line
        if self.kill_count != kills:
            self.mcur = self._recompute_mask(self.mcur)
        if callee.result_type.kind != "void":
            self.define(ins.result, [self._use(r) for r in ret])
        for p, vs in zip(ptrs, outs):
            self.store(p, [self._use(v) for v in vs], ins)

    # ------------------------------------------------------------ memory ops
    def op_Load(self, ins):
        src = ins.ids()[0]
        t = self.m.types[ins.result_type]
        if t.kind == "sampled_image":
            self.values[ins.result] = [f"T[{self._texture(src, ins)}]"]
            return
        self.define(ins.result, self.load(self.pointer(src), ins))

    def _texture(self, vid, ins):
        """The index in T of a sampler variable (or of a sampler parameter's argument)."""
        if vid in self.texture_index:
            return self.texture_index[vid]
        idx = self.frame.tex.get(vid)
        if idx is None:
            self.unsupported("samplers that are not uniforms", ins)
        return idx

    def op_Store(self, ins):
        dst, src = ins.ids()[:2]
        self.store(self.pointer(dst), self.val(src), ins)

    def op_AccessChain(self, ins):
        ids = ins.ids()
        if ids[0] in self.texture_index:
            self.unsupported("arrays of samplers", ins)
        self.pointers[ins.result] = self.access(self.pointer(ids[0]), ids[1:], ins)

    op_InBoundsAccessChain = op_AccessChain

    def op_CopyObject(self, ins):
        src = ins.ids()[0]
        if self.m.type_of(src).kind == "pointer":
            self.pointers[ins.result] = self.pointer(src)
        else:
            self.define(ins.result, self.val(src))

    # logic on lanes: no short-circuit branches inside a lane loop
    def op_LogicalAnd(self, ins):
        self._map(ins, "({} & {})")

    def op_LogicalOr(self, ins):
        self._map(ins, "({} | {})")

    def op_LogicalNot(self, ins):
        self._map(ins, "(not {})")

    def op_Any(self, ins):
        v = self.val(ins.ids()[0])
        self.define(ins.result, ["(" + " | ".join(v) + ")"])

    def op_All(self, ins):
        v = self.val(ins.ids()[0])
        self.define(ins.result, ["(" + " & ".join(v) + ")"])

    def op_ExtInst(self, ins):
        ops = ins.operands
        if self.precision == "fast" and ops[0][1] == self.m.ext_glsl:
            from .spirv import grammar
            name = grammar().glsl_std_450[ops[1][1]]
            args = [v for k, v in ops[2:] if k == "IdRef"]
            if name in _FAST:
                self._map_ids(ins, args, f"{_FAST[name]}(" + ", ".join("{}" for _ in args) + ")")
                return
            if name == "Log":
                self._map_ids(ins, args, "(FM.log2({}) * np.float32(0.6931471805599453))")
                return
        super().op_ExtInst(ins)

    # ------------------------------------------------------------ control flow
    def _enter_block(self, block):
        fr = self.frame
        for ins in block.phis:
            var = fr.phis[ins.result]
            self.define(ins.result, self.load(_Ptr(var, var.type), ins), hint="phiv")

    def _edge(self, src, dst, mask=None, div=None):
        """Phi assignments of dst for the edge src -> dst, under ``mask``."""
        fr = self.frame
        block = fr.f.blocks[dst]
        saved = (self.mcur, fr.fdiv)
        if mask is not None:
            self.mcur = mask
        if div is not None:
            fr.fdiv = div
        pend = []
        for ins in block.phis:
            ops = ins.ids()
            for k in range(0, len(ops), 2):
                if ops[k + 1] == src:
                    vals = self.val(ops[k])
                    tmps = []
                    kinds = self.m.types[ins.result_type].flat()
                    for v, kd in zip(vals, kinds):
                        tmps.append(self._def_name(self.tmp("p"), v, kd))
                    pend.append((fr.phis[ins.result], tmps))
        for var, tmps in pend:
            self.store(_Ptr(var, var.type), [self._use(t) for t in tmps], None)
        self.mcur, fr.fdiv = saved

    def _seq(self, label, stops):
        fr = self.frame
        block = fr.f.blocks[label]
        merge = block.merge
        if merge is not None and merge.op == "OpLoopMerge":
            # the loop's line (for the budget's message) as the scalar backend takes it
            for ins in block.body:
                self.line = ins.line or self.line
            self.line = block.terminator.line or self.line
            self._loop(block, stops)
            return
        self._enter_block(block)
        for ins in block.body:
            if ins.op == "OpPhi":
                continue
            self.line = ins.line or self.line
            self._instruction(ins)
        term = block.terminator
        self.line = term.line or self.line
        op = term.op
        if op == "OpBranch":
            self._branch(label, term.ids()[0], stops)
        elif op == "OpBranchConditional":
            self._selection(block, stops)
        elif op == "OpSwitch":
            self._switch(block, stops)
        elif op == "OpReturn":
            self._return(None)
        elif op == "OpReturnValue":
            self._return(term.ids()[0])
        elif op in ("OpKill", "OpTerminateInvocation"):
            self._kill()
        elif op == "OpUnreachable":
            pass
        else:
            self.unsupported(op, term)

    def _branch(self, src, dst, stops, mask=None):
        fr = self.frame
        self._edge(src, dst, mask)
        if mask is not None:
            saved = self.mcur
            self.mcur = mask
        try:
            for loop in reversed(fr.loops):
                if dst == loop.merge:
                    self._break(loop)
                    return
                if dst == loop.cont:
                    self._continue(loop)
                    return
                if dst == loop.header:
                    return
                break
            for sw in reversed(fr.switches):
                if dst == sw["merge"]:
                    if sw["mode"] == "uni":
                        if self._swdiv:
                            self._mark(self.st_div_switches, sw["key"])
                        self.chunk(f"{sw['out']} = True")
                        sw["nb"] += 1
                    else:
                        o = sw["out"]
                        self.lane(f"{self._mask_ref(o)} = {self._mask_ref(o)} | "
                                  f"{self._mask_ref(self.mcur)}")
                        self.exit_count += 1
                    return
                if dst in sw["targets"]:
                    return
                break
            if dst in stops:
                return
            self._seq(dst, stops)
        finally:
            if mask is not None:
                self.mcur = saved

    def _break(self, loop):
        if loop.mode == "uni":
            if self.ldiv:
                self._mark(self.st_div_loops, loop.key)
            self.chunk(f"{loop.flag} = True")
            self.chunk("break")
            return
        self.lane(f"{self._mask_ref(loop.lm)} = {self._mask_ref(loop.lm)} & "
                  f"({self._mask_ref(self.mcur)} ^ 1)")
        self.exit_count += 1

    def _continue(self, loop):
        if loop.mode == "uni":
            if self.ldiv:
                self._mark(self.st_div_loops, loop.key)
            self.chunk("break")
            return
        self.lane(f"{self._mask_ref(loop.bm)} = {self._mask_ref(loop.bm)} & "
                  f"({self._mask_ref(self.mcur)} ^ 1)")
        self.exit_count += 1

    def _return(self, value):
        fr = self.frame
        if fr.loops:
            for lp in fr.loops:
                self._mark(self.st_div_loops, lp.key)
        if value is not None:
            self.store(_Ptr(fr.ret, fr.ret.type), self.val(value), None)
        if fr.fdiv:
            self._mark(self.st_rt, fr.key)
            if fr.rt is not None:
                self.lane(f"{self._mask_ref(fr.rt)} = {self._mask_ref(fr.rt)} | "
                          f"{self._mask_ref(self.mcur)}")
            self.exit_count += 1
            self.div_return = True
        elif fr.depth > 0:
            self.chunk(f"{fr.done} = True")
            fr.conv_returns += 1

    def _kill(self):
        a = self._mask_ref(ALIVE)
        self.lane(f"{a} = {a} & ({self._mask_ref(self.mcur)} ^ 1)")
        self._if_any(ALIVE, negate=True)
        self.chunk("    return 0")
        self.exit_count += 1
        self.kill_count += 1

    @property
    def ldiv(self):
        return self._ldiv

    _ldiv = False
    _swdiv = False                # inside a varying selection within the current switch case

    def _construct(self):
        """State saved around a construct: (mask, fdiv, ldiv, exits, uniform returns,
        divergent return, uniform-switch breaks, swdiv)."""
        fr = self.frame
        nb = fr.switches[-1]["nb"] if fr.switches else 0
        return (self.mcur, fr.fdiv, self._ldiv, self.exit_count, fr.conv_returns,
                getattr(self, "div_return", False), nb, self._swdiv)

    def _after_construct(self, saved, stops, mlabel, src):
        """Restore after a construct; recompute the mask if lanes left it; go on at mlabel."""
        fr = self.frame
        mask, fdiv, ldiv, exits, conv, _, nb, swdiv = saved
        self.mcur = mask
        self._ldiv = ldiv
        self._swdiv = swdiv
        div_ret = getattr(self, "div_return", False)
        fr.fdiv = fdiv or div_ret
        if self.exit_count != exits:
            self.mcur = self._recompute_mask(mask)
        if mlabel is None or mlabel in stops:
            return
        # a uniform return, or a break out of the uniform switch this construct is in,
        # skips what follows it
        skip = [fr.done] if fr.conv_returns != conv else []
        if fr.switches and fr.switches[-1]["mode"] == "uni" and fr.switches[-1]["nb"] != nb:
            skip.append(fr.switches[-1]["out"])
        if skip:
            self.chunk(f"if not ({' or '.join(skip)}):")
            self.indent += 1
            self._continue_at(src, mlabel, stops)
            self.flush()
            self.chunk("pass")
            self.indent -= 1
        else:
            self._continue_at(src, mlabel, stops)

    def _continue_at(self, src, mlabel, stops):
        fr = self.frame
        for loop in reversed(fr.loops):
            if mlabel in (loop.merge, loop.cont, loop.header):
                return
            break
        for sw in reversed(fr.switches):
            if mlabel == sw["merge"] or mlabel in sw["targets"]:
                return
            break
        self._seq(mlabel, stops)

    def _selection(self, block, stops):
        fr = self.frame
        term = block.terminator
        cond, t_lbl, f_lbl = term.ids()[:3]
        merge = block.merge
        mlabel = merge.ids()[0] if merge is not None else None
        inner = stops | ({mlabel} if mlabel is not None else set())
        c = self.val(cond)[0]
        saved = self._construct()
        self.div_return = False
        fr.depth += 1
        if not self._is_lane_text(c):
            self.chunk(f"if {c}:")
            for k, lbl in enumerate((t_lbl, f_lbl)):
                if k == 1:
                    self.chunk("else:")
                self.indent += 1
                n0 = len(self.out)
                self._branch(block.label, lbl, inner)
                self.flush()
                if len(self.out) == n0 or all(isinstance(it, _Region) and not it.lines
                                              for it in self.out[n0:]):
                    self.chunk("pass")
                self.indent -= 1
        else:
            mc = self.mcur
            mt, me = self._new_mask(), self._new_mask()
            ref = self._mask_ref(mc)
            self.lane(f"{self._mask_ref(mt)} = {ref} if {c} else 0")
            self.lane(f"{self._mask_ref(me)} = 0 if {c} else {ref}")
            fdiv0 = fr.fdiv
            # small arms run under their mask in the same lane loop (if-conversion);
            # others only if a lane takes them
            small = self._construct_size([t_lbl, f_lbl], mlabel) <= IF_CONVERT
            for lbl, mk in ((t_lbl, mt), (f_lbl, me)):
                self.mcur = mk
                fr.fdiv = True
                self._ldiv = True
                self._swdiv = True
                if lbl == mlabel:
                    self._edge(block.label, lbl, mk, True)
                    continue
                if self._is_loop_target(lbl) or small:
                    self._branch(block.label, lbl, inner)
                    continue
                self._if_any(mk)
                self.indent += 1
                self._branch(block.label, lbl, inner)
                self.flush()
                self.chunk("pass")
                self.indent -= 1
            fr.fdiv = fdiv0
        fr.depth -= 1
        div_ret = self.div_return
        self.div_return = saved[5] or div_ret
        self._after_construct(saved, stops, mlabel, block.label)

    def _construct_size(self, starts, merge, limit=None):
        """Instructions in the blocks reached from ``starts`` before ``merge`` (calls counted
        with their callees); a loop or a switch inside counts as too big."""
        limit = IF_CONVERT if limit is None else limit
        fr = self.frame
        stop = {merge}
        for lp in fr.loops:
            stop |= {lp.merge, lp.cont, lp.header}
        seen, todo, size = set(), list(starts), 0
        while todo:
            lbl = todo.pop()
            if lbl in seen or lbl in stop:
                continue
            seen.add(lbl)
            b = fr.f.blocks[lbl]
            if b.merge is not None and b.merge.op == "OpLoopMerge" or b.terminator.op == "OpSwitch":
                return limit + 1
            size += self._body_size(fr.f, b, limit)
            if size > limit:
                return size
            if b.terminator.op in ("OpBranch", "OpBranchConditional"):
                todo += [t for t in b.terminator.ids()[-2:] if t in fr.f.blocks] \
                    if b.terminator.op == "OpBranchConditional" else b.terminator.ids()[:1]
        return size

    def _body_size(self, f, b, limit):
        n = 0
        for ins in b.body:
            if ins.op == "OpPhi":
                continue
            n += 1
            if ins.op == "OpFunctionCall":
                callee = self.m.functions[ins.ids()[0]]
                for cb in callee.blocks.values():
                    if cb.merge is not None or cb.terminator.op not in (
                            "OpBranch", "OpReturn", "OpReturnValue"):
                        return limit + 1     # control flow in the callee: not small
                    n += self._body_size(callee, cb, limit)
            if n > limit:
                break
        return n

    def _is_loop_target(self, lbl):
        fr = self.frame
        if fr.loops:
            lp = fr.loops[-1]
            return lbl in (lp.merge, lp.cont, lp.header)
        return False

    def _switch(self, block, stops):
        fr = self.frame
        term = block.terminator
        merge = block.merge.ids()[0]
        ops = term.operands
        sel = self.val(ops[0][1])[0]
        default = ops[1][1]
        cases = {}
        for k in range(2, len(ops), 2):
            cases.setdefault(ops[k + 1][1], []).append(ops[k][1])
        targets = self._case_order(
            fr.f.blocks, [lbl for lbl in fr.f.blocks if lbl in cases or lbl == default], merge)
        kind = self.m.type_of(ops[0][1]).kind
        all_values = [v for vs in cases.values() for v in vs]

        def lit(v):
            if kind == "int" and v & 0x80000000:
                v -= 1 << 32
            return str(v)

        saved = self._construct()
        self.div_return = False
        fr.depth += 1
        key = (fr.key, block.label)
        uniform = not self._is_lane_text(sel) and key not in self.st_div_switches
        if uniform:
            hit, out = self.tmp("hit"), self.tmp("out")
            self.chunk(f"{hit} = False")
            self.chunk(f"{out} = False")
        else:
            hit, out = self._new_mask(), self._new_mask()
            self.lane(f"{self._mask_ref(hit)} = 0")
            self.lane(f"{self._mask_ref(out)} = 0")
        fr.switches.append({"merge": merge, "targets": set(targets), "out": out,
                            "mode": "uni" if uniform else "div", "key": key, "nb": 0})
        msw = self.mcur
        fdiv0 = fr.fdiv
        for lbl in targets:
            if lbl == merge:
                continue
            if not uniform:
                sel = self.val(ops[0][1])[0]      # (re)loaded in this case's lane loop
            conds = [f"{sel} == {lit(v)}" for v in cases.get(lbl, [])]
            if lbl == default:
                conds.append("not (" + " or ".join(f"{sel} == {lit(v)}" for v in all_values)
                             + ")" if all_values else "True")
            if uniform:
                self.chunk(f"if not {out} and ({hit} or {' or '.join(conds)}):")
                self.indent += 1
                self._swdiv = False
                self.chunk(f"{hit} = True")
                self._edge(block.label, lbl)
                self._seq(lbl, stops | {merge} | set(targets))
                self.flush()
                self.indent -= 1
            else:
                mc = self._new_mask()
                pos, neg = self._active_terms()
                terms = [self._mask_ref(msw), f"({self._mask_ref(out)} ^ 1)"] + \
                    [self._mask_ref(p) for p in pos if p != msw] + \
                    [f"({self._mask_ref(q)} ^ 1)" for q in neg]
                match = " or ".join(f"({c})" for c in conds)
                self.lane(f"{self._mask_ref(mc)} = ({' & '.join(terms)}) & "
                          f"(1 if ({self._mask_ref(hit)} != 0 or {match}) else 0)")
                self.lane(f"{self._mask_ref(hit)} = {self._mask_ref(hit)} | {self._mask_ref(mc)}")
                self._if_any(mc)
                self.indent += 1
                self.mcur = mc
                fr.fdiv = True
                self._ldiv = True
                self._edge(block.label, lbl, mc, True)
                self._seq(lbl, stops | {merge} | set(targets))
                self.flush()
                self.chunk("pass")
                self.indent -= 1
                self.mcur = msw
        fr.fdiv = fdiv0
        fr.switches.pop()
        fr.depth -= 1
        div_ret = self.div_return
        self.div_return = saved[5] or div_ret
        if not uniform:
            self.exit_count += 1         # lanes come back from the cases: recompute
        self._after_construct(saved, stops, merge, block.label)


    def _loop(self, header, stops):
        fr = self.frame
        merge, cont = header.merge.ids()[:2]
        key = (fr.key, header.label)
        mode = "div" if key in self.st_div_loops else "uni"
        line = self.line
        count = self.tmp("n")
        saved = self._construct()
        self.div_return = False
        fr.depth += 1
        self.flush()
        budget = (f"if {count} > budget:",
                  f"    raise RuntimeError(\"{self.filename}:{line}: a loop ran past its "
                  "iteration budget (softgl.compiler.LOOP_BUDGET)\")")
        if mode == "uni":
            loop = _Loop(key, "uni", header.label, merge, cont, flag=self.tmp("brk"), frame=fr)
            self.chunk(f"{loop.flag} = False")
            self.chunk(f"{count} = 0")
            self.chunk("while True:")
            self.indent += 1
            self.chunk(f"{count} += 1")
            for b in budget:
                self.chunk(b)
            self.chunk("while True:")
            self.indent += 1
            fr.loops.append(loop)
            self.loop_stack.append(loop)
            self._ldiv = False
            self._header(header, stops, loop)
            self.chunk("break")
            self.indent -= 1
            self.chunk(f"if {loop.flag}:")
            self.chunk("    break")
            fr.loops.pop()
            if cont != header.label:
                cl = _Loop(key, "uni", header.label, merge, None, flag=loop.flag, frame=fr)
                fr.loops.append(cl)
                self.loop_stack[-1] = cl
                self._ldiv = False
                self._seq(cont, stops | {header.label})
                self.flush()
                fr.loops.pop()
            self.loop_stack.pop()
            self.indent -= 1
        else:
            loop = _Loop(key, "div", header.label, merge, cont, lm=self._new_mask(),
                         bm=self._new_mask(), frame=fr)
            entry = self.mcur
            self.lane(f"{self._mask_ref(loop.lm)} = {self._mask_ref(entry)}")
            self.chunk(f"{count} = 0")
            self.chunk("while True:")
            self.indent += 1
            self.chunk(f"{count} += 1")
            for b in budget:
                self.chunk(b)
            fr.loops.append(loop)
            self.loop_stack.append(loop)
            fdiv0 = fr.fdiv
            fr.fdiv = True
            # lanes still looping (not returned, not discarded)
            act = self._new_mask()
            terms = [self._mask_ref(loop.lm), self._mask_ref(ALIVE)]
            if fr.rt is not None:
                terms.append(f"({self._mask_ref(fr.rt)} ^ 1)")
            self.lane(f"{self._mask_ref(act)} = {' & '.join(terms)}")
            self.lane(f"{self._mask_ref(loop.lm)} = {self._mask_ref(act)}")
            self.lane(f"{self._mask_ref(loop.bm)} = {self._mask_ref(act)}")
            self._if_any(act, negate=True)
            self.chunk("    break")
            self.mcur = act
            self._ldiv = True
            self._header(header, stops, loop)
            self.flush()
            if cont != header.label:
                cl = _Loop(key, "div", header.label, merge, None, lm=loop.lm, bm=None,
                           frame=fr)
                fr.loops[-1] = cl
                self.loop_stack[-1] = cl
                cm = self._new_mask()
                terms = [self._mask_ref(loop.lm), self._mask_ref(ALIVE)]
                if fr.rt is not None:
                    terms.append(f"({self._mask_ref(fr.rt)} ^ 1)")
                self.lane(f"{self._mask_ref(cm)} = {' & '.join(terms)}")
                self.mcur = cm
                self._seq(cont, stops | {header.label})
                self.flush()
            fr.loops.pop()
            self.loop_stack.pop()
            fr.fdiv = fdiv0
            self.indent -= 1
            self.exit_count += 1
        fr.depth -= 1
        div_ret = self.div_return
        self.div_return = saved[5] or div_ret
        self._after_loop_construct(saved, stops, merge)

    def _after_loop_construct(self, saved, stops, merge):
        fr = self.frame
        mask, fdiv, ldiv, exits, conv, _, _, swdiv = saved
        self.mcur = mask
        self._ldiv = ldiv
        self._swdiv = swdiv
        fr.fdiv = fdiv or self.div_return
        if self.exit_count != exits:
            self.mcur = self._recompute_mask(mask)
        if merge in stops:
            return
        for loop in reversed(fr.loops):
            if merge in (loop.merge, loop.cont, loop.header):
                self._branch(None, merge, stops)
                return
            break
        if fr.conv_returns != conv:
            self.chunk(f"if not {fr.done}:")
            self.indent += 1
            self._seq(merge, stops)
            self.flush()
            self.chunk("pass")
            self.indent -= 1
        else:
            self._seq(merge, stops)

    def _header(self, header, stops, loop):
        """A loop header's phis, instructions and terminator (each iteration)."""
        self._enter_block(header)
        for ins in header.body:
            if ins.op == "OpPhi":
                continue
            self.line = ins.line or self.line
            self._instruction(ins)
        term = header.terminator
        if term.op == "OpBranch":
            self._branch(header.label, term.ids()[0], stops)
        elif term.op == "OpBranchConditional":
            c, t_lbl, f_lbl = term.ids()[:3]
            cv = self.val(c)[0]
            if not self._is_lane_text(cv):
                self.chunk(f"if {cv}:")
                self.indent += 1
                self._branch(header.label, t_lbl, stops)
                self.flush()
                self.chunk("pass")
                self.indent -= 1
                self.chunk("else:")
                self.indent += 1
                self._branch(header.label, f_lbl, stops)
                self.flush()
                self.chunk("pass")
                self.indent -= 1
            else:
                if loop.mode == "uni":
                    self._mark(self.st_div_loops, loop.key)
                mc = self.mcur
                mt, me = self._new_mask(), self._new_mask()
                ref = self._mask_ref(mc)
                self.lane(f"{self._mask_ref(mt)} = {ref} if {cv} else 0")
                self.lane(f"{self._mask_ref(me)} = 0 if {cv} else {ref}")
                for lbl, mk in ((f_lbl, me), (t_lbl, mt)):
                    self.mcur = mk
                    if self._is_loop_target(lbl):
                        self._branch(header.label, lbl, stops)
                        continue
                    self._if_any(mk)
                    self.indent += 1
                    self._branch(header.label, lbl, stops)
                    self.flush()
                    self.chunk("pass")
                    self.indent -= 1
                self.mcur = mc
        else:
            self.unsupported(f"a loop header ending in {term.op}", term)

    # ------------------------------------------------------------ quads
    # A chunk's lanes are 2x2 quads: lane l is pixel (l & 1, (l >> 1) & 1) of
    # quad l >> 2 (x right, y up), the order (v00, v10, v01, v11) of
    # softgl.glsl.derivatives.  A lane reads its quad's values of a value
    # from the workspace slot the value is spilled to, in a lane loop after
    # the one that computed it for every lane.
    uses_quads = False

    def _quad(self, e):
        """``e`` in the four lanes of this lane's quad, (v00, v10, v01, v11); None when
        ``e`` is the same in every lane (a uniform or a constant)."""
        info = self.names.get(e)
        while info is not None and info.orig:
            e = info.orig
            info = self.names.get(e)
        if info is None or not info.lane:
            return None
        if self.region is not None and info.region is self.region:
            self.flush()                          # computed for every lane first
        self._use(e)                              # gives it a slot, spilled where defined
        if _cls(info.kind) != "f":
            self.unsupported("a derivative of an integer value")
        base = info.slot * self.L
        return tuple(f"W[{base} + (l & -4) + {k}]" for k in range(4))

    def _derivative(self, ins, which):
        self.uses_quads = True
        out = []
        for e in self.val(ins.ids()[0]):
            q = self._quad(e)
            if q is None:
                out.append("np.float32(0.0)")
                continue
            v00, v10, v01, v11 = q
            dx = f"(({v10} - {v00}) if (l & 2) == 0 else ({v11} - {v01}))"
            dy = f"(({v01} - {v00}) if (l & 1) == 0 else ({v11} - {v10}))"
            if which == "x":
                out.append(dx)
            elif which == "y":
                out.append(dy)
            else:
                out.append(f"(np.abs(({v10} - {v00}) if (l & 2) == 0 else ({v11} - {v01})) + "
                           f"np.abs(({v01} - {v00}) if (l & 1) == 0 else ({v11} - {v10})))")
        self.define(ins.result, out)

    # llvmpipe computes fine derivatives for every form (softgl.glsl.derivatives)
    def op_DPdx(self, ins):
        self._derivative(ins, "x")

    def op_DPdy(self, ins):
        self._derivative(ins, "y")

    def op_Fwidth(self, ins):
        self._derivative(ins, "w")

    op_DPdxFine = op_DPdxCoarse = op_DPdx
    op_DPdyFine = op_DPdyCoarse = op_DPdy
    op_FwidthFine = op_FwidthCoarse = op_Fwidth

    def _sample(self, ins, proj):
        """Implicit level of detail from the quad (softgl.glsl.sampling's *_quad forms)."""
        opnd = self._image_operands(ins, 2)
        if "lod" in opnd or "grad" in opnd:
            return super()._sample(ins, proj)
        self.uses_quads = True
        ops = ins.operands
        img = self.val(ops[0][1])[0]
        cube = self.m.type_of(ops[0][1]).dim == 3
        P = self.val(ops[1][1])
        bias = self.val(opnd["bias"][0])[0] if "bias" in opnd else "np.float32(0.0)"
        res = self.tmp("x")
        if cube:
            if proj or "offset" in opnd:
                self.unsupported("projective or offset lookups of a samplerCube", ins)
            qs = [self._quad(e) for e in P[:3]]
            dx, dy = [], []
            for e, q in zip(P[:3], qs):
                if q is None:
                    dx.append("np.float32(0.0)")
                    dy.append("np.float32(0.0)")
                    continue
                v00, v10, v01, v11 = q
                dx.append(f"(np.float32({v10}) - np.float32({v00}) if (l & 2) == 0 else "
                          f"np.float32({v11}) - np.float32({v01}))")
                dy.append(f"(np.float32({v01}) - np.float32({v00}) if (l & 1) == 0 else "
                          f"np.float32({v11}) - np.float32({v10}))")
            own = [self._use(e) if e in self.names else e for e in P[:3]]
            bias = self._use(bias) if bias in self.names else bias
            self.lane(f"{res} = R.texture_cube_lane({img}, ({', '.join(own)},), "
                      f"({', '.join(dx)},), ({', '.join(dy)},), np.float32({bias}))")
        else:
            if proj:
                # each lane's P.xy / P.z (or / P.w) first; lambda from the projected values
                w = P[len(P) - 1] if len(P) in (3, 4) else P[2]
                uv = self.define_tmp([f"np.float32({P[0]}) / np.float32({w})",
                                      f"np.float32({P[1]}) / np.float32({w})"])
            else:
                uv = self.define_tmp([f"np.float32({P[0]})", f"np.float32({P[1]})"])
            qu, qv = self._quad(uv[0]), self._quad(uv[1])
            u, v = (self._use(x) if x in self.names else x for x in uv)
            u00, u10, u01, _ = qu or (u,) * 4
            v00, v10, v01, _ = qv or (v,) * 4
            off = ("np.int32(0)", "np.int32(0)")
            if "offset" in opnd:
                o = self.val(opnd["offset"][0])
                off = (f"np.int32({o[0]})", f"np.int32({o[1]})")
            bias = self._use(bias) if bias in self.names else bias
            self.lane(f"{res} = R.texture_2d_lane({img}, {u00}, {v00}, {u10}, {v10}, {u01}, "
                      f"{v01}, {u}, {v}, np.float32({bias}), {off[0]}, {off[1]})")
        self.define(ins.result, [f"{res}[{k}]" for k in range(4)])

    def define_tmp(self, exprs):
        """Fresh lane (or uniform) names for ``exprs``."""
        out = []
        for e in exprs:
            t = self.tmp("q")
            out.append(self._def_name(t, e, "float", force_lane=self._is_lane_text(e)))
        return out

    # ------------------------------------------------------------ driver
    def driver(self) -> str:
        """``soa_render_rows``: the chunk kernel over the quads of a band of image rows.

        Same arguments as the scalar backend's ``render_rows``: rows
        ``[r0, r1)`` (row 0 at the top) of ``out``, where ``MASK`` is
        nonzero if ``masked`` (a lane outside it is dead; a chunk with no
        live lane is skipped); quads pair GL rows
        ``2p, 2p + 1`` (counted from the bottom), so a band that starts or
        ends inside a pair shades that pair's other row as lanes it does not
        write (:func:`row_bands` cuts bands on pair boundaries).
        """
        L = self.L
        lines = [f"SOA_LANES = {L}",
                 f"SOA_SIZES = ({max(self.nw, 1) * L}, {max(self.nwi, 1) * L}, "
                 f"{max(self.uscr.nf, 1)}, {max(self.uscr.ni, 1)})   # W, WI, S, SI",
                 "",
                 "@kernel",
                 "def soa_render_rows(r0, r1, width, height, U, UI, T, S, SI, out, budget, MASK, "
                 "masked):",
                 f'    """Rows [r0, r1) of {self.filename}, {L} lanes per chunk '
                 f'({L // 4} quads)."""',
                 *self._chunk_loop_head(),
                 "                a = 1 if (x < width and r >= r0 and r < r1) else 0",
                 "                if a != 0 and masked and MASK[r, x] == 0:",
                 "                    a = 0",
                 "                live += a"]
        if self.uses_quads:
            # every lane runs (a lane it does not write is a helper, for its quad's
            # derivatives); WR says which lanes write
            lines += ["                WR[l] = a",
                      f"                WI[{ALIVE * L} + l] = 1"]
        else:
            lines.append(f"                WI[{ALIVE * L} + l] = a")
        if self.fc_slot is not None:
            s = self.fc_slot
            lines += [f"                W[{s * L} + l] = np.float32(x) + np.float32(0.5)",
                      f"                W[{(s + 1) * L} + l] = np.float32(height - r) - np.float32(0.5)",
                      f"                W[{(s + 2) * L} + l] = np.float32(0.5)",
                      f"                W[{(s + 3) * L} + l] = np.float32(1.0)"]
        if self.ff_slot is not None:
            lines.append(f"                WI[{self.ff_slot * L} + l] = 1")
        lines += ["            if live == 0:",        # a chunk wholly outside the mask
                  "                continue",
                  "            soa_shade(n, W, WI, U, UI, S2, SI2, T, budget)"]
        writes = " and WR[l] != 0" if self.uses_quads else ""
        lines += ["            for l in range(n):",
                  f"                if WI[{ALIVE * L} + l] != 0{writes}:",
                  "                    x = cx + 2 * (l >> 2) + (l & 1)",
                  "                    r = height - 1 - (2 * p + ((l >> 1) & 1))"]
        lines += self._scatter_outputs()
        lines.append(f"                    out[{len(self.outputs)}, r, x, 0] = np.float32(1.0)")
        lines.append("    return 0")
        return "\n".join(lines) + "\n\n"

    def mesh_driver(self) -> str:
        """``soa_shade_mesh``: the chunk kernel on the pixels a draw's triangles won.

        The scalar backend's ``shade_mesh`` arguments; the lanes of each
        chunk are 2x2 quads as in :meth:`driver`, a lane alive where the
        visibility buffer holds one of this draw's triangles
        (``id_base <= id < id_base + T``), with its varyings interpolated
        as ``shade_mesh`` does (the same float64 barycentrics, so the same
        inputs bit for bit).  A chunk with no such pixel is skipped.
        """
        L = self.L
        lines = ["@kernel",
                 "def soa_shade_mesh(r0, r1, width, height, tri_id, id_base, setup, indices, CW, "
                 "CZ, FRONT, VARY, VCOL, U, UI, T, S, SI, out, budget):",
                 f"    TL = np.zeros({L}, np.int64)",
                 "    n_tri = indices.shape[0]",
                 *self._chunk_loop_head(),
                 "                t = -1",
                 "                if x < width and r >= r0 and r < r1:",
                 "                    t = tri_id[r, x] - id_base",
                 "                    if t >= n_tri:",
                 "                        t = -1"]
        if self.uses_quads:
            # a lane its draw did not win is a helper of its quad (derivatives): it runs
            # with the varyings of the quad's first covered lane's triangle, extrapolated
            # to its own pixel, and writes nothing
            lines += ["                TL[l] = t",
                      "                WR[l] = 1 if t >= 0 else 0",
                      "                live += WR[l]",
                      "            if live == 0:",
                      "                continue",
                      "            for l in range(n):",
                      "                x = cx + 2 * (l >> 2) + (l & 1)",
                      "                r = height - 1 - (2 * p + ((l >> 1) & 1))",
                      "                t = TL[l]",
                      "                if t < 0:",
                      "                    for k in range(4):",
                      "                        if TL[(l & -4) + k] >= 0:",
                      "                            t = TL[(l & -4) + k]",
                      "                            break",
                      f"                WI[{ALIVE * L} + l] = 1 if t >= 0 else 0",
                      "                if t < 0:",
                      "                    continue"]
        else:
            lines += [f"                WI[{ALIVE * L} + l] = 1 if t >= 0 else 0",
                      "                if t < 0:",
                      "                    continue",
                      "                live += 1"]
        lines += self._mesh_lane_inputs("                ")
        if not self.uses_quads:
            lines += ["            if live == 0:",
                      "                continue"]
        writes = " and WR[l] != 0" if self.uses_quads else ""
        lines += ["            soa_shade(n, W, WI, U, UI, S2, SI2, T, budget)",
                  "            for l in range(n):",
                  f"                if WI[{ALIVE * L} + l] != 0{writes}:",
                  "                    x = cx + 2 * (l >> 2) + (l & 1)",
                  "                    r = height - 1 - (2 * p + ((l >> 1) & 1))"]
        lines += self._scatter_outputs()
        lines.append("    return 0")
        return "\n".join(lines) + "\n\n"

    def _mesh_lane_inputs(self, pad):
        """Lines giving lane ``l`` (pixel ``x``, row ``r`` of triangle ``t`` of a draw) its
        inputs: gl_FragCoord, gl_FrontFacing and the varyings, interpolated as the scalar
        backend's ``shade_mesh`` and ``forward_mesh`` do (the same float64 barycentrics)."""
        from .program import barycentric_lines, varying_stores

        L = self.L
        lines = [f"{pad}xx = np.float64(x) + 0.5",
                 f"{pad}yy = np.float64(height - r) - 0.5"]
        lines += barycentric_lines(pad)
        if self.fc_slot is not None:
            s = self.fc_slot
            lines += [f"{pad}W[{s * L} + l] = np.float32(xx)",
                      f"{pad}W[{(s + 1) * L} + l] = np.float32(yy)",
                      f"{pad}W[{(s + 2) * L} + l] = np.float32(0.5 * (k0 * CZ[i0] + "
                      "k1 * CZ[i1] + k2 * CZ[i2]) + 0.5)",
                      f"{pad}W[{(s + 3) * L} + l] = np.float32(ks)"]
        if self.ff_slot is not None:
            lines.append(f"{pad}WI[{self.ff_slot * L} + l] = FRONT[t]")
        k = 0
        for name, slot in self.inputs.items():
            if name.startswith("gl_"):
                continue
            dec = self.input_decorations.get(name, {})
            flat = slot.type.flat()
            var = self.gvars[self._output_vid(name, slot)]
            mode = 1 if "Flat" in dec else 2 if "NoPerspective" in dec else 0
            lines += varying_stores(flat, mode, k, pad,
                                    lambda n, v=var: f"W[{(v.base_f + n) * L} + l]",
                                    lambda n, v=var: f"WI[{(v.base_i + n) * L} + l]")
            k += 1
        return lines

    def forward_driver(self) -> str:
        """``soa_forward_mesh``: ``forward_mesh`` (GL's fragment order, for ``discard``)
        with the fragments shaded a chunk of lanes at a time.

        The scalar backend's ``forward_mesh`` arguments and tile walk, early
        depth test and triangle ids; the fragments of one piece that pass the
        depth test gather into the lanes (any pixels: no quads) and are
        shaded when the lanes are full or the piece ends, before the next
        piece is tested, and the lanes that survive write their outputs,
        depth and id.  One piece covers a pixel once, so shading its
        fragments together is shading them in order.  Each lane's inputs are
        ``forward_mesh``'s, bit for bit.  Not for a program that takes
        derivatives (its lanes would need quads) or writes ``gl_FragDepth``
        (tested after shading): those keep the scalar ``forward_mesh`` (an
        empty string here).
        """
        if self.uses_quads or self.frag_depth is not None:
            return ""
        from .program import FORWARD_TAIL, forward_walk

        L = self.L
        # inlined into the tile loop: a call per chunk with its two dozen arrays cost
        # more than the shading (their reference counts)
        head = ['@kernel(inline="always")',
                "def soa_forward_lanes(cnt, LX, LR, LZ, t, width, height, tri_id, depth, "
                "depth_write, id_base, setup, indices, CW, CZ, FRONT, VARY, VCOL, U, UI, T, W, "
                "WI, S2, SI2, out, budget):",
                '    """Shade the cnt fragments of triangle t gathered in LX, LR, LZ; returns how '
                'many survived (and were written)."""',
                f"    n = RS.opaque({L})",
                "    for l in range(n):",
                f"        WI[{ALIVE * L} + l] = 1 if l < cnt else 0",
                # every lane's inputs, without a branch, so the loop vectorises (the
                # lanes past cnt hold an earlier chunk's pixels of this draw: harmless)
                "    for l in range(n):",
                "        x = LX[l]",
                "        r = LR[l]"]
        head += self._mesh_lane_inputs("        ")
        head += ["    soa_shade_inline(n, W, WI, U, UI, S2, SI2, T, budget)",
                 "    written = 0",
                 "    for l in range(cnt):",
                 f"        if WI[{ALIVE * L} + l] != 0:",
                 "            x = LX[l]",
                 "            r = LR[l]"]
        head += self._scatter_outputs("            ")
        head += ["            if depth_write:",
                 "                depth[r, x] = LZ[l]",
                 "            tri_id[r, x] = id_base + t",
                 "            written += 1",
                 "    return written", "", ""]
        args = ("width, height, tri_id, depth, depth_write, id_base, setup, indices, CW, CZ, "
                "FRONT, VARY, VCOL, U, UI, T, W, WI, S2, SI2, out, budget")
        main = forward_walk("soa_forward_mesh", True, [
            f"    W = np.zeros({max(self.nw, 1) * L}, np.float32)",
            f"    WI = np.zeros({max(self.nwi, 1) * L}, np.int32)",
            f"    S2 = np.zeros({max(self.uscr.nf, 1)}, np.float32)",
            f"    SI2 = np.zeros({max(self.uscr.ni, 1)}, np.int32)",
            f"    LX = np.zeros({L}, np.int64)",
            f"    LR = np.full({L}, height - 1, np.int64)",
            f"    LZ = np.zeros({L}, np.float32)",
            "    cnt = 0"])
        main += [
            "                    LX[cnt] = c",
            "                    LR[cnt] = r",
            "                    LZ[cnt] = z",
            "                    cnt += 1",
            f"                    if cnt == {L}:",
            f"                        written += soa_forward_lanes(cnt, LX, LR, LZ, t, {args})",
            "                        cnt = 0",
            "            if cnt > 0:",
            f"                written += soa_forward_lanes(cnt, LX, LR, LZ, t, {args})",
            "                cnt = 0",
            *FORWARD_TAIL]
        # The chunk kernel again, inlined here: a call per chunk, with its arrays'
        # reference counts, cost the forward path as much as the shading (only this
        # driver has the copy; it compiles on a forward draw's first call)
        shade = ['@kernel(inline="always")',
                 self._shade_lines[1].replace("def soa_shade(", "def soa_shade_inline(")]
        shade += self._shade_lines[2:] + ["", ""]
        return "\n".join(["from softgl.raster import tile as RT", ""] + shade + head + main) \
            + "\n\n"

    def _chunk_loop_head(self):
        """The drivers' workspace and their loop over the chunks of quads of rows [r0, r1),
        down to each lane's pixel (x, r) (r may lie outside the band: a helper row)."""
        L = self.L
        return [f"    n = RS.opaque({L})",
                f"    W = np.zeros({max(self.nw, 1) * L}, np.float32)",
                f"    WI = np.zeros({max(self.nwi, 1) * L}, np.int32)",
                f"    S2 = np.zeros({max(self.uscr.nf, 1)}, np.float32)",
                f"    SI2 = np.zeros({max(self.uscr.ni, 1)}, np.int32)",
                f"    WR = np.zeros({L}, np.int32)",
                "    gr0 = height - r1",
                "    gr1 = height - r0",
                "    for p in range(gr0 // 2, (gr1 + 1) // 2):",
                f"        for cx in range(0, width, {L // 2}):",
                "            live = 0",
                "            for l in range(n):",
                "                x = cx + 2 * (l >> 2) + (l & 1)",
                "                gy = 2 * p + ((l >> 1) & 1)",
                "                r = height - 1 - gy"]

    def _scatter_outputs(self, pad="                    "):
        """Lines writing a lane's outputs to ``out[k, r, x]`` (vec4, missing components 0, 0, 0, 1)."""
        from .program import output_stores

        L = self.L
        var = {id(slot): self.gvars[self._output_vid(name, slot)] for _, name, slot in self.outputs}
        return output_stores(self, pad, "r, x",
                             lambda slot, j: f"W[{(var[id(slot)].base_f + j) * L} + l]",
                             lambda slot, j: f"WI[{(var[id(slot)].base_i + j) * L} + l]")

    def _output_vid(self, name, slot):
        for vid, s in self.slots.items():
            if s is slot:
                return vid
        raise Unsupported(f"{self.filename}: output {name} not found")


def row_bands(height, k):
    """About ``k`` bands of rows ``[a, b)`` covering ``[0, height)``, cut between quad rows.

    GL counts rows from the bottom and a quad covers GL rows 2p and 2p + 1,
    so every inner cut ``e`` has ``height - e`` even.
    """
    pairs = (height + 1) // 2
    k = max(1, min(k, pairs))
    edges = sorted({min(height, max(0, height - 2 * int(round(pairs * j / k))))
                    for j in range(k + 1)} | {0, height})
    return [(a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]


__all__ = ["SoACodeGen", "LANES", "PRECISIONS", "any_lane", "opaque", "row_bands"]
