"""Render Shadertoy and The Book of Shaders fragment shaders from their GLSL source.

    import softgl.shadertoy as st
    image = st.render(open("sea.glsl").read(), t=2.0, size=(640, 360))

The style is told from the source (:mod:`softgl.compiler.styles`): a
``mainImage`` shader gets Shadertoy's uniforms (``iTime``, ``iTimeDelta``,
``iFrame``, ``iResolution``, ``iMouse``, ``iDate``, ``iChannel0-3``,
``iChannelResolution``), a Book of Shaders sketch ``u_time``,
``u_resolution`` and ``u_mouse`` if it declares them.  Channels are
images (``(H, W, C)`` float32 arrays, row 0 at the top, or file names,
read as 8-bit values / 255) or :class:`softgl.texture.Texture2D` objects;
images become textures with linear filtering, repeat wrapping and no
mipmaps (Shadertoy's default is mipmapped; see the README's deviations),
with ``v = 0`` the bottom row, as Shadertoy's default vertical flip gives.
An unbound channel samples black, as on Shadertoy.
"""

from __future__ import annotations

import dataclasses

import re

import numpy as np

__all__ = ["render", "compile", "channel_texture", "ShaderScene", "MultiPass"]


def channel_texture(image):
    """A Shadertoy channel from an image array, a file name or a Texture2D."""
    from .texture import Texture2D, TextureCube

    if isinstance(image, (Texture2D, TextureCube)):
        return image
    if isinstance(image, (str, bytes)) or hasattr(image, "__fspath__"):
        from PIL import Image

        try:
            with Image.open(image) as im:
                arr = np.asarray(im.convert("RGBA"), dtype=np.float32) / np.float32(255.0)
        except (OSError, ValueError) as exc:
            raise ValueError(f"cannot read the channel image {image}: {exc}") from None
        image = arr
    return Texture2D(np.asarray(image, dtype=np.float32), filter="linear", wrap="repeat")


_QUAD_FUNCTIONS = re.compile(r"\b(dFdx|dFdy|fwidth)\s*\(")


def compile(source, *, filename="<shader>", style="auto", backend=None, precision="highp"):
    """The :class:`softgl.compiler.Program` of a shader (cached on disk).

    ``backend`` None: ``"soa"`` for a shader that calls ``dFdx``, ``dFdy``
    or ``fwidth`` (they need 2x2 quads), else ``"scalar"``.  ``precision``
    ``"mediump"``: half-precision mediump values, ``"spec-minimum"``: those and
    the least accurate built-ins GLSL ES 3.00 allows (the scalar backend only).
    """
    from .compiler import compile_glsl

    if backend is None:
        backend = "soa" if _QUAD_FUNCTIONS.search(source) and \
            precision not in ("mediump", "spec-minimum") \
            else "scalar"
    return compile_glsl(source, filename=filename, style=style, backend=backend,
                        precision=precision)


def render(source, *, t=0.0, size=(640, 360), frame=0, mouse=(0.0, 0.0, 0.0, 0.0),
           delta=1.0 / 60.0, channels=None, uniforms=None, filename="<shader>", style="auto",
           program=None, precision="highp"):
    """One frame of a shader: an (H, W, 4) float32 image, row 0 at the top.

    ``channels``: a list or dict (index -> image) for ``iChannel0-3``;
    ``uniforms``: any other uniform by its GLSL name.
    """
    prog = program or compile(source, filename=filename, style=style, precision=precision)
    values, textures = host_inputs(prog, t=t, size=size, frame=frame, mouse=mouse, delta=delta,
                                   channels=channels, uniforms=uniforms)
    return prog.render(size, uniforms=values, textures=textures)


