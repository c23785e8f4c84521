"""The undefined-behaviour sanitizer: a checked build of a program, and what it found.

:class:`CheckGen` is the scalar code generator with checks compiled in:
before an operation whose result the GLSL spec leaves undefined for some
inputs, a test of those inputs; after every floating-point operation, a
test for a NaN or an infinity made from finite inputs; on every read of a
local variable declared without an initialiser, a test that something was
stored to it first.  A check that fires calls :func:`runtime.hit`, which
counts each invocation once per site (a site is a source line and a rule)
and keeps the first pixel (smallest id) with the operation's inputs there.  Sites live in
the per-thread scratch arrays, after the program's own variables, so the
checked build needs no new arguments; the normal build is not touched.

What is checked, per component (the rules of GLSL 4.60 §8 and GLSL ES
3.00 §8, which agree on these):

* ``pow(x, y)`` with x < 0, or x = 0 and y <= 0;
* ``sqrt(x)`` with x < 0, ``inversesqrt(x)`` with x <= 0, ``log(x)`` and
  ``log2(x)`` with x <= 0, ``asin(x)`` and ``acos(x)`` with |x| > 1,
  ``acosh(x)`` with x < 1, ``atanh(x)`` with |x| >= 1, ``atan(y, x)`` with
  x = y = 0;
* float division and ``mod`` by zero; integer ``/`` and ``%`` by zero, and
  ``%`` with a negative operand; shifts by a negative amount or by 32 or
  more;
* ``normalize`` of a zero vector; ``clamp`` with minVal > maxVal;
  ``smoothstep`` with edge0 >= edge1;
* conversions of a float to an int outside [-2^31, 2^31) or to a uint
  outside [0, 2^32) (and of NaN);
* array, matrix and vector indices out of range (the normal build clamps
  them);
* reads of a local variable before anything was stored to it (any part of
  it: a variable written in part counts as written);
* any other floating-point operation that makes a NaN or an infinity from
  finite inputs (an overflow, ``0 * inf`` cannot happen).

Not seen: operations glslang folds at compile time (constant inputs), and
uses of an ``out`` parameter before the callee writes it.
"""

from __future__ import annotations

import dataclasses
import re
import threading

import numpy as np

from .codegen import CodeGen
from .module import Unsupported

#: scratch per site: SI [count, last pixel, first pixel, x, y, i0, i1, i2]; S [f0, f1, f2]
SITE_I, SITE_F = 8, 3

# the GLSL name of a GLSL.std.450 instruction where it is not its name in lower case
_GLSL_NAME = {"FMix": "mix", "Atan2": "atan", "InverseSqrt": "inversesqrt",
              "SmoothStep": "smoothstep", "FClamp": "clamp", "NClamp": "clamp",
              "SClamp": "clamp", "UClamp": "clamp", "MatrixInverse": "inverse",
              "FaceForward": "faceforward", "FMin": "min", "FMax": "max", "NMin": "min",
              "NMax": "max", "FAbs": "abs", "FSign": "sign", "RoundEven": "roundEven"}
_OP_NAME = {"OpFAdd": "a + b", "OpFSub": "a - b", "OpFMul": "a * b", "OpFDiv": "a / b",
            "OpFMod": "mod(a, b)", "OpVectorTimesScalar": "v * s",
            "OpMatrixTimesScalar": "m * s", "OpDot": "dot", "OpMatrixTimesVector": "m * v",
            "OpVectorTimesMatrix": "v * m", "OpMatrixTimesMatrix": "m * m",
            "OpOuterProduct": "outerProduct"}

