"""Scenes: the paper's "A Really Cold Place" and its parts."""

from .camera_path import OrbitPath, StillCamera
from .cold_place import PASSES, ColdPlace, FrameInputs
from .post import PostPass

__all__ = ["ColdPlace", "FrameInputs", "OrbitPath", "StillCamera", "PASSES", "PostPass"]
