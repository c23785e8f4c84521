"""GLSL built-in functions as Numba-jitted Python, for kernels and for tests.

Representation (the one convention to remember)
------------------------------------------------
* ``float``: a scalar.  Pass ``np.float32`` values to get GLSL ``highp``
  (IEEE single precision) arithmetic; Python floats compile a float64
  specialisation of the same code, which reference twins use.
* ``vecN``: a tuple of N scalars, ``(x, y, z)``.  Numba keeps small tuples in
  registers, so they cost nothing in a pixel loop.  Because ``+`` on tuples
  concatenates, vector operations carry a width suffix: ``add3(a, b)`` is
  GLSL ``a + b`` for ``vec3``, ``mix3(x, y, a)`` is GLSL
  ``mix(vec3, vec3, float)``, ``dot3``, ``normalize3``, ``reflect3`` ...
* ``matN``: a flat tuple of N*N scalars in GLSL's **column-major** order,
  exactly the argument order of GLSL's ``matN(...)`` constructor:
  ``mat2(a, b, c, d)`` has first column ``(a, b)`` and second ``(c, d)``.
  ``mat2_mul_vec2(m, v)`` is GLSL ``m * v``; ``vec2_mul_mat2(v, m)`` is GLSL
  ``v * m`` (the transpose, as in ``p *= mm2(a)``).

Every function keeps its GLSL name and argument order (``mix(x, y, a)``,
``smoothstep(edge0, edge1, x)``, ``refract(I, N, eta)``) and cites the
GLSL 4.60 specification section in its docstring.

The same compiled functions are usable on NumPy arrays through
:mod:`softgl.glsl.arrays`, so property tests exercise the code the kernels
run.
"""

from .common import (
    abs, sign, floor, ceil, fract, mod, min, max, clamp, mix, step, smoothstep,
)
from .exponential import sqrt, inversesqrt, pow, exp, exp2, log, log2
from .trig import radians, degrees, sin, cos, tan, asin, acos, atan, atan2
from .vector import (
    vec2, vec3, vec4,
    add2, add3, add4, sub2, sub3, sub4, mul2, mul3, mul4, scale2, scale3, scale4,
    neg2, neg3, neg4, mix2, mix3, mix4, clamp2, clamp3, clamp4,
    abs2, abs3, abs4, floor2, floor3, floor4, fract2, fract3, fract4,
    sin2, sin3, sin4, cos2, cos3, cos4,
)
from .geometric import (
    dot2, dot3, dot4, length2, length3, length4, distance2, distance3, distance4,
    normalize2, normalize3, normalize4, cross, cross3,
    reflect2, reflect3, reflect4, refract2, refract3, refract4,
    faceforward2, faceforward3, faceforward4,
)
from .matrix import (
    mat2, mat3, mat4,
    mat2_mul_vec2, mat3_mul_vec3, mat4_mul_vec4,
    vec2_mul_mat2, vec3_mul_mat3, vec4_mul_mat4,
    mat2_mul_mat2, mat3_mul_mat3, mat4_mul_mat4,
    transpose2, transpose3, transpose4,
)

__all__ = [name for name in dir() if not name.startswith("_")]
