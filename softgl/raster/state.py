"""GL's fixed-function state for :func:`softgl.raster.draw` and :func:`~softgl.raster.shade_fullscreen`.

:class:`RenderState` holds what GL 3.3 sets with ``glBlendFuncSeparate``,
``glBlendEquationSeparate``, ``glBlendColor``, ``glColorMask``,
``glDepthFunc``, ``glDepthMask``, ``glCullFace``, ``glFrontFace``,
``glPolygonOffset``, ``GL_DEPTH_CLAMP`` and ``glScissor``, under the names
moderngl gives them,
with ``glStencilFuncSeparate``, ``glStencilOpSeparate`` and
``glStencilMaskSeparate`` as :class:`StencilFace` records.
A draw takes one (``state=``) or the same names as keyword arguments, or
both (the keywords override the record's fields)::

    draw(fb, pos, vary, idx, frag, blend=("src_alpha", "one_minus_src_alpha"))
    decal = RenderState(depth_func="lequal", polygon_offset=(-1.0, -1.0))
    draw(fb, pos, vary, idx, frag, state=decal, color_mask=(True, True, True, False))

Values are GL's, by lower-case name without ``GL_`` (``"one_minus_src_alpha"``,
``"reverse_subtract"``, ``"gequal"``) or as GL's enum values (moderngl's
constants: ``moderngl.SRC_ALPHA``, ``moderngl.MAX``); depth functions also
as moderngl's symbols (``"<="``, ``"!="``, ``"0"`` for never, ``"1"`` for
always).

The kernels get the state as two tuples of numbers (:meth:`RenderState.packed`):
a tuple is passed by value, so the tile loop keeps it in registers, and the
default state takes the same branch per fragment as before it existed.

What is softgl's own (GL leaves it to the implementation or the format):

* Targets are float (RGBA32F), so as GL specifies for floating-point
  attachments nothing is clamped: not the source, the destination, the
  blend colour nor the factors.  ``min`` and ``max`` of a NaN are
  undefined in GL; here they are Python's ``min(src, dst)`` and
  ``max(src, dst)``: a NaN source gives NaN, a NaN destination the source.
* The depth buffer is float32.  The polygon offset's ``r`` is then, as GL
  specifies for floating-point depth, ``2**(e - 23)`` with ``e`` the
  exponent of the largest depth of the primitive; softgl takes the largest
  depth of each piece's plane over its pixel bounding box (a bound on the
  primitive's largest depth, so ``r`` can be one power of two larger than
  a tight bound gives), and at least ``2**-126``.  ``m`` is
  ``max(|dz/dx|, |dz/dy|)``, the bound GL allows in place of the gradient's
  length.  The offset is added to each fragment's float32 depth (in
  float64, then rounded), so ``units=-1`` moves a depth in that binade by
  exactly one step; the result is clamped to [0, 1], as every depth is.
  A draw with a polygon offset does without the per-tile early depth test.
* With ``depth_clamp`` a vertex's window depth is held within +-2**40
  before interpolation (only a vertex within 2**-40 of the eye plane gets
  there), so depth planes stay finite; GL interpolates the unclamped value.
* Dual-source blend factors (``src1_color`` ...) need a second fragment
  output, which a fragment function does not have: refused.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .tile import (
    DEPTH_ALWAYS, DEPTH_EQUAL, DEPTH_GEQUAL, DEPTH_GREATER, DEPTH_LEQUAL, DEPTH_LESS, DEPTH_NEVER,
    DEPTH_NOTEQUAL,
)

# GL's enum values, used as the kernels' codes too.
ZERO = 0
ONE = 1
SRC_COLOR = 0x0300
ONE_MINUS_SRC_COLOR = 0x0301
SRC_ALPHA = 0x0302
ONE_MINUS_SRC_ALPHA = 0x0303
DST_ALPHA = 0x0304
ONE_MINUS_DST_ALPHA = 0x0305
DST_COLOR = 0x0306
ONE_MINUS_DST_COLOR = 0x0307
SRC_ALPHA_SATURATE = 0x0308
CONSTANT_COLOR = 0x8001
ONE_MINUS_CONSTANT_COLOR = 0x8002
CONSTANT_ALPHA = 0x8003
ONE_MINUS_CONSTANT_ALPHA = 0x8004

FACTORS = {
    "zero": ZERO, "one": ONE, "src_color": SRC_COLOR, "one_minus_src_color": ONE_MINUS_SRC_COLOR,
    "src_alpha": SRC_ALPHA, "one_minus_src_alpha": ONE_MINUS_SRC_ALPHA, "dst_alpha": DST_ALPHA,
    "one_minus_dst_alpha": ONE_MINUS_DST_ALPHA, "dst_color": DST_COLOR,
    "one_minus_dst_color": ONE_MINUS_DST_COLOR, "src_alpha_saturate": SRC_ALPHA_SATURATE,
    "constant_color": CONSTANT_COLOR, "one_minus_constant_color": ONE_MINUS_CONSTANT_COLOR,
    "constant_alpha": CONSTANT_ALPHA, "one_minus_constant_alpha": ONE_MINUS_CONSTANT_ALPHA,
}
_DUAL_SOURCE = {"src1_color": 0x88F9, "one_minus_src1_color": 0x88FA, "src1_alpha": 0x8589,
                "one_minus_src1_alpha": 0x88FB}

FUNC_ADD = 0x8006
MIN = 0x8007
MAX = 0x8008
FUNC_SUBTRACT = 0x800A
FUNC_REVERSE_SUBTRACT = 0x800B
EQUATIONS = {"add": FUNC_ADD, "subtract": FUNC_SUBTRACT, "reverse_subtract": FUNC_REVERSE_SUBTRACT,
             "min": MIN, "max": MAX}

#: The presets :func:`draw` has always had, as GL factors.
BLEND_PRESETS = {"alpha": (SRC_ALPHA, ONE_MINUS_SRC_ALPHA, SRC_ALPHA, ONE_MINUS_SRC_ALPHA),
                 "additive": (ONE, ONE, ONE, ONE)}

#: Every depth function of GL, by name, moderngl symbol and GL enum value.
DEPTH_FUNCTIONS = {
    "never": DEPTH_NEVER, "less": DEPTH_LESS, "equal": DEPTH_EQUAL, "lequal": DEPTH_LEQUAL,
    "greater": DEPTH_GREATER, "notequal": DEPTH_NOTEQUAL, "gequal": DEPTH_GEQUAL,
    "always": DEPTH_ALWAYS,
}
_DEPTH_SYMBOLS = {"0": "never", "<": "less", "==": "equal", "<=": "lequal", ">": "greater",
                  "!=": "notequal", ">=": "gequal", "1": "always"}
_DEPTH_ENUMS = {0x0200 + k: name for k, name in enumerate(
    ("never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always"))}

#: GL's glCullFace modes; culling off is None.
CULL_MODES = ("back", "front", "front_and_back")
FRONT_FACES = ("ccw", "cw")

# Slots of the packed integer state (RenderState.packed()[0]).
S_BLEND = 0          # 1: blending on
S_EQ_RGB = 1
S_EQ_ALPHA = 2
S_SRC_RGB = 3
S_DST_RGB = 4
S_SRC_ALPHA = 5
S_DST_ALPHA = 6
S_MASK = 7           # colour write mask, bit k for channel k (15: all)
S_DEPTH_TEST = 8
S_DEPTH_FUNC = 9
S_DEPTH_WRITE = 10
S_OFFSET = 11        # 1: polygon offset on
S_STENCIL = 12       # 1: stencil test on
S_FRONT_CCW = 13     # 1: counter-clockwise triangles are front faces
S_STENCIL_FRONT = 14  # 14..20: the front faces' StencilFace.packed()
S_STENCIL_BACK = 21   # 21..27: the back faces'
# offsets inside a face's seven
SF_FUNC = 0
SF_REF = 1
SF_VALUE_MASK = 2
SF_SFAIL = 3
SF_DPFAIL = 4
SF_DPPASS = 5
SF_WRITE_MASK = 6
S_WRITE = 28         # how the tile loops write colour: write_kind()
# Slots of the packed float state (RenderState.packed()[1]).
F_COLOR = 0          # 0..3: the blend colour
F_OFFSET_FACTOR = 4
F_OFFSET_UNITS = 5

_GL_NAMES = {v: k for k, v in {**FACTORS, **EQUATIONS}.items()}


def _name(value, what):
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{what} must be a GL name or enum value, got {value!r}")
    if isinstance(value, (int, np.integer)):
        return _GL_NAMES.get(int(value), value)
    if isinstance(value, str):
        name = value.lower()
        return name[3:] if name.startswith("gl_") else name
    return value


def _factor(value):
    name = _name(value, "a blend factor")
    if name in _DUAL_SOURCE or value in _DUAL_SOURCE.values():
        raise ValueError(f"blend factor {value!r} is a dual-source factor: it needs a second "
                         "fragment output, which draw's fragment function does not have")
    if not isinstance(name, str) or name not in FACTORS:
        raise ValueError(f"blend factor must be one of {sorted(FACTORS)} (or its GL enum value), "
                         f"got {value!r}")
    return FACTORS[name]


def _equation(value):
    name = _name(value, "a blend equation")
    if not isinstance(name, str) or name not in EQUATIONS:
        raise ValueError(f"blend_equation must be one of {sorted(EQUATIONS)} (or its GL enum "
                         f"value), or a pair (rgb, alpha) of them, got {value!r}")
    return EQUATIONS[name]


def _pair(value, what):
    """One value for both RGB and alpha, or a pair (rgb, alpha)."""
    if isinstance(value, (tuple, list)):
        if len(value) != 2:
            raise ValueError(f"{what} must be one value or a pair (rgb, alpha), got {value!r}")
        return tuple(value)
    return (value, value)


def blend_factors(blend):
    """``blend`` as GL's (src_rgb, dst_rgb, src_alpha, dst_alpha) factor codes, or None (off)."""
    if blend is None or (isinstance(blend, str) and blend.lower() == "none"):
        return None
    if isinstance(blend, str):
        if blend.lower() in BLEND_PRESETS:
            return BLEND_PRESETS[blend.lower()]
        raise ValueError(f"blend must be None, 'alpha', 'additive', (src, dst) or (src_rgb, "
                         f"dst_rgb, src_alpha, dst_alpha) GL factors, got {blend!r}")
    try:
        vals = tuple(blend)
    except TypeError:
        vals = ()
    if len(vals) == 2:
        vals = vals + vals
    if len(vals) != 4:
        raise ValueError(f"blend must be None, 'alpha', 'additive', (src, dst) or (src_rgb, "
                         f"dst_rgb, src_alpha, dst_alpha) GL factors, got {blend!r}")
    return tuple(_factor(v) for v in vals)


