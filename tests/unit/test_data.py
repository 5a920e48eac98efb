"""vo.data.KittiSequence, the torch Dataset: every modality decoded as documented, windows, resize, the
memory and disk caches, DataLoader workers, real-KITTI folders (no vogen.yaml), one-line errors."""
from __future__ import annotations

import pickle

import cv2
import numpy as np
import pytest

torch = pytest.importorskip("torch")

from vo.data import DEFAULT_MODALITIES, KittiSequence, available_modalities  # noqa: E402
from vo.dataset import kitti  # noqa: E402
from vo.dataset.encodings import encode_depth, encode_flow  # noqa: E402
from vo.dataset.errors import DatasetError, VogenError  # noqa: E402

N, H, W = 9, 24, 40
FX, CX, CY = 30.0, 19.5, 11.5


def poses(n=N):
    P = np.tile(np.eye(4), (n, 1, 1))
    for k in range(n):
        a = 0.05 * k
        P[k, :3, :3] = [[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]]
        P[k, :3, 3] = [0.1 * k, 0.0, 0.9 * k]
    return P


def write_sequence(root, seq="00", vogen=True, flow_frames=N):
    """A synthetic sequence as a vogen render lays it out (vogen=False: as real KITTI, no vogen.yaml,
    grey image_0/image_1, colour image_2, no labels)."""
    rng = np.random.default_rng(int(seq))
    d = root / "sequences" / seq
    folders = ["image_2", "depth_2", "flow_2", "mask_2", "semantic_2", "instance_2"] if vogen else \
        ["image_0", "image_1", "image_2"]
    for f in folders:
        (d / f).mkdir(parents=True, exist_ok=True)
    truth = {f: [] for f in folders}
    for k in range(N):
        name = f"{k:06d}.png"
        rgb = rng.integers(0, 256, (H, W, 3), dtype=np.uint8)
        cv2.imwrite(str(d / "image_2" / name), rgb[..., ::-1])
        truth["image_2"].append(rgb)
        if not vogen:
            for g in ("image_0", "image_1"):
                gray = rng.integers(0, 256, (H, W), dtype=np.uint8)
                cv2.imwrite(str(d / g / name), gray)
                truth[g].append(gray)
            continue
        depth = np.round(rng.uniform(0.0, 80.0, (H, W)) * 256) / 256
        depth[0, :5] = 0.0                                             # no depth (sky)
        cv2.imwrite(str(d / "depth_2" / name), encode_depth(depth))
        truth["depth_2"].append(depth)
        if k < flow_frames:
            u = np.round(rng.uniform(-20, 20, (H, W)) * 64) / 64
            v = np.round(rng.uniform(-5, 5, (H, W)) * 64) / 64
            valid = rng.random((H, W)) > 0.3
            cv2.imwrite(str(d / "flow_2" / name), encode_flow(u, v, valid))
            truth["flow_2"].append((u, v, valid))
        mask = rng.random((H, W)) > 0.8
        cv2.imwrite(str(d / "mask_2" / name), mask.astype(np.uint8) * 255)
        truth["mask_2"].append(mask)
        sem = rng.integers(0, 19, (H, W), dtype=np.uint8)
        cv2.imwrite(str(d / "semantic_2" / name), sem)
        truth["semantic_2"].append(sem)
        inst = rng.integers(0, 3000, (H, W), dtype=np.uint16)
        cv2.imwrite(str(d / "instance_2" / name), inst)
        truth["instance_2"].append(inst)
    (root / "poses").mkdir(exist_ok=True)
    kitti.write_poses(root / "poses" / f"{seq}.txt", poses())
    kitti.write_calib(d / "calib.txt", kitti.projection_matrices(FX, FX, CX, CY, 0.5))
    kitti.write_times(d / "times.txt", np.arange(N) * 0.1)
    if vogen:
        (d / "vogen.yaml").write_text(f"frames: {N}\nsequence: '{seq}'\n")
    return truth


@pytest.fixture
def data(tmp_path):
    truth = write_sequence(tmp_path)
    return tmp_path, truth


