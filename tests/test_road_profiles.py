"""Road inputs: ISO 8608 class values and generated PSD, bump shape, harmonic, band road,
the Drake sources, and the errors that name the parameter."""

import math

import numpy as np
import pytest

from qzs_drake.physics.road_profiles import (ISO8608_CLASSES, BumpRoad, HarmonicRoad, RoadError,
                                             band_limited_road, iso8608_class_of, iso8608_gd0_m3,
                                             iso8608_psd_m3, iso8608_road, periodogram_psd)
from qzs_drake.systems.road_sources import harmonic_road_sine, make_harmonic_road_source, make_road_source

# ISO 8608 geometric means and boundaries at n0 = 0.1 cycles/m, 1e-6 m^3 (seed digest)
MEANS = {"A": 16, "B": 64, "C": 256, "D": 1024, "E": 4096, "F": 16384, "G": 65536, "H": 262144}
BOUNDARIES = [32, 128, 512, 2048, 8192, 32768, 131072]  # A/B ... G/H (the seed's 2^k, k = 3..9 misread)


def test_iso8608_class_values_are_the_geometric_means():
    for cls, mean in MEANS.items():
        assert iso8608_gd0_m3(cls) == pytest.approx(mean * 1e-6)
        assert iso8608_gd0_m3(cls.lower()) == pytest.approx(mean * 1e-6)


def test_iso8608_boundaries_on_request():
    for better, worse, b in zip(ISO8608_CLASSES[:-1], ISO8608_CLASSES[1:], BOUNDARIES):
        assert iso8608_gd0_m3(better, "upper") == pytest.approx(b * 1e-6)
        assert iso8608_gd0_m3(worse, "lower") == pytest.approx(b * 1e-6)
        assert math.sqrt(iso8608_gd0_m3(worse, "lower") * iso8608_gd0_m3(worse, "upper")) == \
            pytest.approx(iso8608_gd0_m3(worse))
    assert iso8608_class_of(4096e-6) == "E"
    assert iso8608_class_of(8000e-6) == "E" and iso8608_class_of(8200e-6) == "F"


def test_unknown_class_and_bad_speed_are_refused():
    with pytest.raises(RoadError, match=r"road_class.*'Z'.*A, B, C, D, E, F, G, H"):
        iso8608_road("Z")
    with pytest.raises(RoadError, match="speed_m_s"):
        iso8608_road("E", speed_m_s=0.0)
    with pytest.raises(RoadError, match="speed_m_s"):
        band_limited_road(speed_m_s=-5.0)
    with pytest.raises(RoadError, match="level"):
        iso8608_gd0_m3("E", "median")


@pytest.mark.parametrize("cls, level", [("E", "mean"), ("C", "mean"), ("E", "upper")])
def test_generated_profile_psd_matches_the_class(cls, level):
    road = iso8608_road(cls, speed_m_s=20.0, length_m=1000.0, seed=3, level=level)
    dx = 0.1
    x = np.arange(0.0, 1000.0, dx)
    n, G = periodogram_psd(road.spatial_profile_m(x), dx, segment_length_m=100.0)
    n, G = n[1:], G[1:]
    target = iso8608_psd_m3(n, iso8608_gd0_m3(cls, level))
    # octave bands inside the generated range 0.011-2.83 cycles/m (Welch, Hann: leakage at the edges)
    edges = 0.04 * 2.0 ** np.arange(0, 6)
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (n >= lo) & (n < hi)
        ratio = np.mean(G[sel]) / np.mean(target[sel])
        assert ratio == pytest.approx(1.0, abs=0.2), (lo, hi, ratio)
    # fitted Gd(n0) with w = 2 over 0.04-1.28 cycles/m puts the road in its class
    sel = (n >= 0.04) & (n <= 1.28)
    gd0 = np.exp(np.mean(np.log(G[sel] * (n[sel] / 0.1) ** 2)))
    assert gd0 == pytest.approx(iso8608_gd0_m3(cls, level), rel=0.2)
    if level == "mean":
        assert iso8608_class_of(gd0) == cls
    else:  # the class's upper boundary is twice its geometric mean
        assert gd0 / iso8608_gd0_m3(cls) == pytest.approx(2.0, rel=0.2)


def test_generated_profile_rms_matches_the_integrated_psd():
    road = iso8608_road("D", speed_m_s=10.0, length_m=1000.0, seed=1, n_min_cycles_per_m=0.05,
                        n_max_cycles_per_m=2.0)
    # integral of Gd0 (n/n0)^-2 from 0.05 to 2 = Gd0 n0^2 (1/0.05 - 1/2)
    expected = math.sqrt(1024e-6 * 0.01 * (1 / 0.05 - 1 / 2.0))
    x = np.arange(0.0, 1000.0, 0.1)
    assert np.std(road.spatial_profile_m(x)) == pytest.approx(expected, rel=0.03)


