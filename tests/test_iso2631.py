"""ISO 2631-1 Wk weighting and comfort, against the standard's tabulated values (seed digest)."""

import math

import numpy as np
import pytest

from qzs_drake.analyses.iso2631 import comfort_class, comfort_classes, weighted_rms, wk_weighting


@pytest.mark.parametrize("f_hz, wk", [(1.0, 0.482), (6.3, 1.054), (80.0, 0.132)])
def test_wk_matches_the_standard(f_hz, wk):
    assert abs(wk_weighting(f_hz)) == pytest.approx(wk, abs=1.5e-3)


def test_wk_band_limits():
    assert abs(wk_weighting(0.01)) < 1e-3  # 0.4 Hz high-pass
    assert abs(wk_weighting(1000.0)) < 0.01  # 100 Hz low-pass
    f = np.geomspace(0.5, 80, 200)
    assert np.argmax(np.abs(wk_weighting(f))) == pytest.approx(np.argmin(np.abs(f - 6.3)), abs=25)


def test_weighted_rms_of_sines():
    fs = 1000.0
    t = np.arange(0, 20.0, 1 / fs)
    for f, wk in ((1.0, 0.482), (6.3, 1.054)):
        a = 2.0 * np.sin(2 * math.pi * f * t)
        assert weighted_rms(a, fs) == pytest.approx(2.0 / math.sqrt(2) * wk, rel=3e-3)
    two = np.sin(2 * math.pi * 1.0 * t) + np.sin(2 * math.pi * 6.3 * t)
    assert weighted_rms(two, fs) == pytest.approx(math.sqrt((0.482 ** 2 + 1.054 ** 2) / 2), rel=3e-3)


def test_comfort_classes():
    assert comfort_class(0.2) == "not uncomfortable"
    assert comfort_class(0.4) == "a little uncomfortable"
    assert comfort_class(0.9) == "fairly uncomfortable"
    assert comfort_class(1.2) == "uncomfortable"
    assert comfort_class(2.2) == "very uncomfortable"
    assert comfort_class(3.0) == "extremely uncomfortable"
    assert comfort_classes(0.55) == ["a little uncomfortable", "fairly uncomfortable"]
    with pytest.raises(ValueError, match="a_w_m_s2"):
        comfort_class(-1.0)
