"""Almen-Laszlo force laws against published numbers (DIN 2093 catalogue, seed digest)."""

import math

import numpy as np
import pytest

from qzs_drake.physics.coned_disk import ConedDisk

# DIN 2093 catalogue (E 206 GPa, nu 0.3): force at s = 0.75 h0 (seed digest, seed 000 part)
CATALOGUE = {
    "A40": ((40.0, 20.4, 2.25, 0.90), 6500.0),
    "B40": ((40.0, 20.4, 1.50, 1.15), 2620.0),
    "A31.5": ((31.5, 16.3, 1.75, 0.70), 3870.0),
}


@pytest.mark.parametrize("name", sorted(CATALOGUE))
def test_din_form_matches_din2093_catalogue_within_half_percent(name):
    (De, Di, t, h0), force = CATALOGUE[name]
    disk = ConedDisk.from_mm(De, Di, t, h0, 206.0, 0.3, "din")
    assert disk.force_n(0.75 * disk.cone_height_m) == pytest.approx(force, rel=5e-3)


def test_din_zero_stiffness_threshold_is_sqrt2_and_seed_form_is_1p4164():
    din = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200.0, 0.3, "din")
    seed = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200.0, 0.3, "seed")
    assert din.zero_stiffness_height_to_thickness == pytest.approx(math.sqrt(2.0), rel=1e-12)
    assert seed.zero_stiffness_height_to_thickness == pytest.approx(1.4164, abs=5e-5)


def test_seed_form_is_0p916_of_din_for_the_seed_geometry():
    # Digest: "it gives 0.916 x DIN" (small deflection, where the N term dominates least)
    din = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200.0, 0.3, "din")
    seed = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.705, 200.0, 0.3, "seed")
    s = 0.75 * din.cone_height_m
    assert seed.force_n(s) / din.force_n(s) == pytest.approx(0.916, abs=0.005)


def test_stiffness_is_the_derivative_of_force():
    disk = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.8, 200.0, 0.3, "din")
    s = np.linspace(0.0, 2.0 * disk.cone_height_m, 41)
    eps = 1e-9
    numeric = (disk.force_n(s + eps) - disk.force_n(s - eps)) / (2 * eps)
    np.testing.assert_allclose(disk.stiffness_n_per_m(s), numeric, rtol=1e-6)


def test_force_at_flat_din_closed_form():
    # DIN EN 16983: at s = h0, F = 4E/(1-nu^2) t^4/(K1 De^2) (h0/t)  (the bracket is 1)
    disk = ConedDisk.from_mm(40.0, 20.4, 2.25, 0.90, 206.0, 0.3, "din")
    E, t, De, h0 = 206e9, 2.25e-3, 40e-3, 0.9e-3
    d = 40.0 / 20.4
    K1 = (1 / math.pi) * ((d - 1) / d) ** 2 / ((d + 1) / (d - 1) - 2 / math.log(d))
    expected = 4 * E / (1 - 0.09) * t ** 4 / (K1 * De ** 2) * (h0 / t)
    assert disk.force_n(h0) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("field,value", [
    ("thickness_mm", 0.0), ("thickness_mm", -0.5), ("youngs_modulus_gpa", 0.0),
    ("cone_height_mm", -1.0), ("outer_diameter_mm", float("nan")),
])
def test_bad_geometry_is_refused_naming_the_parameter(field, value):
    kwargs = dict(outer_diameter_mm=34.5, inner_diameter_mm=22.4, thickness_mm=0.5,
                  cone_height_mm=0.705, youngs_modulus_gpa=200.0)
    kwargs[field] = value
    with pytest.raises(ValueError, match=field):
        ConedDisk.from_mm(**kwargs)


def test_outer_not_larger_than_inner_is_refused():
    with pytest.raises(ValueError, match="outer_diameter"):
        ConedDisk.from_mm(20.0, 22.4, 0.5, 0.7, 200.0)
    with pytest.raises(ValueError, match="outer_diameter"):
        ConedDisk.from_mm(22.4, 22.4, 0.5, 0.7, 200.0)
