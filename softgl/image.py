"""Image output: float images to 8 or 16 bits (or float32 files), written atomically.

softgl's images are (H, W, C) float32 with row 0 at the top.  The shaders
write display values, as the paper's WebGL canvas shows them: 8- and 16-bit
output clamps to [0, 1] and rounds to nearest, with no transfer curve unless
``srgb=True`` asks for the sRGB encoding of linear data.

:func:`save_image` writes ``.npy`` (the float data as it is), 8-bit images
through Pillow (``.png``, ``.jpg``, ``.bmp``, ``.tif``, ``.webp``),
16-bit PNGs through imagecodecs (libpng; Pillow cannot write 16-bit RGB),
16-bit and float32 TIFFs through tifffile, and float32 OpenEXR files
through the ``openexr`` package (``pip install 'softgl[exr]'``).

Every file is written to a temporary name in the destination folder and
renamed into place, so an interrupted write never leaves a partial file
under the final name.
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager

import numpy as np

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")
#: Every suffix :func:`save_image` writes.
SAVE_SUFFIXES = IMAGE_SUFFIXES + (".exr", ".npy")
#: The bit depths each suffix can be written at (32: float32 samples).
BIT_DEPTHS = {".png": (8, 16), ".tif": (8, 16, 32), ".tiff": (8, 16, 32), ".exr": (32,),
              ".npy": (32,)}


def _check_image(img, name="image"):
    a = np.asarray(img)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in (1, 3, 4) or a.shape[0] == 0 or a.shape[1] == 0:
        raise ValueError(f"{name}: expected an (H, W), (H, W, 1), (H, W, 3) or (H, W, 4) array, "
                         f"got shape {np.shape(img)}")
    return a


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1) of linear values in [0, 1]."""
    x = np.clip(np.asarray(linear, dtype=np.float64), 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)


def to_uint8(img, *, srgb: bool = False) -> np.ndarray:
    """An (H, W, C) float image as uint8: clamp to [0, 1], optional sRGB, round to nearest.

    GL's float-to-unorm8 conversion.  ``srgb=True`` encodes the colour
    channels with the sRGB curve (a fourth, alpha channel stays linear).
    NaN becomes 0.  A uint8 image is returned as a copy.
    """
    a = _check_image(img)
    if a.dtype == np.uint8:
        return a.copy()
    if not srgb and a.dtype in (np.float32, np.float64):
        from .unorm import unorm8

        return unorm8(a)
    return _to_uint8_numpy(a, srgb)


def _to_uint8_numpy(a, srgb):
    """:func:`to_uint8` in NumPy: any dtype, and the sRGB curve."""
    x = np.clip(np.nan_to_num(np.asarray(a, dtype=np.float64), nan=0.0, posinf=1.0, neginf=0.0),
                0.0, 1.0)
    if srgb:
        c = min(x.shape[2], 3)
        x[..., :c] = srgb_encode(x[..., :c])
    return np.floor(x * 255.0 + 0.5).astype(np.uint8)


def to_uint16(img, *, srgb: bool = False) -> np.ndarray:
    """An (H, W, C) float image as uint16: clamp to [0, 1], optional sRGB, round to nearest.

    GL's float-to-unorm16 conversion, as :func:`to_uint8` with 65535 steps.
    A uint16 image is returned as a copy; a uint8 one is widened exactly
    (``v * 257``).
    """
    a = _check_image(img)
    if a.dtype == np.uint16:
        return a.copy()
    if a.dtype == np.uint8:
        return a.astype(np.uint16) * np.uint16(257)
    x = np.clip(np.nan_to_num(np.asarray(a, dtype=np.float64), nan=0.0, posinf=1.0, neginf=0.0),
                0.0, 1.0)
    if srgb:
        c = min(x.shape[2], 3)
        x[..., :c] = srgb_encode(x[..., :c])
    return np.floor(x * 65535.0 + 0.5).astype(np.uint16)


def _name_max(folder) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):
        return 255


def sibling_name(name: str, *, prefix: str = ".", suffix: str = "", folder: str = ".",
                 reserve: int = 0) -> str:
    """``prefix + name + suffix``, shortened (with a digest of ``name``) to fit the folder's name limit.

    ``reserve`` characters are left free for what a caller adds (a random
    part).  A name that fits is returned as it is.
    """
    import hashlib

    limit = _name_max(folder) - reserve
    full = f"{prefix}{name}{suffix}"
    if len(full.encode("utf-8", "surrogateescape")) <= limit:
        return full
    tag = "~" + hashlib.sha1(name.encode("utf-8", "surrogateescape")).hexdigest()[:10]
    keep = max(0, limit - len(prefix) - len(suffix) - len(tag))
    # Shorten by characters until the UTF-8 name fits (the limit is in bytes).
    while keep > 0 and len(f"{prefix}{name[:keep]}{tag}{suffix}".encode("utf-8", "surrogateescape")) > limit:
        keep -= 1
    return f"{prefix}{name[:keep]}{tag}{suffix}"


