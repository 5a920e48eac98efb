"""`vogen vo-classic`: classical monocular VO (vo.classic) over a KITTI-layout sequence."""
from __future__ import annotations

import click

from vo.tools.vo_common import one_line_command

PROG = "vogen vo-classic"


def camera_height_of(seq_dir) -> float | None:
    """camera.height_m from a vogen sequence's vogen.yaml, or None (real KITTI has none)."""
    from pathlib import Path

    p = Path(seq_dir) / "vogen.yaml"
    if not p.is_file():
        return None
    try:
        import yaml

        h = (yaml.safe_load(p.read_text()) or {}).get("camera", {}).get("height_m")
        return float(h) if h is not None else None
    except Exception:  # noqa: BLE001 - a broken yaml just means "unknown"
        return None


def run_on_sequence(data, sequence, images="image_2", features="klt", scale="height", camera_height=None,
                    progress=False):
    """Returns (poses, stats, camera_height_used)."""
    from vo.classic import ClassicOptions, run_classic_vo
    from vo.deepvo.data import read_sequence_poses, sequence_paths
    from vo.deepvo.errors import VOError
    from vo.kitti import KittiFormatError, read_calib

    sdir, files = sequence_paths(data, sequence, images)
    calib = sdir / "calib.txt"
    if not calib.is_file():
        raise VOError(f"sequence {sequence}: no calib.txt in {sdir}")
    try:
        c = read_calib(calib)
    except KittiFormatError as e:
        raise VOError(str(e)) from None
    K = c["P2"][:3, :3]      # the left colour camera; a rectified rig's P0..P3 share K
    h = camera_height if camera_height is not None else (camera_height_of(sdir) or 1.65)
    gt = read_sequence_poses(data, sequence, len(files)) if scale == "gt" else None   # the oracle only
    o = ClassicOptions(features=features, scale=scale, camera_height=h)
    poses = run_classic_vo(files, K, o, gt_poses=gt, progress=progress)
    return poses, o.stats, h


@click.command(cls=one_line_command(PROG), context_settings={"help_option_names": ["-h", "--help"]})
@click.option("--data", required=True, type=click.Path(), help="Dataset root.")
@click.option("--sequence", required=True, help="Sequence NN.")
@click.option("--images", default="image_2", show_default=True, help="Image folder inside the sequence.")
@click.option("--features", type=click.Choice(["klt", "orb"]), default="klt", show_default=True)
@click.option("--scale", type=click.Choice(["height", "gt"]), default="height", show_default=True,
              help="height: metric scale from the camera height over the road (monocular). "
                   "gt: ORACLE, per-pair |t| from DATA/poses/NN.txt.")
@click.option("--camera-height", type=float, default=None,
              help="Camera height over the road in m (default: vogen.yaml's camera.height_m, else KITTI's 1.65).")
@click.option("--quiet", is_flag=True)
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="Output KITTI pose file.")
def classic_command(data, sequence, images, features, scale, camera_height, quiet, out):
    """Monocular feature VO: KLT/ORB, essential matrix (RANSAC), recoverPose, metric scale."""
    from vo.tools.vo_common import write_poses_atomic

    poses, st, h = run_on_sequence(data, sequence, images, features, scale, camera_height, progress=not quiet)
    write_poses_atomic(out, poses)              # temp file + rename: a failure keeps the old file
    label = "ORACLE scale from ground truth" if scale == "gt" else f"scale from camera height {h:.3f} m"
    click.echo(f"wrote {len(poses)} poses to {out} ({features}, {label}; {st['fallback_pairs']} of "
               f"{st['pairs']} pairs reused the previous motion)")
    return 0
