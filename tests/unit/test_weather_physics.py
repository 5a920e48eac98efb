"""Weather physics (not pictures): linear light, Koschmieder fog, rain drops and streaks, night noise, blur."""
from __future__ import annotations

import math

import numpy as np
import pytest

from generator.errors import UserError
from generator.weather import blur, color, fog, night, rain
from generator.weather import spec as S
from generator.weather.geometry import effect_key, effect_rng, range_m, right_view

K = np.array([[180.0, 0, 151.7], [0, 180.0, 46.3], [0, 0, 1]])
SHAPE = (94, 310)


# -- linear light ---------------------------------------------------------------------------------

def test_decode_table_matches_colour_science():
    codes = np.arange(256, dtype=np.uint8)
    ref = color.decode_reference(codes)
    assert np.abs(color.decode(codes).astype(np.float64) - ref).max() < 1e-7
    img = np.random.default_rng(0).integers(0, 256, (20, 30, 3), dtype=np.uint8)
    assert np.abs(color.decode(img) - color.decode_reference(img)).max() < 1e-7


def test_encoder_matches_colour_science():
    rng = np.random.default_rng(1)
    x = np.concatenate([rng.random(200_000) ** 3, rng.random(1000) * 1.4 - 0.2]).astype(np.float32)
    fast, ref = color.encode(x).astype(int), color.encode_reference(x.astype(np.float64)).astype(int)
    assert np.abs(fast - ref).max() <= 1
    assert (fast != ref).mean() < 1e-4          # only float32 ties at a decision boundary
    codes = np.arange(256, dtype=np.uint8)
    assert np.array_equal(color.encode(color.decode(codes)), codes)  # round trip is exact


# -- fog ----------------------------------------------------------------------------------------

def test_density_to_visibility_mapping():
    table = {0: math.inf, 25: 1257.4, 50: 316.2, 75: 79.5, 100: 20.0}
    for s, v in table.items():
        got = S.fog_visibility_m(s)
        assert (math.isinf(got) and math.isinf(v)) or abs(got - v) / v < 1e-3, (s, got)
        if s:
            assert abs(S.fog_density(got) - s) < 1e-9
            beta = S.beta_from_visibility(got)
            assert abs(math.exp(-beta * got) - 0.05) < 1e-12  # MOR: 5 % contrast


def test_fog_uses_ray_length_not_z():
    depth = np.full(SHAPE, 50.0, np.float32)
    tau = fog.optical_depth(depth, K, 0.01)
    assert abs(tau[46, 152] - 0.5) < 1e-3                       # on the axis r = z
    corner = 50.0 * math.sqrt(1 + ((0 - K[0, 2]) / K[0, 0]) ** 2 + ((0 - K[1, 2]) / K[1, 1]) ** 2)
    assert abs(tau[0, 0] - 0.01 * corner) < 1e-4


def test_height_fog_is_thinner_upwards_and_homogeneous_at_zero_falloff():
    depth = np.full(SHAPE, 80.0, np.float32)
    depth[:10] = 0  # sky rows
    homo = fog.optical_depth(depth, K, 0.02)
    h0 = fog.optical_depth(depth, K, 0.02, height_falloff=1e-9)
    assert np.allclose(homo[10:], h0[10:], rtol=1e-4)
    hf = fog.optical_depth(depth, K, 0.02, height_falloff=0.1)
    assert hf[20, 150] < hf[90, 150]                 # upward rays cross less fog
    assert np.isfinite(hf[0, 150]) and hf[0, 150] > 0  # the sky is seen through a finite layer
    assert np.isinf(homo[0, 150])


def test_contrast_falls_monotonically_with_density(fog_frames):
    rgb, depth = fog_frames
    J = color.decode(rgb)
    contrasts = []
    for s in (0, 10, 25, 40, 55, 70, 85, 100):
        beta = S.beta_from_visibility(S.fog_visibility_m(s))
        I = color.decode(color.encode(fog.composite(J, fog.transmittance(fog.optical_depth(depth, K, beta)),
                                                    [0.5, 0.5, 0.5])))
        Y = I @ np.array([0.2126, 0.7152, 0.0722], np.float32)
        contrasts.append(float(Y.std() / Y.mean()))
    assert all(a > b for a, b in zip(contrasts, contrasts[1:])), contrasts