@contextmanager
def _signals_held():
    """SIGINT and SIGTERM wait (blocked in this thread) until the block ends."""
    import signal

    block = getattr(signal, "pthread_sigmask", None)
    if block is None:                     # no POSIX signal masks (Windows)
        yield
        return
    old = block(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        yield
    finally:
        block(signal.SIG_SETMASK, old)


@contextmanager
def atomic_path(path: str | os.PathLike, *, before_replace=None):
    """Yield a temporary path next to ``path``; rename it into place on success.

    On any error (or KeyboardInterrupt) the temporary file is removed and
    ``path`` is left as it was.  ``before_replace(tmp)``, if given, runs
    once the file is complete, just before the rename (to record a digest
    of it, say).
    """
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"output folder does not exist: {folder!r}")
    if not os.access(folder, os.W_OK):
        raise ValueError(f"output folder is not writable: {folder!r}")
    base, ext = os.path.splitext(os.path.basename(path))
    # The temporary name is longer than the final one: shorten it so that a
    # final name at the filesystem's limit is still writable (mkstemp adds
    # 8 random characters).
    prefix = sibling_name(base, prefix=".", suffix=".", folder=folder,
                          reserve=8 + len(f".partial{ext}".encode("utf-8", "surrogateescape")))
    tmp = None
    try:
        # A signal (Ctrl-C, SIGTERM: KeyboardInterrupt) that lands between the file's
        # creation and ``tmp`` holding its name would leave the file behind: they are
        # held back until the name is known, and then unwind through the cleanup below.
        with _signals_held():
            try:
                fd, tmp = tempfile.mkstemp(prefix=prefix, suffix=f".partial{ext}", dir=folder)
            except OSError as exc:
                # The temporary name is softgl's business: the error names the user's path.
                raise OSError(exc.errno, f"cannot create a file in {folder} "
                              f"({exc.strerror or exc})", path) from None
            os.close(fd)
        yield tmp
        # mkstemp creates the file private (0600); give it the permissions
        # an ordinary open() would, from the process's umask.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        if before_replace is not None:
            before_replace(tmp)
        os.replace(tmp, path)
    except BaseException as exc:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
        if tmp is not None and isinstance(exc, OSError) and tmp in (exc.filename, exc.filename2) \
                and exc.errno:
            raise OSError(exc.errno, exc.strerror, path) from None
        raise


def _output_type(path: str, bit_depth):
    """(suffix, bit depth) of an output, or a ValueError saying what cannot be written."""
    ext = os.path.splitext(path)[1].lower()
    if ext not in SAVE_SUFFIXES:
        raise ValueError(f"unsupported image file type {ext or '(none)'!r} for {path!r}; "
                         f"use one of {', '.join(SAVE_SUFFIXES)}")
    depths = BIT_DEPTHS.get(ext, (8,))
    if bit_depth is None:
        bit_depth = depths[0] if ext not in (".npy", ".exr") else 32
    if isinstance(bit_depth, bool) or bit_depth not in (8, 16, 32):
        raise ValueError(f"{path}: bit depth must be 8, 16 or 32 (float32), got {bit_depth!r}")
    if bit_depth not in depths:
        able = {8: "every type but .exr and .npy", 16: ".png and .tiff",
                32: ".tiff, .exr and .npy"}[bit_depth]
        raise ValueError(f"{path}: cannot write {ext} at {bit_depth} bits per sample "
                         f"({bit_depth} bits: {able})")
    if ext == ".exr":
        import importlib.util

        if importlib.util.find_spec("OpenEXR") is None:
            raise ValueError(f"{path}: writing OpenEXR needs the openexr package: {EXR_HINT}")
    return ext, bit_depth


def check_output(path: str | os.PathLike, bit_depth: int | None = None) -> None:
    """Raise the ValueError :func:`save_image` would for ``path`` and ``bit_depth``, writing nothing.

    For a command to refuse an output it cannot write before it renders.
    """
    _output_type(os.fspath(path), bit_depth)


def check_png_level(level):
    """``level`` as a zlib compression level for PNG files (0-9), or a ValueError."""
    if isinstance(level, bool) or not isinstance(level, (int, np.integer)) or not 0 <= level <= 9:
        raise ValueError(f"png_level must be a whole number from 0 (fastest, largest) to 9 "
                         f"(slowest, smallest), got {level!r}")
    return int(level)