def test_phases_are_seeded():
    a = iso8608_road("E", seed=7).spatial_profile_m(np.linspace(0, 50, 200))
    b = iso8608_road("E", seed=7).spatial_profile_m(np.linspace(0, 50, 200))
    c = iso8608_road("E", seed=8).spatial_profile_m(np.linspace(0, 50, 200))
    assert np.array_equal(a, b) and not np.allclose(a, c)


def test_time_history_is_the_profile_at_speed_with_a_fade_in():
    road = iso8608_road("E", speed_m_s=25.0, length_m=200.0, seed=2, fade_in_s=1.0)
    t = np.linspace(1.0, 7.0, 301)
    assert road.displacement_m(t) == pytest.approx(road.spatial_profile_m(25.0 * t), abs=1e-12)
    assert road.displacement_m(0.0) == 0.0 and road.velocity_m_s(0.0) == 0.0
    h = 1e-6
    for tt in (0.3, 0.9, 2.5):
        fd = (road.displacement_m(tt + h) - road.displacement_m(tt - h)) / (2 * h)
        assert road.velocity_m_s(tt) == pytest.approx(fd, rel=1e-5, abs=1e-8)


def test_band_limited_road_keeps_its_band():
    road = band_limited_road(1.0, 3.5, "E", speed_m_s=15.0, length_m=300.0, seed=0, fade_in_s=0.0)
    t = np.arange(0.0, road.duration_s, 1e-3)
    z = road.displacement_m(t)
    spec = np.abs(np.fft.rfft(z)) ** 2
    f = np.fft.rfftfreq(len(z), 1e-3)
    inside = (f >= 0.99) & (f <= 3.51)
    assert spec[inside].sum() / spec.sum() > 0.999
    assert road.max_frequency_hz() <= 3.5 + 1e-9


def test_bump_is_cubic_up_flat_cubic_down():
    bump = BumpRoad(amplitude_m=0.05, start_s=0.5)
    A = 0.05
    assert bump.displacement_m(0.5) == 0.0
    # 3 tau^2 - 2 tau^3 (MSC Adams STEP): tau = 1/4 -> 5/32, 1/2 -> 1/2
    assert bump.displacement_m(0.525) == pytest.approx(A * 5 / 32)
    assert bump.displacement_m(0.55) == pytest.approx(A / 2)
    assert bump.displacement_m(np.array([0.6, 0.65, 0.7])) == pytest.approx([A, A, A])
    assert bump.displacement_m(0.75) == pytest.approx(A / 2)
    assert bump.displacement_m(0.8) == 0.0 and bump.displacement_m(5.0) == 0.0
    assert bump.velocity_m_s(0.55) == pytest.approx(1.5 * A / 0.1)  # peak slope of the cubic step
    assert bump.velocity_m_s(0.75) == pytest.approx(-1.5 * A / 0.1)
    assert bump.velocity_m_s(0.5) == 0.0 and bump.velocity_m_s(0.6) == pytest.approx(0.0, abs=1e-12)


def test_harmonic_road():
    road = HarmonicRoad(0.01, 2.0)
    assert road.displacement_m(0.125) == pytest.approx(0.01)
    assert road.velocity_m_s(0.0) == pytest.approx(0.01 * 4 * math.pi)


def _eval_road(source, t):
    ctx = source.CreateDefaultContext()
    ctx.SetTime(t)
    return source.GetOutputPort("road").Eval(ctx)


def test_drake_sources_play_the_profiles():
    bump = BumpRoad(0.04, start_s=0.3, duration_s=2.0)
    src = make_road_source(bump)
    for t in (0.0, 0.31, 0.37, 0.45, 0.55, 0.61, 1.5):
        assert _eval_road(src, t) == pytest.approx([bump.displacement_m(t), bump.velocity_m_s(t)], abs=1e-12)
    road = iso8608_road("E", 15.0, 60.0, seed=4)
    src = make_road_source(road)
    scale = np.max(np.abs(road.sample()[1]))
    for t in (0.7, 1.3333, 2.9):
        out = _eval_road(src, t)
        assert out[0] == pytest.approx(road.displacement_m(t), abs=1e-4 * scale)
    harmonic = make_harmonic_road_source(0.005, 1.5)
    assert _eval_road(harmonic, 0.1) == pytest.approx(
        [0.005 * math.sin(2 * math.pi * 0.15), 0.005 * 3 * math.pi * math.cos(2 * math.pi * 0.15)])
    ctx = harmonic.CreateDefaultContext()
    harmonic_road_sine(harmonic).set_sine(ctx, amplitude_m=0.02, frequency_hz=0.25)
    ctx.SetTime(1.0)
    assert harmonic.GetOutputPort("road").Eval(ctx)[0] == pytest.approx(0.02)