@pytest.fixture(scope="module")
def fog_frames():
    """A synthetic frame: textured surfaces from 3 m to 200 m and sky."""
    rng = np.random.default_rng(5)
    rgb = rng.integers(10, 250, SHAPE + (3,), dtype=np.uint8)
    v = np.arange(SHAPE[0])[:, None]
    depth = np.broadcast_to(np.where(v < 20, 0.0, 3.0 + 197.0 * (SHAPE[0] - v) / SHAPE[0]), SHAPE)
    return rgb, np.ascontiguousarray(depth, dtype=np.float32)


# -- rain ---------------------------------------------------------------------------------------

def _coverage(rate, seed=0, depth=None, t=1.0, exposure=0.005, v=(0, 0, 5.0)):
    field = rain.DropField(effect_key(seed, "rain"), rate, [0, -1, 0])
    if depth is None:
        depth = np.zeros(SHAPE, np.float32)
    cams = [(np.eye(4), np.asarray(v, float), np.zeros(3))]
    return rain.streak_coverage(field, t, exposure, cams, K, SHAPE, [depth])[0]


def test_rain_mapping_and_extinction_grow_with_rate():
    rates = [S.rain_rate_mm_h(s) for s in (10, 25, 50, 75, 100)]
    assert abs(S.rain_rate_mm_h(50) - 10.0) < 1e-9 and abs(S.rain_rate_mm_h(100) - 200.0) < 1e-9
    betas = [rain.beta_rain_per_m(r) for r in rates]
    assert all(a < b for a, b in zip(betas, betas[1:]))
    assert abs(rain.beta_rain_per_m(10.0) - 1.46e-3) < 2e-5   # 0.312 R^0.67 per km


def test_streak_coverage_grows_with_rate():
    cov = [float(_coverage(r).mean()) for r in (1.0, 5.0, 25.0, 100.0)]
    assert all(a < b for a, b in zip(cov, cov[1:])), cov
    assert cov[0] > 0


def test_streak_length_follows_the_exposure():
    short, long_ = _coverage(25.0, exposure=0.002, v=(0, 0, 0)), _coverage(25.0, exposure=0.02, v=(0, 0, 0))
    # the same drops' total image area, spread over longer streaks: more pixels touched, similar sum
    assert (long_ > 1e-4).sum() > 2 * (short > 1e-4).sum()
    assert 0.5 < long_.sum() / short.sum() < 2.0


def test_streak_behind_a_near_object_is_hidden():
    open_ = _coverage(50.0)
    wall = np.zeros(SHAPE, np.float32)
    wall[:, :150] = rain.Z_MIN_M      # a surface at the nearest drop distance covers the left half
    hidden = _coverage(50.0, depth=wall)
    assert hidden[:, :145].max() == 0.0 and open_[:, :145].max() > 0
    assert np.array_equal(hidden[:, 160:], open_[:, 160:])
    mid = np.zeros(SHAPE, np.float32)
    mid[:, :150] = 0.8               # drops (within ~2 m at this focal length) partly behind it
    part = _coverage(50.0, depth=mid)
    assert 0 < part[:, :145].sum() < 0.9 * open_[:, :145].sum()


def test_same_seed_same_drops_other_seed_others_any_order():
    a, b, c = _coverage(20.0, seed=3), _coverage(20.0, seed=3), _coverage(20.0, seed=4)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    later = _coverage(20.0, seed=3, t=1.3)
    again = _coverage(20.0, seed=3, t=1.0)   # after another frame: no hidden state
    assert np.array_equal(a, again) and not np.array_equal(a, later)


def test_drops_are_coherent_in_time():
    field = rain.DropField(effect_key(0, "rain"), 20.0, [0, -1, 0])
    T = np.eye(4)
    X0, D0, V0 = field.drops(2.0, 0.0, [T], K, SHAPE)
    X1, D1, _ = field.drops(2.05, 0.0, [T], K, SHAPE)
    moved = {tuple(np.round(x + v * 0.05, 6)) + (round(d, 9),) for x, v, d in zip(X0, V0, D0)}
    now = {tuple(np.round(x, 6)) + (round(d, 9),) for x, d in zip(X1, D1)}
    common = moved & now
    assert len(common) > 0.5 * min(len(moved), len(now))   # the same drops, 5 cm further down
    speeds = np.linalg.norm(V0, axis=1)
    assert np.all(np.diff(speeds[np.argsort(D0)]) >= -1e-9)  # bigger drops fall faster


