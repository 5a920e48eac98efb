"""Scenes: presets and their validation, determinism, the route, the meshes and their labels."""
from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest
import yaml

from scenes.build import build_world
from scenes.presets import PresetError, list_presets, load_preset
from scenes.validate import route_clearance, self_approach, turning_radius
from scenes.world import CITYSCAPES_TRAIN_IDS as ID
from scenes.world import World

PRESETS = ("town", "suburb", "highway")
SMALL = {"blocks": {"x": 2, "y": 2}, "ground": {"far_ring": False, "hills": 2}}   # a cheap town


@pytest.fixture(scope="module")
def worlds() -> dict[str, World]:
    return {name: build_world(name, 0) for name in PRESETS}


# --- presets -----------------------------------------------------------------------------------
def test_builtin_presets_listed_and_load():
    assert set(PRESETS) <= set(list_presets())
    for name in PRESETS:
        p = load_preset(name)
        assert p["name"] == name
    assert load_preset("town")["layout"] == "grid"
    assert load_preset("suburb")["layout"] == "curved"
    assert load_preset("highway")["layout"] == "highway"


def test_user_preset_inherits_from_base(tmp_path):
    f = tmp_path / "mine.yaml"
    f.write_text("base: suburb\nblocks:\n  x: 2\nroad:\n  lane_width_m: 3.0\n")
    p = load_preset(str(f))
    suburb = load_preset("suburb")
    assert p["name"] == "mine"
    assert p["layout"] == "curved" and p["blocks"]["x"] == 2 and p["road"]["lane_width_m"] == 3.0
    assert p["buildings"] == suburb["buildings"]
    g = tmp_path / "small.yaml"
    g.write_text("blocks: {x: 2}\n")                  # no base: inherits from town
    assert load_preset(str(g))["layout"] == "grid"
    assert load_preset({"blocks": {"y": 2}})["blocks"]["y"] == 2


@pytest.mark.parametrize("text, key, why", [
    ("blocks:\n  x: abc\n", "'blocks.x'", "expected an integer"),
    ("blocks:\n  x: 0\n", "'blocks.x'", "in [1, 20]"),
    ("blockz: 3\n", "'blockz'", "unknown key"),
    ("road:\n  lane_width: 3\n", "'road.lane_width'", "unknown key"),
    ("road: 5\n", "'road'", "expected a mapping"),
    ("road:\n  lane_width_m: 99\n", "'road.lane_width_m'", "in [2.5, 5]"),
    ("layout: spiral\n", "'layout'", "one of"),
    ("markings:\n  crosswalks: maybe\n", "'markings.crosswalks'", "true or false"),
    ("sky_color: [1, 2]\n", "'sky_color'", "3 integers"),
    ("base: nowhere\n", "'base'", "unknown preset"),
    ("buildings:\n  min_height_m: 50\n  max_height_m: 10\n", "'buildings.min_height_m'", "<="),
    ("blocks: {x: 3\n", "YAML syntax error", "line"),
    ("- a\n- b\n", "top level", "mapping"),
])
def test_bad_preset_names_the_key(tmp_path, text, key, why):
    f = tmp_path / "my.yaml"
    f.write_text(text)
    with pytest.raises(PresetError) as e:
        load_preset(str(f))
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith("preset ") and "my.yaml" in msg
    assert key in msg and why in msg, msg
    assert isinstance(e.value, ValueError)


def test_unknown_preset_and_missing_file(tmp_path):
    with pytest.raises(PresetError, match="unknown preset name"):
        load_preset("metropolis")
    with pytest.raises(PresetError, match="file not found"):
        load_preset(str(tmp_path / "absent.yaml"))
    with pytest.raises(PresetError):
        build_world("metropolis", 0)


def test_import_scenes_is_light():
    code = textwrap.dedent("""
        import sys, scenes, scenes.build, scenes.presets
        heavy = [m for m in ("pyrender", "OpenGL", "torch", "mujoco", "trimesh") if m in sys.modules]
        assert not heavy, heavy
    """)
    subprocess.run([sys.executable, "-c", code], check=True)


