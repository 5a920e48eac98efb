"""Frozen-seed regression: the mechanism, and the small frozen case that guards the generator."""
from pathlib import Path

import cv2
import yaml

from benchmarks.regress import FROZEN_DIR, run_regress


def test_freeze_then_regress_detects_a_change(tmp_path):
    cases = tmp_path / "cases.yaml"
    cases.write_text(yaml.safe_dump({"cases": [
        {"name": "tiny", "preset": "town", "seed": 4, "frames": 2, "width": 160, "height": 48}]}))
    lines = []
    assert run_regress(cases, echo=lines.append) == 1 and "no reference" in lines[-1]
    assert run_regress(cases, update=True, echo=lines.append) == 0
    assert (tmp_path / "tiny" / "SHA256SUMS").is_file()
    lines.clear()
    assert run_regress(cases, echo=lines.append) == 0 and "identical" in lines[0]

    # Tamper with the reference: the re-render must be reported as changed, with numbers.
    ref = tmp_path / "tiny" / "sequences" / "00" / "image_2" / "000001.png"
    img = cv2.imread(str(ref))
    img[10:20, 10:20] = 0
    cv2.imwrite(str(ref), img)
    sums = (tmp_path / "tiny" / "SHA256SUMS").read_text().splitlines()
    lines.clear()
    # The stored hash still describes the original: regenerate it from the tampered file.
    import hashlib

    digest = hashlib.sha256(ref.read_bytes()).hexdigest()
    rel = "sequences/00/image_2/000001.png"
    (tmp_path / "tiny" / "SHA256SUMS").write_text(
        "\n".join(f"{digest}  {rel}" if l.endswith(rel) else l for l in sums) + "\n")
    assert run_regress(cases, echo=lines.append) == 1
    text = "\n".join(lines)
    assert "changed  sequences/00/image_2/000001.png" in text and "PSNR" in text
    assert run_regress(cases, update=True, echo=lines.append) == 0
    assert run_regress(cases, echo=lines.append) == 0


def test_generator_output_matches_the_frozen_ci_case():
    """The small frozen case: any change to what the generator writes fails here. If the change is
    intended, re-freeze with `vogen bench regress --update --case ci-town` and commit the result."""
    lines = []
    changed = run_regress(FROZEN_DIR / "cases.yaml", only=["ci-town"], echo=lines.append)
    assert changed == 0, "\n".join(lines)
