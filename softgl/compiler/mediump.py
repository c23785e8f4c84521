"""``precision="mediump"``: mediump values computed in IEEE half precision.

glslang marks every value and variable of ``mediump`` precision (written,
or from a ``precision mediump float;`` default) with SPIR-V's
``RelaxedPrecision``; desktop GLSL (``#version 330``) ignores precision
qualifiers, as its spec says, and gets no marks.  :class:`MediumpGen` is
the scalar code generator rounding, as a GPU that honours the qualifier
with fp16 arithmetic would:

* the result of every marked floating-point operation, component by
  component, to the nearest binary16 value (``runtime.f16``: ties to even,
  overflow to infinity, half's subnormals);
* every float operand of a marked operation that is not itself marked
  (a constant, a ``highp`` value), before the operation;
* every value stored to a marked variable, except a shader output: the
  attachment's format decides what an output keeps (a ``highp`` value
  written to a ``mediump`` output reaches an RGBA32F target whole), which
  is also what llvmpipe does.

Each operation is still evaluated in float32 with softgl's built-ins and
then rounded, so a mediump ``sin`` is the float32 ``sin`` rounded to half,
not a half-precision polynomial.  Integers stay 32-bit (``mediump int``'s
16 bits are a minimum range, which 32 bits satisfy).
"""

from __future__ import annotations

from .codegen import CodeGen
from .module import OUTPUT


class MediumpGen(CodeGen):
    """The scalar code generator with mediump values rounded to binary16."""

    def __init__(self, m, filename, **kw):
        super().__init__(m, filename, **kw)
        self.relaxed = {k for k, d in m.decorations.items() if "RelaxedPrecision" in d}
        self._marked = False

    def _kinds(self, vid):
        t = self.m.type_of(vid)
        if t.kind == "pointer":
            t = t.elem
        try:
            return t.flat()
        except ValueError:                     # images and samplers: nothing to round
            return []

    @staticmethod
    def _round(exprs, kinds):
        return [f"R.f16({e})" if k == "float" else e for e, k in zip(exprs, kinds)] + \
            list(exprs[len(kinds):])

    def _instruction(self, ins):
        self._marked = ins.result in self.relaxed and ins.op not in (
            "OpLoad", "OpAccessChain", "OpInBoundsAccessChain", "OpVariable")
        try:
            super()._instruction(ins)
        finally:
            self._marked = False

    def val(self, vid):
        v = super().val(vid)
        if self._marked and vid not in self.relaxed:
            return self._round(v, self._kinds(vid))
        return v

    def define(self, vid, exprs, hint=None):
        if vid in self.relaxed:
            exprs = self._round(exprs, self._kinds(vid))
        return super().define(vid, exprs, hint)

    def store(self, p, exprs, ins):
        g = self.m.globals.get(p.var)
        if p.var in self.relaxed and not (g is not None and g[1] == OUTPUT):
            exprs = self._round(list(exprs), p.type.flat())
        super().store(p, exprs, ins)
