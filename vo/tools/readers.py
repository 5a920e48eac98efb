"""Trajectory readers, re-exported from vo.eval.readers (their home): TUM, EuRoC and KITTI files.
"""
from __future__ import annotations

# The readers moved to vo.eval.readers (so vo.eval.evaluate reads files without the CLI floor); the
# names stay importable from here.
from vo.eval.readers import (FORMATS, NS_STAMPS, TrajectoryFormatError, detect_format, quat_to_matrix,  # noqa: F401
                             read_euroc, read_kitti, read_trajectory, read_tum)

__all__ = ["FORMATS", "NS_STAMPS", "TrajectoryFormatError", "detect_format", "quat_to_matrix", "read_euroc",
           "read_kitti", "read_trajectory", "read_tum"]
