"""After the joint refit, an accepted effect the model no longer needs is taken out
(selection._backward_elimination): e.g. absolute viscous damping that stood in for ground
friction before the friction came, and that the joint refit drove to zero."""

from dataclasses import dataclass, replace

import pytest

from qzs_drake.analyses.calibration.effects.base import Candidate, Param
from qzs_drake.analyses.calibration.selection import Decision, _backward_elimination, gain_threshold, joint_params

N = 10_000


@dataclass(frozen=True)
class Spec:
    c_abs: float = 0.0
    friction: float = 0.0
    v_s: float = 1.0


def _param(key):
    return Param(key, lambda s, k=key: getattr(s, k), lambda s, v, k=key: replace(s, **{k: v}), 0.0, 10.0, 0.01)


class FakeCost:
    """S of a model whose data need friction 1.0 and ``c_abs``: N at the truth."""

    n_samples = N

    def __init__(self, weight, c_abs=0.0):
        self.weight, self.c_abs = weight, c_abs

    def evaluate(self, specs):
        return [(N + self.weight * ((s.friction - 1.0) ** 2 + (s.c_abs - self.c_abs) ** 2), None) for s in specs]


class WholeRecords:
    N = N

    @staticmethod
    def S(S_whole, predictions):
        return S_whole


def _accepted():
    viscous = Decision(Candidate("viscous_damping", "effect", (_param("c_abs"),), acts_on="absolute"), accepted=True)
    friction = Decision(Candidate("coulomb_friction", "effect", (_param("friction"), _param("v_s")),
                                  acts_on="absolute"), accepted=True)
    return [viscous, friction]


def test_an_effect_the_joint_refit_drove_to_its_null_value_is_removed():
    oe = FakeCost(1e6)
    spec = Spec(c_abs=1e-6, friction=1.0, v_s=0.5)  # the joint refit took c_abs to ~0
    (S, _), = oe.evaluate([spec])
    accepted = _accepted()
    out_spec, S_out, _, _, _ = _backward_elimination(oe, WholeRecords, Spec(), spec, S, None, accepted, None, [],
                                                     lambda msg: None)
    assert [d.candidate.name for d in accepted] == ["coulomb_friction"]
    assert out_spec.c_abs == 0.0 and out_spec.friction == 1.0 and out_spec.v_s == 0.5
    assert S_out == pytest.approx(N)


def test_an_effect_that_still_carries_the_fit_stays():
    oe = FakeCost(1e6, c_abs=0.05)
    spec = Spec(c_abs=0.05, friction=1.0, v_s=0.5)  # taking c_abs out costs 1e6 * 0.05^2 = 2500 > 100
    (S, _), = oe.evaluate([spec])
    assert 1e6 * 0.05 ** 2 > gain_threshold(N, 1)
    accepted = _accepted()
    _backward_elimination(oe, WholeRecords, Spec(), spec, S, None, accepted, None, [], lambda msg: None)
    assert [d.candidate.name for d in accepted] == ["viscous_damping", "coulomb_friction"]


def test_shared_parameters_are_refit_once():
    a = (_param("friction"), _param("v_s"))
    b = (_param("c_abs"), _param("v_s"))
    assert [p.key for p in joint_params(a, b)] == ["friction", "v_s", "c_abs"]


class CountingCost(FakeCost):
    def __init__(self, *a, **k):
        super().__init__(*a, **k)
        self.calls = 0

    def evaluate(self, specs):
        self.calls += len(specs)
        return super().evaluate(specs)


def test_a_removal_the_refits_local_model_prices_far_above_the_threshold_is_not_simulated():
    import numpy as np

    from qzs_drake.analyses.calibration.refit import RefitResult

    oe = CountingCost(1e6, c_abs=0.05)
    spec = Spec(c_abs=0.05, friction=1.0, v_s=0.5)
    (S, _), = oe.evaluate([spec])
    oe.calls = 0
    accepted = _accepted()
    params = [p for d in accepted for p in d.candidate.params]
    # the Gauss-Newton model of FakeCost: dS = 1e6 dx^2 per unit row weight, on N rows
    J = np.zeros((N, len(params)))
    J[:, 0] = np.sqrt(1e6 / N)  # c_abs: putting it back by 0.05 costs 2500 > 10 x 100
    J[:, 1] = np.sqrt(1e6 / N)  # friction: putting it back by 1.0 costs 1e6
    refit = RefitResult(spec, [p.get(spec) for p in params], [0.0] * len(params), S, None, 1, 1, True, [S],
                        jacobian=J)
    _backward_elimination(oe, WholeRecords, Spec(), spec, S, None, accepted, refit, params, lambda msg: None)
    assert oe.calls == 0  # both removals priced far above the threshold: no simulation
    assert [d.candidate.name for d in accepted] == ["viscous_damping", "coulomb_friction"]
    # near its null value the same model prices the removal low: it is simulated, and removed
    spec0 = Spec(c_abs=1e-6, friction=1.0, v_s=0.5)
    oe = CountingCost(1e6)
    (S, _), = oe.evaluate([spec0])
    oe.calls = 0
    accepted = _accepted()
    _backward_elimination(oe, WholeRecords, Spec(), spec0, S, None, accepted, refit, params, lambda msg: None)
    assert oe.calls == 1 and [d.candidate.name for d in accepted] == ["coulomb_friction"]