def host_inputs(prog, *, t=0.0, size=(640, 360), frame=0, mouse=(0.0, 0.0, 0.0, 0.0),
                delta=1.0 / 60.0, channels=None, uniforms=None):
    """``(uniforms, textures)``: what :func:`render` gives a program for one frame (the
    style's host uniforms, the channels as textures, black for unbound ``iChannel``)."""
    from .compiler.styles import host_uniforms

    textures = {}
    sizes = [(0.0, 0.0)] * 4
    chans = dict(enumerate(channels)) if isinstance(channels, (list, tuple)) else dict(channels or {})
    for k, img in chans.items():
        if img is None:
            continue
        if int(k) not in range(4):
            raise ValueError(f"channels: iChannel0 to iChannel3, got index {k}")
        tex = channel_texture(img)
        name = f"iChannel{int(k)}"
        textures[name] = tex
        w, h = tex.data.levels[0, 1], tex.data.levels[0, 2]
        sizes[int(k)] = (float(w), float(h))
    black = None
    for name in prog.samplers:
        if name not in textures:
            if prog.style != "shadertoy" or not name.startswith("iChannel"):
                raise ValueError(f"{prog.filename}: sampler {name} needs a texture")
            if black is None:
                from .texture import Texture2D

                black = Texture2D(np.zeros((1, 1, 4), np.float32), filter="linear")
            textures[name] = black
    textures = {k: v for k, v in textures.items() if k in prog.samplers}
    values = host_uniforms(prog.style, prog.uniforms, size=size, time=t, frame=frame,
                           mouse=mouse, delta=delta, channel_sizes=sizes)
    values.update(uniforms or {})
    return values, textures


@dataclasses.dataclass(frozen=True)
class ShaderScene:
    """A shader file as an animation: what ``softgl animate --shader`` renders.

    Frame ``k`` of an animation at time ``t`` gets ``iTime = t`` and
    ``iFrame = round(t * fps)``; the parameters are recorded beside the
    frames (``--resume`` checks them) with the source named by its digest.
    """

    source: str
    filename: str
    width: int
    height: int
    fps: float = 24.0
    style: str = "auto"
    mouse: tuple = (0.0, 0.0, 0.0, 0.0)
    channels: tuple = (None, None, None, None)
    uniforms: tuple = ()

    @property
    def source_digest(self):
        import hashlib

        return hashlib.sha256(self.source.encode()).hexdigest()[:16]

    def make_renderer(self):
        return _ShaderRenderer(self)

    def __getstate__(self):
        return dataclasses.asdict(self)

    def __setstate__(self, state):
        for k, v in state.items():
            object.__setattr__(self, k, v)


class _ShaderRenderer:
    def __init__(self, scene: ShaderScene):
        self.scene = scene
        self.program = compile(scene.source, filename=scene.filename, style=scene.style)
        self.channels = [channel_texture(c) if c is not None else None for c in scene.channels]

    def render(self, t, out=None):
        s = self.scene
        img = render(None, program=self.program, t=float(t), size=(s.width, s.height),
                     frame=int(round(float(t) * s.fps)), mouse=s.mouse, delta=1.0 / s.fps,
                     channels=self.channels, uniforms=dict(s.uniforms))
        if out is not None and out.shape == img.shape:
            out[...] = img
            return out
        return img


# ------------------------------------------------------------ multi-pass

BUFFERS = ("buffer_a", "buffer_b", "buffer_c", "buffer_d")
PASS_ORDER = BUFFERS + ("image",)


