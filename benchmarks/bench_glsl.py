"""Throughput of the GLSL built-ins on float32 arrays: softgl.glsl.arrays against NumPy.

    python benchmarks/bench_glsl.py                 # 1,000,000 elements, median of 7
    python benchmarks/bench_glsl.py --n 200000 --repeats 3 --only sin,mod,dot

Each row times one built-in over arrays of ``--n`` float32 elements (for
vector and matrix functions an element is one vec3 or one mat3), first
with softgl's array form (a Numba ufunc running the shading kernels' own
code, single-threaded), then with the plain NumPy expression of the same
formula.  Every function is called once before timing, so Numba's
compilation is not counted; the figure is the median of the repeats, in
millions of elements per second.  Not a test: the numbers depend on the
machine and on what else it is running.
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from softgl.glsl import arrays as A  # noqa: E402

F32 = np.float32


def _inputs(n, seed=1):
    rng = np.random.default_rng(seed)
    u = lambda lo, hi, *shape: rng.uniform(lo, hi, (n,) + shape).astype(F32)  # noqa: E731
    v = rng.standard_normal((n, 3))
    unit = (v / np.linalg.norm(v, axis=1, keepdims=True)).astype(F32)
    w = rng.standard_normal((n, 3))
    unit2 = (w / np.linalg.norm(w, axis=1, keepdims=True)).astype(F32)
    return dict(x=u(-10, 10), y=u(0.5, 10), a=u(0, 1), pos=u(1e-3, 100), unit1=u(-1, 1),
                e0=np.full(n, -1.0, F32), e1=np.full(n, 2.0, F32), lo=np.full(n, -1, F32),
                hi=np.full(n, 1, F32), small=u(-20, 20), v=u(-10, 10, 3), w=u(-10, 10, 3),
                I=unit, N=unit2, eta=np.full(n, 1.0 / 1.333, F32), m=u(-10, 10, 3, 3),
                m2=u(-10, 10, 3, 3))


def _np_smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), F32(0), F32(1))
    return t * t * (F32(3) - F32(2) * t)


def _np_refract(I, N, eta):
    d = np.einsum("ij,ij->i", N, I)
    k = F32(1) - eta * eta * (F32(1) - d * d)
    t = eta[:, None] * I - (eta * d + np.sqrt(np.maximum(k, F32(0))))[:, None] * N
    return np.where((k < 0)[:, None], F32(0), t)


def _np_faceforward(N, I, Nref):
    d = np.einsum("ij,ij->i", Nref, I)
    return np.where((d < 0)[:, None], N, -N)


def _cases(d):
    """(name, softgl call, NumPy call) for every built-in."""
    x, y, a, pos, u1 = d["x"], d["y"], d["a"], d["pos"], d["unit1"]
    v, w, I, N, eta, m, m2 = d["v"], d["w"], d["I"], d["N"], d["eta"], d["m"], d["m2"]
    one = F32(1)
    return [
        ("abs", lambda: A.abs(x), lambda: np.abs(x)),
        ("sign", lambda: A.sign(x), lambda: np.sign(x)),
        ("floor", lambda: A.floor(x), lambda: np.floor(x)),
        ("ceil", lambda: A.ceil(x), lambda: np.ceil(x)),
        ("fract", lambda: A.fract(x), lambda: x - np.floor(x)),
        ("mod", lambda: A.mod(x, y), lambda: x - y * np.floor(x / y)),
        ("min", lambda: A.min(x, y), lambda: np.minimum(x, y)),
        ("max", lambda: A.max(x, y), lambda: np.maximum(x, y)),
        ("clamp", lambda: A.clamp(x, d["lo"], d["hi"]), lambda: np.clip(x, d["lo"], d["hi"])),
        ("mix", lambda: A.mix(x, y, a), lambda: x * (one - a) + y * a),
        ("step", lambda: A.step(a, x), lambda: np.where(x < a, F32(0), one)),
        ("smoothstep", lambda: A.smoothstep(d["e0"], d["e1"], x),
         lambda: _np_smoothstep(d["e0"], d["e1"], x)),
        ("sqrt", lambda: A.sqrt(pos), lambda: np.sqrt(pos)),
        ("inversesqrt", lambda: A.inversesqrt(pos), lambda: one / np.sqrt(pos)),
        ("pow", lambda: A.pow(pos, a), lambda: np.power(pos, a)),
        ("exp", lambda: A.exp(d["small"]), lambda: np.exp(d["small"])),
        ("exp2", lambda: A.exp2(d["small"]), lambda: np.exp2(d["small"])),
        ("log", lambda: A.log(pos), lambda: np.log(pos)),
        ("log2", lambda: A.log2(pos), lambda: np.log2(pos)),
        ("radians", lambda: A.radians(x), lambda: np.radians(x)),
        ("degrees", lambda: A.degrees(x), lambda: np.degrees(x)),
        ("sin", lambda: A.sin(x), lambda: np.sin(x)),
        ("cos", lambda: A.cos(x), lambda: np.cos(x)),
        ("tan", lambda: A.tan(x), lambda: np.tan(x)),
        ("asin", lambda: A.asin(u1), lambda: np.arcsin(u1)),
        ("acos", lambda: A.acos(u1), lambda: np.arccos(u1)),
        ("atan", lambda: A.atan(x), lambda: np.arctan(x)),
        ("atan(y, x)", lambda: A.atan(x, y), lambda: np.arctan2(x, y)),
        ("dot (vec3)", lambda: A.dot(v, w), lambda: np.einsum("ij,ij->i", v, w)),
        ("length (vec3)", lambda: A.length(v), lambda: np.sqrt(np.einsum("ij,ij->i", v, v))),
        ("distance (vec3)", lambda: A.distance(v, w),
         lambda: np.sqrt(np.einsum("ij,ij->i", v - w, v - w))),
        ("normalize (vec3)", lambda: A.normalize(v),
         lambda: v / np.sqrt(np.einsum("ij,ij->i", v, v))[:, None]),
        ("cross (vec3)", lambda: A.cross(v, w), lambda: np.cross(v, w)),
        ("reflect (vec3)", lambda: A.reflect(I, N),
         lambda: I - (F32(2) * np.einsum("ij,ij->i", N, I))[:, None] * N),
        ("refract (vec3)", lambda: A.refract(I, N, eta), lambda: _np_refract(I, N, eta)),
        ("faceforward (vec3)", lambda: A.faceforward(N, I, N), lambda: _np_faceforward(N, I, N)),
        # matrices indexed [column, row]: m * v sums columns m[c] times v[c]
        ("mat3 * vec3", lambda: A.mat_mul_vec(m, v), lambda: np.einsum("icr,ic->ir", m, v)),
        ("vec3 * mat3", lambda: A.vec_mul_mat(v, m), lambda: np.einsum("ir,icr->ic", v, m)),
        ("mat3 * mat3", lambda: A.mat_mul_mat(m, m2), lambda: np.einsum("ikr,ick->icr", m, m2)),
    ]


def _median_seconds(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=1_000_000, help="elements per array (default 1e6)")
    p.add_argument("--repeats", type=int, default=7, help="timed calls per function (median)")
    p.add_argument("--only", default="", help="comma-separated names to run (prefix match)")
    args = p.parse_args(argv)

    cases = _cases(_inputs(args.n))
    if args.only:
        wanted = [s.strip() for s in args.only.split(",") if s.strip()]
        cases = [c for c in cases if any(c[0].startswith(w) for w in wanted)]
    print(f"{args.n:,} float32 elements, median of {args.repeats} (after a warm-up call)\n")
    print(f"{'built-in':<20} {'softgl Melem/s':>15} {'NumPy Melem/s':>15} {'softgl/NumPy':>13}")
    print("-" * 66)
    with np.errstate(all="ignore"):
        for name, ours, theirs in cases:
            r_ours, r_np = ours(), theirs()           # warm-up: compiles the ufunc loop
            assert np.asarray(r_ours).dtype == np.float32, name
            assert np.asarray(r_np).dtype == np.float32, f"{name}: NumPy side left float32"
            t_ours = _median_seconds(ours, args.repeats)
            t_np = _median_seconds(theirs, args.repeats)
            mo, mn = args.n / t_ours / 1e6, args.n / t_np / 1e6
            print(f"{name:<20} {mo:>15.1f} {mn:>15.1f} {mo / mn:>12.2f}x")


if __name__ == "__main__":
    main()
