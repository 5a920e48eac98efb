"""Regression against frozen seeds: re-render frozen cases and compare them file by file.

`benchmarks/frozen/cases.yaml` lists the cases (render options and frame count). For each case,
`benchmarks/frozen/<name>/` holds the reference output as it was frozen, with `SHA256SUMS` listing
every file. `vogen bench regress` re-renders each case into a temporary folder and puts every file in
one of three classes:

  identical          the same bytes;
  within tolerance   not the same bytes, but equal within TOLERANCES (below): text numbers (poses,
                     calib, times, objects.txt, vogen.yaml) relative 1e-9 or absolute 1e-12, every
                     other token equal; colour images max |diff| <= 1 code on <= 0.01 % of the pixels;
                     depth and disparity max |diff| <= 1 unit (1/256 m, 1/256 px); flow u, v <= 1
                     code (1/64 px) with the valid flags exact; label images (semantic, instance,
                     mask) exact. vogen.yaml's `provenance` (software versions), `timing` (seconds) and
                     `sha256` (each file is compared on its own) are left out;
  changed            anything else, reported with max |difference| and PSNR for images.

Exit status 1 on any change; `--exact` counts "within tolerance" as a change too. `--update`
re-freezes on purpose and says what moved.

The contract is the lock (requirements.lock): with it, renders are byte-identical run to run and
machine to machine of one kind. Without it, a new MuJoCo or numpy may move the trajectory (see the
README's regression section); llvmpipe's rasteriser can differ across CPU generations.
"""
from __future__ import annotations

import hashlib
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import yaml

from generator.errors import UserError
from generator.pipeline import RenderOptions, render_sequence
from vo.dataset.meta import parse_meta

FROZEN_DIR = Path(__file__).resolve().parent / "frozen"
CASE_KEYS = {"name", "preset", "seed", "frames", "width", "height", "options"}


# The documented tolerances of the "within tolerance" class.
TOLERANCES = {"text_rel": 1e-9, "text_abs": 1e-12, "image_max_code": 1, "image_max_share": 1e-4,
              "depth_max_unit": 1, "flow_max_code": 1}
DEPTH_FOLDERS = ("depth_2", "background_depth_2", "disp_2")
FLOW_FOLDERS = ("flow_2", "flow_2_back", "flow_3")
LABEL_FOLDERS = ("semantic_2", "instance_2", "mask_2")
META_IGNORED = ("provenance", "timing", "sha256")


@dataclass
class FileChange:
    path: str
    status: str      # "within-tolerance", "changed", "missing" (reference has it), "new"
    max_abs_diff: float | None = None
    psnr_db: float | None = None
    detail: str = ""


def load_cases(path: Path) -> list[dict]:
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as e:
        raise UserError(f"cannot read frozen cases {path}: {e}") from None
    cases = data.get("cases") if isinstance(data, dict) else None
    if not isinstance(cases, list) or not cases:
        raise UserError(f"{path}: expected a mapping with a non-empty 'cases' list")
    names = set()
    for i, c in enumerate(cases):
        if not isinstance(c, dict) or "name" not in c:
            raise UserError(f"{path}: case {i} needs a 'name'")
        unknown = set(c) - CASE_KEYS
        if unknown:
            raise UserError(f"{path}: case {c['name']!r}: unknown key(s) {', '.join(sorted(unknown))}")
        if c["name"] in names:
            raise UserError(f"{path}: duplicate case name {c['name']!r}")
        names.add(c["name"])
    return cases


def render_case(case: dict, out: Path) -> Path:
    """Render one case into `out` (the dataset root); returns the sequence folder."""
    opts = dict(case.get("options") or {})
    o = RenderOptions(preset=case.get("preset", "town"), seed=int(case.get("seed", 0)),
                      frames=int(case.get("frames", 3)), width=int(case.get("width", 310)),
                      height=int(case.get("height", 94)), out_dir=str(out), progress=False,
                      preview=False, **opts)
    return render_sequence(o)


def tree_hashes(root: Path) -> dict[str, str]:
    out = {}
    for p in sorted(root.rglob("*")):
        if p.is_file() and p.name != "SHA256SUMS":
            out[p.relative_to(root).as_posix()] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def read_sums(path: Path) -> dict[str, str]:
    sums = {}
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.strip():
            digest, rel = line.split(None, 1)
            sums[rel.strip()] = digest
    return sums


