"""Every kernel gets its compile options from softgl/_jit.py, nowhere else."""

import pathlib
import re

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "softgl"


def test_no_fastmath_or_cache_literals_outside_jit_module():
    offenders = []
    for path in PACKAGE.rglob("*.py"):
        if path.name == "_jit.py":
            continue
        text = path.read_text()
        for m in re.finditer(r"\b(fastmath|cache)\s*=", text):
            line = text.count("\n", 0, m.start()) + 1
            offenders.append(f"{path.relative_to(PACKAGE.parent)}:{line}")
    assert not offenders, "compile options spelled outside softgl/_jit.py: " + ", ".join(offenders)


def test_kernels_are_cached_nopython_functions():
    from softgl import glsl

    for name in ("fract", "mod", "smoothstep", "reflect3", "refract3", "mat2_mul_vec2"):
        fn = getattr(glsl, name)
        assert type(fn._cache).__name__ == "FunctionCache", f"{name} is not cached on disk"
        assert fn.targetoptions.get("nopython") is True, name
        assert fn.targetoptions.get("error_model") == "numpy", name
