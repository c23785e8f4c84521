"""GLSL 4.60 §5.4 and §5.10 matrices: construction and products.

A ``matN`` is a flat tuple of N*N scalars in GLSL's column-major order:
element ``m[c * N + r]`` is GLSL's ``m[c][r]`` (column c, row r), and the
constructor ``matN(...)`` takes its arguments in that same order, column
by column, exactly like GLSL's::

    mat2(a, b, c, d)        # columns (a, b) and (c, d)
                            # | a  c |
                            # | b  d |

Products follow GLSL's linear-algebra rules:

* ``matN_mul_vecN(m, v)`` is GLSL ``m * v`` (v is a column vector);
* ``vecN_mul_matN(v, m)`` is GLSL ``v * m`` (v is a row vector), which is
  ``transpose(m) * v``; the aurora's ``p *= mm2(a)`` is ``p = p * mm2(a)``;
* ``matN_mul_matN(a, b)`` is GLSL ``a * b``.
"""

import numpy as np

from .._jit import kernel

@kernel
def mat2(m00, m01, m10, m11):
    """GLSL ``mat2(...)`` from 4 scalars, column by column (``m<column><row>``)."""
    return (m00, m01, m10, m11)

@kernel
def mat2_mul_vec2(m, v):
    """GLSL ``m * v`` for a mat2 and a column vec2."""
    return (m[0] * v[0] + m[2] * v[1],
            m[1] * v[0] + m[3] * v[1])

@kernel
def vec2_mul_mat2(v, m):
    """GLSL ``v * m`` for a row vec2 and a mat2: ``transpose(m) * v``."""
    return (v[0] * m[0] + v[1] * m[1],
            v[0] * m[2] + v[1] * m[3])

@kernel
def mat2_mul_mat2(a, b):
    """GLSL ``a * b`` for two mat2: column c of the result is ``a * b[c]``."""
    return (a[0] * b[0] + a[2] * b[1],
            a[1] * b[0] + a[3] * b[1],
            a[0] * b[2] + a[2] * b[3],
            a[1] * b[2] + a[3] * b[3])

@kernel
def transpose2(m):
    """GLSL ``transpose(m)`` (§8.6) for a mat2."""
    return (m[0], m[2], m[1], m[3])

@kernel
def mat3(m00, m01, m02, m10, m11, m12, m20, m21, m22):
    """GLSL ``mat3(...)`` from 9 scalars, column by column (``m<column><row>``)."""
    return (m00, m01, m02, m10, m11, m12, m20, m21, m22)

@kernel
def mat3_mul_vec3(m, v):
    """GLSL ``m * v`` for a mat3 and a column vec3."""
    return (m[0] * v[0] + m[3] * v[1] + m[6] * v[2],
            m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
            m[2] * v[0] + m[5] * v[1] + m[8] * v[2])

@kernel
def vec3_mul_mat3(v, m):
    """GLSL ``v * m`` for a row vec3 and a mat3: ``transpose(m) * v``."""
    return (v[0] * m[0] + v[1] * m[1] + v[2] * m[2],
            v[0] * m[3] + v[1] * m[4] + v[2] * m[5],
            v[0] * m[6] + v[1] * m[7] + v[2] * m[8])

@kernel
def mat3_mul_mat3(a, b):
    """GLSL ``a * b`` for two mat3: column c of the result is ``a * b[c]``."""
    return (a[0] * b[0] + a[3] * b[1] + a[6] * b[2],
            a[1] * b[0] + a[4] * b[1] + a[7] * b[2],
            a[2] * b[0] + a[5] * b[1] + a[8] * b[2],
            a[0] * b[3] + a[3] * b[4] + a[6] * b[5],
            a[1] * b[3] + a[4] * b[4] + a[7] * b[5],
            a[2] * b[3] + a[5] * b[4] + a[8] * b[5],
            a[0] * b[6] + a[3] * b[7] + a[6] * b[8],
            a[1] * b[6] + a[4] * b[7] + a[7] * b[8],
            a[2] * b[6] + a[5] * b[7] + a[8] * b[8])

@kernel
def transpose3(m):
    """GLSL ``transpose(m)`` (§8.6) for a mat3."""
    return (m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8])

@kernel
def mat4(m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23, m30, m31, m32, m33):
    """GLSL ``mat4(...)`` from 16 scalars, column by column (``m<column><row>``)."""
    return (m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23, m30, m31, m32, m33)

@kernel
def mat4_mul_vec4(m, v):
    """GLSL ``m * v`` for a mat4 and a column vec4."""
    return (m[0] * v[0] + m[4] * v[1] + m[8] * v[2] + m[12] * v[3],
            m[1] * v[0] + m[5] * v[1] + m[9] * v[2] + m[13] * v[3],
            m[2] * v[0] + m[6] * v[1] + m[10] * v[2] + m[14] * v[3],
            m[3] * v[0] + m[7] * v[1] + m[11] * v[2] + m[15] * v[3])

@kernel
def vec4_mul_mat4(v, m):
    """GLSL ``v * m`` for a row vec4 and a mat4: ``transpose(m) * v``."""
    return (v[0] * m[0] + v[1] * m[1] + v[2] * m[2] + v[3] * m[3],
            v[0] * m[4] + v[1] * m[5] + v[2] * m[6] + v[3] * m[7],
            v[0] * m[8] + v[1] * m[9] + v[2] * m[10] + v[3] * m[11],
            v[0] * m[12] + v[1] * m[13] + v[2] * m[14] + v[3] * m[15])

@kernel
def mat4_mul_mat4(a, b):
    """GLSL ``a * b`` for two mat4: column c of the result is ``a * b[c]``."""
    return (a[0] * b[0] + a[4] * b[1] + a[8] * b[2] + a[12] * b[3],
            a[1] * b[0] + a[5] * b[1] + a[9] * b[2] + a[13] * b[3],
            a[2] * b[0] + a[6] * b[1] + a[10] * b[2] + a[14] * b[3],
            a[3] * b[0] + a[7] * b[1] + a[11] * b[2] + a[15] * b[3],
            a[0] * b[4] + a[4] * b[5] + a[8] * b[6] + a[12] * b[7],
            a[1] * b[4] + a[5] * b[5] + a[9] * b[6] + a[13] * b[7],
            a[2] * b[4] + a[6] * b[5] + a[10] * b[6] + a[14] * b[7],
            a[3] * b[4] + a[7] * b[5] + a[11] * b[6] + a[15] * b[7],
            a[0] * b[8] + a[4] * b[9] + a[8] * b[10] + a[12] * b[11],
            a[1] * b[8] + a[5] * b[9] + a[9] * b[10] + a[13] * b[11],
            a[2] * b[8] + a[6] * b[9] + a[10] * b[10] + a[14] * b[11],
            a[3] * b[8] + a[7] * b[9] + a[11] * b[10] + a[15] * b[11],
            a[0] * b[12] + a[4] * b[13] + a[8] * b[14] + a[12] * b[15],
            a[1] * b[12] + a[5] * b[13] + a[9] * b[14] + a[13] * b[15],
            a[2] * b[12] + a[6] * b[13] + a[10] * b[14] + a[14] * b[15],
            a[3] * b[12] + a[7] * b[13] + a[11] * b[14] + a[15] * b[15])

@kernel
def transpose4(m):
    """GLSL ``transpose(m)`` (§8.6) for a mat4."""
    return (m[0], m[4], m[8], m[12], m[1], m[5], m[9], m[13], m[2], m[6], m[10], m[14], m[3], m[7], m[11], m[15])
