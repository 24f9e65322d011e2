"""Write a synthetic ``qzs-measurement/1`` folder from a configuration.

:func:`write_synthetic_measurement` simulates every run (``simulate``), adds what the
shaker and the sensors do (``sensors``), makes the static test (``static_test``) and
writes, all at once:

    OUT/meta.json       the DECLARED model, the runs, the static test (the contract's keys)
    OUT/sine_NNNNdHz.csv one run per frequency (NNNN: tenths of a Hz; hundredths if needed)
    OUT/static.csv      deflection_mm,force_n (if a static test is configured)
    OUT/truth.json      what the data really hold (not part of the contract: the loop ignores it)

It is written atomically: into a temporary folder beside OUT, renamed into place when
complete.  An existing non-empty OUT is refused unless ``overwrite=True``.  Nothing is
printed; ``progress(message)`` is called after each run.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from qzs_drake.analyses.synthetic.config import SyntheticMeasurementConfig
from qzs_drake.analyses.synthetic.declared import spring_entries
from qzs_drake.analyses.synthetic.effects import BASE, BODY, CHANNELS, spring_of, true_model
from qzs_drake.analyses.synthetic.sensors import sensor_readings, shaker_motion
from qzs_drake.analyses.synthetic.simulate import SimulatedRun, simulate_run
from qzs_drake.analyses.synthetic.static_test import static_test
from qzs_drake.errors import InputError
from qzs_drake.params.model import RigModel, Sensor

FORMAT = "qzs-measurement/1"
TRUTH_FORMAT = "qzs-synthetic-truth/1"
COLUMN_FORMAT = "%.10g"
TIME_FORMAT = "%.9f"
#: the true rig's sensors beside the isolator's accelerometers: a displacement sensor on the base and on the mass
DISPLACEMENT_SENSORS = (Sensor("base_displacement", BASE, "displacement"),
                        Sensor("mass_displacement", BODY, "displacement"))


@dataclass(frozen=True)
class SyntheticRun:
    """One written run: its file, the commanded frequency, the columns as written (file
    units), ``clean`` (the same columns without hum, drift and noise), the simulation
    (``simulated``, SI, noise-free) and the shaker's actual components."""

    file: str
    frequency_hz: float
    columns: dict
    clean: dict
    simulated: SimulatedRun
    base_components: tuple


@dataclass(frozen=True)
class SyntheticMeasurement:
    """What :func:`write_synthetic_measurement` wrote: ``folder``, ``runs``, ``static``
    ((deflection_mm, force_n, clean force_n) or None), ``truth`` (truth.json's content),
    ``true_model`` (the RigModel that made the data) and ``config``."""

    folder: Path
    runs: tuple
    static: tuple | None
    truth: dict
    true_model: RigModel
    config: SyntheticMeasurementConfig

    def noise_floor_nrmse(self) -> float:
        """Mean over runs of rms(clean - measured) / rms(measured - mean) of the mass channel
        (the format's waveform NRMSE of a perfect model; means removed for displacements)."""
        out = []
        for run in self.runs:
            col = "mass_acc_m_s2" if "mass_acc_m_s2" in run.columns else "mass_disp_mm"
            y, c = run.columns[col], run.clean[col]
            r = (c - c.mean()) - (y - y.mean()) if col == "mass_disp_mm" else c - y
            out.append(np.sqrt(np.mean(r ** 2)) / np.sqrt(np.mean((y - y.mean()) ** 2)))
        return float(np.mean(out)) if out else 0.0


def build_true_model(config: SyntheticMeasurementConfig) -> RigModel:
    """The RigModel that makes the data: the declared one (``config.declared.model``) with a
    displacement sensor on the base and on the mass beside its accelerometers, and the
    configured effects applied (``effects.true_model``)."""
    model = config.declared.model
    for sensor in DISPLACEMENT_SENSORS:
        model = model.with_sensor(sensor)
    return true_model(model, config.effects)


def run_file_name(frequency_hz: float, frequencies_hz) -> str:
    """``sine_0040dHz.csv`` (tenths of a Hz), or ``sine_004000cHz.csv`` when tenths collide."""
    tenths = [round(f * 10) for f in frequencies_hz]
    if len(set(tenths)) == len(tenths):
        return f"sine_{int(round(frequency_hz * 10)):04d}dHz.csv"
    return f"sine_{int(round(frequency_hz * 100)):06d}cHz.csv"


def _check_output(folder: Path, overwrite: bool) -> None:
    if folder.exists() and not folder.is_dir():
        raise InputError(f"{folder}: the output path exists and is not a folder")
    if folder.is_dir() and any(folder.iterdir()) and not overwrite:
        raise InputError(f"{folder}: the output folder is not empty (pass overwrite=True to replace it)")
    parent = folder.parent
    if parent.exists() and not parent.is_dir():
        raise InputError(f"{parent}: the output folder's parent is not a folder")