def test_marshall_palmer_sizes():
    field = rain.DropField(effect_key(1, "rain"), 10.0, [0, -1, 0])
    T = np.eye(4)
    _, D, _ = field.drops(0.0, 0.0, [T], np.array([[2000.0, 0, 151.7], [0, 2000.0, 46.3], [0, 0, 1]]), SHAPE)
    lam = rain.mp_lambda(10.0)
    small = D[(D >= 0.5) & (D < 1.0)]
    assert len(small) > 500 and abs((small - 0.5).mean() - (1 / lam - 0.5 / (math.exp(lam * 0.5) - 1))) < 0.02


# -- the compiled rain path (kernels.py) against the pass-by-pass model --------------------------

def _scene(seed=0):
    rng = np.random.default_rng(seed)
    rgb = rng.integers(0, 256, SHAPE + (3,), dtype=np.uint8)
    depth = np.tile(np.linspace(3.0, 200.0, SHAPE[1], dtype=np.float32), (SHAPE[0], 1))
    depth[:20] = 0.0                       # sky
    sem = np.full(SHAPE, 2, np.uint8)      # building
    sem[:20] = 10
    sem[60:] = 0                           # road below the horizon
    return rgb, depth, sem


def test_bit_encoder_is_exact():
    # through the kernel: J = 255 (linear 1), A = E = 0, no streaks -> out = encode(t) for any t given as tmap
    rng = np.random.default_rng(5)
    b = color._eotf((np.arange(255) + 0.5) / 255.0).astype(np.float32)
    x = np.concatenate([rng.random(20_000).astype(np.float32) ** 3, b, np.nextafter(b, np.float32(0)),
                        np.nextafter(b, np.float32(2)), np.float32([0, 1e-7, 6e-5, 1.0, 1.5, -0.5])])
    n = len(x) - len(x) % SHAPE[1]
    tmap = x[:n].reshape(-1, SHAPE[1]).astype(np.float32)
    h = tmap.shape[0]
    rgb = np.full((h, SHAPE[1], 3), 255, np.uint8)
    out = rain.composite_fused(rgb, np.ones((h, SHAPE[1]), np.float32), None, K, [0, 0, 0], 0.0, t_map=tmap)
    assert np.array_equal(out[..., 0], color.encode(tmap))    # bit for bit, the float32 boundaries included
    rand = out[..., 0].ravel()[:20_000]                           # and colour-science away from them
    assert np.array_equal(rand, color.encode_reference(tmap.ravel()[:20_000].astype(np.float64)))


def test_fused_extinction_and_wet_road_match_the_pass_by_pass_model():
    rgb, depth, sem = _scene()
    A, beta, wet = np.array([0.6, 0.6, 0.6]), 0.01, rain.wetness(10.0)
    fused = rain.composite_fused(rgb, depth, sem, K, A, beta, wet=wet)
    lin = rain.wet_road(color.decode(rgb), sem, K, wet, A)
    ref = color.encode(fog.composite(lin, fog.transmittance_homogeneous(depth, K, beta), A))
    d = np.abs(fused.astype(int) - ref)
    # the tabulated transmittance and float order: at most one code. The glossy blur's 9 rows differ at
    # the road's first and last 4 rows: the fused path blurs the scene (rows beyond the mirrored band
    # included), the pass-by-pass one the mirrored slab (reflected at its ends)
    inner = np.r_[0:60, 64:90]
    assert d[inner].max() <= 1 and (d[inner] > 0).mean() < 0.01
    assert d[60:].mean() < 1.0
    sky = fused[:20].reshape(-1, 3)
    assert np.all(sky == color.encode(A.astype(np.float32)))   # sky = airlight