# key -> (input names, [(rule, message, condition on one component's inputs)])
_DOMAIN = {
    "Pow": (("x", "y"), [("pow", "pow(x, y) with x < 0", "{0} < 0"),
                         ("pow", "pow(x, y) with x = 0 and y <= 0", "({0} == 0) & ({1} <= 0)")]),
    "Sqrt": (("x",), [("sqrt", "sqrt(x) with x < 0", "{0} < 0")]),
    "InverseSqrt": (("x",), [("inversesqrt", "inversesqrt(x) with x <= 0", "{0} <= 0")]),
    "Log": (("x",), [("log", "log(x) with x <= 0", "{0} <= 0")]),
    "Log2": (("x",), [("log2", "log2(x) with x <= 0", "{0} <= 0")]),
    "Asin": (("x",), [("asin", "asin(x) with |x| > 1", "({0} < -1) | ({0} > 1)")]),
    "Acos": (("x",), [("acos", "acos(x) with |x| > 1", "({0} < -1) | ({0} > 1)")]),
    "Acosh": (("x",), [("acosh", "acosh(x) with x < 1", "{0} < 1")]),
    "Atanh": (("x",), [("atanh", "atanh(x) with |x| >= 1", "({0} <= -1) | ({0} >= 1)")]),
    "MatrixInverse": (("m",), [("inverse", "inverse(m) of a singular matrix", None)]),
    "Atan2": (("y", "x"), [("atan", "atan(y, x) with x = 0 and y = 0", "({0} == 0) & ({1} == 0)")]),
    "FClamp": (("x", "minVal", "maxVal"),
               [("clamp", "clamp(x, minVal, maxVal) with minVal > maxVal", "{1} > {2}")]),
    "SmoothStep": (("edge0", "edge1", "x"),
                   [("smoothstep", "smoothstep(edge0, edge1, x) with edge0 >= edge1",
                     "{0} >= {1}")]),
    "OpFDiv": (("a", "b"), [("division", "a / b with b = 0", "{1} == 0")]),
    "OpFMod": (("a", "b"), [("division", "mod(a, b) with b = 0", "{1} == 0")]),
    "OpSDiv": (("a", "b"), [("int-division", "a / b with b = 0 (integers)", "{1} == 0")]),
    "OpUDiv": (("a", "b"), [("int-division", "a / b with b = 0 (integers)", "{1} == 0")]),
    "OpSRem": (("a", "b"), [("int-division", "a % b with b = 0", "{1} == 0"),
                            ("int-remainder", "a % b with a < 0 or b < 0", "({0} < 0) | ({1} < 0)")]),
    "OpSMod": (("a", "b"), [("int-division", "a % b with b = 0", "{1} == 0"),
                            ("int-remainder", "a % b with a < 0 or b < 0", "({0} < 0) | ({1} < 0)")]),
    "OpUMod": (("a", "b"), [("int-division", "a % b with b = 0", "{1} == 0")]),
    "OpShiftLeftLogical": (("a", "b"), [("shift", "a << b with b < 0 or b >= 32",
                                         "({1} < 0) | ({1} >= 32)")]),
    "OpShiftRightArithmetic": (("a", "b"), [("shift", "a >> b with b < 0 or b >= 32",
                                             "({1} < 0) | ({1} >= 32)")]),
    "OpShiftRightLogical": (("a", "b"), [("shift", "a >> b with b < 0 or b >= 32",
                                          "({1} < 0) | ({1} >= 32)")]),
    "OpConvertFToS": (("x",), [("float-to-int", "int(x) with x outside [-2^31, 2^31) or NaN",
                                "({0} < -2147483648.0) | ({0} >= 2147483648.0) | ({0} != {0})")]),
    "OpConvertFToU": (("x",), [("float-to-int", "uint(x) with x outside [0, 2^32) or NaN",
                                "({0} < 0.0) | ({0} >= 4294967296.0) | ({0} != {0})")]),
}
_DOMAIN["NClamp"] = _DOMAIN["FClamp"]
_DOMAIN["SClamp"] = _DOMAIN["UClamp"] = _DOMAIN["FClamp"]