def test_every_modality_is_decoded_as_documented(data):
    root, truth = data
    ds = KittiSequence(root, "00", modalities=DEFAULT_MODALITIES + ("semantic_2", "instance_2"), window=3)
    assert len(ds) == N - 2
    it = ds[2]
    assert it["sequence"] == "00" and it["frames"].tolist() == [2, 3, 4]
    assert it["image_2"].dtype == torch.uint8 and tuple(it["image_2"].shape) == (3, 3, H, W)
    np.testing.assert_array_equal(it["image_2"][1].permute(1, 2, 0).numpy(), truth["image_2"][3])
    assert it["depth_2"].dtype == torch.float32
    np.testing.assert_array_equal(it["depth_2"][0].numpy(), truth["depth_2"][2].astype(np.float32))
    assert it["mask_2"].dtype == torch.bool
    np.testing.assert_array_equal(it["mask_2"][2].numpy(), truth["mask_2"][4])
    u, v, valid = truth["flow_2"][3]
    assert tuple(it["flow_2"].shape) == (3, 2, H, W) and it["flow_2_valid"].dtype == torch.bool
    np.testing.assert_array_equal(it["flow_2"][1, 0].numpy(), u.astype(np.float32))
    np.testing.assert_array_equal(it["flow_2"][1, 1].numpy(), v.astype(np.float32))
    np.testing.assert_array_equal(it["flow_2_valid"][1].numpy(), valid)
    assert it["semantic_2"].dtype == torch.int64 and it["instance_2"].dtype == torch.int32
    np.testing.assert_array_equal(it["instance_2"][0].numpy(), truth["instance_2"][2])
    P = kitti.read_poses(root / "poses" / "00.txt")
    assert it["poses"].dtype == torch.float64 and tuple(it["poses"].shape) == (3, 4, 4)
    np.testing.assert_array_equal(it["poses"].numpy(), P[2:5])
    np.testing.assert_allclose(it["rel_poses"].numpy(), np.linalg.inv(P[2:4]) @ P[3:5], atol=1e-12)
    np.testing.assert_allclose(it["K"].numpy(), [[FX, 0, CX], [0, FX, CY], [0, 0, 1]])
    np.testing.assert_allclose(it["times"].numpy(), [0.2, 0.3, 0.4])


def test_windows_stride_and_indexing(data):
    root, _ = data
    ds = KittiSequence(root, "00", modalities=("image_2",), window=4, stride=2)
    assert len(ds) == (N - 4) // 2 + 1 == 3
    assert ds[-1]["frames"].tolist() == [4, 5, 6, 7] and ds[np.int64(1)]["frames"].tolist() == [2, 3, 4, 5]
    with pytest.raises(IndexError):
        ds[3]
    assert [it["frames"][0].item() for it in ds] == [0, 2, 4]          # iteration stops at IndexError
    assert ds.get_window(7, 2)["frames"].tolist() == [7, 8]
    assert tuple(KittiSequence(root, "00", window=1)[0]["rel_poses"].shape) == (0, 4, 4)
    assert len(KittiSequence(root, "00", modalities=("image_2",), window=N + 1)) == 0


def test_resize_image_dtype_and_transform(data):
    root, truth = data
    ds = KittiSequence(root, "00", modalities=("image_2", "flow_2", "depth_2"), size=(12, 20),
                       image_dtype="float32", transform=lambda it: {**it, "extra": torch.ones(1)})
    it = ds[0]
    assert it["image_2"].dtype == torch.float32 and tuple(it["image_2"].shape) == (2, 3, 12, 20)
    want = cv2.resize(truth["image_2"][0], (20, 12), interpolation=cv2.INTER_AREA)
    np.testing.assert_allclose(it["image_2"][0].permute(1, 2, 0).numpy(), want / 255.0, atol=1e-7)
    u, v, valid = truth["flow_2"][0]
    u_near = cv2.resize(u.astype(np.float32), (20, 12), interpolation=cv2.INTER_NEAREST)
    np.testing.assert_allclose(it["flow_2"][0, 0].numpy(), u_near * 0.5, atol=1e-6)   # vectors scaled too
    assert tuple(it["depth_2"].shape) == (2, 12, 20) and "extra" in it
    # K follows the image (pixel centres at integers)
    np.testing.assert_allclose(it["K"].numpy(), [[FX / 2, 0, (CX + 0.5) / 2 - 0.5], [0, FX / 2, (CY + 0.5) / 2 - 0.5],
                                                 [0, 0, 1]])


def test_real_kitti_folder_without_vogen_yaml(tmp_path):
    truth = write_sequence(tmp_path, "03", vogen=False)
    assert available_modalities(tmp_path, "03") == ["image_0", "image_1", "image_2", "poses"]
    ds = KittiSequence(tmp_path, "03")                       # the defaults it has: image_2 and poses
    assert ds.modalities == ("image_2", "poses") and len(ds) == N - 1
    g = KittiSequence(tmp_path, "03", modalities=("image_0", "image_1"))[4]
    assert tuple(g["image_0"].shape) == (2, 1, H, W)
    np.testing.assert_array_equal(g["image_1"][0, 0].numpy(), truth["image_1"][4])
    with pytest.raises(DatasetError, match=r"no modality 'depth_2' \(present: image_0, image_1, image_2, poses\)"):
        KittiSequence(tmp_path, "03", modalities=("image_2", "depth_2"))
    (tmp_path / "poses" / "03.txt").unlink()                 # KITTI 11-21: no ground truth
    assert KittiSequence(tmp_path, "03").modalities == ("image_2",)
    with pytest.raises(VogenError, match="no modality 'poses'"):
        KittiSequence(tmp_path, "03", modalities=("image_2", "poses"))