def test_fused_streaks_match_the_coverage_map():
    rgb, depth, _ = _scene(1)
    field = rain.DropField(effect_key(2, "rain"), 40.0, [0, -1, 0])
    cams = [(np.eye(4), np.array([0.0, 0.0, 8.0]), np.array([0.0, 0.05, 0.0]))]
    layers = rain.streak_layers(field, 1.0, 0.01, cams, K, SHAPE, [depth])[0]
    cov = rain.streak_coverage(field, 1.0, 0.01, cams, K, SHAPE, [depth])[0]
    assert cov.max() > 0.01
    A = np.array([0.5, 0.5, 0.5])
    fused = rain.composite_fused(rgb, depth, None, K, A, 0.0, layers=layers)
    prep = rain.fused_prepare(rgb, depth, None, K, A, 0.0)
    E = prep["args_b"][1]
    ref = color.encode(rain.apply_streaks(color.decode(rgb), cov, E))
    d = np.abs(fused.astype(int) - ref)
    assert d.max() <= 1 and (d > 0).mean() < 0.01


def test_streak_splat_equals_splat_then_blur():
    import cv2

    taps, radii = rain._taps()
    for k, sigma in ((1, rain.WIDTH_SIGMA_PX[1]), (3, rain.WIDTH_SIGMA_PX[3] / 2)):
        g = taps[k][rain.TAP_RADIUS - radii[k]: rain.TAP_RADIUS + radii[k] + 1].astype(np.float64)
        assert abs(g.sum() - 1) < 1e-6
        # one sample at (u, v) = (10.3, 7.6): bilinear splat, then the same discrete Gaussian (as a filter)
        bil = np.zeros((20, 24))
        bil[7, 10], bil[7, 11], bil[8, 10], bil[8, 11] = 0.7 * 0.4, 0.3 * 0.4, 0.7 * 0.6, 0.3 * 0.6
        ref = cv2.sepFilter2D(bil, -1, g, g, borderType=cv2.BORDER_CONSTANT)
        ours = np.zeros((20, 24))
        ox = np.zeros(2 * radii[k] + 2)
        oy = np.zeros(2 * radii[k] + 2)
        for o in range(2 * radii[k] + 2):
            q = o + rain.TAP_RADIUS - radii[k]
            g0 = taps[k, q] if q < 2 * rain.TAP_RADIUS + 1 else 0.0
            g1 = taps[k, q - 1] if q >= 1 else 0.0
            ox[o], oy[o] = 0.7 * g0 + 0.3 * g1, 0.4 * g0 + 0.6 * g1
        ours[7 - radii[k]: 7 + radii[k] + 2, 10 - radii[k]: 10 + radii[k] + 2] = np.outer(oy, ox)
        assert np.abs(ours - ref).max() < 1e-6, sigma


def test_wet_road_darkens_and_reflects_more_at_grazing_angles():
    assert abs(rain.fresnel_unpolarised(np.array([1.0]))[0] - 0.0204) < 1e-3
    assert rain.fresnel_unpolarised(np.array([0.05]))[0] > 0.6
    lin = np.full(SHAPE + (3,), 0.2, np.float32)
    sem = np.full(SHAPE, 10, np.uint8)   # sky above the horizon: the mirror sees only airlight
    sem[60:] = 0                         # road below
    out = rain.wet_road(lin, sem, K, 1.0, [0.5, 0.5, 0.5])
    assert np.array_equal(out[:60], lin[:60])
    v = np.arange(60, 94)
    cos_i = ((v - K[1, 2]) / K[1, 1]) / np.sqrt(1 + ((v - K[1, 2]) / K[1, 1]) ** 2)   # centre column
    expected = 0.2 * 0.6 + rain.fresnel_unpolarised(cos_i) * 0.5
    assert np.allclose(out[60:, int(K[0, 2]), 0], expected, atol=2e-3)
    assert out[61, 152, 0] > out[93, 152, 0]  # grazing: more reflection


# -- night --------------------------------------------------------------------------------------

