"""A single run holds data out in blocks of time (issue 7 point 3): the equation error's
folds alternate blocks of whole periods, and the selection judges gains on the record's
beginning, which the refits (on its end) never see."""

import math

import numpy as np
import pytest

from qzs_drake.analyses.calibration.measurement import Run
from qzs_drake.analyses.calibration.residuals import MIN_BLOCK_PERIODS, time_block_cycles
from qzs_drake.analyses.calibration.run_input import prepare_run

FS_HZ = 1000.0


def _run(f_hz=9.0, seconds=3.0, noise=0.0, seed=0):
    """A base-excited record in closed form: base a_b = A w^2 sin(w t), mass a_m = T A w^2 sin(w t - phi)."""
    t = np.arange(int(seconds * FS_HZ)) / FS_HZ
    w = 2 * math.pi * f_hz
    rng = np.random.default_rng(seed)
    base = 1e-4 * w * w * np.sin(w * t) + noise * rng.standard_normal(t.size)
    mass = 2.5e-4 * w * w * np.sin(w * t - 0.7) + noise * rng.standard_normal(t.size)
    return Run("r.csv", f_hz, 0.2, t, "acceleration", base, mass)


def test_blocks_are_whole_periods_with_the_records_harmonics():
    run = _run()
    cycles = time_block_cycles(run, prepare_run(run, FS_HZ))
    assert len(cycles) == 4 and [c.file for c in cycles] == [f"r.csv [block {k}/4]" for k in range(1, 5)]
    w = 2 * math.pi * 9.0
    for c in cycles:  # each block's fit is the closed form's first harmonic
        assert abs(c.base.coefficients[0]) == pytest.approx(1e-4 * w * w, rel=1e-9)
        assert abs(c.mass.coefficients[0]) == pytest.approx(2.5e-4 * w * w, rel=1e-9)
        assert c.base.n_samples >= MIN_BLOCK_PERIODS * FS_HZ / 9.0 - 1
    # blocks of whole periods: 27 periods in 3 s -> 6 periods each, disjoint
    assert sum(c.base.n_samples for c in cycles) == pytest.approx(4 * 6 / 9.0 * FS_HZ, abs=4)


def test_a_record_too_short_for_two_blocks_is_one_cycle():
    run = _run(f_hz=2.0, seconds=3.0)  # 6 periods: fewer than two blocks of MIN_BLOCK_PERIODS
    cycles = time_block_cycles(run, prepare_run(run, FS_HZ))
    assert len(cycles) == 1 and cycles[0].file == "r.csv"


def test_noise_is_independent_between_blocks():
    run = _run(noise=0.05, seed=3)
    cycles = time_block_cycles(run, prepare_run(run, FS_HZ))
    amps = np.array([abs(c.mass.coefficients[0]) for c in cycles])
    # each block sees its own noise: the fits differ, by about sigma sqrt(2 / n) each
    spread = np.std(amps)
    n = cycles[0].mass.n_samples
    assert 0 < spread < 5 * 0.05 * math.sqrt(2.0 / n)
