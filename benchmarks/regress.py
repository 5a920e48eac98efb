"""Regression against frozen seeds: re-render frozen cases and report every file that changed.

`benchmarks/frozen/cases.yaml` lists the cases (render options and frame count). For each case,
`benchmarks/frozen/<name>/` holds the reference output as it was frozen, with `SHA256SUMS` listing
every file. `vogen bench regress` re-renders each case into a temporary folder and compares:
a file whose sha256 differs is reported, with max |difference| and PSNR for images (the reference
files are kept so a change can be measured, not only detected). Exit status 1 on any change.
`--update` re-freezes on purpose and says what moved.

Renders are byte-identical run to run on one machine; llvmpipe's rasteriser can differ across CPU
generations, so frozen references belong to the machine kind that froze them.
"""
from __future__ import annotations

import hashlib
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

FROZEN_DIR = Path(__file__).resolve().parent / "frozen"
CASE_KEYS = {"name", "preset", "seed", "frames", "width", "height", "options"}


@dataclass
class FileChange:
    path: str
    status: str                      # "changed", "missing" (reference has it), "new"
    max_abs_diff: float | None = None
    psnr_db: float | None = None


def load_cases(path: Path) -> list[dict]:
    from generator.errors import UserError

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
    from generator.pipeline import RenderOptions, render_sequence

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


def image_difference(a: Path, b: Path) -> tuple[float | None, float | None]:
    import cv2

    ia, ib = cv2.imread(str(a), cv2.IMREAD_UNCHANGED), cv2.imread(str(b), cv2.IMREAD_UNCHANGED)
    if ia is None or ib is None or ia.shape != ib.shape:
        return None, None
    d = ia.astype(np.float64) - ib.astype(np.float64)
    peak = 65535.0 if ia.dtype == np.uint16 else 255.0
    mse = float(np.mean(d * d))
    psnr = float("inf") if mse == 0 else 10 * np.log10(peak * peak / mse)
    return float(np.abs(d).max()), psnr


def compare(reference: Path, candidate: Path) -> list[FileChange]:
    ref, new = read_sums(reference / "SHA256SUMS"), tree_hashes(candidate)
    changes = []
    for rel in sorted(set(ref) | set(new)):
        if rel not in new:
            changes.append(FileChange(rel, "missing"))
        elif rel not in ref:
            changes.append(FileChange(rel, "new"))
        elif ref[rel] != new[rel]:
            ch = FileChange(rel, "changed")
            if rel.endswith(".png") and (reference / rel).is_file():
                ch.max_abs_diff, ch.psnr_db = image_difference(reference / rel, candidate / rel)
            changes.append(ch)
    return changes


def freeze(case: dict, frozen_dir: Path, rendered: Path) -> None:
    dest = frozen_dir / case["name"]
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(rendered, dest)
    write_sums(dest / "SHA256SUMS", tree_hashes(dest))


def run_regress(cases_path: Path, update: bool = False, only: list[str] | None = None,
                echo=print) -> int:
    """Returns the number of cases that changed (0 = all identical)."""
    frozen_dir = Path(cases_path).resolve().parent
    cases = load_cases(cases_path)
    if only:
        missing = set(only) - {c["name"] for c in cases}
        if missing:
            from generator.errors import UserError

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
            if not changes:
                echo(f"{case['name']}: identical ({len(read_sums(ref / 'SHA256SUMS'))} files)")
                continue
            changed += 1
            echo(f"{case['name']}: {len(changes)} file(s) {'moved' if update else 'changed'}")
            for ch in changes:
                extra = ""
                if ch.max_abs_diff is not None:
                    extra = f"  max|diff| {ch.max_abs_diff:g}, PSNR {ch.psnr_db:.1f} dB"
                echo(f"  {ch.status:8} {ch.path}{extra}")
            if update:
                freeze(case, frozen_dir, Path(tmp))
                echo(f"  re-frozen {case['name']}")
    return 0 if update else changed