class MultiPass:
    """Shadertoy's multi-pass form: Common code, Buffers A-D and the Image pass.

    Every frame runs Buffer A, B, C, D (those present), then Image.  A pass
    reading a buffer through an ``iChannel`` gets that buffer's output of
    this frame if the buffer already ran this frame, else of the previous
    frame (its own previous output for a feedback buffer), as Shadertoy
    does; buffers start as zero.  Buffers are RGBA float32 targets of the
    output size, sampled with linear filtering and clamp-to-edge wrapping
    (Shadertoy's defaults for buffers).

    ``passes`` maps pass names (``"buffer_a"`` ... ``"image"``) to source;
    ``channels`` maps pass names to a list of up to four channel entries:
    a buffer name, an image (array, file name or Texture2D) or None.
    """

    def __init__(self, passes: dict, *, common: str = "", channels: dict | None = None,
                 filename: str = "shadertoy"):
        unknown = set(passes) - set(PASS_ORDER)
        if unknown:
            raise ValueError(f"unknown pass {sorted(unknown)[0]!r}: passes are "
                             f"{', '.join(PASS_ORDER)}")
        if "image" not in passes:
            raise ValueError("a multi-pass shader needs an image pass")
        self.order = [p for p in PASS_ORDER if p in passes]
        channels = dict(channels or {})
        self.channels = {}
        for p in self.order:
            chans = list(channels.get(p, _default_channels(p, self.order)))
            if len(chans) > 4:
                raise ValueError(f"{p}: at most four channels, got {len(chans)}")
            chans += [None] * (4 - len(chans))
            resolved = []
            for c in chans:
                if isinstance(c, str) and c in BUFFERS:
                    if c not in passes:
                        raise ValueError(f"{p} reads {c}, which is not one of the passes")
                    resolved.append(c)
                elif c is None:
                    resolved.append(None)
                else:
                    resolved.append(channel_texture(c))
            self.channels[p] = resolved
        self.programs = {}
        for p in self.order:
            src = (common + "\n#line 1\n" if common else "") + passes[p]
            self.programs[p] = compile(src, filename=f"{filename}/{p}.glsl", style="shadertoy")

    @classmethod
    def from_path(cls, path):
        """From a folder (``common.glsl``, ``buffer_a.glsl`` ... ``image.glsl``) or a JSON manifest.

        The manifest names each pass's file and channels::

            {"common": "common.glsl",
             "buffer_a": {"source": "a.glsl", "channels": ["buffer_a", "noise.png"]},
             "image": {"source": "image.glsl", "channels": ["buffer_a"]}}

        Without a manifest, each buffer reads itself on iChannel0 and the
        image reads the buffers in order on iChannel0-3.  Image file names
        are relative to the manifest's folder.
        """
        import json
        import os

        path = os.fspath(path)
        if os.path.isdir(path):
            manifest = os.path.join(path, "shadertoy.json")
            if os.path.exists(manifest):
                return cls.from_path(manifest)
            folder = path
            spec = {p: {"source": f"{p}.glsl"} for p in PASS_ORDER
                    if os.path.exists(os.path.join(folder, f"{p}.glsl"))}
            if os.path.exists(os.path.join(folder, "common.glsl")):
                spec["common"] = "common.glsl"
        else:
            folder = os.path.dirname(os.path.abspath(path))
            try:
                with open(path, encoding="utf-8") as f:
                    spec = json.load(f)
            except (OSError, ValueError) as exc:
                raise ValueError(f"cannot read the manifest {path}: {exc}") from None
            if not isinstance(spec, dict):
                raise ValueError(f"{path}: the manifest is a JSON object of passes")

        def read(name):
            try:
                with open(os.path.join(folder, name), encoding="utf-8") as f:
                    return f.read()
            except (OSError, UnicodeDecodeError) as exc:
                raise ValueError(f"cannot read {name} in {folder}: {exc}") from None

        common = read(spec["common"]) if spec.get("common") else ""
        passes, channels = {}, {}
        for p, entry in spec.items():
            if p == "common":
                continue
            if isinstance(entry, str):
                entry = {"source": entry}
            if not isinstance(entry, dict) or "source" not in entry:
                raise ValueError(f"{p}: a pass is {{\"source\": FILE, \"channels\": [...]}}")
            passes[p] = read(entry["source"])
            if "channels" in entry:
                channels[p] = [c if (c is None or c in BUFFERS) else os.path.join(folder, c)
                               for c in entry["channels"]]
        return cls(passes, common=common, channels=channels,
                   filename=os.path.basename(path.rstrip("/")))

    def frames(self, count, *, size=(640, 360), fps=60.0, start=0.0, mouse=(0.0,) * 4,
               uniforms=None):
        """Yield the Image pass of frames 0 .. count - 1 (iTime = start + k / fps)."""
        from .texture import Texture2D

        w, h = size
        prev = {b: np.zeros((h, w, 4), np.float32) for b in self.order if b != "image"}
        for k in range(int(count)):
            t = start + k / fps
            cur = {}
            for p in self.order:
                chans = []
                for c in self.channels[p]:
                    if isinstance(c, str):
                        data = cur[c] if c in cur else prev[c]
                        chans.append(Texture2D(data, filter="linear", wrap="clamp_to_edge"))
                    else:
                        chans.append(c)
                img = render(None, program=self.programs[p], t=t, size=size, frame=k,
                             mouse=mouse, delta=1.0 / fps, channels=chans, uniforms=uniforms)
                if p == "image":
                    yield img
                else:
                    cur[p] = img
            prev.update(cur)

    def render(self, frame=0, **kw):
        """The Image pass of frame ``frame`` (every earlier frame is run first)."""
        img = None
        for img in self.frames(int(frame) + 1, **kw):
            pass
        return img


def _default_channels(p, order):
    if p == "image":
        return [b for b in order if b != "image"][:4]
    return [p]
