"""Image output: float images to 8 bits, and files written atomically.

softgl's images are (H, W, C) float32 with row 0 at the top.  The shaders
write display values, as the paper's WebGL canvas shows them: 8-bit output
clamps to [0, 1] and rounds to nearest, with no transfer curve unless
``srgb=True`` asks for the sRGB encoding of linear data.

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
    x = np.clip(np.nan_to_num(np.asarray(a, dtype=np.float64), nan=0.0, posinf=1.0, neginf=0.0),
                0.0, 1.0)
    if srgb:
        c = min(x.shape[2], 3)
        x[..., :c] = srgb_encode(x[..., :c])
    return np.floor(x * 255.0 + 0.5).astype(np.uint8)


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
    fd, tmp = tempfile.mkstemp(prefix=prefix, suffix=f".partial{ext}", dir=folder)
    os.close(fd)
    try:
        yield tmp
        # mkstemp creates the file private (0600); give it the permissions
        # an ordinary open() would, from the process's umask.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        if before_replace is not None:
            before_replace(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def save_image(path: str | os.PathLike, img, *, srgb: bool = False, before_replace=None) -> str:
    """Write an image atomically: ``.npy`` keeps the float data, else 8-bit via Pillow.

    Returns the path written.  ``before_replace``: see :func:`atomic_path`.
    """
    from PIL import Image

    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    a = _check_image(img)
    if ext == ".npy":
        with atomic_path(path, before_replace=before_replace) as tmp:
            with open(tmp, "wb") as f:
                np.save(f, np.asarray(img))
        return path
    if ext not in IMAGE_SUFFIXES:
        raise ValueError(f"unsupported image file type {ext or '(none)'!r} for {path!r}; "
                         f"use one of {', '.join(IMAGE_SUFFIXES + ('.npy',))}")
    u8 = to_uint8(a, srgb=srgb)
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
        pil.save(tmp, format=fmt)
    return path