def depth_function(value):
    """A depth function's kernel code, from its name, moderngl symbol or GL enum value."""
    name = value
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        name = _DEPTH_ENUMS.get(int(value), value)
    elif isinstance(value, str):
        name = _DEPTH_SYMBOLS.get(value.strip(), value.lower())
    if not isinstance(name, str) or name not in DEPTH_FUNCTIONS:
        raise ValueError(f"depth_func must be one of {list(DEPTH_FUNCTIONS)} (or moderngl's "
                         f"{list(_DEPTH_SYMBOLS)}), got {value!r}")
    return DEPTH_FUNCTIONS[name]


def _numbers(value, n, what):
    try:
        vals = tuple(value)
    except TypeError:
        vals = ()
    ok = len(vals) == n and all(isinstance(v, (int, float, np.integer, np.floating))
                                and not isinstance(v, (bool, np.bool_)) for v in vals)
    if not ok or not all(math.isfinite(float(v)) for v in vals):
        raise ValueError(f"{what} must be {n} finite numbers, got {value!r}")
    return tuple(float(v) for v in vals)


def _flag(value, what):
    if not isinstance(value, (bool, np.bool_, int, np.integer)) or value not in (0, 1):
        raise ValueError(f"{what} must be True or False, got {value!r}")
    return bool(value)


