"""Issue 13 point 1: linearisation is about the chosen equilibrium, on its own branch (the
frozen split of that equilibrium), for stacks whose node has several splits at the load.
Checked against the disks' own laws: every disk carries m g, and the tangent stiffness is
1 / sum(1 / k_i) with k_i the disk's stiffness at its deflection (seed 000, Fig. 6)."""

import math

import pytest

from qzs_drake.analyses.linearization import linearize_disk_stack
from qzs_drake.physics.coned_disk import ConedDisk
from qzs_drake.physics.disk_stack import DiskStack

from rig_models import stack_isolator


def _params(disks, mass_kg):
    return stack_isolator(DiskStack(disks), mass_kg)


# Two of the seed-000-tolerance study's stacks (designs 1362 and 2026 of qzs_drake/studies/
# seed-000-tolerance.json, rounded): three node splits at the static load; the second also
# has two stable equilibria.
STUDY_1362 = ([ConedDisk.from_mm(34.26, 22.55, 0.449, 0.848, 196.2, force_form="seed"),
               ConedDisk.from_mm(34.48, 22.58, 0.499, 0.731, 188.8, force_form="seed")], 11.107)
STUDY_2026 = ([ConedDisk.from_mm(34.27, 22.56, 0.456, 0.797, 199.1, force_form="seed"),
               ConedDisk.from_mm(34.36, 22.59, 0.489, 0.702, 200.1, force_form="seed")], 10.921)
STEEP = ConedDisk.from_mm(34.5, 22.4, 0.5, 0.9, 200, force_form="seed")  # h/t 1.8
THREE_STEEP = ([STEEP] * 3, 13.0)  # 127.5 N: inside the disks' falling band (118.7-159.3 N)


@pytest.mark.parametrize("case", [STUDY_1362, STUDY_2026, THREE_STEEP], ids=["study-1362", "study-2026", "3x h/t 1.8"])
def test_every_stable_equilibrium_linearises_on_its_own_split(case):
    disks, mass = case
    params = _params(disks, mass)
    load = mass * params.gravity_m_s2
    stack = params.stack
    n_eq = len(stack.stable_equilibria_for_load(load))
    n_splits = []
    for which in range(n_eq):
        rep = linearize_disk_stack(params, which=which)  # raised "not at rest" before
        s = [v * 1e-3 for v in rep.disk_deflections_mm]
        D = sum(s)
        n_splits.append(len(stack.node.roots(D)) if len(disks) == 2 else len(stack.enumerate_states(D)))
        for d, si in zip(disks, s):
            assert float(d.force_n(si)) == pytest.approx(load, rel=1e-9)  # each disk carries m g
            assert d.stiffness_n_per_m(si) > 0.0  # stable under the dead load
        k = 1.0 / sum(1.0 / float(d.stiffness_n_per_m(si)) for d, si in zip(disks, s))
        assert rep.tangent_stiffness_n_per_mm * 1e3 == pytest.approx(k, rel=1e-8)
        assert rep.undamped_natural_frequency_hz == pytest.approx(math.sqrt(k / mass) / (2 * math.pi), rel=1e-8)
        assert rep.mass_position_mm == pytest.approx(-D * 1e3, rel=1e-12)
    assert max(n_splits) >= 3  # several node splits at an equilibrium's compression
    assert n_eq >= (1 if case is STUDY_1362 else 2)