def write_sums(path: Path, sums: dict[str, str]) -> None:
    path.write_text("".join(f"{d}  {rel}\n" for rel, d in sorted(sums.items())), encoding="utf-8")


def _read_image(path: Path):
    return cv2.imread(str(path), cv2.IMREAD_UNCHANGED)


def image_difference(a: Path, b: Path) -> tuple[float | None, float | None]:
    ia, ib = _read_image(a), _read_image(b)
    if ia is None or ib is None or ia.shape != ib.shape:
        return None, None
    d = ia.astype(np.float64) - ib.astype(np.float64)
    peak = 65535.0 if ia.dtype == np.uint16 else 255.0
    mse = float(np.mean(d * d))
    psnr = float("inf") if mse == 0 else 10 * np.log10(peak * peak / mse)
    return float(np.abs(d).max()), psnr


def _image_within(rel: str, a: Path, b: Path) -> tuple[bool, str]:
    ia, ib = _read_image(a), _read_image(b)
    if ia is None or ib is None or ia.shape != ib.shape or ia.dtype != ib.dtype:
        return False, "unreadable or of another shape"
    d = np.abs(ia.astype(np.int64) - ib.astype(np.int64))
    if d.ndim == 3:
        d = d.max(axis=2)
    folder = rel.split("/")[-2] if "/" in rel else ""
    if folder in LABEL_FOLDERS:
        return False, f"{int(np.count_nonzero(d))} label pixel(s) differ"
    if folder in DEPTH_FOLDERS:
        ok = int(d.max()) <= TOLERANCES["depth_max_unit"]
        return ok, f"depth max |diff| {int(d.max())} unit(s)"
    if folder in FLOW_FOLDERS:       # OpenCV order: valid, v, u; the valid bit is exact, u and v 1/64 px
        flips = int(np.count_nonzero(ia[..., 0] != ib[..., 0]))
        uv = int(np.abs(ia[..., 1:].astype(np.int64) - ib[..., 1:].astype(np.int64)).max())
        ok = flips == 0 and uv <= TOLERANCES["flow_max_code"]
        return ok, f"flow max |diff| {uv} code(s) (1/64 px), {flips} valid flag(s) flipped"
    share = float(np.count_nonzero(d)) / d.size
    ok = int(d.max()) <= TOLERANCES["image_max_code"] and share <= TOLERANCES["image_max_share"]
    return ok, f"max |diff| {int(d.max())} code(s) on {100 * share:.4f} % of the pixels"


def _number(token: str) -> float | None:
    try:
        return float(token)
    except ValueError:
        return None


def _numbers_close(x: float, y: float) -> bool:
    if x == y:
        return True
    if not (np.isfinite(x) and np.isfinite(y)):
        return False
    return abs(x - y) <= max(TOLERANCES["text_abs"], TOLERANCES["text_rel"] * max(abs(x), abs(y)))


def _text_within(a: str, b: str) -> tuple[bool, str]:
    """Line by line, token by token: numbers within the text tolerance, everything else equal."""
    la, lb = a.splitlines(), b.splitlines()
    if len(la) != len(lb):
        return False, f"{len(lb)} lines instead of {len(la)}"
    worst = 0.0
    for i, (ra, rb) in enumerate(zip(la, lb), 1):
        ta, tb = ra.split(), rb.split()
        if len(ta) != len(tb):
            return False, f"line {i}: {len(tb)} fields instead of {len(ta)}"
        for x, y in zip(ta, tb):
            if x == y:
                continue
            fx, fy = _number(x), _number(y)
            if fx is None or fy is None or not _numbers_close(fx, fy):
                return False, f"line {i}: {x} -> {y}"
            worst = max(worst, abs(fx - fy))
    return True, f"max |diff| {worst:.3g}"