KEEP = 0x1E00
REPLACE = 0x1E01
INCR = 0x1E02
DECR = 0x1E03
INVERT = 0x150A
INCR_WRAP = 0x8507
DECR_WRAP = 0x8508
#: GL's stencil operations (glStencilOp), by name.
STENCIL_OPS = {"keep": KEEP, "zero": ZERO, "replace": REPLACE, "incr": INCR, "decr": DECR,
               "invert": INVERT, "incr_wrap": INCR_WRAP, "decr_wrap": DECR_WRAP}
_STENCIL_OP_NAMES = {v: k for k, v in STENCIL_OPS.items()}


def _stencil_op(value, what):
    if isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_)):
        value = _STENCIL_OP_NAMES.get(int(value), value)
    name = value.lower() if isinstance(value, str) else value
    if isinstance(name, str) and name.startswith("gl_"):
        name = name[3:]
    if not isinstance(name, str) or name not in STENCIL_OPS:
        raise ValueError(f"stencil {what} must be one of {list(STENCIL_OPS)} (or its GL enum "
                         f"value), got {value!r}")
    return STENCIL_OPS[name]


def _whole(value, what):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"stencil {what} must be a whole number, got {value!r}")
    return int(value)


@dataclasses.dataclass(frozen=True)
class StencilFace:
    """GL's stencil state of one face: ``glStencilFuncSeparate``, ``glStencilOpSeparate``,
    ``glStencilMaskSeparate``.

    A fragment passes when ``(ref & value_mask) func (stored & value_mask)``
    (``func`` one of the depth functions' names); ``sfail`` is applied when
    it fails, ``dpfail`` when it passes and the depth test fails, ``dppass``
    when both pass (or the depth test is off); only the bits of
    ``write_mask`` are written.  The stencil buffer has 8 bits:
    ``ref`` is clamped to [0, 255] as GL clamps it, ``incr``/``decr``
    saturate there and the ``_wrap`` forms wrap.
    """

    func: object = "always"
    ref: int = 0
    value_mask: int = 0xFF
    sfail: object = "keep"
    dpfail: object = "keep"
    dppass: object = "keep"
    write_mask: int = 0xFF

    def __post_init__(self):
        self.packed()

    def packed(self):
        """(func, ref, value_mask, sfail, dpfail, dppass, write_mask) as the kernels read them."""
        ref = min(max(_whole(self.ref, "ref"), 0), 255)
        return (depth_function(self.func), ref, _whole(self.value_mask, "value_mask") & 0xFF,
                _stencil_op(self.sfail, "sfail"), _stencil_op(self.dpfail, "dpfail"),
                _stencil_op(self.dppass, "dppass"), _whole(self.write_mask, "write_mask") & 0xFF)


