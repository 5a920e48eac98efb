"""KITTI-layout sequences as a PyTorch map-style Dataset: `KittiSequence`.

    from torch.utils.data import DataLoader
    from vo.data import KittiSequence

    ds = KittiSequence("data", "00", window=2)              # every default modality the sequence has
    for batch in DataLoader(ds, batch_size=8, shuffle=True, num_workers=2):
        batch["image_2"]    # (B, 2, 3, H, W) uint8 RGB
        batch["rel_poses"]  # (B, 1, 4, 4) float64, frame k+1 in frame k's camera

Item i is the window of `window` consecutive frames starting at frame i * stride; len(ds) =
(frames - window) // stride + 1. Frames are read from the files when an item is asked for (through
vo.dataset: open_sequence, the KITTI text files, the documented PNG encodings), so a Dataset costs
nothing to build and holds no open file: it pickles, and works with DataLoader(num_workers > 0)
under fork and spawn alike.

Works on any KITTI odometry folder (ROOT/sequences/NN/..., ROOT/poses/NN.txt): a vogen render, a
weathered or inpainted copy, or real KITTI (no vogen.yaml needed), with the modalities it holds.

Modalities (the item's keys; H x W is the file's size, or `size`):

    image_2, image_3, image_2_clean, background_2, inpainted_2 ... (any other folder: colour)
                    (window, 3, H, W) uint8 RGB, or float32 in [0, 1] with image_dtype="float32"
    image_0, image_1    (window, 1, H, W) grey, the same dtypes
    depth_2, background_depth_2   (window, H, W) float32 z-depth in metres, 0 = no depth
    mask_2          (window, H, W) bool, True = dynamic actor
    semantic_2      (window, H, W) int64 Cityscapes trainId (255 = void)
    instance_2      (window, H, W) int32 instance id (0 = stuff)
    flow_2, flow_2_back, flow_3   (window, 2, H, W) float32 optical flow (u, v) in pixels, the file
                    of each frame of the window (KITTI 2015 flow PNG, vo.dataset.encodings.decode_flow;
                    flow_2: frame t -> t+1 at t's pixels, the last frame all invalid, see
                    vo.dataset.layout.ENCODINGS), with "<name>_valid" (window, H, W) bool. A folder of
                    frames - 1 files (other tools' flow) leaves the last frame zero, valid False.
    disp_2          (window, H, W) float32 disparity in pixels, 0 = invalid
    poses           "poses" (window, 4, 4) float64 (camera-to-frame-0, KITTI) and "rel_poses"
                    (window - 1, 4, 4) float64, inv(T_k) @ T_k+1 (vo.se3.relative_poses)

Every item also has "frames" (window,) int64 frame indices, "sequence" (the name), "K" (3, 3)
float64 intrinsics of the left colour camera (P2, scaled to `size`) when calib.txt exists, and
"times" (window,) float64 when times.txt exists.

`modalities=None` (the default) takes those of DEFAULT_MODALITIES the sequence has (real KITTI:
image_2 and poses, for sequences 00-10). A modality named explicitly that the sequence lacks is a
one-line DatasetError (a VogenError) naming it and what is there.

`size=(H, W)` resizes on load: colour and grey with cv2.INTER_AREA (as DeepVO always did), labels,
masks, depth and disparity with INTER_NEAREST (no mixed values), flow and disparity with their
pixel values scaled by W'/W (and H'/H for v); K follows (pixel centres at integers: c' = (c + 0.5) s - 0.5).

Cache (`cache=`): what is cached is each frame as read from its PNG (after `size`), in its file's
dtype (uint8 for colour, grey, masks, labels; uint16 for depth, instance ids and flow), decoded to the
item's dtypes on access:
  * None: decode every access (the default);
  * "memory": a numpy array per modality in this process, filled as frames are read (each DataLoader
    worker fills its own; `preload()` before the DataLoader shares the filled arrays with fork workers);
  * a folder path: a memory-mapped .npy per modality there, shared by every worker and every later run:
    CACHE/<seq>_<folder>_<H>x<W>_<key>.npy (N, ...) and a <...>.ready.npy of N flags, where <key> is a
    hash of the sequence folder's absolute path, `size` and each file's name, size and mtime (a changed
    sequence gets a new file). Frames are written before their flag. Delete the folder at any time.

`transform(item) -> item` is called on every item (a dict of tensors) before it is returned.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import cv2
import numpy as np
import torch
from torch.utils.data import Dataset

from vo.dataset import encodings, layout
from vo.dataset.errors import DatasetError
from vo.dataset.sequence import open_sequence
from vo.se3 import relative_poses

DEFAULT_MODALITIES = ("image_2", "depth_2", "flow_2", "mask_2", "poses")
POSES = "poses"
IMAGE_DTYPES = ("uint8", "float32")
_GRAY = ("image_0", "image_1")


def modality_kind(name: str) -> str:
    """rgb, gray, depth, mask, semantic, instance, flow, disparity or poses: how a folder is decoded."""
    if name == POSES:
        return "poses"
    if name in _GRAY:
        return "gray"
    for prefix, kind in (("depth_", "depth"), ("background_depth_", "depth"), ("mask_", "mask"),
                         ("semantic_", "semantic"), ("instance_", "instance"), ("flow_", "flow"),
                         ("disp_", "disparity")):
        if name.startswith(prefix):
            return kind
    return "rgb"


def available_modalities(root, seq: str) -> list[str]:
    """The modalities ROOT/sequences/SEQ holds: its frame folders (sorted) and "poses" when the pose
    file exists."""
    s = open_sequence(root, seq)
    have = sorted(p.name for p in s.dir.iterdir() if p.is_dir() and s.frame_files(p.name))
    return have + ([POSES] if s.poses_file.is_file() else [])


def _read_png(kind: str, path: Path, size):
    """One frame as cached: rgb (3, H, W) uint8 RGB, gray (1, H, W) uint8, flow (H, W, 3) uint16 as
    OpenCV reads it (B, G, R = valid, v, u), the others (H, W) in the file's dtype."""
    flag = {"rgb": cv2.IMREAD_COLOR, "gray": cv2.IMREAD_GRAYSCALE}.get(kind, cv2.IMREAD_UNCHANGED)
    img = cv2.imread(str(path), flag)
    if img is None:
        raise DatasetError(f"{path}: missing or not a readable image")
    want = {"depth": (2, np.uint16), "instance": (2, np.uint16), "disparity": (2, np.uint16),
            "mask": (2, np.uint8), "semantic": (2, np.uint8), "flow": (3, np.uint16)}.get(kind)
    if want is not None and (img.ndim != want[0] or img.dtype != want[1]):
        raise DatasetError(f"{path}: expected a {'3-channel ' if want[0] == 3 else ''}{np.dtype(want[1]).name} "
                           f"PNG for {kind}, found {img.dtype.name} with shape {img.shape}")
    if size is not None:
        h, w = size
        interp = cv2.INTER_AREA if kind in ("rgb", "gray") else cv2.INTER_NEAREST
        img = cv2.resize(img, (w, h), interpolation=interp)
    if kind == "rgb":
        return np.ascontiguousarray(img[:, :, ::-1].transpose(2, 0, 1))
    if kind == "gray":
        return img[None]
    return img