def save_image(path: str | os.PathLike, img, *, srgb: bool = False, bit_depth: int | None = None,
               before_replace=None, png_level: int | None = None) -> str:
    """Write an image atomically; returns the path written.

    ``bit_depth`` (None: the file type's own, 8 bits, float32 for ``.npy``
    and ``.exr``) picks the samples: 8 (any image type), 16 (``.png``,
    ``.tif``/``.tiff``) or 32 (float32: ``.tif``/``.tiff``, ``.exr``,
    ``.npy``).  ``.npy`` keeps the array as it is.  Integer output clamps
    to [0, 1] and rounds to nearest; ``srgb=True`` encodes it with the sRGB
    curve.  ``before_replace``: see :func:`atomic_path`.  ``png_level``: the
    zlib level of a PNG file, 0-9 (None: Pillow's default, 6); the pixels
    are the same at every level (see :func:`_save_png8`).
    """
    path = os.fspath(path)
    a = _check_image(img)
    ext, bit_depth = _output_type(path, bit_depth)
    options = {} if png_level is None or ext != ".png" else {
        "compress_level": check_png_level(png_level)}
    if ext == ".npy":
        with atomic_path(path, before_replace=before_replace) as tmp:
            with open(tmp, "wb") as f:
                np.save(f, np.asarray(img))
        return path
    if ext == ".exr":
        _save_exr(path, a, before_replace)
        return path
    if bit_depth == 8 and ext == ".png" and png_level is not None:
        u8 = a if a.dtype == np.uint8 else to_uint8(a, srgb=srgb)
        _save_png8(path, u8, options["compress_level"], before_replace)
    elif bit_depth == 8:
        u8 = a if a.dtype == np.uint8 else to_uint8(a, srgb=srgb)    # Pillow only reads it
        _save_8bit(path, ext, u8, before_replace, options)
    elif ext == ".png":
        import imagecodecs

        data = imagecodecs.png_encode(np.ascontiguousarray(_drop_lone_channel(to_uint16(a, srgb=srgb))),
                                      level=options.get("compress_level"))
        with atomic_path(path, before_replace=before_replace) as tmp:
            with open(tmp, "wb") as f:
                f.write(data)
    else:
        import tifffile

        samples = to_uint16(a, srgb=srgb) if bit_depth == 16 else np.asarray(a, dtype=np.float32)
        samples = np.ascontiguousarray(_drop_lone_channel(samples))
        with atomic_path(path, before_replace=before_replace) as tmp:
            tifffile.imwrite(tmp, samples, photometric="minisblack" if samples.ndim == 2 else "rgb",
                             extrasamples=("unassalpha",) if samples.ndim == 3 and
                             samples.shape[2] == 4 else None, compression="zlib")
    return path


def _drop_lone_channel(a):
    return a[:, :, 0] if a.shape[2] == 1 else a


def _save_png8(path, u8, level, before_replace):
    """An 8-bit PNG at zlib ``level`` through libpng (imagecodecs).

    At levels 0-3 every row takes the Sub filter instead of libpng's
    per-row choice among five: about half Pillow's time at level 1 for a
    1280x720 frame of the scene, and a file of about the same size (the
    scene's smooth gradients suit Sub); levels 4-9 keep the adaptive
    choice.  The pixels are the same either way.
    """
    import imagecodecs

    data = np.ascontiguousarray(_drop_lone_channel(u8))
    filt = imagecodecs.PNG.FILTER.SUB if level <= 3 else None
    encoded = imagecodecs.png_encode(data, level=level, filter=filt)
    with atomic_path(path, before_replace=before_replace) as tmp:
        with open(tmp, "wb") as f:
            f.write(encoded)


def _save_8bit(path, ext, u8, before_replace, options=None):
    from PIL import Image

    if u8.shape[2] == 1:
        pil = Image.fromarray(u8[:, :, 0], "L")
    elif u8.shape[2] == 3:
        pil = Image.fromarray(u8, "RGB")
    else:
        pil = Image.fromarray(u8, "RGBA")
        if ext in (".jpg", ".jpeg", ".bmp"):
            pil = pil.convert("RGB")
    fmt = {".jpg": "JPEG", ".jpeg": "JPEG", ".tif": "TIFF", ".tiff": "TIFF"}.get(ext, ext[1:].upper())
    with atomic_path(path, before_replace=before_replace) as tmp:
        pil.save(tmp, format=fmt, **(options or {}))


EXR_HINT = "pip install 'softgl[exr]' (the openexr package)"


def _save_exr(path, a, before_replace):
    try:
        import OpenEXR
    except ImportError:
        raise ValueError(f"{path}: writing OpenEXR needs the openexr package: {EXR_HINT}") from None
    f = np.asarray(a, dtype=np.float32)
    names = {1: "Y", 3: "RGB", 4: "RGBA"}[f.shape[2]]
    channels = {names: np.ascontiguousarray(f[:, :, 0] if f.shape[2] == 1 else f)}
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with atomic_path(path, before_replace=before_replace) as tmp:
        with OpenEXR.File(header, channels) as exr:
            exr.write(tmp)