def _meta_within(a, b, where: str = "") -> tuple[bool, str]:
    """Two parsed vogen.yaml trees: same keys and strings, numbers within the text tolerance."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b), key=str):
            if not where and key in META_IGNORED:
                continue
            if key not in a or key not in b:
                return False, f"{where}{key}: only in {'the new output' if key in b else 'the reference'}"
            ok, why = _meta_within(a[key], b[key], f"{where}{key}.")
            if not ok:
                return ok, why
        return True, ""
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return False, f"{where.rstrip('.')}: {len(b)} items instead of {len(a)}"
        for i, (x, y) in enumerate(zip(a, b)):
            ok, why = _meta_within(x, y, f"{where}{i}.")
            if not ok:
                return ok, why
        return True, ""
    num = (int, float)
    if isinstance(a, num) and isinstance(b, num) and not isinstance(a, bool) and not isinstance(b, bool):
        return _numbers_close(float(a), float(b)), f"{where.rstrip('.')}: {a} -> {b}"
    return a == b, f"{where.rstrip('.')}: {a!r} -> {b!r}"


def classify(rel: str, ref: Path, new: Path) -> FileChange:
    """A file whose bytes differ: within tolerance (see TOLERANCES) or changed."""
    if rel.endswith(".png"):
        ok, why = _image_within(rel, ref, new)
        ch = FileChange(rel, "within-tolerance" if ok else "changed", detail=why)
        ch.max_abs_diff, ch.psnr_db = image_difference(ref, new)
        return ch
    try:
        ta, tb = ref.read_text(encoding="utf-8"), new.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return FileChange(rel, "changed", detail="not text")
    if rel.endswith(".yaml"):
        try:
            ok, why = _meta_within(parse_meta(ta), parse_meta(tb))
        except yaml.YAMLError as e:
            ok, why = False, f"unreadable YAML ({str(e).splitlines()[0]})"
    else:
        ok, why = _text_within(ta, tb)
    return FileChange(rel, "within-tolerance" if ok else "changed", detail=why)


def compare(reference: Path, candidate: Path) -> list[FileChange]:
    """Every file whose bytes differ from the reference (identical files are not listed)."""
    ref, new = read_sums(reference / "SHA256SUMS"), tree_hashes(candidate)
    changes = []
    for rel in sorted(set(ref) | set(new)):
        if rel not in new:
            changes.append(FileChange(rel, "missing"))
        elif rel not in ref:
            changes.append(FileChange(rel, "new"))
        elif ref[rel] != new[rel]:
            if (reference / rel).is_file():
                changes.append(classify(rel, reference / rel, candidate / rel))
            else:
                changes.append(FileChange(rel, "changed", detail="reference file absent"))
    return changes


def freeze(case: dict, frozen_dir: Path, rendered: Path) -> None:
    dest = frozen_dir / case["name"]
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(rendered, dest)
    write_sums(dest / "SHA256SUMS", tree_hashes(dest))


def run_regress(cases_path: Path, update: bool = False, only: list[str] | None = None,
                echo=print, exact: bool = False) -> int:
    """Returns the number of cases that changed (0 = every file identical or within tolerance;
    with `exact`, 0 = every file identical)."""
    frozen_dir = Path(cases_path).resolve().parent
    cases = load_cases(cases_path)
    if only:
        missing = set(only) - {c["name"] for c in cases}
        if missing:
            raise UserError(f"no frozen case named {', '.join(sorted(missing))}")
        cases = [c for c in cases if c["name"] in only]
    changed = 0
    for case in cases:
        with tempfile.TemporaryDirectory(prefix="vogen-regress-") as tmp:
            render_case(case, Path(tmp))
            ref = frozen_dir / case["name"]
            if not (ref / "SHA256SUMS").is_file():
                if update:
                    freeze(case, frozen_dir, Path(tmp))
                    echo(f"{case['name']}: frozen for the first time ({len(tree_hashes(ref))} files)")
                else:
                    echo(f"{case['name']}: no reference yet (run with --update to freeze it)")
                    changed += 1
                continue
            changes = compare(ref, Path(tmp))
            n = len(read_sums(ref / "SHA256SUMS"))
            same = n - sum(c.status != "new" for c in changes)      # reference files with the same bytes
            hard = [c for c in changes if c.status != "within-tolerance" or exact]
            if not changes:
                echo(f"{case['name']}: identical ({n} files)")
                continue
            if not hard:
                echo(f"{case['name']}: equal within tolerance ({same} of {n} files identical, "
                     f"{len(changes)} within tolerance)")
            else:
                changed += 1
                echo(f"{case['name']}: changed ({len(hard)} file(s) {'moved' if update else 'changed'}"
                     f"{', identical bytes demanded' if exact else ''}; {same} of {n} identical)")
            for ch in changes:
                extra = f"  {ch.detail}" if ch.detail else ""
                if ch.psnr_db is not None and ch.status == "changed":
                    extra += f"; max|diff| {ch.max_abs_diff:g}, PSNR {ch.psnr_db:.1f} dB"
                echo(f"  {ch.status:16} {ch.path}{extra}")
            if update and changes:
                freeze(case, frozen_dir, Path(tmp))
                echo(f"  re-frozen {case['name']}")
    return 0 if update else changed
