"""Batch plans: a YAML product of axes plus fixed options, expanded to jobs.

A plan (every key is optional except `presets` and `seeds`)::

    presets: [town, suburb]            # axis: preset names or preset YAML files
    seeds: [1, 2, 3]                   # axis: a list, or an inclusive range {from: 1, to: 100}
    frames: 20                         # axis: a number or a list of numbers (default 100)
    traffic: [0, 60]                   # axis: traffic densities 0..100 (default: the preset's own)
    weather:                           # axis: variants of each clean render (default [{kind: clear}])
      - {kind: clear}
      - {kind: fog, density: [25, 50]} # a list of densities expands to one variant each
    width: 310                         # fixed render options: any `vogen render` option except the
    height: 94                         #   axes and --sequence/--out/--overwrite
    first_sequence: 0                  # number of the first sequence (default 0)
    sequences: ["00", "01", ...]       # or: explicit numbers, one per sequence in expansion order
    split: {val: 0.1, test: 0.1}       # fraction of the seeds (or a list of seeds) per split
    retries: 2                         # extra attempts of a failing job (default 2)
    resources: {num_cpus: 1}           # Ray hints per job: num_cpus, memory_gb

Expansion order: preset, seed, frames, traffic, weather (the last varies fastest), so the variants of a
job get consecutive sequence numbers. A job is one clean render (preset, seed, frames, traffic) and its
weather variants; each variant is one output sequence.

The plan's fixed options are checked against generator.pipeline.RenderOptions (its fields and their
types); everything else a job will ask of the renderer is checked by generator.batch.validate.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from generator.errors import UserError
from generator.pipeline import RenderOptions
from scenes.presets import list_presets
from vo.dataset.yamlio import read_small_text, safe_load

AXES = ("presets", "seeds", "frames", "traffic", "weather")
BATCH_KEYS = ("first_sequence", "sequences", "split", "retries", "resources")
# RenderOptions fields a plan may not set as fixed options (the batch owns them).
_MANAGED = {"preset", "seed", "frames", "traffic", "weather", "density", "sequence", "out_dir",
            "overwrite", "progress", "stage_times", "weather_options", "inside_batch"}
MAX_SEQUENCE = 9999  # `--sequence` is 2 to 4 digits
MAX_SEED = 2 ** 32 - 1  # the random streams use 32 bits of a seed (scenes.rng)
MAX_JOBS = 10000


def _render_fields() -> dict[str, object]:
    """RenderOptions fields and their defaults."""
    out = {}
    for f in dataclasses.fields(RenderOptions):
        if f.default is not dataclasses.MISSING:
            out[f.name] = f.default
        elif f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
            out[f.name] = f.default_factory()  # type: ignore[misc]
        else:
            out[f.name] = None
    return out


def fixed_option_names() -> list[str]:
    return sorted(k for k in _render_fields() if k not in _MANAGED)


@dataclass(frozen=True)
class Variant:
    sequence: str
    weather: str
    density: float


@dataclass(frozen=True)
class Job:
    index: int              # position in the plan (0-based)
    preset: str
    seed: int
    frames: int
    traffic: float | None   # None: the preset's default (not passed to the renderer)
    variants: tuple[Variant, ...]
    options: tuple = ()     # fixed render options as sorted (key, value) pairs

    @property
    def sequences(self) -> list[str]:
        return [v.sequence for v in self.variants]

    def render_kwargs(self, variant: Variant) -> dict:
        kw = dict(self.options)
        kw.update(preset=self.preset, seed=self.seed, frames=self.frames, weather=variant.weather,
                  density=variant.density, sequence=variant.sequence)
        if self.traffic is not None:
            kw["traffic"] = self.traffic
        return kw

    def label(self) -> str:
        seqs = self.sequences
        span = seqs[0] if len(seqs) == 1 else f"{seqs[0]}-{seqs[-1]}"
        t = "" if self.traffic is None else f" traffic {_num(self.traffic)}"
        return f"job {self.index} (seq {span}: {self.preset} seed {self.seed} {self.frames} frames{t})"

    def to_dict(self) -> dict:
        return {"index": self.index, "preset": self.preset, "seed": self.seed, "frames": self.frames,
                "traffic": self.traffic, "options": [list(p) for p in self.options],
                "variants": [dataclasses.asdict(v) for v in self.variants]}

    @staticmethod
    def from_dict(d: dict) -> "Job":
        return Job(d["index"], d["preset"], d["seed"], d["frames"], d["traffic"],
                   tuple(Variant(**v) for v in d["variants"]), tuple(tuple(p) for p in d["options"]))


@dataclass
class Plan:
    source: str
    jobs: list[Job]
    options: dict                      # fixed render options (resolved: only what the plan sets)
    split: dict[str, list[int]]        # split name -> seeds
    retries: int = 2
    resources: dict = field(default_factory=lambda: {"num_cpus": 1})
    traffic_supported: bool = True

    @property
    def variants(self) -> list[tuple[Job, Variant]]:
        return [(j, v) for j in self.jobs for v in j.variants]

    def split_of_seed(self, seed: int) -> str:
        for name, seeds in self.split.items():
            if seed in seeds:
                return name
        return "train"

    def normalized(self) -> dict:
        """What identifies this batch's output (written to DIR/batch.yaml; compared on a rerun)."""
        return {"jobs": [j.to_dict() for j in self.jobs], "split": self.split}

    def fingerprint(self) -> str:
        text = json.dumps(self.normalized(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()


def _num(x: float) -> str:
    return str(int(x)) if float(x).is_integer() else str(x)


def _where(src: str, key: str) -> str:
    return f"{src}: {key}"


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_num(v) -> bool:
    return (isinstance(v, (int, float))) and not isinstance(v, bool)


def _as_list(src: str, key: str, value, what: str) -> list:
    if value is None:
        raise UserError(f"{_where(src, key)}: empty; give {what}")
    items = value if isinstance(value, list) else [value]
    if not items:
        raise UserError(f"{_where(src, key)}: empty list, so the plan expands to no sequence; give {what}")
    return items


def _no_duplicates(src: str, key: str, items: list) -> None:
    seen = set()
    for it in items:
        k = json.dumps(it, sort_keys=True) if isinstance(it, (dict, list)) else repr(it)
        if k in seen:
            raise UserError(f"{_where(src, key)}: {it!r} is listed twice (it would render the same "
                            f"sequences twice)")
        seen.add(k)


def _presets(src: str, value) -> list[str]:
    items = _as_list(src, "presets", value, "preset names such as [town]")
    for p in items:
        if not isinstance(p, str) or not p:
            raise UserError(f"{_where(src, 'presets')}: {p!r} is not a preset name or file")
    _no_duplicates(src, "presets", items)
    return items


def _seeds(src: str, value) -> list[int]:
    if isinstance(value, dict):
        unknown = sorted(set(value) - {"from", "to"})
        if unknown or "from" not in value or "to" not in value:
            bad = f"unknown key {unknown[0]!r}" if unknown else "needs both 'from' and 'to'"
            raise UserError(f"{_where(src, 'seeds')}: a range is {{from: A, to: B}} (inclusive); {bad}")
        a, b = value["from"], value["to"]
        if not (_is_int(a) and _is_int(b)) or not (0 <= a <= MAX_SEED and 0 <= b <= MAX_SEED):
            raise UserError(f"{_where(src, 'seeds')}: from/to must be integers within 0..{MAX_SEED}, "
                            f"got {a!r}..{b!r}")
        if b < a:
            raise UserError(f"{_where(src, 'seeds')}: empty range {a}..{b}, so the plan expands to no "
                            f"sequence")
        if b - a + 1 > MAX_JOBS:
            raise UserError(f"{_where(src, 'seeds')}: {b - a + 1} seeds; at most {MAX_JOBS} sequences fit "
                            f"the numbering")
        return list(range(a, b + 1))
    items = _as_list(src, "seeds", value, "a list such as [1, 2] or a range {from: 1, to: 10}")
    for s in items:
        if not _is_int(s) or not 0 <= s <= MAX_SEED:
            raise UserError(f"{_where(src, 'seeds')}: {s!r} is not an integer within 0..{MAX_SEED}")
    _no_duplicates(src, "seeds", items)
    return items


def _frames(src: str, value) -> list[int]:
    items = _as_list(src, "frames", value, "a number of frames such as 20")
    for n in items:
        if not _is_int(n) or n < 1:
            raise UserError(f"{_where(src, 'frames')}: {n!r} is not an integer >= 1")
    _no_duplicates(src, "frames", items)
    return items


def _traffic(src: str, value) -> list[float | None]:
    items = _as_list(src, "traffic", value, "traffic densities 0..100 such as [0, 60]")
    for t in items:
        if not _is_num(t) or not 0 <= t <= 100:
            raise UserError(f"{_where(src, 'traffic')}: {t!r} is not a number within 0..100")
    _no_duplicates(src, "traffic", items)
    return items


def _weather(src: str, value) -> list[tuple[str, float]]:
    items = _as_list(src, "weather", value, "variants such as [{kind: clear}, {kind: fog, density: 50}]")
    out: list[tuple[str, float]] = []
    for i, w in enumerate(items):
        where = f"weather[{i}]"
        if isinstance(w, str):
            w = {"kind": w}
        if not isinstance(w, dict):
            raise UserError(f"{_where(src, where)}: expected {{kind: K, density: N}}, got {w!r}")
        unknown = sorted(set(w) - {"kind", "density"})
        if unknown:
            raise UserError(f"{_where(src, where)}: unknown key {unknown[0]!r} (valid: kind, density)")
        kind = w.get("kind")
        if not isinstance(kind, str) or not kind:
            raise UserError(f"{_where(src, where)}: 'kind' is missing (clear, fog, ...)")
        dens = w.get("density", 0 if kind == "clear" else None)
        if dens is None:
            raise UserError(f"{_where(src, where)}: kind {kind} needs a density 0..100 (or a list)")
        dlist = dens if isinstance(dens, list) else [dens]
        if not dlist:
            raise UserError(f"{_where(src, where)}: empty density list, so the plan expands to no sequence")
        for d in dlist:
            if not _is_num(d) or not 0 <= d <= 100:
                raise UserError(f"{_where(src, where)}: density {d!r} is not a number within 0..100")
            if kind == "clear" and d != 0:
                raise UserError(f"{_where(src, where)}: clear takes no density (got {d!r})")
            out.append((kind, float(d)))
    seen = set()
    for kind, d in out:
        if (kind, d) in seen:
            raise UserError(f"{_where(src, 'weather')}: {kind} density {_num(d)} is listed twice (it would "
                            f"render the same sequence twice)")
        seen.add((kind, d))
    return out


def _split(src: str, value, seeds: list[int]) -> dict[str, list[int]]:
    if value is None:
        value = {"val": 0.1, "test": 0.1}
    if not isinstance(value, dict):
        raise UserError(f"{_where(src, 'split')}: expected {{val: 0.1, test: 0.1}} or lists of seeds")
    unknown = sorted(set(value) - {"val", "test"})
    if unknown:
        raise UserError(f"{_where(src, 'split')}: unknown key {unknown[0]!r} (valid: val, test; the rest "
                        f"is train)")
    uniq = sorted(set(seeds))
    # Fractions take seeds in a fixed pseudo-random order (a hash of the seed), so adding seeds to a
    # plan keeps the earlier seeds in their split.
    order = sorted(uniq, key=lambda s: hashlib.sha256(f"vogen-split:{s}".encode()).hexdigest())
    out: dict[str, list[int]] = {}
    taken: set[int] = set()
    for name in ("test", "val"):
        v = value.get(name, 0)
        if isinstance(v, list):
            for s in v:
                if s not in uniq:
                    raise UserError(f"{_where(src, f'split.{name}')}: seed {s!r} is not among the plan's "
                                    f"seeds")
                if s in taken:
                    raise UserError(f"{_where(src, f'split.{name}')}: seed {s} is already in another split")
            chosen = sorted(v)
        elif _is_num(v) and 0 <= v < 1:
            n = round(v * len(uniq))
            if v > 0 and n == 0 and len(uniq) >= 3:
                n = 1
            chosen = sorted([s for s in order if s not in taken][:n])
        else:
            raise UserError(f"{_where(src, f'split.{name}')}: {v!r} is neither a fraction 0..1 nor a list "
                            f"of seeds")
        taken.update(chosen)
        out[name] = chosen
    train = [s for s in uniq if s not in taken]
    if not train:
        raise UserError(f"{_where(src, 'split')}: no seed is left for training")
    return {"train": train, "val": out["val"], "test": out["test"]}


def _sequence_numbers(src: str, raw: dict, count: int) -> list[str]:
    if "sequences" in raw:
        if "first_sequence" in raw:
            raise UserError(f"{src}: give either 'sequences' or 'first_sequence', not both")
        seqs = raw["sequences"]
        if not isinstance(seqs, list):
            raise UserError(f"{_where(src, 'sequences')}: expected a list of sequence numbers")
        if len(seqs) != count:
            raise UserError(f"{_where(src, 'sequences')}: {len(seqs)} numbers for {count} sequences")
        out = []
        for s in seqs:
            if _is_int(s) and 0 <= s <= MAX_SEQUENCE:
                s = f"{s:02d}"
            if not isinstance(s, str) or not re.fullmatch(r"[0-9]{2,4}", s):  # ASCII digits only
                raise UserError(f"{_where(src, 'sequences')}: {s!r} is not a sequence number (2 to 4 digits)")
            out.append(s)
        seen = {}
        for s in out:
            if int(s) in seen:
                raise UserError(f"{_where(src, 'sequences')}: duplicate sequence number {s}"
                                + (f" (same as {seen[int(s)]})" if seen[int(s)] != s else ""))
            seen[int(s)] = s
        return out
    first = raw.get("first_sequence", 0)
    if not _is_int(first) or first < 0:
        raise UserError(f"{_where(src, 'first_sequence')}: {first!r} is not an integer >= 0")
    last = first + count - 1
    if last > MAX_SEQUENCE:
        raise UserError(f"{src}: {count} sequences from {first:02d} would need number {last}, beyond "
                        f"{MAX_SEQUENCE} (sequence numbers have 2 to 4 digits); split the plan")
    width = max(2, len(str(last)))
    return [f"{n:0{width}d}" for n in range(first, last + 1)]


def _fixed_options(src: str, raw: dict, known: dict) -> dict:
    opts = {}
    for key, value in raw.items():
        if key in AXES or key in BATCH_KEYS:
            continue
        if key in _MANAGED:
            hint = {"preset": "presets", "seed": "seeds", "density": "weather"}.get(key)
            raise UserError(f"{src}: key {key!r} is set by the batch" + (f"; use the axis {hint!r}" if hint
                                                                          else ""))
        if key not in known:
            raise UserError(f"{src}: unknown key {key!r} (axes: {', '.join(AXES)}; batch: "
                            f"{', '.join(BATCH_KEYS)}; render options: {', '.join(fixed_option_names())})")
        default = known[key]
        ok = (value is None and default is None) or (
            isinstance(default, bool) and isinstance(value, bool)) or (
            isinstance(default, str) and isinstance(value, str)) or (
            not isinstance(default, (bool, str)) and _is_num(value))
        if isinstance(default, int) and not isinstance(default, bool) and not _is_int(value):
            ok = False
        if not ok:
            kind = type(default).__name__ if default is not None else "number"
            raise UserError(f"{_where(src, key)}: {value!r} is not a valid {kind}")
        if _is_num(value) and not math.isfinite(value):
            raise UserError(f"{_where(src, key)}: {value!r} is not a finite number")
        opts[key] = value
    return opts


def _resolve_preset_files(presets: list[str], base: Path | None) -> list[str]:
    """Preset files named in a plan are relative to the plan's folder; built-in names stay names."""
    if base is None:
        return presets
    builtin = set(list_presets())
    out = []
    for p in presets:
        if p not in builtin and not Path(p).is_absolute() and (
                Path(p).suffix.lower() in (".yaml", ".yml") or "/" in p):
            p = str((base / p).resolve())
        out.append(p)
    return out


def load_plan_text(text: str, source: str = "plan", base: Path | None = None) -> Plan:
    """A plan from its YAML text. Numbers such as `1e9` or `1.0e9` (strings under YAML 1.1) are
    numbers here (vo.dataset.yamlio.safe_load)."""
    try:
        raw = safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise UserError(f"{source}: not valid YAML{where}: {problem}") from None
    if raw is None:
        raise UserError(f"{source}: the plan is empty; it needs at least presets and seeds")
    if not isinstance(raw, dict):
        raise UserError(f"{source}: a plan is a mapping of keys (presets, seeds, ...), got "
                        f"{type(raw).__name__}")
    for key in raw:
        if not isinstance(key, str):
            raise UserError(f"{source}: key {key!r} is not a name")
    for req in ("presets", "seeds"):
        if req not in raw:
            raise UserError(f"{source}: missing key {req!r}")
    known = _render_fields()
    options = _fixed_options(source, raw, known)
    presets = _resolve_preset_files(_presets(source, raw["presets"]), base)
    seeds = _seeds(source, raw["seeds"])
    frames = _frames(source, raw.get("frames", known.get("frames", 100)))
    traffic_supported = "traffic" in known
    traffic = _traffic(source, raw["traffic"]) if "traffic" in raw else [None]
    weather = _weather(source, raw.get("weather", [{"kind": "clear"}]))
    retries = raw.get("retries", 2)
    if not _is_int(retries) or not 0 <= retries <= 100:
        raise UserError(f"{_where(source, 'retries')}: {retries!r} is not an integer within 0..100")
    resources = raw.get("resources", {}) or {}
    if not isinstance(resources, dict):
        raise UserError(f"{_where(source, 'resources')}: expected {{num_cpus: 1, memory_gb: 2}}")
    for k, v in resources.items():
        if k not in ("num_cpus", "memory_gb"):
            raise UserError(f"{_where(source, 'resources')}: unknown key {k!r} (valid: num_cpus, memory_gb)")
        if not _is_num(v) or not 0 < v < math.inf:
            raise UserError(f"{_where(source, f'resources.{k}')}: {v!r} is not a finite number > 0")
    resources = {"num_cpus": 1, **resources}

    combos = [(p, s, f, t) for p in presets for s in seeds for f in frames for t in traffic]
    count = len(combos) * len(weather)
    if count > MAX_JOBS:
        raise UserError(f"{source}: the plan expands to {count} sequences; at most {MAX_JOBS} fit the "
                        f"numbering (4 digits); split the plan")
    numbers = _sequence_numbers(source, raw, count)
    split = _split(source, raw.get("split"), seeds)
    opt_items = tuple(sorted(options.items()))
    jobs = []
    it = iter(numbers)
    for i, (p, s, f, t) in enumerate(combos):
        variants = tuple(Variant(next(it), kind, d) for kind, d in weather)
        jobs.append(Job(i, p, s, f, None if t is None else float(t), variants, opt_items))
    return Plan(source, jobs, options, split, retries, resources, traffic_supported)


def load_plan(path: str | Path) -> Plan:
    """A plan file: a regular file of at most 1 MiB (vo.dataset.yamlio.read_small_text)."""
    p = Path(path)
    if not p.exists() and not p.is_symlink():
        raise UserError(f"plan {p} does not exist")
    return load_plan_text(read_small_text(p, f"plan {p}"), str(p), p.parent)