# floating-point operations checked for a NaN or an infinity from finite inputs:
# component by component (inputs broadcast), or as a whole
_FLOAT_CW = {"OpFAdd", "OpFSub", "OpFMul", "OpFDiv", "OpFMod", "OpVectorTimesScalar",
             "OpMatrixTimesScalar", "Sin", "Cos", "Tan", "Asin", "Acos", "Atan", "Sinh", "Cosh",
             "Tanh", "Asinh", "Acosh", "Atanh", "Atan2", "Pow", "Exp", "Log", "Exp2", "Log2",
             "Sqrt", "InverseSqrt", "FMix", "SmoothStep", "Degrees"}
_FLOAT_WHOLE = {"OpDot", "OpMatrixTimesVector", "OpVectorTimesMatrix", "OpMatrixTimesMatrix",
                "OpOuterProduct", "Length", "Distance", "Normalize", "FaceForward", "Reflect",
                "Refract", "Cross", "Determinant", "MatrixInverse"}


@dataclasses.dataclass(frozen=True)
class Site:
    line: int | None
    rule: str
    message: str
    names: tuple                 # the inputs recorded, by name
    kinds: tuple                 # and their kinds ("float", "int", "uint")
    bi: int
    bf: int


def _fin(e):
    return f"(({e}) - ({e}) == 0)"


class IntConstants:
    """Integer arguments of the calls a variant build adds, as module-level int64 constants.

    A plain integer argument is typed as its literal value, and Numba would
    compile and resolve a specialisation of the callee per call site (ten
    times the compile time for a shader the size of the paper's aurora);
    NumPy scalars are typed by their type alone.
    """

    def _init_int_constants(self):
        self._int_consts = set()

    def _N(self, x):
        self._int_consts.add(int(x))
        return f"N{int(x)}"

    def generate(self):
        # the constants _N named, at the end (the kernels resolve globals when they compile)
        text = super().generate()
        return text + "".join(f"N{x} = np.int64({x})\n" for x in sorted(self._int_consts))