@pytest.mark.parametrize("gain", [1.0, 4.0, 16.0])
def test_night_noise_variance_follows_the_sensor_model(gain):
    L = 0.01
    out = night.sensor(np.full((400, 500), L, np.float32), effect_rng(0, "night", 0, 0), gain)
    var = float(out.astype(np.float64).var())
    model = night.noise_variance(L, gain)
    assert abs(var / model - 1) < 0.03, (var, model)
    assert abs(out.mean() - gain * L) < 0.01 * gain * L


def test_night_gain_grows_with_density_until_its_limit():
    gains = [night.gain_for(S.night_factor(s), 16.0) for s in (0, 20, 40, 60, 100)]
    assert gains[0] == 1.0 and all(a <= b for a, b in zip(gains, gains[1:])) and gains[-1] == 16.0
    a = night.sensor(np.full((50, 50), 0.1, np.float32), effect_rng(7, "night", 3, 0), 4.0)
    b = night.sensor(np.full((50, 50), 0.1, np.float32), effect_rng(7, "night", 3, 0), 4.0)
    c = night.sensor(np.full((50, 50), 0.1, np.float32), effect_rng(7, "night", 4, 0), 4.0)
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_headlights_light_the_road_ahead():
    depth = np.zeros(SHAPE, np.float32)
    v = np.arange(60, 94)[:, None]
    depth[60:] = 1.65 * K[1, 1] / (v - K[1, 2])      # a flat road 1.65 m below the camera
    E = night.headlight_irradiance(depth, K)
    assert E[93, 152] > E[65, 152] > 0 and E[:60].max() == 0
    assert E[93, 152] > E[93, 5]                        # the beam is centred


# -- motion blur --------------------------------------------------------------------------------

def test_motion_blur_length_follows_exposure_and_rotation():
    rng = np.random.default_rng(2)
    lin = rng.random(SHAPE + (3,)).astype(np.float32)
    depth = np.full(SHAPE, 20.0, np.float32)
    still, L0 = blur.motion_blur(lin, depth, K, np.zeros(3), np.zeros(3), 0.02)
    assert L0 == 0 and np.array_equal(still, lin)
    for T in (0.01, 0.04):
        _, L = blur.motion_blur(lin, depth, K, np.zeros(3), np.array([0, 0.5, 0]), T)
        # yaw rate w: flow (fx (1 + x^2), fy x y) w T, largest at the corners
        x, y = (0 - K[0, 2]) / K[0, 0], (0 - K[1, 2]) / K[1, 1]
        expected = math.hypot(K[0, 0] * (1 + x * x), K[1, 1] * x * y) * 0.5 * T
        assert abs(L - expected) / expected < 0.05, (L, expected)
    out, _ = blur.motion_blur(lin, depth, K, np.zeros(3), np.array([0, 0.5, 0]), 0.04)
    assert out[:, 20:-20].std() < 0.8 * lin[:, 20:-20].std()            # blurred: lower contrast


# -- geometry and syntax ------------------------------------------------------------------------

def test_right_view_depth_of_a_plane():
    depth = np.full(SHAPE, 10.0, np.float32)
    dr, lab = right_view(depth, np.full(SHAPE, 7, np.uint8), K, 0.54)
    assert np.allclose(dr, 10.0) and (lab == 7).all()
    assert np.isinf(range_m(np.zeros(SHAPE, np.float32), K)).all()


@pytest.mark.parametrize("text, effects", [
    ("fog", {"fog": 50.0}), ("fog+rain", {"rain": 50.0, "fog": 50.0}),
    ("fog:30,rain:60", {"rain": 60.0, "fog": 30.0}), ("night+motion-blur:10", {"night": 50.0, "motion-blur": 10.0}),
    ("clear", {}),
])
def test_weather_syntax(text, effects):
    assert S.parse_weather(text, 50).effects == effects


@pytest.mark.parametrize("text, density, needle", [
    ("hail", 50, "valid kinds: clear, fog, rain"), ("fog", 150, "--density"), ("fog:120", 0, "0..100"),
    ("clear+fog", 50, "cannot be combined"), ("fog+fog", 50, "twice"), ("fog:x", 50, "not a number"),
    ("fog++rain", 50, "empty"),
])
def test_weather_syntax_errors(text, density, needle):
    with pytest.raises(UserError, match=needle.replace("+", r"\+").replace(".", r"\.")):
        S.parse_weather(text, density)
