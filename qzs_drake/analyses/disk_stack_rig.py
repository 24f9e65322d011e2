"""The disk-stack isolator's stepped-sine rig: :func:`qzs_drake.analyses.rig_harmonic.harmonic_rig`.

Kept as a name for its callers: ``disk_stack_rig(model, ...)`` is ``harmonic_rig`` of a
:class:`~qzs_drake.params.model.RigModel` (``load_model("seed-000", mass_kg=11.2)``), which
serves any rig, not only a disk stack.  The sweep defaults live there.
"""

from __future__ import annotations

from qzs_drake.analyses.rig_harmonic import (SWEEP_ACCURACY, SWEEP_INTEGRATOR, SWEEP_MAX_STEP_S,  # noqa: F401
                                             harmonic_rig)


def disk_stack_rig(model, **options):
    """``harmonic_rig(model, **options)`` (see :func:`qzs_drake.analyses.rig_harmonic.harmonic_rig`)."""
    return harmonic_rig(model, **options)
