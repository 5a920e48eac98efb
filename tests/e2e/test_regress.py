"""Frozen-seed regression: the mechanism, and the small frozen case that guards the generator."""
from pathlib import Path

import cv2
import yaml

import numpy as np

from benchmarks.regress import FROZEN_DIR, TOLERANCES, classify, run_regress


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
    assert "changed          sequences/00/image_2/000001.png" in text and "PSNR" in text
    assert run_regress(cases, update=True, echo=lines.append) == 0
    assert run_regress(cases, echo=lines.append) == 0


def test_generator_output_matches_the_frozen_ci_case():
    """The small frozen case: any change to what the generator writes fails here. If the change is
    intended, re-freeze with `vogen bench regress --update --case ci-town` and commit the result."""
    lines = []
    changed = run_regress(FROZEN_DIR / "cases.yaml", only=["ci-town"], echo=lines.append)
    assert changed == 0, "\n".join(lines)


def _png(path, img):
    path.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(path), img)
    return path


def test_tolerance_classes_of_images_depth_and_labels(tmp_path):
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 255, (100, 200, 3), dtype=np.uint8)     # 20000 pixels: 0.01 % = 2 pixels
    ref = _png(tmp_path / "a" / "image_2" / "000000.png", rgb)

    def variant(name, img):
        return classify(f"image_2/{name}.png", ref, _png(tmp_path / "b" / "image_2" / f"{name}.png", img))

    two = rgb.copy()
    two[0, 0, 0] += 1
    two[5, 5, 2] += 1
    assert variant("two", two).status == "within-tolerance"
    three = two.copy()
    three[9, 9, 1] += 1                                          # 3 pixels > 0.01 %
    assert variant("three", three).status == "changed"
    big = rgb.copy()
    big[0, 0, 0] += 2                                            # 2 codes on one pixel
    assert variant("big", big).status == "changed"

    depth = rng.integers(1, 60000, (50, 80), dtype=np.uint16)
    dref = _png(tmp_path / "a" / "depth_2" / "000000.png", depth)
    d1 = depth + (rng.random(depth.shape) < 0.5).astype(np.uint16)   # half the pixels by 1 unit
    assert classify("depth_2/000000.png", dref, _png(tmp_path / "b" / "depth_2" / "000000.png", d1)).status \
        == "within-tolerance"
    d2 = depth.copy()
    d2[0, 0] += TOLERANCES["depth_max_unit"] + 1
    assert classify("depth_2/000000.png", dref, _png(tmp_path / "c" / "depth_2" / "000000.png", d2)).status \
        == "changed"

    sem = rng.integers(0, 19, (50, 80), dtype=np.uint8)
    sref = _png(tmp_path / "a" / "semantic_2" / "000000.png", sem)
    s1 = sem.copy()
    s1[0, 0] = (s1[0, 0] + 1) % 19                                # one label pixel: labels are exact
    assert classify("semantic_2/000000.png", sref, _png(tmp_path / "b" / "semantic_2" / "000000.png",
                                                         s1)).status == "changed"


def test_tolerance_classes_of_text_and_metadata(tmp_path):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text("1.000000000000e+00 2.5e-13 word\n")
    b.write_text("1.000000000500e+00 -2.5e-13 word\n")            # rel 5e-10, abs 5e-13
    assert classify("poses/00.txt", a, b).status == "within-tolerance"
    b.write_text("1.000000002000e+00 2.5e-13 word\n")            # rel 2e-9
    assert classify("poses/00.txt", a, b).status == "changed"
    b.write_text("1.000000000000e+00 2.5e-13 other\n")           # a token that is not a number
    assert classify("poses/00.txt", a, b).status == "changed"

    ya, yb = tmp_path / "a.yaml", tmp_path / "b.yaml"
    base = {"seed": 0, "camera": {"fx": 179.569186140}, "up": [0.0, -1.0, 0.0], "kind": "clear"}
    ya.write_text(yaml.safe_dump({**base, "provenance": {"mujoco": "4.0.1"}, "sha256": {"x": "1"}}))
    yb.write_text(yaml.safe_dump({**base, "camera": {"fx": 179.56918614001}, "up": [1e-22, -1.0, 0.0],
                                  "provenance": {"mujoco": "4.1.0"}, "sha256": {"x": "2"}}))
    assert classify("sequences/00/vogen.yaml", ya, yb).status == "within-tolerance"
    yb.write_text(yaml.safe_dump({**base, "kind": "fog", "provenance": {"mujoco": "4.0.1"}}))
    ch = classify("sequences/00/vogen.yaml", ya, yb)
    assert ch.status == "changed" and "kind" in ch.detail


def test_exact_counts_a_within_tolerance_file_as_a_change(tmp_path):
    cases = tmp_path / "cases.yaml"
    cases.write_text(yaml.safe_dump({"cases": [
        {"name": "tiny", "preset": "town", "seed": 4, "frames": 2, "width": 96, "height": 32,
         "options": {"stereo": False}}]}))
    assert run_regress(cases, update=True, echo=lambda _l: None) == 0
    times = tmp_path / "tiny" / "sequences" / "00" / "times.txt"
    values = [float(t) for t in times.read_text().split()]
    times.write_text("".join(f"{v * (1 + 1e-11) + 1e-13:.15e}\n" for v in values))   # last-digit noise
    import hashlib

    sums = tmp_path / "tiny" / "SHA256SUMS"
    digest = hashlib.sha256(times.read_bytes()).hexdigest()
    sums.write_text("".join(f"{digest}  sequences/00/times.txt\n" if l.endswith("times.txt") else l + "\n"
                            for l in sums.read_text().splitlines()))
    lines = []
    assert run_regress(cases, echo=lines.append) == 0, lines
    assert "equal within tolerance" in lines[0] and "within-tolerance sequences/00/times.txt" in lines[1]
    lines.clear()
    assert run_regress(cases, echo=lines.append, exact=True) == 1
    assert "identical bytes demanded" in lines[0]


def test_tolerance_class_of_flow(tmp_path):
    rng = np.random.default_rng(1)
    flow = rng.integers(0, 65535, (20, 30, 3), dtype=np.uint16)
    flow[..., 0] = rng.integers(0, 2, (20, 30))                      # OpenCV order: valid, v, u
    ref = _png(tmp_path / "a" / "flow_2" / "000000.png", flow)
    near = flow.copy()
    near[..., 2] = np.clip(near[..., 2].astype(int) + 1, 0, 65535)   # every u by 1/64 px
    assert classify("flow_2/000000.png", ref, _png(tmp_path / "b" / "flow_2" / "000000.png", near)).status \
        == "within-tolerance"
    flip = flow.copy()
    flip[0, 0, 0] ^= 1                                               # one valid flag
    assert classify("flow_2/000000.png", ref, _png(tmp_path / "c" / "flow_2" / "000000.png", flip)).status \
        == "changed"
