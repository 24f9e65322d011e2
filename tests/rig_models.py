"""Rig models the disk-stack tests share (a helper module, not a test file).

* :func:`stack_isolator`: seed 000's isolator (``load_model("seed-000")``) with another stack
  and mass -- what the tests built as ``DiskStackParameters`` with a replaced stack before.
* :func:`held_top_model`: a stack whose top is held still while its base strokes it (the
  tests' "very heavy mass without gravity"): a 1e6 kg body on the stack, held by a stiff
  spring to ground preloaded to the stack's force there, so the top moves by F / k, a few
  hundredths of a micrometre.
"""

from __future__ import annotations

import numpy as np

from qzs_drake.elements.disk_stack import DiskStackElement
from qzs_drake.elements.registry import make_element
from qzs_drake.params.model import isolator
from qzs_drake.params.model_file import load_model

HELD_MASS_KG = 1e6  # the largest body mass a model takes
HOLD_STIFFNESS_N_PER_M = 1e10  # 100 rad/s with the held mass: RK5 at 10 ms steps is stable


def stack_element(stack, name="stack", between=("mass", "base")):
    return DiskStackElement.from_stack(name, between, stack)


def stack_isolator(stack, mass_kg, gravity_m_s2=None, damping=True):
    """Seed 000's model (its damper kept unless ``damping`` is False) on ``stack`` with ``mass_kg``."""
    model = load_model("seed-000").with_element(stack_element(stack)).with_body_mass("mass", float(mass_kg))
    if not damping:
        model = model.without_element("damper")
    if gravity_m_s2 is not None:
        model = model.with_(gravity_m_s2=float(gravity_m_s2))
    return model


def held_top_model(stack, top_position_m=-1.45e-3):
    """``stack`` under a body held at ``top_position_m`` (m, the base at 0) by a stiff spring to
    ground; no gravity.  Elements: ``stack`` (index 0) and ``hold``."""
    element = stack_element(stack)
    F = float(element.quasi_static_force(np.array([-top_position_m]))[0])
    hold = make_element("linear_spring", "hold", ("ground", "mass"), stiffness_n_per_m=HOLD_STIFFNESS_N_PER_M,
                        preload_compression_m=F / HOLD_STIFFNESS_N_PER_M - top_position_m)
    return isolator("held-top", HELD_MASS_KG, [element, hold], gravity_m_s2=0.0)
