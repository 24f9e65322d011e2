"""Issue 8 point 2: a candidate the model cannot carry (e.g. a mass the stack cannot hold:
NoEquilibriumError while fitting it) is a rejected candidate with its reason, never a crash."""

from types import SimpleNamespace

from qzs_drake.analyses.calibration import selection
from qzs_drake.physics.disk_stack import NoEquilibriumError


def test_an_infeasible_candidate_is_rejected_with_its_reason(monkeypatch):
    def no_equilibrium(ee, spec, params, **kw):
        raise NoEquilibriumError("load 4316 N: the stack carries at most 122.9 N")

    monkeypatch.setattr(selection, "ee_fit", no_equilibrium)
    predictor = SimpleNamespace(simulations=0)
    oe = SimpleNamespace(n_samples=1000, predictor=predictor, windowed=lambda *a: SimpleNamespace(targets=[]),
                         runs=[None, None], targets=[], run_inputs=[])
    cand = SimpleNamespace(key="mass_offset", params=[])
    result = selection.forward_selection(None, oe, spec="declared", candidates=[cand], S_start=1e9,
                                         predictions_start=[])
    (decision,) = result.decisions
    assert not decision.accepted and result.accepted == []
    assert "no solution" in decision.note and "122.9 N" in decision.note
    assert result.spec == "declared"
