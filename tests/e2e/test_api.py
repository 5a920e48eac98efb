"""The Python API in a few lines, as the README shows it: render, weather over it, preview, check, read
it with the torch Dataset (every default modality, DataLoader workers), evaluate files by path."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

torch = pytest.importorskip("torch")

FRAMES = 8


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    from generator.api import render

    out = tmp_path_factory.mktemp("api") / "data"
    seq = render(preset="town", seed=3, frames=FRAMES, out=out, width=310, height=94, progress=False)
    assert seq == out / "sequences" / "00" and (seq / "vogen.yaml").is_file()
    return out


def test_import_is_light():
    code = "import sys, generator.api; print([m for m in ('numpy', 'cv2', 'torch', 'pyrender') if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_weather_preview_check(data, tmp_path):
    from generator.api import check, preview, weather_over
    from generator.video import FALLBACK_NOTE

    fog = weather_over(data, tmp_path / "fog", weather="fog", density=60, progress=False)
    assert (fog / "image_2_clean").is_dir()
    msg = preview(tmp_path / "fog", frames=2)
    assert (fog / "mosaic.png").is_file() and (fog / "mosaic.mp4").is_file()
    assert "(H.264)" in msg or FALLBACK_NOTE in msg
    lines, ok = check(tmp_path / "fog")
    assert ok, lines
    with pytest.raises(TypeError, match="unknown option"):
        weather_over(data, tmp_path / "x", visibilty_m=100)


def test_dataset_over_a_render_and_eval_by_path(data, tmp_path):
    from torch.utils.data import DataLoader

    from vo.data import KittiSequence
    from vo.eval import evaluate

    ds = KittiSequence(data, "00")
    assert ds.modalities == ("image_2", "depth_2", "flow_2", "mask_2", "poses") and len(ds) == FRAMES - 1
    it = ds[len(ds) - 1]
    assert tuple(it["image_2"].shape) == (2, 3, 94, 310) and tuple(it["flow_2"].shape) == (2, 2, 94, 310)
    assert it["flow_2_valid"][0].any() and not it["flow_2_valid"][1].any()    # the last frame has no t+1
    assert (it["depth_2"] > 0).any()
    batches = list(DataLoader(ds, batch_size=4, num_workers=2))
    assert sum(len(b["frames"]) for b in batches) == FRAMES - 1
    gt = data / "poses" / "00.txt"
    est = np.array([p for p in np.loadtxt(gt)])
    est[:, 3] += 0.01                                                    # 1 cm off in x everywhere
    np.savetxt(tmp_path / "est.txt", est)
    r = evaluate(str(gt), tmp_path / "est.txt", align="none")
    assert r.ate_trans.rmse == pytest.approx(0.01, abs=1e-6)