def _signature(files, size) -> str:
    h = hashlib.sha1()
    h.update(json.dumps(list(size) if size else None).encode())
    for f in files:
        if f is None:
            h.update(b"-\n")
            continue
        st = f.stat()
        h.update(f"{f.resolve()}\0{st.st_size}\0{st.st_mtime_ns}\n".encode())
    return h.hexdigest()[:12]


class KittiSequence(Dataset):
    """Windows of a KITTI-layout sequence as dicts of tensors (see the module docstring).

    root, seq: the dataset root (ROOT/sequences/SEQ) and the sequence name ("00").
    modalities: folder names and/or "poses"; None = those of DEFAULT_MODALITIES that are present.
    window, stride: frames per item, and frames between the first frames of consecutive items.
    transform: called on each item (dict -> dict). cache: None, "memory" or a folder (module doc).
    size: (H, W) to resize to on load, or None. image_dtype: "uint8" or "float32" (x / 255).
    """

    def __init__(self, root, seq: str, modalities=None, window: int = 2, stride: int = 1, transform=None,
                 cache=None, size: tuple[int, int] | None = None, image_dtype: str = "uint8"):
        s = open_sequence(root, seq)
        self.root, self.sequence, self.dir = str(root), seq, s.dir
        for name, v in (("window", window), ("stride", stride)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise DatasetError(f"KittiSequence {name} must be an integer >= 1, got {v!r}")
        if image_dtype not in IMAGE_DTYPES:
            raise DatasetError(f"KittiSequence image_dtype must be one of {', '.join(IMAGE_DTYPES)}, "
                               f"got {image_dtype!r}")
        if size is not None:
            size = tuple(int(v) for v in size)
            if len(size) != 2 or min(size) < 1:
                raise DatasetError(f"KittiSequence size must be (H, W) with H, W >= 1, got {size!r}")
        self.window, self.stride, self.size, self.image_dtype = int(window), int(stride), size, image_dtype
        self.transform = transform
        have = available_modalities(root, seq)
        if modalities is None:
            mods = [m for m in DEFAULT_MODALITIES if m in have]
            if not mods:
                raise DatasetError(f"sequence {seq} in {root}: none of the modalities "
                                   f"{', '.join(DEFAULT_MODALITIES)} (present: {', '.join(have) or 'nothing'})")
        else:
            mods = [modalities] if isinstance(modalities, str) else list(modalities)
            if not mods:
                raise DatasetError("KittiSequence modalities: empty; name at least one (e.g. image_2)")
            for m in mods:
                if m not in have:
                    raise DatasetError(f"sequence {seq} in {root} has no modality {m!r} "
                                       f"(present: {', '.join(have) or 'nothing'})")
        self.modalities = tuple(dict.fromkeys(mods))
        folders = [m for m in self.modalities if m != POSES]
        self.frames = self._count_frames(s, folders)
        self.files = {m: self._frame_list(s, m) for m in folders}
        self.kinds = {m: modality_kind(m) for m in folders}
        self.poses = s.read_poses(self.frames if folders else None) if POSES in self.modalities else None
        if self.poses is not None and not self.frames:
            self.frames = len(self.poses)
        self.times = None
        if (s.dir / layout.TIMES_FILE).is_file():
            t = s.read_times()
            self.times = t if len(t) == self.frames else None
        self._shape, self._flow_scale = {}, {}
        for m in folders:
            first = next(f for f in self.files[m] if f is not None)
            self._shape[m] = _read_png(self.kinds[m], first, size).shape
            if self.kinds[m] in ("flow", "disparity"):
                h0, w0 = cv2.imread(str(first), cv2.IMREAD_UNCHANGED).shape[:2]
                h1, w1 = self._shape[m][:2]
                self._flow_scale[m] = (w1 / w0, h1 / h0)
        self.K = self._intrinsics(s)
        self.cache = cache
        self._cache_paths = self._make_disk_cache(folders) if cache not in (None, "memory") else {}
        self._store, self._store_pid = {}, None

    # -- what the sequence holds -------------------------------------------------------------------

    def _count_frames(self, s, folders) -> int:
        meta_frames = int(s.meta["frames"]) if s.meta and "frames" in s.meta else None
        n = meta_frames
        for m in folders:
            c = len(s.frame_files(m))
            if n is None:
                n = c
            elif c != n and not (modality_kind(m) == "flow" and c == n - 1):
                raise DatasetError(f"sequence {s.name}: {s.dir / m} holds {c} frames but "
                                   + ("vogen.yaml says" if meta_frames is not None else f"{folders[0]} holds")
                                   + f" {n}")
        return n or 0

    def _frame_list(self, s, m) -> list:
        files = s.frame_files(m)
        if len(files) == self.frames:
            return files
        by_index = {}
        for f in files:       # flow with one frame fewer: match by frame number, the gap stays None
            try:
                by_index[int(f.stem)] = f
            except ValueError:
                raise DatasetError(f"{f}: not a frame-numbered file (%06d.png)") from None
        return [by_index.get(i) for i in range(self.frames)]

    def _intrinsics(self, s):
        if not (s.dir / layout.CALIB_FILE).is_file():
            return None
        K = s.K()
        ref = next((m for m in self.modalities if m != POSES and self.kinds[m] in ("rgb", "gray")), None)
        if self.size is not None and ref is not None:
            h0, w0 = cv2.imread(str(next(f for f in self.files[ref] if f is not None)),
                                cv2.IMREAD_UNCHANGED).shape[:2]
            sx, sy = self.size[1] / w0, self.size[0] / h0
            K[0, 0] *= sx
            K[0, 2] = (K[0, 2] + 0.5) * sx - 0.5
            K[1, 1] *= sy
            K[1, 2] = (K[1, 2] + 0.5) * sy - 0.5
        return K

    # -- the cache ----------------------------------------------------------------------------------

    def _make_disk_cache(self, folders) -> dict:
        """Create (in this process, before any worker starts) the memory-mapped files that are missing."""
        d = Path(self.cache)
        try:
            d.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise DatasetError(f"cache folder {d}: {e.strerror or e}") from None
        tag = f"{self.size[0]}x{self.size[1]}" if self.size else "full"
        out = {}
        for m in folders:
            key = _signature(self.files[m], self.size)
            data = d / f"{self.sequence}_{m}_{tag}_{key}.npy"
            ready = data.with_name(data.stem + ".ready.npy")
            shape = (self.frames, *self._shape[m])
            dtype = np.uint8 if self.kinds[m] in ("rgb", "gray", "mask", "semantic") else np.uint16
            if not self._cache_ok(data, ready, shape, dtype):
                try:
                    for path, shp, dt in ((data, shape, dtype), (ready, (self.frames,), np.uint8)):
                        tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
                        arr = np.lib.format.open_memmap(tmp, mode="w+", dtype=dt, shape=shp)
                        del arr
                        os.replace(tmp, path)
                except OSError as e:
                    raise DatasetError(f"cache folder {d}: cannot write {data.name}: {e.strerror or e}") from None
            out[m] = (data, ready)
        return out

    @staticmethod
    def _cache_ok(data: Path, ready: Path, shape, dtype) -> bool:
        if not (data.is_file() and ready.is_file()):
            return False
        try:
            a = np.load(data, mmap_mode="r")
            r = np.load(ready, mmap_mode="r")
        except (OSError, ValueError):
            return False
        return a.shape == shape and a.dtype == dtype and r.shape == (shape[0],)

    def _stores(self) -> dict:
        """folder -> (data, ready) arrays of this process (opened again after a fork or a spawn)."""
        if self.cache is None:
            return {}
        if self._store_pid != os.getpid():
            self._store, self._store_pid = {}, os.getpid()
        if not self._store:
            for m in self.files:
                if self.cache == "memory":
                    dtype = np.uint8 if self.kinds[m] in ("rgb", "gray", "mask", "semantic") else np.uint16
                    self._store[m] = (np.zeros((self.frames, *self._shape[m]), dtype),
                                      np.zeros(self.frames, np.uint8))
                else:
                    data, ready = self._cache_paths[m]
                    try:
                        self._store[m] = (np.load(data, mmap_mode="r+"), np.load(ready, mmap_mode="r+"))
                    except PermissionError:      # a read-only cache: use what is there, add nothing
                        self._store[m] = (np.load(data, mmap_mode="r"), np.load(ready, mmap_mode="r"))
                    except (OSError, ValueError) as e:
                        raise DatasetError(f"cache {data}: cannot open: {e}") from None
        return self._store

    def __getstate__(self):
        state = dict(self.__dict__)
        state["_store"], state["_store_pid"] = {}, None     # no mapping or array travels to a worker
        return state

    def raw_frame(self, modality: str, index: int):
        """Frame `index` of a folder modality as cached (see _read_png), from the cache when it holds it;
        None for a frame without a file (flow's last)."""
        path = self.files[modality][index]
        if path is None:
            return None
        store = self._stores().get(modality)
        if store is not None and store[1][index]:
            return store[0][index]
        arr = _read_png(self.kinds[modality], path, self.size)
        if arr.shape != self._shape[modality]:
            raise DatasetError(f"{path}: size {arr.shape} differs from the folder's first frame "
                               f"{self._shape[modality]}")
        if store is not None and store[0].flags.writeable:
            store[0][index] = arr
            store[1][index] = 1          # after the frame: a reader that sees the flag sees the frame
        return arr

    def preload(self) -> KittiSequence:
        """Read every frame into the cache (no-op without one); returns self."""
        if self.cache is not None:
            for m in self.files:
                for i in range(self.frames):
                    self.raw_frame(m, i)
        return self

    def array(self, modality: str) -> np.ndarray:
        """The whole cached folder, (frames, ...) in the cache layout (preloads it; needs a cache)."""
        if self.cache is None:
            raise DatasetError("KittiSequence.array needs a cache (cache='memory' or a folder)")
        for i in range(self.frames):
            self.raw_frame(modality, i)
        return self._stores()[modality][0]

    # -- items --------------------------------------------------------------------------------------

    def __len__(self) -> int:
        return max(0, (self.frames - self.window) // self.stride + 1)

    def __getitem__(self, i):
        n = len(self)
        if isinstance(i, (torch.Tensor, np.integer)):
            i = int(i)
        if not -n <= i < n:
            raise IndexError(f"window {i} out of range: {n} windows of {self.window} frames")
        return self.get_window((i % n) * self.stride, self.window)

    def get_window(self, start: int, length: int | None = None) -> dict:
        """The item of frames start .. start + length - 1 (length: `window` by default)."""
        length = self.window if length is None else int(length)
        idx = range(start, start + length)
        if start < 0 or length < 1 or idx[-1] >= self.frames:
            raise IndexError(f"frames {start}..{start + length - 1} outside 0..{self.frames - 1}")
        item = {"sequence": self.sequence, "frames": torch.arange(start, start + length, dtype=torch.int64)}
        for m in self.files:
            item.update(self._decode(m, [self.raw_frame(m, k) for k in idx]))
        if self.poses is not None:
            p = self.poses[start:start + length]
            item["poses"] = torch.from_numpy(p.copy())
            item["rel_poses"] = torch.from_numpy(relative_poses(p) if length > 1 else np.zeros((0, 4, 4)))
        if self.K is not None:
            item["K"] = torch.from_numpy(self.K.copy())
        if self.times is not None:
            item["times"] = torch.from_numpy(self.times[start:start + length].copy())
        return self.transform(item) if self.transform is not None else item

    def _decode(self, m: str, raws: list) -> dict:
        kind = self.kinds[m]
        if kind == "flow":
            h, w = self._shape[m][:2]
            flow = np.zeros((len(raws), 2, h, w), np.float32)
            valid = np.zeros((len(raws), h, w), bool)
            sx, sy = self._flow_scale[m]
            for k, r in enumerate(raws):
                if r is not None:
                    u, v, ok = encodings.decode_flow(np.asarray(r))
                    flow[k, 0] = u * sx if sx != 1 else u
                    flow[k, 1] = v * sy if sy != 1 else v
                    valid[k] = ok
            return {m: torch.from_numpy(flow), f"{m}_valid": torch.from_numpy(valid)}
        x = np.stack(raws)               # a copy: the cache is never handed out
        if kind in ("rgb", "gray"):
            t = torch.from_numpy(x)
            return {m: t.float().div_(255.0) if self.image_dtype == "float32" else t}
        if kind == "depth":
            return {m: torch.from_numpy(encodings.decode_depth(x))}
        if kind == "disparity":
            d = encodings.decode_disparity(x)
            sx = self._flow_scale[m][0]
            return {m: torch.from_numpy(d * np.float32(sx) if sx != 1 else d)}
        if kind == "mask":
            return {m: torch.from_numpy(x > 0)}
        if kind == "semantic":
            return {m: torch.from_numpy(x.astype(np.int64))}
        return {m: torch.from_numpy(x.astype(np.int32))}          # instance

    def __repr__(self) -> str:
        return (f"KittiSequence({self.root!r}, {self.sequence!r}, modalities={self.modalities}, "
                f"window={self.window}, stride={self.stride}, frames={self.frames}, windows={len(self)}, "
                f"size={self.size}, cache={self.cache!r})")


__all__ = ["KittiSequence", "DEFAULT_MODALITIES", "available_modalities", "modality_kind"]
