"""Trajectory evaluation maths (no file formats, no plots): evo-compatible APE/RPE, Umeyama
alignment, association, statistics, and the KITTI devkit's drift metrics.

    from vo.eval import Trajectory, evaluate
    res = evaluate(Trajectory(gt_poses), Trajectory(est_poses), align="sim3")
    res = evaluate("data/poses/00.txt", "est.txt", align="sim3")      # files: KITTI, TUM or EuRoC
    res.ate_trans.rmse, res.kitti.t_rel_pct

Readers for KITTI/TUM/EuRoC files live in ``vo.eval.readers`` (KITTI through ``vo.dataset.kitti``).
"""
from vo.eval.align import Alignment, align, umeyama
from vo.eval.api import EvalOptions, Evaluation, as_trajectory, evaluate, validate_rotations
from vo.eval.errors import DegenerateError, EvalError
from vo.eval.kitti_drift import KittiDrift, kitti_drift
from vo.eval.metrics import APEResult, RPEResult, ape, pairs_by_frames, pairs_by_path, rpe
from vo.eval.readers import TrajectoryFormatError, detect_format, read_trajectory
from vo.eval.stats import Stats, compute_stats
from vo.eval.sync import Association, associate, drop_duplicate_stamps, matching_indices
from vo.eval.trajectory import Trajectory

__all__ = [
    "Alignment", "align", "umeyama", "EvalOptions", "Evaluation", "as_trajectory", "evaluate", "validate_rotations",
    "TrajectoryFormatError", "detect_format", "read_trajectory",
    "DegenerateError", "EvalError", "KittiDrift", "kitti_drift", "APEResult", "RPEResult", "ape",
    "pairs_by_frames", "pairs_by_path", "rpe", "Stats", "compute_stats", "Association", "associate",
    "drop_duplicate_stamps", "matching_indices", "Trajectory",
]
