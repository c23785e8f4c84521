"""``precision="spec-minimum"``: the least accuracy GLSL ES 3.00 allows.

:class:`SpecMinGen` is the scalar code generator that computes every
operation the spec's precision table bounds with the functions of
:mod:`.worstcase`, which return the correctly rounded result moved as
far as the bound allows (up or down by a hash of the inputs), and the
operations the table defines by a formula by that formula, so they
inherit its error.  It is always composed with :class:`.mediump.MediumpGen`:
a ``mediump`` value is binary16, as in ``precision="mediump"``, and its
operations take the table's half-precision bounds.  The result is a
render from a GPU that is conformant but no better: where a shader's look
depends on more accuracy than the spec promises, it shows.

What changes (per component), and what does not:

* ``a / b``, ``mod``, ``OpFRem`` (through the division), ``exp``,
  ``exp2``, ``log``, ``log2``, ``inversesqrt``, ``sqrt``, ``pow``, the
  trigonometric and hyperbolic functions and their inverses,
  ``smoothstep``, ``length``, ``distance``, ``normalize`` and ``refract``
  (through their square roots);
* not: ``+``, ``-``, ``*``, comparisons, conversions, ``floor``, ``fract``,
  ``min``, ``max``, ``clamp``, ``mix``, ``dot``, ``cross``, ``reflect``
  and the other functions the table says are correctly rounded or built
  from correctly rounded operations (softgl computes them so already),
  nor what the table leaves undefined without a Vulkan bound either
  (``determinant``, ``inverse``, texture filtering): those stay softgl's
  exact ones.
"""

from __future__ import annotations

from .mediump import MediumpGen

# GLSL.std.450 instructions computed by worstcase's function of the same (lower-case) name
_WORST = {"Exp": "exp", "Exp2": "exp2", "Log": "log", "Log2": "log2",
          "InverseSqrt": "inversesqrt", "Sqrt": "sqrt", "Pow": "pow", "Sin": "sin",
          "Cos": "cos", "Tan": "tan", "Asin": "asin", "Acos": "acos", "Atan": "atan",
          "Atan2": "atan2", "Sinh": "sinh", "Cosh": "cosh", "Tanh": "tanh", "Asinh": "asinh",
          "Acosh": "acosh", "Atanh": "atanh", "SmoothStep": "smoothstep"}


class SpecMinGen(MediumpGen):
    """The scalar code generator at the least accuracy GLSL ES 3.00 allows."""

    def __init__(self, m, filename, **kw):
        super().__init__(m, filename, **kw)
        self.const_lines += ["H0 = np.int64(0)", "H1 = np.int64(1)"]

    def generate(self):
        text = super().generate()
        head = "from softgl.compiler import runtime as R\n"
        return text.replace(head, head + "from softgl.compiler import worstcase as W\n", 1)

    def _half(self, ins):
        return "H1" if ins.result in self.relaxed else "H0"

    def _worst(self, ins, ids, fn):
        h = self._half(ins)
        self._map_ids(ins, ids, f"W.{fn}(" + "".join("{}, " for _ in ids) + h + ")")

    def _im(self, ins, e):
        """An intermediate value of a formula: rounded to binary16 in a mediump operation."""
        return f"R.f16({e})" if ins.result in self.relaxed else e

    def op_FDiv(self, ins):
        self._worst(ins, ins.ids()[:2], "div")

    def op_FMod(self, ins):
        self._worst(ins, ins.ids()[:2], "mod")

    def op_FRem(self, ins):
        self._worst(ins, ins.ids()[:2], "frem")

    def op_ExtInst(self, ins):
        ops = ins.operands
        if ops[0][1] == self.m.ext_glsl:
            from .spirv import grammar

            name = grammar().glsl_std_450[ops[1][1]]
            args = [v for k, v in ops[2:] if k == "IdRef"]
            if name in _WORST:
                return self._worst(ins, args, _WORST[name])
            h = getattr(self, f"_std_{name}", None)
            if h is not None:
                return h(ins, args)
        return super().op_ExtInst(ins)

    # the geometric functions whose table entry is a formula with a square root in it
    def _dot(self, ins, a, b):
        n = len(a)
        if n == 1:
            return self._im(ins, f"({a[0]} * {b[0]})")
        return self._im(ins, f"G.dot{n}(({', '.join(a)},), ({', '.join(b)},))")

    def _std_Length(self, ins, args):
        v = self.val(args[0])
        self.define(ins.result, [f"W.sqrt({self._dot(ins, v, v)}, {self._half(ins)})"])

    def _std_Distance(self, ins, args):
        a, b = self.val(args[0]), self.val(args[1])
        d = self.tmp("d")
        self.emit(f"{d} = ({', '.join(self._im(ins, f'({x} - {y})') for x, y in zip(a, b))},)")
        dv = [f"{d}[{k}]" for k in range(len(a))]
        self.define(ins.result, [f"W.sqrt({self._dot(ins, dv, dv)}, {self._half(ins)})"])

    def _std_Normalize(self, ins, args):
        v = self.val(args[0])
        s = self.tmp("s")
        self.emit(f"{s} = W.inversesqrt({self._dot(ins, v, v)}, {self._half(ins)})")
        self.define(ins.result, [f"({x} * {s})" for x in v])

    def _std_Refract(self, ins, args):
        # k = 1 - eta * eta * (1 - dot(N, I) * dot(N, I));
        # k < 0 ? 0 : eta * I - (eta * dot(N, I) + sqrt(k)) * N
        i, n = self.val(args[0]), self.val(args[1])
        eta = self.val(args[2])[0]
        im = lambda e: self._im(ins, e)                                     # noqa: E731
        d, k, s = self.tmp("d"), self.tmp("k"), self.tmp("s")
        self.emit(f"{d} = {self._dot(ins, n, i)}")
        self.emit(f"{k} = " + im(f"(np.float32(1.0) - " + im(f"({im(f'({eta} * {eta})')} * " +
                                                          im(f"(np.float32(1.0) - {im(f'({d} * {d})')})")
                                                          + ")") + ")"))
        self.emit(f"{s} = " + im(f"({im(f'({eta} * {d})')} + W.sqrt({k}, {self._half(ins)}))"))
        self.define(ins.result, [
            f"(np.float32(0.0) if {k} < 0 else " + im(f"({im(f'({eta} * {x})')} - "
                                                     f"{im(f'({s} * {y})')})") + ")"
            for x, y in zip(i, n)])