def _stencil_face(value, what):
    if value is None or isinstance(value, StencilFace):
        return value
    if isinstance(value, dict):
        try:
            return StencilFace(**value)
        except TypeError as exc:
            raise ValueError(f"{what}: {exc}") from None
    raise ValueError(f"{what} must be None, a StencilFace or a dict of its fields, got "
                     f"{type(value).__name__}")


# How the tile loops write a fragment's colour: stored as it comes, the two
# common blends written out inline, or anything else through the general
# blend (a function call per fragment, not inlined: its branches would make
# every fragment function's tile loop slow to compile).
WRITE_PLAIN = 0
WRITE_ALPHA = 1        # ("src_alpha", "one_minus_src_alpha"), add, every channel
WRITE_ADDITIVE = 2     # ("one", "one"), add, every channel
WRITE_GENERAL = 3


def write_kind(ints):
    """WRITE_PLAIN ... WRITE_GENERAL for the packed state's first slots."""
    if ints[S_MASK] != 15:
        return WRITE_GENERAL
    if not ints[S_BLEND]:
        return WRITE_PLAIN
    add = ints[S_EQ_RGB] == FUNC_ADD and ints[S_EQ_ALPHA] == FUNC_ADD
    factors = tuple(ints[S_SRC_RGB:S_DST_ALPHA + 1])
    if add and factors == BLEND_PRESETS["alpha"]:
        return WRITE_ALPHA
    if add and factors == BLEND_PRESETS["additive"]:
        return WRITE_ADDITIVE
    return WRITE_GENERAL


