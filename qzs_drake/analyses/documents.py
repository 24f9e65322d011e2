"""The blocks every command's JSON document shares (one shape for ``sweep``, ``frf``, ``linearize``,
``compare``, ``synthesize``; their schemas in ``qzs_drake/schemas/*-result.schema.json``).

* :func:`model_block`: the ``model`` object: ``name``, ``source`` (the file it was read from, or
  the name given), ``schema`` (that file's schema), ``mass_kg`` (the output body's),
  ``damping_model``, ``c_n_s_per_mm``, ``mu`` (:func:`damping_summary`), and the model as run in
  ``qzs-model/1`` form: ``gravity_m_s2``, ``bodies``, ``excitation``, ``elements`` (each element's
  ``qzs-model/1`` object, file units), ``sensors``, ``transmissibility``.  Replacing ``schema`` by
  ``"qzs-model/1"`` and keeping those keys (:func:`model_document_of_block`) gives a model file
  ``load_model`` reads;
* :func:`excitation_block`: ``kind``, ``node``, ``amplitude_mm``, ``amplitude_mm_pk_pk``,
  ``direction``;
* :func:`signals_block`: ``input``, ``output`` (the signals' names), ``input_sensor``,
  ``output_sensor``, ``input_gain``, ``output_gain``, ``phase_delay_s`` (the sensors' terms);
* :func:`unanswered_entry`: a requested frequency without an answer: ``frequency_hz``,
  ``direction``, ``reason``.

Names carry their units (``amplitude_mm``, ``frequency_hz``); a result's ``to_dataframe()`` uses the
same names as its JSON.
"""

from __future__ import annotations

from pathlib import Path

from qzs_drake.params.model_file import SCHEMA as MODEL_SCHEMA
from qzs_drake.params.model_file import model_document

#: the keys of a model block that are the model itself (``qzs-model/1`` form)
MODEL_KEYS = ("gravity_m_s2", "bodies", "excitation", "elements", "sensors", "transmissibility")


def damping_summary(model) -> dict:
    """The isolator's damping in the documents' terms: the elements between the suspended body and
    the excitation node (``damping_model`` "none", "viscous", "coulomb", "viscous+coulomb", or every
    dissipative type of the model joined by "+"), c (N s/mm, the viscous elements') and mu
    (F_c / (m g), the Coulomb elements')."""
    between = model.elements_between(model.output_body, model.excitation.node)
    viscous = [e for e in between if e.TYPE == "viscous"]
    coulomb = [e for e in between if e.TYPE == "coulomb"]
    types = ["viscous"] if viscous else []
    types += ["coulomb"] if coulomb else []
    for e in model.elements:
        if e.ROLE in ("damper", "hysteresis") and e not in viscous + coulomb and e.TYPE not in types:
            types.append(e.TYPE)
    weight = model.mass_kg * model.gravity_m_s2
    return {"damping_model": "+".join(types) or "none",
            "c_n_s_per_mm": sum(e.p["c_n_s_per_m"] for e in viscous) * 1e-3,
            "mu": sum(e.p["friction_force_n"] for e in coulomb) / weight if weight > 0 else 0.0}


def model_block(model, given: str | None = None) -> dict:
    """The ``model`` block of a command's document (module docstring) for a
    :class:`~qzs_drake.params.model.RigModel`; ``given``: the name or path on the command line
    (the source when the model has none)."""
    doc = model_document(model)
    name = model.name or (Path(given).stem if given else "model")
    block = {"name": name, "source": str(model.source or given or ""),
             "schema": model.source_schema or MODEL_SCHEMA, "mass_kg": model.mass_kg, **damping_summary(model)}
    block.update({k: doc[k] for k in MODEL_KEYS if k in doc})
    return block


def model_document_of_block(block: dict) -> dict:
    """The ``qzs-model/1`` document a model block holds (``parse_model_document`` reads it; the
    model's prose, description and citations, stays in its file)."""
    return {"schema": MODEL_SCHEMA, "name": block["name"], **{k: block[k] for k in MODEL_KEYS if k in block}}


def excitation_block(node: str, amplitude_m: float, direction: str) -> dict:
    """The ``excitation`` block: a sine displacement of ``node`` of ``amplitude_m`` (0-pk, m)."""
    kind = "sine base displacement" if node == "base" else f"sine {node} displacement"
    return {"kind": kind, "node": node, "amplitude_mm": amplitude_m * 1e3, "amplitude_mm_pk_pk": 2e3 * amplitude_m,
            "direction": direction}


def signals_block(model, input_name: str, output_name: str) -> dict:
    """The ``signals`` block: the transmissibility's signals and its sensors' terms (``model``: the
    RigModel; gain and delay as :class:`~qzs_drake.params.model.Sensor` reports them)."""
    names = model.transmissibility or ("", "")
    sensors = {s.name: s for s in model.sensors}
    s_in, s_out = sensors.get(names[0]), sensors.get(names[1])
    return {"input": input_name, "output": output_name, "input_sensor": names[0], "output_sensor": names[1],
            "input_gain": 1.0 if s_in is None else float(s_in.gain),
            "output_gain": 1.0 if s_out is None else float(s_out.gain),
            "phase_delay_s": (0.0 if s_out is None else float(s_out.delay_s))
            - (0.0 if s_in is None else float(s_in.delay_s))}


def unanswered_entry(frequency_hz: float, direction: str, reason: str) -> dict:
    """A requested frequency the command could not answer, and why."""
    return {"frequency_hz": float(frequency_hz), "direction": direction, "reason": str(reason)}


def sweep_plan(frequencies_hz, direction: str) -> list:
    """(direction, frequency) in the order a sweep runs them: up ascending, down descending, both
    up then down."""
    freqs = sorted(float(f) for f in frequencies_hz)
    return ([("up", f) for f in freqs] if direction in ("up", "both") else []) + \
        ([("down", f) for f in reversed(freqs)] if direction in ("down", "both") else [])