# --- determinism ---------------------------------------------------------------------------------
def _arrays(w: World):
    for g in w.meshes:
        yield g.name
        for a in (g.vertices, g.faces, g.uv, g.shade, g.texture, g.semantic, g.instance):
            yield a
    yield w.route.points
    yield w.route.speed_limit_mps
    yield w.roads.nodes
    for e in w.roads.edges:
        yield e.centerline


def test_same_seed_same_world_other_seed_other_town(worlds):
    a = worlds["town"]
    b = build_world("town", 0)
    for x, y in zip(_arrays(a), _arrays(b), strict=True):
        if isinstance(x, str):
            assert x == y
        else:
            assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()
    c, d = build_world(SMALL, 1), build_world(SMALL, 2)
    assert c.params["grid_x_m"] != d.params["grid_x_m"]
    assert not np.array_equal(c.route.points[:10], d.route.points[:10])
    assert c.meshes[0].texture.tobytes() != d.meshes[0].texture.tobytes()


def test_route_stream_is_independent_of_scene_stream(monkeypatch):
    # another route stream (same scene stream) moves the route, never the town
    import scenes.build as sb
    from scenes.rng import stream

    base = build_world(SMALL, 0)
    monkeypatch.setattr(sb, "stream", lambda seed, name: stream(seed + 17 if name == "route" else seed, name))
    other = build_world(SMALL, 0)
    n = 8 * len(base.meshes)                       # the mesh arrays come first in _arrays
    for x, y in zip(list(_arrays(base))[:n], list(_arrays(other))[:n], strict=True):
        assert (x == y) if isinstance(x, str) else x.tobytes() == y.tobytes()
    assert not np.array_equal(base.route.points[:50], other.route.points[:50])


# --- route ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", PRESETS)
def test_route_properties(worlds, name):
    w = worlds[name]
    r = w.route
    p = r.points
    assert p.dtype == np.float64 and p.ndim == 2 and p.shape[1] == 2
    assert r.speed_limit_mps.shape == (len(p),)
    steps = np.linalg.norm(np.diff(np.concatenate([p, p[:1]]) if r.closed else p, axis=0), axis=1)
    assert steps.max() <= 1.0 and steps.min() > 0.05
    length = steps.sum()
    assert length >= 1000.0
    if name in ("town", "suburb"):
        assert r.closed
    radius = turning_radius(p, r.closed)
    assert radius.min() >= 6.0, radius.min()
    assert self_approach(p, r.closed) > 8.0
    clear = route_clearance(w)
    assert clear["road_m"] >= 1.5, clear          # a car (half width ~0.9 m) stays on the asphalt
    assert clear["obstacle_m"] >= 1.2, clear      # and clear of buildings, poles, trees, parked cars
    speed = float(np.median(r.speed_limit_mps))
    if name == "town":
        assert 12.0 <= speed <= 15.0
    if name == "highway":
        assert 25.0 <= speed <= 30.0 and not r.closed


def test_min_route_length(worlds):
    # an open route (highway) is at least as long as asked; a loop keeps the town's size (it is lapped)
    assert worlds["highway"].params["route_length_m"] < 2700.0
    w = build_world({"base": "highway", "trees": {"spacing_m": 60.0}}, 2, min_route_length_m=2700.0)
    assert w.params["route_length_m"] >= 2700.0
    small = build_world({"blocks": {"x": 2, "y": 1}}, 2, min_route_length_m=4000.0)
    assert small.route.closed and small.params["route_length_m"] < 1000.0
    assert sum(len(g.faces) for g in small.meshes) < sum(len(g.faces) for g in worlds["town"].meshes)


def test_simulation_section_passes_through(tmp_path):
    f = tmp_path / "sim.yaml"
    f.write_text("simulation:\n  controller: {lookahead_m: 8}\n")
    assert load_preset(str(f))["simulation"] == {"controller": {"lookahead_m": 8}}
    assert load_preset("town")["simulation"] == {}
    f.write_text("simulation:\n  gravity: 3\n")
    with pytest.raises(PresetError, match="'simulation.gravity': unknown key"):
        load_preset(str(f))