class CheckGen(IntConstants, CodeGen):
    """The scalar code generator with the sanitizer's checks compiled in."""

    def __init__(self, m, filename, **kw):
        self.sites = {}                      # (line, rule, message) -> Site
        super().__init__(m, filename, **kw)
        self.pix = self.scratch.ni           # the current pixel: id, x, y (the driver sets them)
        self.scratch.ni += 3
        self.const_lines += ["Z = np.float32(0.0)", "ZI = np.int64(0)"]
        self._init_int_constants()

    def per_pixel(self):
        """The driver's lines before each invocation: which pixel (row r, column c) runs."""
        pix = self.pix
        return [f"SI[{pix}] = r * width + c + 1", f"SI[{pix + 1}] = c",
                f"SI[{pix + 2}] = height - 1 - r"]

    # ------------------------------------------------------------ sites
    def _site(self, ins, rule, message, names=(), kinds=()):
        line = (ins.line if ins is not None and ins.line else None) or self.line
        key = (line, rule, message)
        s = self.sites.get(key)
        if s is None:
            s = Site(line, rule, message, tuple(names), tuple(kinds), self.scratch.ni,
                     self.scratch.nf)
            self.scratch.ni += SITE_I
            self.scratch.nf += SITE_F
            self.sites[key] = s
        return s

    @staticmethod
    def _inputs(site, values):
        # float values are float32 already; integers are int32, uint32 or int64
        fl = [str(v) for v, k in zip(values, site.kinds) if k == "float"]
        it = [f"np.int64({v})" for v, k in zip(values, site.kinds) if k != "float"]
        fl += ["Z"] * (3 - len(fl))
        it += ["ZI"] * (3 - len(it))
        return ", ".join(fl[:3] + it[:3])

    # Every check is one call of the same signature: its condition computed without
    # branches (``&``, ``|``, ``not``) and its offsets int64 constants (IntConstants).
    def _ints(self, *xs):
        return ", ".join(self._N(x) for x in xs)

    def _check(self, ins, rule, message, cond, names=(), kinds=(), values=()):
        site = self._site(ins, rule, message, names, kinds)
        self.emit(f"R.hit_if({cond}, S, SI, {self._ints(self.pix, site.bi, site.bf)}, "
                  f"{self._inputs(site, values)})")

    def _kind(self, vid):
        t = self.m.type_of(vid)
        while t.kind in ("vector", "matrix"):
            t = t.elem
        return t.kind

    # ------------------------------------------------------------ per instruction
    def _instruction(self, ins):
        key, args = ins.op, None
        if ins.op == "OpExtInst" and ins.operands[0][1] == self.m.ext_glsl:
            from .spirv import grammar

            key = grammar().glsl_std_450[ins.operands[1][1]]
            args = [v for k, v in ins.operands[2:] if k == "IdRef"]
        elif ins.op in _DOMAIN or ins.op in _FLOAT_CW or ins.op in _FLOAT_WHOLE:
            args = ins.ids()
        if args is None or not (key in _DOMAIN or key in _FLOAT_CW or key in _FLOAT_WHOLE):
            return super()._instruction(ins)
        kinds = [self._kind(a) for a in args]
        vals = [self.val(a) for a in args]
        n = max(len(v) for v in vals)
        cw = all(len(v) in (1, n) for v in vals)
        bvals = [v * n if len(v) == 1 else v for v in vals] if cw else vals
        spec = [[] for _ in range(n)]         # per component: the domain conditions
        if key in _DOMAIN and cw and key != "MatrixInverse":
            names, rules = _DOMAIN[key]
            for k in range(n):
                comp = [f"({v[k]})" for v in bvals]
                for rule, message, fmt in rules:
                    cond = fmt.format(*comp)
                    spec[k].append(cond)
                    self._check(ins, rule, message, cond, names, kinds, comp)
        if key == "MatrixInverse":
            n = self.m.type_of(args[0]).count
            singular = f"(G.determinant{n}(({', '.join(vals[0])},)) == 0)"
            spec = [[singular]] * self.m.types[ins.result_type].size
            self._check(ins, "inverse", "inverse(m) of a singular matrix", singular)
        if key == "Normalize":
            zero = " & ".join(f"(({x}) == 0)" for x in vals[0])
            spec = [[zero]] * self.m.types[ins.result_type].size
            self._check(ins, "normalize", "normalize(v) with v = 0", zero)
        super()._instruction(ins)
        if key in _FLOAT_CW or key in _FLOAT_WHOLE:
            self._nonfinite(ins, key, args, kinds, bvals if cw else vals,
                            cw and key in _FLOAT_CW, spec)

    def _nonfinite(self, ins, key, args, kinds, vals, cw, spec):
        if any(k != "float" for k in kinds) or ins.result not in self.values:
            return
        ext = not key.startswith("Op")
        names = _DOMAIN[key][0] if key in _DOMAIN else \
            (("x", "y", "z") if ext else ("a", "b", "c"))[:len(args)]
        name = _OP_NAME.get(key) or f"{_GLSL_NAME.get(key, key.lower())}({', '.join(names)})"
        res = self.values[ins.result]
        if cw:
            for k, r in enumerate(res):
                ins_k = [v[k] for v in vals]
                cond = " & ".join([f"(not {_fin(r)})"] + [_fin(x) for x in ins_k] +
                                  [f"(not ({c}))" for c in spec[k]])
                self._nan_or_inf(ins, name, names, ins_k, cond, [r])
            return
        fin = self.tmp("fin")
        self.emit(f"{fin} = {' & '.join(_fin(x) for v in vals for x in v)}")
        parts = [fin, "(not (" + " & ".join(_fin(r) for r in res) + "))"]
        parts += [f"(not ({c}))" for c in (spec[0] if spec else [])]
        cond = " & ".join(parts)
        self._nan_or_inf(ins, name, (), (), cond, res)

    def _nan_or_inf(self, ins, name, names, values, cond, res):
        kinds = ("float",) * len(values)
        nan = self._site(ins, "nan", f"{name} gave NaN from finite inputs", names, kinds)
        inf = self._site(ins, "inf", f"{name} overflowed to infinity from finite inputs", names,
                         kinds)
        is_nan = " | ".join(f"(({r}) != ({r}))" for r in res)
        self.emit(f"R.hit_nan_or_inf({cond}, {is_nan}, S, SI, "
                  f"{self._ints(self.pix, nan.bi, nan.bf, inf.bi, inf.bf)}, "
                  f"{self._inputs(nan, values)})")

    def op_DPdx(self, ins):
        base = re.sub(r"(Fine|Coarse)$", "", ins.op[2:])
        name = {"DPdx": "dFdx", "DPdy": "dFdy", "Fwidth": "fwidth"}[base]
        where = f"{self.filename}:{ins.line or self.line}"
        raise Unsupported(f"{where}: {name} needs 2x2 quads, and the checked build runs one "
                          "pixel at a time: check() does not run shaders that take "
                          "derivatives yet")

    op_DPdy = op_Fwidth = op_DPdxFine = op_DPdyFine = op_DPdxCoarse = op_DPdyCoarse = op_DPdx
    op_FwidthFine = op_FwidthCoarse = op_DPdx

    # ------------------------------------------------------------ indices
    def op_AccessChain(self, ins):
        ids = ins.ids()
        t = self.pointer(ids[0]).type
        for idx in ids[1:]:
            if t.kind == "struct":
                t = t.members[int(self.m.constants[idx][1][0])]
                continue
            if idx not in self.m.constants:
                e = self.val(idx)[0]
                self._check(ins, "index", f"index i outside [0, {t.count - 1}] of a {t.glsl()}",
                            f"(({e}) < 0) | (({e}) >= {t.count})", ("i",), (self._kind(idx),), (e,))
            t = t.elem
        super().op_AccessChain(ins)

    op_InBoundsAccessChain = op_AccessChain

    def _vector_index(self, ins, vec, idx):
        n = self.m.type_of(vec).count
        e = self.val(idx)[0]
        self._check(ins, "index", f"index i outside [0, {n - 1}] of a "
                    f"{self.m.type_of(vec).glsl()}", f"(({e}) < 0) | (({e}) >= {n})", ("i",),
                    (self._kind(idx),), (e,))

    def op_VectorExtractDynamic(self, ins):
        self._vector_index(ins, *ins.ids()[:2])
        super().op_VectorExtractDynamic(ins)

    def op_VectorInsertDynamic(self, ins):
        ids = ins.ids()
        self._vector_index(ins, ids[0], ids[2])
        super().op_VectorInsertDynamic(ins)

    # ------------------------------------------------------------ uninitialised locals
    def _prologue(self, f):
        self.tracked = {}
        for v in f.variables:
            name = self.m.names.get(v.result, "")
            if len(v.operands) > 1 or not name:
                continue
            self.tracked[v.result] = name
            self.emit(f"_w{v.result} = False")

    def store(self, p, exprs, ins):
        super().store(p, exprs, ins)
        if p.var in getattr(self, "tracked", {}):
            self.emit(f"_w{p.var} = True")

    def op_Load(self, ins):
        src = ins.ids()[0]
        t = self.m.types[ins.result_type]
        var = self.pointer(src).var if self.m.type_of(src).kind == "pointer" else None
        if var in self.tracked and t.kind != "sampled_image":
            self._check(ins, "uninitialised", f"read of {self.tracked[var]} before anything "
                        "was stored to it", f"(not _w{var})")
        super().op_Load(ins)


