"""KITTI file formats and per-folder encodings."""
import numpy as np
import pytest

from vo.dataset.encodings import decode_depth, encode_depth
from vo.dataset import kitti


def test_depth_encoding_round_trip_and_limits():
    d = np.array([[0.0, 1.0, 12.3456, 255.99], [300.0, -1.0, 1 / 256, 0.001]], np.float32)
    png = encode_depth(d)
    assert png.dtype == np.uint16
    assert png[0, 0] == 0 and png[1, 0] == 0 and png[1, 1] == 0  # no depth, out of range, invalid
    back = decode_depth(png)
    ok = png > 0
    assert np.all(np.abs(back[ok] - d[ok]) <= 0.5 / 256 + 1e-6)


def test_poses_calib_times_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    from scipy.spatial.transform import Rotation

    poses = np.tile(np.eye(4), (5, 1, 1))
    poses[:, :3, :3] = Rotation.from_rotvec(rng.normal(size=(5, 3))).as_matrix()
    poses[:, :3, 3] = rng.normal(size=(5, 3)) * 100
    kitti.write_poses(tmp_path / "p.txt", poses)
    assert np.allclose(kitti.read_poses(tmp_path / "p.txt"), poses, rtol=1e-12, atol=1e-9)
    line = (tmp_path / "p.txt").read_text().splitlines()[0].split()
    assert len(line) == 12 and "e" in line[0]

    P = kitti.projection_matrices(718.856, 718.856, 607.1928, 185.2157, 0.54)
    kitti.write_calib(tmp_path / "calib.txt", P)
    text = (tmp_path / "calib.txt").read_text()
    assert text.startswith("P0: 7.188560000000e+02 0.000000000000e+00 6.071928000000e+02")
    c = kitti.read_calib(tmp_path / "calib.txt")
    assert c["P3"][0, 3] == pytest.approx(-718.856 * 0.54)
    assert np.allclose(c["Tr"], kitti.TR_VELO_TO_CAM)

    kitti.write_times(tmp_path / "times.txt", np.arange(4) / 10)
    assert np.allclose(kitti.read_times(tmp_path / "times.txt"), np.arange(4) / 10)


@pytest.mark.parametrize("content, needle", [
    ("1 2 3\n", "expected 12 numbers"),
    ("1 0 0 0 0 1 0 0 0 0 1 x\n", "not a number"),
    ("1 0 0 0 0 1 0 0 0 0 1 nan\n", "non-finite"),
    ("", "empty"),
])
def test_pose_reader_errors_name_file_and_line(tmp_path, content, needle):
    p = tmp_path / "bad.txt"
    p.write_text(content)
    with pytest.raises(kitti.KittiFormatError, match=needle) as e:
        kitti.read_poses(p)
    assert "bad.txt" in str(e.value)