@dataclasses.dataclass(frozen=True)
class RenderState:
    """The fixed-function state of one draw (GL 3.3's, see the module docstring).

    * ``blend``: None (off), ``"alpha"``, ``"additive"``, ``(src, dst)`` or
      ``(src_rgb, dst_rgb, src_alpha, dst_alpha)`` GL factors;
    * ``blend_equation``: ``"add"`` (default), ``"subtract"``,
      ``"reverse_subtract"``, ``"min"``, ``"max"``, or a pair (rgb, alpha);
    * ``blend_color``: the constant colour of the ``constant_*`` factors;
    * ``color_mask``: four bools, the channels written;
    * ``depth_test``, ``depth_func`` (GL's eight), ``depth_write``;
    * ``cull``: None, ``"back"``, ``"front"`` or ``"front_and_back"``;
      ``front_face``: ``"ccw"`` (default) or ``"cw"``, in window
      coordinates (y up);
    * ``polygon_offset``: None or ``(factor, units)``;
    * ``depth_clamp``: GL_DEPTH_CLAMP: no clipping at the near and far
      planes, each fragment's depth clamped to [0, 1] instead;
    * ``scissor``: None or ``(x, y, width, height)`` in window pixels, y up;
    * ``stencil``: None (the stencil test off) or a :class:`StencilFace`
      (or a dict of its fields) for both faces, or for front faces when
      ``stencil_back`` gives the back faces' own.  A target without a
      stencil attachment passes the test and keeps no stencil, as GL.
    """

    blend: object = None
    blend_equation: object = "add"
    blend_color: tuple = (0.0, 0.0, 0.0, 0.0)
    color_mask: tuple = (True, True, True, True)
    depth_test: bool = True
    depth_func: object = "less"
    depth_write: bool = True
    cull: str | None = None
    front_face: str = "ccw"
    polygon_offset: tuple | None = None
    depth_clamp: bool = False
    scissor: tuple | None = None
    stencil: StencilFace | None = None
    stencil_back: StencilFace | None = None

    def __post_init__(self):
        for name in ("stencil", "stencil_back"):      # a dict of fields becomes a StencilFace
            object.__setattr__(self, name, _stencil_face(getattr(self, name), name))
        self.packed()        # every field checked when the record is made

    @classmethod
    def of(cls, state=None, options=None) -> "RenderState":
        """``state`` (a RenderState or None) with ``options`` (field names) overriding it.

        ``cull_back=True`` is accepted as the older spelling of ``cull="back"``.
        """
        if state is not None and not isinstance(state, RenderState):
            raise ValueError(f"state must be a RenderState or None, got {type(state).__name__}")
        options = dict(options or {})
        if "cull_back" in options:
            cull_back = _flag(options.pop("cull_back"), "cull_back")
            if "cull" in options and cull_back:
                raise ValueError("give cull= or cull_back=, not both")
            options.setdefault("cull", "back" if cull_back else None)
        fields = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(options) - fields)
        if unknown:
            raise TypeError(f"unknown render state option {unknown[0]!r}; the options are "
                            f"{sorted(fields)} (and cull_back)")
        base = state if state is not None else cls()
        return dataclasses.replace(base, **options) if options else base

    def packed(self):
        """``(ints, floats)``: the state as the kernels read it (slots S_* and F_*)."""
        factors = blend_factors(self.blend)
        eq_rgb, eq_alpha = (_equation(v) for v in _pair(self.blend_equation, "blend_equation"))
        color = _numbers(self.blend_color, 4, "blend_color")
        try:
            mask_vals = tuple(self.color_mask)
        except TypeError:
            mask_vals = ()
        if len(mask_vals) != 4:
            raise ValueError(f"color_mask must be four bools (r, g, b, a), got {self.color_mask!r}")
        mask = sum(int(_flag(v, "color_mask")) << k for k, v in enumerate(mask_vals))
        func = depth_function(self.depth_func)
        offset = (0.0, 0.0)
        if self.polygon_offset is not None:
            offset = _numbers(self.polygon_offset, 2, "polygon_offset (factor, units)")
        self.cull_bits()
        front = _stencil_face(self.stencil, "stencil")
        back = _stencil_face(self.stencil_back, "stencil_back")
        if back is not None and front is None:
            raise ValueError("stencil_back needs stencil= (the front faces' state, "
                             "which turns the test on)")
        faces = (front or StencilFace()).packed() + (back or front or StencilFace()).packed()
        ints = (int(factors is not None), eq_rgb, eq_alpha) + (factors or BLEND_PRESETS["additive"]) \
            + (mask, int(_flag(self.depth_test, "depth_test")), func,
               int(_flag(self.depth_write, "depth_write")), int(self.polygon_offset is not None),
               int(front is not None), int(self.front_face == "ccw")) + faces
        return ints + (write_kind(ints),), color + offset

    def cull_bits(self):
        """The setup's culling code: bit 0 drops clockwise triangles, bit 1 counter-clockwise
        ones, bit 2 is the depth clamp."""
        if self.cull is not None and self.cull not in CULL_MODES:
            raise ValueError(f"cull must be None or one of {list(CULL_MODES)}, got {self.cull!r}")
        if self.front_face not in FRONT_FACES:
            raise ValueError(f"front_face must be one of {list(FRONT_FACES)}, got "
                             f"{self.front_face!r}")
        clamp = 4 if _flag(self.depth_clamp, "depth_clamp") else 0     # setup.CULL_DEPTH_CLAMP
        if self.cull is None:
            return clamp
        back, front = (1, 2) if self.front_face == "ccw" else (2, 1)
        return clamp | {"back": back, "front": front, "front_and_back": 3}[self.cull]


#: The state a draw has when nothing is set (GL's defaults, with the depth test on).
DEFAULT = RenderState()
