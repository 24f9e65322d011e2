"""What a range warning means, in a few words: the causes every mark names (table, JSON, legend).

A run that leaves a model's valid range carries warnings (plain text, one per finding: the
elements' ``range_warnings`` / ``orbit_verdict``, ``qzs_drake.analyses.validity``, harmonic
balance's row checks).  :func:`warning_causes` names the cause of each: ``"tyre lift-off"``,
``"stop contact"``, ``"stack on its seats"`` ... (:data:`CAUSES`, in this order), so a mark says
*why* a number is outside the model's range, not only *that* it is.  A text no cause matches is
:data:`UNCLASSIFIED` ("outside the model's range").

>>> warning_causes(["road iso_E_15mps: the tyre is off the ground 17.8 % of the time (no road holding then)",
...                 "sweep at 50 mm: wheel travel reaches 93 mm in bump (compression), 13 mm into the stop, "
...                 "beyond its usable compression of 10 mm (the elastomer would be solid; ...)"])
['tyre lift-off', 'stop contact']
>>> mark_text(["tyre lift-off"])
' [!] tyre lift-off'
"""

from __future__ import annotations

import re

#: (cause, what it means, pattern of the warning texts it names), in the order marks list them
CAUSES = (
    ("tyre lift-off", "the tyre left the ground for part of the run (no road holding then)",
     r"tyre (is off the ground|lifts off)"),
    ("stop contact", "the wheel travel went into an end stop beyond its usable compression",
     r"into (the|its) stop|beyond its usable compression"),
    ("travel beyond the limit", "the wheel travel went past the suspension's travel (no end stops modelled)",
     r"beyond the \+/-\S+ mm travel"),
    ("amplitude beyond the travel", "the excitation amplitude exceeds the suspension's travel",
     r"amplitude .* beyond the suspension's travel"),
    ("stack on its seats", "the disks went past flat onto their seats (the seat contact, not the disk law)",
     r"on (its|their) seats?|meets its seat"),
    ("stack lift-off", "the mass lifted off the disk stack (the stack in tension)",
     r"stack in tension|lifted off the\s+stack|stack lifts off"),
    ("disk in tension", "a disk of the stack was pulled past its free height",
     r"disk \d+ in tension"),
    ("spring lift-off", "the mass lifted off a spring", r"lifts off\s+the spring"),
    ("strut past its stroke", "the oblique strut went beyond its stroke limit", r"beyond the stroke limit"),
    ("linkage past its fitted range", "the wheel travel went beyond the range the linkage's motion ratio is fitted over",
     r"beyond its fitted range"),
    ("node snap-through", "the disks' shared node snapped between branches (harmonic balance does not apply)",
     r"node (snaps|would snap)"),
    ("implausible static sag", "the static sag is beyond any real suspension", r"static sag"),
    ("not converged in H", "harmonic balance had not converged in the number of harmonics",
     r"not converged in H"),
    ("no stable periodic solution", "no stable periodic response: quasi-periodic or chaotic",
     r"no stable periodic solution|Floquet multipliers overflow"),
    ("time-domain fallback", "harmonic balance could not answer; the stepped sine did",
     r"answered in the time domain"),
)
UNCLASSIFIED = "outside the model's range"
_COMPILED = tuple((name, re.compile(pattern)) for name, _, pattern in CAUSES)
MEANINGS = {name: meaning for name, meaning, _ in CAUSES}


def warning_cause(text: str) -> str:
    """The cause of one warning text (:data:`UNCLASSIFIED` when no cause matches)."""
    for name, pattern in _COMPILED:
        if pattern.search(str(text)):
            return name
    return UNCLASSIFIED


def warning_causes(warnings) -> list:
    """The distinct causes of ``warnings`` (texts), in :data:`CAUSES` order (unclassified last)."""
    found = {warning_cause(w) for w in warnings or ()}
    order = [name for name, _, _ in CAUSES] + [UNCLASSIFIED]
    return [name for name in order if name in found]


def mark_text(causes, prefix: str = " [!] ") -> str:
    """A legend mark naming ``causes`` (``" [!] tyre lift-off"``); ``""`` without causes."""
    return f"{prefix}{', '.join(causes)}" if causes else ""


def causes_footnote(causes, mark: str = "(!)") -> str:
    """One line explaining a table's marks and the ``causes`` it names, e.g. ``"(!): from a run that
    left the model's range, for the cause named: tyre lift-off = the tyre left the ground ...
    (see the warnings)"``."""
    parts = "; ".join(f"{c} = {MEANINGS.get(c, 'see the warning')}" for c in causes)
    return f"{mark.strip()}: from a run that left the model's range, for the cause named: {parts} (see the warnings)"
