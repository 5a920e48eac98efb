"""The floors of the architecture (README, Architecture), checked on the source: who may import whom,
where click lives, where vogen.yaml is parsed, no import cycles, no room over ~600 lines."""
from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("generator", "scenes", "vo", "benchmarks")
MAX_LINES = 600


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).rglob("*.py")):
            if "__pycache__" in p.parts:
                continue
            parts = list(p.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = p
    return out


MODULES = _modules()


def _imports(path: Path) -> list[tuple[str, bool]]:
    """(imported module name, at module level?) for every import in the file."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    top = set(map(id, tree.body))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, id(node) in top) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append((node.module, id(node) in top))
            out += [(f"{node.module}.{a.name}", id(node) in top) for a in node.names]
    return out


def _first_party(name: str) -> str | None:
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


GRAPH = {m: {r for n, _ in _imports(p) if (r := _first_party(n)) and r != m} for m, p in MODULES.items()}
THIRD_PARTY = {m: {n.split(".")[0] for n, _ in _imports(p) if n.split(".")[0] not in PACKAGES}
               for m, p in MODULES.items()}


def _under(module: str, *prefixes: str) -> bool:
    return any(module == p or module.startswith(p + ".") for p in prefixes)


def test_the_dataset_format_is_the_bottom_floor():
    allowed_third = {"numpy", "cv2", "yaml", "__future__", "contextlib", "dataclasses", "hashlib", "os",
                     "pathlib", "re", "stat"}
    for m in MODULES:
        if _under(m, "vo.dataset"):
            assert all(_under(d, "vo.dataset") for d in GRAPH[m]), (m, GRAPH[m])
            assert THIRD_PARTY[m] <= allowed_third, (m, THIRD_PARTY[m] - allowed_third)


@pytest.mark.parametrize("floor, forbidden", [
    ("vo", ("generator", "scenes", "benchmarks")),       # consumers read the dataset format only
    ("scenes", ("generator", "benchmarks")),             # what the world is, below how it is made
    ("generator", ("benchmarks",)),                      # ... but the `vogen bench` CLI module
])
def test_floors_import_only_downwards(floor, forbidden):
    bad = [(m, d) for m in MODULES if _under(m, floor) and m != "generator.cli.bench"
           for d in GRAPH[m] if _under(d, *forbidden)]
    assert not bad, bad


def test_click_lives_in_cli_modules_only():
    users = sorted(m for m in MODULES if "click" in THIRD_PARTY[m])
    assert users and all(_under(m, "generator.cli", "vo.tools") for m in users), users


def test_vogen_yaml_is_named_only_by_the_dataset_format():
    """No module outside vo.dataset builds a path to vogen.yaml itself (messages may name it)."""
    bad = []
    for m, p in MODULES.items():
        if _under(m, "vo.dataset"):
            continue
        for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
            if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Div) and \
                    isinstance(node.right, ast.Constant) and node.right.value == "vogen.yaml":
                bad.append(f"{m}:{node.lineno}")
    assert not bad, bad


def test_no_import_cycles():
    index, low, stack, on, cycles, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in GRAPH:
        if v not in index:
            visit(v)
    assert not cycles, cycles


def test_no_room_is_over_600_lines():
    big = {m: n for m, p in MODULES.items() if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert not big, big


def test_every_user_error_has_the_one_root():
    from generator.errors import UserError
    from vo.dataset.errors import KNOWN_EXCEPTIONS, DatasetError, VogenError
    from vo.deepvo.errors import VOError
    from vo.eval.errors import EvalError
    from vo.inpaint.base import InpaintError
    from vo.eval.readers import TrajectoryFormatError
    from vo.dataset.kitti import KittiFormatError
    from scenes.presets import PresetError

    for cls in (UserError, DatasetError, VOError, EvalError, InpaintError, TrajectoryFormatError,
                KittiFormatError, PresetError):
        assert issubclass(cls, VogenError), cls
    assert VogenError in KNOWN_EXCEPTIONS and OSError in KNOWN_EXCEPTIONS