# --- meshes and labels ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", PRESETS)
def test_mesh_groups(worlds, name):
    w = worlds[name]
    assert 5 <= len(w.meshes) < 20
    names = [g.name for g in w.meshes]
    assert len(set(names)) == len(names)
    tris = 0
    for g in w.meshes:
        n = len(g.vertices)
        assert g.vertices.dtype == np.float32 and g.vertices.shape == (n, 3)
        assert g.faces.dtype == np.uint32 and g.faces.ndim == 2 and g.faces.shape[1] == 3
        assert g.faces.max() < n
        assert g.uv.dtype == np.float32 and g.uv.shape == (n, 2) and np.isfinite(g.uv).all()
        assert g.shade.dtype == np.uint8 and g.shade.shape == (n, 3)
        assert g.semantic.dtype == np.uint8 and g.semantic.shape == (n,)
        assert g.instance.dtype == np.uint16 and g.instance.shape == (n,)
        assert g.texture is not None and g.texture.dtype == np.uint8 and g.texture.ndim == 3
        assert 64 <= g.texture.shape[0] <= 1024 and g.texture.shape[2] == 3
        assert set(np.unique(g.semantic)) <= set(ID.values()) - {ID["sky"]}
        tris += len(g.faces)
    assert tris < 400_000
    if name == "town":
        assert tris < 300_000
    # the road surface is z = 0 and the ground extends >= 300 m around the route
    allv = np.concatenate([g.vertices for g in w.meshes if g.name == "grass"])
    lo, hi = w.route.points.min(axis=0), w.route.points.max(axis=0)
    assert (allv[:, :2].min(axis=0) <= lo - 300).all() and (allv[:, :2].max(axis=0) >= hi + 300).all()
    from scipy.spatial import cKDTree

    road = np.concatenate([g.vertices[g.semantic == ID["road"]] for g in w.meshes]).astype(np.float64)
    near = cKDTree(w.route.points).query(road[:, :2])[0] < 12.0
    z = road[near, 2]
    assert ((np.abs(z) < 0.05) | (z > 5.0)).all()     # the ego's road is z = 0 (overpasses pass above)


@pytest.mark.parametrize("name", PRESETS)
def test_labels(worlds, name):
    w = worlds[name]
    inst_sem: dict[int, set] = {}
    for g in w.meshes:
        stuff = np.isin(g.semantic, [ID["road"], ID["sidewalk"], ID["terrain"]])
        assert (g.instance[stuff & (g.name != "concrete")] == 0).all() or g.name == "concrete"
        if g.name in ("asphalt", "paint", "grass"):
            assert (g.instance == 0).all()
        for i in np.unique(g.instance):
            if i:
                inst_sem.setdefault(int(i), set()).update(np.unique(g.semantic[g.instance == i]).tolist())
    cars = [i for i, s in inst_sem.items() if ID["car"] in s]
    for i in cars:
        assert inst_sem[i] == {ID["car"]}           # a parked car is all car, and one id per car
    if name in ("town", "suburb"):
        assert len(cars) >= 20
        assert len(cars) == w.params["parked_cars"]
    buildings = [i for i, s in inst_sem.items() if ID["building"] in s]
    assert len(buildings) >= (50 if name != "highway" else 1)
    for cls in ("vegetation", "pole"):
        assert any(ID[cls] in s for s in inst_sem.values())
    if name == "town":
        assert any(ID["traffic_sign"] in s for s in inst_sem.values())