# ---------------------------------------------------------------- the report

@dataclasses.dataclass(frozen=True)
class Finding:
    """One site that fired: a source line and a rule, the pixels it fired at, an example."""

    line: int | None
    rule: str
    message: str
    pixels: int
    example: tuple               # (x, y): the pixel's window coordinates, gl_FragCoord.xy - 0.5
    inputs: dict                 # the operation's inputs at the example pixel, by name


@dataclasses.dataclass
class CheckReport:
    """What ``Program.check`` found; ``findings`` in source order, ``image`` the render."""

    filename: str
    size: tuple
    findings: list
    image: np.ndarray
    source: str = ""

    @property
    def clean(self):
        return not self.findings

    def __str__(self):
        return self.format()

    def format(self):
        w, h = self.size
        if self.clean:
            return f"{self.filename}: no undefined behaviour found in {w}x{h} pixels"
        lines = self.source.splitlines()
        n = len(self.findings)
        out = [f"{self.filename}: {n} finding{'s' if n != 1 else ''} in {w}x{h} pixels"]
        for f in self.findings:
            where = f"line {f.line}" if f.line else "line ?"
            share = 100.0 * f.pixels / (w * h)
            out.append(f"  {where}: {f.message}: {f.pixels} pixel{'s' if f.pixels != 1 else ''}"
                       f" ({share:.3g}%), e.g. ({f.example[0]}, {f.example[1]})"
                       + (": " + ", ".join(f"{k} = {_fmt(v)}" for k, v in f.inputs.items())
                          if f.inputs else ""))
            if f.line and 0 < f.line <= len(lines):
                out.append(f"      {f.line:>4} | {lines[f.line - 1].strip()}")
        return "\n".join(out)