def test_bad_input_is_one_line(data, tmp_path):
    root, _ = data
    for kw, needle in (({"window": 0}, "window must be"), ({"stride": -1}, "stride must be"),
                       ({"image_dtype": "float16"}, "image_dtype"), ({"modalities": ()}, "empty"),
                       ({"size": (0, 4)}, "size must be")):
        with pytest.raises(DatasetError, match=needle) as e:
            KittiSequence(root, "00", **kw)
        assert "\n" not in str(e.value)
    with pytest.raises(VogenError, match="has no sequence '07'"):
        KittiSequence(root, "07")
    (root / "sequences/00/mask_2/000004.png").unlink()
    with pytest.raises(DatasetError, match="mask_2 holds 8 frames but vogen.yaml says 9"):
        KittiSequence(root, "00")
    with pytest.raises(DatasetError, match="KittiSequence.array needs a cache"):
        KittiSequence(root, "00", modalities=("image_2",)).array("image_2")


def test_flow_folder_one_frame_short(tmp_path):
    write_sequence(tmp_path, flow_frames=N - 1)               # other tools' flow: frames - 1 files
    ds = KittiSequence(tmp_path, "00", modalities=("flow_2",))
    last = ds[len(ds) - 1]
    assert last["flow_2_valid"][0].any() and not last["flow_2_valid"][1].any()
    assert not last["flow_2"][1].any()


def _same(a, b):
    assert a.keys() == b.keys()
    for k in a:
        assert (a[k] == b[k]) if isinstance(a[k], str) else torch.equal(a[k], b[k]), k


def test_memory_and_disk_caches_serve_the_same_items(data, tmp_path):
    root, _ = data
    plain = KittiSequence(root, "00", window=3)
    mem = KittiSequence(root, "00", window=3, cache="memory")
    cache = tmp_path / "cache"
    disk = KittiSequence(root, "00", window=3, cache=cache, size=(24, 40))
    for i in range(len(plain)):
        _same(plain[i], mem[i])
        _same(plain[i], disk[i])
    files = sorted(p.name for p in cache.iterdir())
    assert len(files) == 2 * 4 and all(f.startswith("00_") and "_24x40_" in f for f in files)
    ready = np.load(next(cache.glob("00_image_2_*.ready.npy")))
    assert ready.all()
    again = KittiSequence(root, "00", window=3, cache=cache, size=(24, 40))   # reuses the filled files
    assert again._stores()["depth_2"][1].all()
    _same(again[1], plain[1])
    img = mem.array("image_2")
    assert img.shape == (N, 3, H, W) and img.dtype == np.uint8
    it = mem[0]
    it["image_2"].zero_()                                       # an item is a copy, never the cache
    _same(mem[0], plain[0])
    # a changed sequence gets a new cache file, not stale frames
    cv2.imwrite(str(root / "sequences/00/image_2/000000.png"), np.zeros((H, W, 3), np.uint8))
    changed = KittiSequence(root, "00", window=3, cache=cache, size=(24, 40))
    assert not changed[0]["image_2"][0].any()
    assert len(list(cache.glob("00_image_2_*.ready.npy"))) == 2


@pytest.mark.parametrize("cache, context", [(None, None), ("disk", None), ("disk", "spawn")])
def test_dataloader_with_two_workers(data, tmp_path, cache, context):
    from torch.utils.data import DataLoader

    root, _ = data
    ds = KittiSequence(root, "00", window=2, cache=tmp_path / "c" if cache else None)
    clone = pickle.loads(pickle.dumps(ds))                      # no open file, no mapping travels
    _same(clone[3], ds[3])
    seq = list(DataLoader(ds, batch_size=3, num_workers=0))
    par = list(DataLoader(ds, batch_size=3, num_workers=2, multiprocessing_context=context))
    assert len(par) == len(seq) == 3
    for a, b in zip(seq, par):
        assert a["sequence"] == b["sequence"] == ["00"] * len(a["sequence"])
        for k in a:
            if k != "sequence":
                assert torch.equal(a[k], b[k]), k
    assert tuple(seq[0]["image_2"].shape) == (3, 2, 3, H, W) and tuple(seq[0]["rel_poses"].shape) == (3, 1, 4, 4)
    if cache:
        ready = np.load(next((tmp_path / "c").glob("00_image_2_*.ready.npy")))
        assert ready.all()                                      # the workers filled the shared files


def test_deepvo_reads_through_the_dataset(data):
    from vo.deepvo.data import WindowDataset, load_images, load_sequence

    root, _ = data
    q = load_sequence(root, "00", (64, 96))
    assert isinstance(q.source, KittiSequence)
    files = sorted((root / "sequences/00/image_2").glob("*.png"))
    np.testing.assert_array_equal(q.images, load_images(files, (64, 96)))     # the pixels DeepVO always had
    x, y = WindowDataset([q], [(0, 2, 5)], flip=[True])[0]
    np.testing.assert_array_equal(x.numpy(), q.images[2:7, :, :, ::-1])
    assert tuple(y.shape) == (4, 6)