@pytest.mark.parametrize("name", PRESETS)
def test_parked_cars_carry_their_boxes(worlds, name):
    """World.parked_cars: one record per parked-car instance of the meshes, whose box is the tight box
    of that car's vertices in the car's frame, and whose heading points at its front (the tail lights,
    red patches of the metal group, are at the back)."""
    w = worlds[name]
    verts, tail = {}, {}
    for g in w.meshes:
        car = g.semantic == ID["car"]
        red = (g.name == "metal") & (g.shade[:, 0] > 60) & (g.shade[:, 0] > 3 * g.shade[:, 1].astype(int))
        for i in np.unique(g.instance[car]):
            own = car & (g.instance == i)
            verts.setdefault(int(i), []).append(g.vertices[own])
            tail.setdefault(int(i), []).append(g.vertices[own & red])
    assert [c.instance for c in w.parked_cars] == sorted(verts)
    assert len(w.parked_cars) == w.params["parked_cars"]
    for c in w.parked_cars:
        v = np.concatenate(verts[c.instance]).astype(np.float64)
        cs, sn = np.cos(c.yaw), np.sin(c.yaw)
        along = (v[:, 0] - c.x) * cs + (v[:, 1] - c.y) * sn
        across = -(v[:, 0] - c.x) * sn + (v[:, 1] - c.y) * cs
        got = (along.min(), along.max(), across.min(), across.max(), v[:, 2].min(), v[:, 2].max())
        box = (-c.length_m / 2, c.length_m / 2, -c.width_m / 2, c.width_m / 2, c.z0, c.z0 + c.height_m)
        assert np.allclose(got, box, rtol=0, atol=1e-3), (c, got)
        back = np.concatenate(tail[c.instance]).astype(np.float64)
        assert len(back) and ((back[:, 0] - c.x) * cs + (back[:, 1] - c.y) * sn < -c.length_m / 2 + 0.1).all()


def test_world_fields_and_params(worlds):
    for name, w in worlds.items():
        assert w.preset == name and w.seed == 0
        assert len(w.sky_color) == 3 and all(0 <= c <= 255 for c in w.sky_color)
        assert abs(np.linalg.norm(w.sun_direction) - 1) < 1e-9 and w.sun_direction[2] > 0
        assert len(w.roads.edges) >= 1 and w.roads.nodes.shape[1] == 2
        for e in w.roads.edges:
            assert 0 <= e.start < len(w.roads.nodes) and 0 <= e.end < len(w.roads.nodes)
            assert e.centerline.shape[1] == 2 and e.lane_width_m > 0
        yaml.safe_load(yaml.safe_dump(w.params))   # plain types only (goes into vogen.yaml)
    town = worlds["town"]
    assert len(town.roads.nodes) >= 20 and len(town.roads.edges) >= 30


# --- texture for VO (one cheap render; the full-resolution figures are in benchmarks/) -------------
def test_frame_carries_orb_features(worlds):
    pytest.importorskip("pyrender")
    cv2 = pytest.importorskip("cv2")
    try:
        from generator.render import Renderer
    except Exception as e:  # pragma: no cover - the renderer is another module's business
        pytest.skip(f"generator.render unavailable: {e}")
    w = worlds["town"]
    s = 0.5
    r = Renderer(620, 188, 718.856 * s, 718.856 * s, 607.1928 * s, 185.2157 * s)
    try:
        r.load_world(w)
        p = w.route.points
        i = len(p) // 7
        t = p[i + 4] - p[i]
        t /= np.linalg.norm(t)
        T = np.eye(4)
        T[:3, 2] = [t[0], t[1], 0]
        T[:3, 1] = [0, 0, -1]
        T[:3, 0] = np.cross(T[:3, 1], T[:3, 2])
        T[:3, 3] = [p[i, 0], p[i, 1], 1.65]
        rgb = r.render_rgb(T)
    finally:
        r.close()
    gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    kp = cv2.ORB_create(nfeatures=3000).detect(gray, None)
    cells = np.zeros((4, 8), int)
    for k in kp:
        cells[min(3, int(k.pt[1] * 4 / gray.shape[0])), min(7, int(k.pt[0] * 8 / gray.shape[1]))] += 1
    assert len(kp) >= 500 and (cells >= 5).mean() >= 0.6, (len(kp), cells)
