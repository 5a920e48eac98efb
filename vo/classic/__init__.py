"""Classical monocular visual odometry (OpenCV): the traditional baseline beside DeepVO."""
from vo.classic.mono import ClassicOptions, run_classic_vo

__all__ = ["ClassicOptions", "run_classic_vo"]