def _fmt(v):
    return f"{v:.7g}" if isinstance(v, float) else str(v)


def findings(gen: CheckGen, scratches):
    """Merge the per-thread scratch arrays into findings (sorted by line, then rule)."""
    out = []
    for s in gen.sites.values():
        count = sum(int(SI[s.bi]) for _, SI in scratches)
        if count == 0:
            continue
        S, SI = min(((S, SI) for S, SI in scratches if SI[s.bi] > 0),
                    key=lambda p: int(p[1][s.bi + 2]))
        inputs = {}
        kf = ki = 0
        for name, kind in zip(s.names, s.kinds):
            if kind == "float":
                inputs[name] = float(S[s.bf + kf])
                kf += 1
            else:
                v = int(SI[s.bi + 5 + ki])
                inputs[name] = v & 0xFFFFFFFF if kind == "uint" else v
                ki += 1
        out.append(Finding(s.line, s.rule, s.message, count,
                           (int(SI[s.bi + 3]), int(SI[s.bi + 4])), inputs))
    out.sort(key=lambda f: (f.line or 0, f.rule, f.message))
    return out


_lock = threading.Lock()


def check(prog, size, attributes=None, indices=None, *, uniforms=None, textures=None,
          threads=None, loop_budget=None, **draw_options):
    """Render ``prog`` with the checks compiled in: a :class:`CheckReport`."""
    from .program import Program, ProgramError, _build, module_is_fragment

    if not module_is_fragment(prog._gen):
        raise ProgramError(f"{prog.filename}: check() runs fragment shaders")
    if prog.vertex is None and (attributes is not None or indices is not None or draw_options):
        raise ProgramError(f"{prog.filename}: attributes, indices and draw options are for "
                           "a vertex + fragment program; this one runs full screen")
    with _lock:                    # one check at a time per process: the sink is shared
        checked = prog.__dict__.get("_checked")
        if checked is None:
            gen, mod, path = _build(prog.source, "frag", prog.filename,
                                    precision=prog.precision, variant="check")
            checked = Program(prog.source, prog.filename, gen, mod, path, style=prog.style)
            if prog.vertex is not None:
                checked.vertex, checked.attributes = prog.vertex, prog.attributes
                checked.uniforms = prog.uniforms
            prog._checked = checked
        scratches = []
        checked._scratch_sink = scratches
        try:
            if prog.vertex is None:
                img = checked.render_outputs(size, uniforms=uniforms, textures=textures,
                                             threads=threads, loop_budget=loop_budget)[0]
            else:
                img = checked.draw(size, attributes, indices, uniforms=uniforms,
                                   textures=textures, threads=threads, loop_budget=loop_budget,
                                   **draw_options)
        finally:
            checked._scratch_sink = None
    return CheckReport(prog.filename, tuple(size), findings(checked._gen, scratches), img,
                       prog.user_source)


__all__ = ["CheckGen", "CheckReport", "Finding", "check"]