def write_synthetic_measurement(config: SyntheticMeasurementConfig, folder, *, overwrite: bool = False,
                                progress: Callable[[str], None] | None = None) -> SyntheticMeasurement:
    """Simulate and write the measurement folder ``folder`` (module docstring).

    Raises InputError for a bad output path (or a config the true model cannot carry,
    e.g. a mass the stack cannot hold) and ComputationError when a simulation fails;
    nothing is left half-written either way.
    """
    folder = Path(folder)
    _check_output(folder, overwrite)
    model = build_true_model(config)
    # one independent stream each: the static test's first, then run i's (stable when runs are appended)
    static_seed, *run_seeds = np.random.SeedSequence(int(config.seed)).spawn(len(config.runs.frequencies_hz) + 1)
    runs = []
    freqs = config.runs.frequencies_hz
    for i, f in enumerate(freqs):
        rng = np.random.default_rng(run_seeds[i])
        base = shaker_motion(float(f), config, rng)
        sim = simulate_run(model, base, config.runs.settle_s, config.runs.record_s, config.sample_rate_hz,
                           config.accuracy)
        columns, clean = sensor_readings(sim, config, rng)
        runs.append(SyntheticRun(run_file_name(f, freqs), float(f), columns, clean, sim, base.components))
        if progress is not None:
            progress(f"run {i + 1}/{len(freqs)}: {f:g} Hz, {sim.steps} integrator steps")
    static = None
    if config.static_test is not None:
        static = static_test(model, config.static_test, np.random.default_rng(static_seed))
        if progress is not None:
            progress(f"static test: {static[0].size} points")
    meta = _meta(config, runs, static is not None)
    truth = _truth(config, model, runs)
    _write_atomically(folder, overwrite, meta, truth, runs, static)
    if progress is not None:
        progress(f"wrote {folder}")
    return SyntheticMeasurement(folder, tuple(runs), static, truth, model, config)


def _meta(config, runs, has_static) -> dict:
    meta = {"format": FORMAT,
            "description": config.description or "synthetic measurement (qzs_drake.analyses.synthetic); "
                                                 "truth.json holds the true model",
            "sample_rate_hz": config.sample_rate_hz}
    meta.update(config.declared.meta_entries())
    meta["runs"] = [{"file": r.file, "excitation": {"kind": "sine", "frequency_hz": r.frequency_hz,
                                                    "amplitude_mm_pk_pk": config.runs.amplitude_mm_pk_pk}}
                    for r in runs]
    if has_static:
        meta["static_test"] = {"file": "static.csv", "note": "synthetic: loading then unloading"}
    return meta


def _truth(config, model, runs) -> dict:
    return {"format": TRUTH_FORMAT,
            "generator": "qzs_drake.analyses.synthetic (the project's own Drake diagrams: not an independent truth)",
            "effects": [e.as_dict() for e in config.effects],
            "true_model": truth_entries(model),
            "runs": [{"file": r.file, "frequency_hz": r.frequency_hz,
                      "base_motion_components": [{"amplitude_mm": a * 1e3, "frequency_hz": f, "phase_rad": p}
                                                 for a, f, p in r.base_components],
                      "integrator_steps": r.simulated.steps} for r in runs],
            "config": config.as_dict()}


def truth_entries(model: RigModel) -> dict:
    """truth.json's ``true_model`` (file units): the mass, gravity, the spring in meta.json's keys,
    ``elements`` (every element of the true RigModel, its ``qzs-model/1`` object), the mass
    channel's ``sensor_delay_s`` and each channel's ``sensor_gain``."""
    out = {"mass_kg": model.mass_kg, "gravity_m_s2": model.gravity_m_s2}
    out.update(spring_entries(spring_of(model)))
    out["elements"] = [e.to_document() for e in model.elements]
    out["sensor_delay_s"] = max((s.delay_s for s in model.sensors if s.node == BODY), default=0.0)
    out["sensor_gain"] = {node: next((s.gain for s in model.sensors if s.node == node), 1.0) for node in CHANNELS}
    return out


def _write_atomically(folder: Path, overwrite, meta, truth, runs, static) -> None:
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name}.tmp-", dir=folder.parent))
    except OSError as exc:
        raise InputError(f"{folder}: cannot create the output folder: {exc}") from None
    try:
        for run in runs:
            names = [c for c in ("time_s", "base_acc_m_s2", "mass_acc_m_s2", "base_disp_mm", "mass_disp_mm")
                     if c in run.columns]
            data = np.column_stack([run.columns[c] for c in names])
            np.savetxt(tmp / run.file, data, delimiter=",", header=",".join(names), comments="",
                       fmt=[TIME_FORMAT] + [COLUMN_FORMAT] * (len(names) - 1))
        if static is not None:
            np.savetxt(tmp / "static.csv", np.column_stack(static[:2]), delimiter=",",
                       header="deflection_mm,force_n", comments="", fmt=COLUMN_FORMAT)
        (tmp / "meta.json").write_text(json.dumps(meta, indent=2) + "\n")
        (tmp / "truth.json").write_text(json.dumps(truth, indent=2) + "\n")
        old = None
        if folder.exists():
            _check_output(folder, overwrite)  # again: it may have changed while we simulated
            old = Path(tempfile.mkdtemp(prefix=f".{folder.name}.old-", dir=folder.parent))
            os.replace(folder, old / folder.name)
        try:
            os.replace(tmp, folder)
        except OSError:
            if old is not None:
                os.replace(old / folder.name, folder)
            raise
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise InputError(f"{folder}: cannot write the measurement: {exc}") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise

