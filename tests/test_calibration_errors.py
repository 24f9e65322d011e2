"""The contract's error definitions, and the residual-tracing maths on analytic signals."""

import math

import numpy as np
import pytest

from qzs_drake.analyses.calibration.errors import run_error, summary
from qzs_drake.analyses.calibration.residuals import Cycle, EquationError, describing_functions, phase_delay
from qzs_drake.analyses.calibration.signals import fit_periodic

from calibration_models import isolator_model

FS = 1000.0


def test_run_error_on_analytic_signals():
    f = 7.0
    t = 3.21 + np.arange(1234) / FS  # not whole periods, odd start
    w = 2 * math.pi * f
    base = 2.0 * np.sin(w * t)
    meas = 1.0 * np.sin(w * t - 0.4) + 0.3  # T_measured = 0.5, with an offset
    model = 1.25 * np.sin(w * t - 0.4) + 0.3  # T_model = 0.625
    e = run_error("r.csv", t, base, meas, model, f, "acceleration")
    assert e.error_db == pytest.approx(20 * math.log10(1.25), abs=1e-9)
    expected = math.sqrt(np.mean((model - meas) ** 2)) / math.sqrt(np.mean((meas - meas.mean()) ** 2))
    assert e.nrmse == pytest.approx(expected, rel=1e-12)
    # displacements: each with its mean removed, so an offset costs nothing
    e = run_error("r.csv", t, base, meas, meas + 5.0, f, "displacement")
    assert e.nrmse == pytest.approx(0.0, abs=1e-12) and e.error_db == pytest.approx(0.0, abs=1e-9)


def test_summary_is_rms_of_db_and_mean_of_nrmse():
    from qzs_drake.analyses.calibration.errors import RunError

    errs = [RunError("a", 1, 1, 3.0, 0.1), RunError("b", 1, 1, -4.0, 0.3)]
    s = summary(errs)
    assert s["transmissibility_error_db"] == pytest.approx(math.sqrt((9 + 16) / 2))
    assert s["waveform_nrmse"] == pytest.approx(0.2)


def test_non_finite_prediction_is_refused_with_its_time():
    t = np.arange(500) / FS
    y = np.sin(2 * math.pi * 5 * t)
    bad = y.copy()
    bad[100] = np.nan
    with pytest.raises(ValueError, match=r"r\.csv: model prediction is not finite at t = 0\.1"):
        run_error("r.csv", t, y, y, bad, 5.0, "acceleration")


def _linear_cycle(k, c, m, f, delay_s=0.0, quantity="acceleration"):
    """Exact steady state of m x'' = -k (x - x_b) - c (x' - x_b') (relative to gravity), as fits."""
    t = np.arange(4000) / FS
    w = 2 * math.pi * f
    H = (k + 1j * w * c) / (k - m * w * w + 1j * w * c)  # x / x_b
    xb = 1e-4 * np.cos(w * t)
    x = 1e-4 * np.real(H * np.exp(1j * w * t))
    x_late = 1e-4 * np.real(H * np.exp(1j * w * (t - delay_s)))
    if quantity == "acceleration":
        base, mass = -w * w * xb, -w * w * x_late
    else:
        base, mass = xb, x_late
    return Cycle("c.csv", f, quantity, fit_periodic(t, base, f, 3), fit_periodic(t, mass, f, 3)), x


@pytest.mark.parametrize("quantity", ["acceleration", "displacement"])
def test_restoring_force_surface_of_a_linear_rig_is_its_own_equation(quantity):
    k, c, m = 1190.0, 6.0, 1.0
    spec = isolator_model(m, linear_stiffness_n_per_m=k, c_n_s_per_m=c)
    ee = EquationError([_linear_cycle(k, c, m, f, quantity=quantity)[0] for f in (3.0, 5.5, 9.0)])
    assert ee.cost(spec) < 1e-18
    assert ee.cost(isolator_model(m, linear_stiffness_n_per_m=k, c_n_s_per_m=2 * c)) > 1e-4
    for row in describing_functions(ee, spec):
        assert row["k_eq_measured_n_per_m"] == pytest.approx(k, rel=1e-9)
        assert row["c_eq_measured_n_s_per_m"] == pytest.approx(c, rel=1e-6)


def test_equation_error_undoes_a_sensor_delay_exactly():
    k, c, m, tau = 1190.0, 6.0, 1.0, 1.7e-3
    ee = EquationError([_linear_cycle(k, c, m, f, delay_s=tau)[0] for f in (4.0, 9.0, 20.0)])
    spec = isolator_model(m, linear_stiffness_n_per_m=k, c_n_s_per_m=c)
    late = isolator_model(m, linear_stiffness_n_per_m=k, c_n_s_per_m=c, delay_s=tau)
    assert ee.cost(late) < 1e-18 < 1e-6 < ee.cost(spec)


def test_phase_delay_line():
    f = np.array([4.0, 8.0, 12.0, 20.0, 26.0])
    fit = phase_delay(f, 2 * math.pi * f * 1.5e-3 + 0.05)
    assert fit["delay_s"] == pytest.approx(1.5e-3, rel=1e-9) and fit["r2"] == pytest.approx(1.0)


def test_periodic_fit_integrates_and_shifts_exactly():
    f = 6.0
    t = 10.0 + np.arange(3000) / FS
    w = 2 * math.pi * f
    y = 3.0 * np.cos(w * t + 0.2) + 0.5 * np.sin(2 * w * t)
    p = fit_periodic(t, y, f, 4)
    assert p.derivative(-2)(t) == pytest.approx(-3.0 / w ** 2 * np.cos(w * t + 0.2) - 0.5 / (2 * w) ** 2
                                                 * np.sin(2 * w * t), abs=1e-12)
    assert p.shifted(0.01)(t) == pytest.approx(p(t + 0.01), abs=1e-12)
    assert p.noise_rms < 1e-12
