"""The typed configuration of a synthetic measurement, and its JSON form.

Every section is a frozen dataclass whose numbers carry their unit in their name and are
checked on construction; :meth:`SyntheticMeasurementConfig.from_dict` (or
:func:`load_config` for a file) reads the JSON form, refusing unknown keys, and every
refusal is an :class:`~qzs_drake.errors.InputError` (``ParameterError``) that names the
key and the bound.  Example (JSON)::

    {"model": {"parameters": "seed-000"},
     "effects": [{"effect": "coulomb_friction", "parameters": {"force_n": 1.0}}],
     "runs": {"frequencies_hz": [4, 6, 9], "amplitude_mm_pk_pk": 0.5, "record_s": 2, "settle_s": 2},
     "sample_rate_hz": 1000,
     "sensors": {"channels": "acceleration", "acc_noise_rms_m_s2": 0.004},
     "hum": {"frequency_hz": 50, "acc_amplitude_m_s2": 0.01, "harmonic_fractions": [0.3]},
     "shaker": {"second_harmonic_fraction": 0.05, "third_harmonic_fraction": 0.03, "gain_error": 0.02},
     "static_test": {"points_per_branch": 24, "noise_rms_n": 0.3},
     "seed": 1}
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from qzs_drake.analyses.synthetic.declared import DeclaredModel
from qzs_drake.analyses.synthetic.effects import Effect, effect_from_dict
from qzs_drake.params.loading import ParameterError, check_bounds, check_keys, read_json

CHANNEL_SETS = ("acceleration", "displacement", "both")


def _bounded(default, low=None, high=None, low_inclusive=True, high_inclusive=True, optional=False):
    """A dataclass field with bounds, checked by :func:`_check_fields`."""
    return field(default=default, metadata={"low": low, "high": high, "low_inclusive": low_inclusive,
                                            "high_inclusive": high_inclusive, "optional": optional})


def _check_fields(obj, section: str) -> None:
    for f in dataclasses.fields(obj):
        if "low" not in f.metadata:
            continue
        value = getattr(obj, f.name)
        if value is None and f.metadata["optional"]:
            continue
        if isinstance(value, bool):
            raise ParameterError(f"{section}.{f.name}: expected a number, got {value!r}")
        check_bounds(value, f"{section}.{f.name}", low=f.metadata["low"], high=f.metadata["high"],
                     low_inclusive=f.metadata["low_inclusive"], high_inclusive=f.metadata["high_inclusive"])


def _section(cls, obj, where: str, tuples=()):
    """Build dataclass ``cls`` from a JSON object, refusing unknown keys."""
    if obj is None:
        return None
    names = [f.name for f in dataclasses.fields(cls)]
    check_keys(obj, where, optional=names)
    values = dict(obj)
    for name in tuples:
        if name in values:
            if not isinstance(values[name], (list, tuple)):
                raise ParameterError(f"{where}.{name}: expected a list, got {values[name]!r}")
            values[name] = tuple(values[name])
    return cls(**values)


@dataclass(frozen=True)
class RunPlan:
    """Stepped-sine runs: one run file per frequency (Hz), each commanded at
    ``amplitude_mm_pk_pk``; ``settle_s`` simulated before the ``record_s`` recorded."""

    frequencies_hz: tuple = (4.0, 6.0, 9.0, 13.0, 18.0, 26.0)
    amplitude_mm_pk_pk: float = _bounded(0.2, low=0.0, high=100.0, low_inclusive=False)
    record_s: float = _bounded(2.0, low=0.0, high=3600.0, low_inclusive=False)
    settle_s: float = _bounded(2.0, low=0.0, high=3600.0)

    def __post_init__(self):
        _check_fields(self, "runs")
        if not isinstance(self.frequencies_hz, tuple):
            raise ParameterError(f"runs.frequencies_hz: expected a tuple of numbers, got {self.frequencies_hz!r}")
        for i, f in enumerate(self.frequencies_hz):
            check_bounds(f, f"runs.frequencies_hz[{i}]", low=0.0, high=1e4)
        if len(set(self.frequencies_hz)) != len(self.frequencies_hz):
            raise ParameterError(f"runs.frequencies_hz: every frequency once, got {list(self.frequencies_hz)}")


@dataclass(frozen=True)
class SensorSpec:
    """Which channels the files hold, and their white noise (rms) and constant offsets.

    ``channels``: "acceleration" (``base_acc_m_s2``, ``mass_acc_m_s2``), "displacement"
    (``base_disp_mm``, ``mass_disp_mm``) or "both".  Displacement channels read the
    position from the unloaded configuration plus ``*_disp_offset_mm`` (any constant).
    """

    channels: str = "acceleration"
    acc_noise_rms_m_s2: float = _bounded(0.0, low=0.0, high=100.0)
    disp_noise_rms_mm: float = _bounded(0.0, low=0.0, high=10.0)
    base_disp_offset_mm: float = _bounded(0.0, low=-500.0, high=500.0)
    mass_disp_offset_mm: float = _bounded(0.0, low=-500.0, high=500.0)

    def __post_init__(self):
        _check_fields(self, "sensors")
        if self.channels not in CHANNEL_SETS:
            raise ParameterError(f"sensors.channels: must be one of {list(CHANNEL_SETS)}, got {self.channels!r}")

    @property
    def acceleration(self) -> bool:
        return self.channels in ("acceleration", "both")

    @property
    def displacement(self) -> bool:
        return self.channels in ("displacement", "both")


@dataclass(frozen=True)
class HumSpec:
    """Mains hum on every channel: a sine at ``frequency_hz`` (50 or 60 Hz grids; any
    frequency is accepted) of 0-pk amplitude ``acc_amplitude_m_s2`` on acceleration and
    ``disp_amplitude_mm`` on displacement channels, plus harmonics 2, 3, ... of
    ``harmonic_fractions`` times that amplitude.  Phases random per channel (seeded)."""

    frequency_hz: float = _bounded(50.0, low=0.0, high=1e5, low_inclusive=False)
    acc_amplitude_m_s2: float = _bounded(0.0, low=0.0, high=100.0)
    disp_amplitude_mm: float = _bounded(0.0, low=0.0, high=10.0)
    harmonic_fractions: tuple = ()

    def __post_init__(self):
        _check_fields(self, "hum")
        for i, h in enumerate(self.harmonic_fractions):
            check_bounds(h, f"hum.harmonic_fractions[{i}]", low=0.0, low_inclusive=True, high=10.0)

    def lines(self):
        """(frequency Hz, relative amplitude) of every hum line."""
        return [(self.frequency_hz, 1.0)] + [(self.frequency_hz * (k + 2), h)
                                             for k, h in enumerate(self.harmonic_fractions)]


@dataclass(frozen=True)
class DriftSpec:
    """Linear sensor drift of each channel (reading units per second), from the record's start."""

    base_acc_m_s2_per_s: float = _bounded(0.0, low=-100.0, high=100.0)
    mass_acc_m_s2_per_s: float = _bounded(0.0, low=-100.0, high=100.0)
    base_disp_mm_per_s: float = _bounded(0.0, low=-100.0, high=100.0)
    mass_disp_mm_per_s: float = _bounded(0.0, low=-100.0, high=100.0)

    def __post_init__(self):
        _check_fields(self, "drift")


@dataclass(frozen=True)
class ShakerSpec:
    """How the shaker disobeys the command.

    The fundamental's amplitude is the command times (1 + ``gain_error`` + ``gain_error_rms``
    * N(0, 1)), drawn per run; the 2nd and 3rd harmonics of the base motion have
    ``second_harmonic_fraction`` / ``third_harmonic_fraction`` of the fundamental's
    ACCELERATION amplitude (displacement amplitude fraction / k^2).  Phases: the
    fundamental's random per run; the harmonics' random (seeded) if
    ``random_harmonic_phases``, else zero.
    """

    gain_error: float = _bounded(0.0, low=-0.9, high=10.0)
    gain_error_rms: float = _bounded(0.0, low=0.0, high=0.5)
    second_harmonic_fraction: float = _bounded(0.0, low=0.0, high=1.0)
    third_harmonic_fraction: float = _bounded(0.0, low=0.0, high=1.0)
    random_harmonic_phases: bool = True

    def __post_init__(self):
        _check_fields(self, "shaker")


@dataclass(frozen=True)
class StaticTestSpec:
    """A quasi-static test of the spring: loading from 0 to ``max_deflection_mm`` and back,
    ``cycles`` times, ``points_per_branch`` points each way (None: past flat, 1.25 x the
    stack's summed cone heights; for a linear spring 2 x the static deflection), force
    noise ``noise_rms_n`` (N rms) and a deflection zero ``zero_offset_mm`` (the rig's)."""

    max_deflection_mm: float | None = _bounded(None, low=0.0, high=500.0, low_inclusive=False, optional=True)
    points_per_branch: int = _bounded(24, low=3, high=100000)
    cycles: int = _bounded(1, low=1, high=100)
    noise_rms_n: float = _bounded(0.0, low=0.0, high=1e5)
    zero_offset_mm: float = _bounded(0.0, low=-500.0, high=500.0)

    def __post_init__(self):
        _check_fields(self, "static_test")
        for name in ("points_per_branch", "cycles"):
            if int(getattr(self, name)) != getattr(self, name):
                raise ParameterError(f"static_test.{name}: must be an integer, got {getattr(self, name)!r}")


@dataclass(frozen=True)
class SyntheticMeasurementConfig:
    """Everything a synthetic measurement is made of (see the module docstring).

    ``declared``: the model meta.json declares (a ``DeclaredModel`` holding its RigModel);
    ``effects``: what the truth adds (``qzs_drake.analyses.synthetic.effects``: each a change
    of the RigModel); ``runs``, ``sample_rate_hz`` (Hz),
    ``sensors``, ``hum`` (None: none), ``drift``, ``shaker``, ``static_test`` (None:
    none); ``seed`` makes every random draw reproducible; ``accuracy``: the Drake
    integrator's target accuracy (RK5, ``diagrams.simulation``).
    """

    declared: DeclaredModel
    effects: tuple = ()
    runs: RunPlan = field(default_factory=RunPlan)
    sample_rate_hz: float = _bounded(1000.0, low=0.0, high=1e6, low_inclusive=False)
    sensors: SensorSpec = field(default_factory=SensorSpec)
    hum: HumSpec | None = None
    drift: DriftSpec = field(default_factory=DriftSpec)
    shaker: ShakerSpec = field(default_factory=ShakerSpec)
    static_test: StaticTestSpec | None = None
    seed: int = _bounded(0, low=0, high=2 ** 63)
    accuracy: float = _bounded(1e-7, low=0.0, high=1e-3, low_inclusive=False)
    description: str = ""

    def __post_init__(self):
        _check_fields(self, "config")
        if int(self.seed) != self.seed:
            raise ParameterError(f"config.seed: must be an integer, got {self.seed!r}")
        if not isinstance(self.declared, DeclaredModel):
            raise ParameterError(f"config.declared: expected a DeclaredModel (DeclaredModel.build or from_dict builds "
                                 f"it), got {type(self.declared).__name__}")
        if not all(isinstance(e, Effect) for e in self.effects):
            raise ParameterError("config.effects: expected Effect objects (effect_from_dict builds them)")
        nyquist = 0.5 * self.sample_rate_hz
        for i, f in enumerate(self.runs.frequencies_hz):
            if f * self.runs.record_s < 1.0:
                raise ParameterError(f"runs.record_s: {self.runs.record_s:g} s is less than one period of "
                                     f"runs.frequencies_hz[{i}] = {f:g} Hz")
            if 3.0 * f >= nyquist:
                raise ParameterError(f"runs.frequencies_hz[{i}]: {f:g} Hz; its 3rd harmonic must stay below "
                                     f"the Nyquist frequency {nyquist:g} Hz (sample_rate_hz / 2)")
        if self.hum is not None:
            top = max(f for f, _ in self.hum.lines())
            if top >= nyquist:
                raise ParameterError(f"hum: its highest line ({top:g} Hz) must stay below the Nyquist "
                                     f"frequency {nyquist:g} Hz")
        if self.runs.record_s * self.sample_rate_hz < 16:
            raise ParameterError(f"runs.record_s: {self.runs.record_s:g} s at {self.sample_rate_hz:g} Hz gives "
                                 "fewer than 16 samples")
        if not self.runs.frequencies_hz and self.static_test is None:
            raise ParameterError("runs.frequencies_hz: no runs and no static_test: nothing to write")

    @classmethod
    def from_dict(cls, obj: dict, where: str = "config") -> "SyntheticMeasurementConfig":
        check_keys(obj, where, required=("model",),
                   optional=("effects", "runs", "sample_rate_hz", "sensors", "hum", "drift", "shaker",
                             "static_test", "seed", "accuracy", "description"))
        try:
            return cls._from_checked_dict(obj, where)
        except ParameterError as exc:
            if str(exc).startswith(where):
                raise
            raise ParameterError(f"{where}: {exc}") from None

    @classmethod
    def _from_checked_dict(cls, obj: dict, where: str) -> "SyntheticMeasurementConfig":
        effects = obj.get("effects", [])
        if not isinstance(effects, list):
            raise ParameterError(f"{where}.effects: expected a list of {{'effect': NAME, 'parameters': {{}}}}")
        kwargs = {
            "declared": DeclaredModel.from_dict(obj["model"], f"{where}.model"),
            "effects": tuple(effect_from_dict(e, f"{where}.effects[{i}]") for i, e in enumerate(effects)),
            "runs": _section(RunPlan, obj.get("runs", {}), f"{where}.runs", ("frequencies_hz",)),
            "sensors": _section(SensorSpec, obj.get("sensors", {}), f"{where}.sensors"),
            "hum": _section(HumSpec, obj.get("hum"), f"{where}.hum", ("harmonic_fractions",)),
            "drift": _section(DriftSpec, obj.get("drift", {}), f"{where}.drift"),
            "shaker": _section(ShakerSpec, obj.get("shaker", {}), f"{where}.shaker"),
            "static_test": _section(StaticTestSpec, obj.get("static_test"), f"{where}.static_test"),
        }
        for key in ("sample_rate_hz", "seed", "accuracy", "description"):
            if key in obj:
                kwargs[key] = obj[key]
        return cls(**kwargs)

    def as_dict(self) -> dict:
        """The JSON form (as ``from_dict`` reads it, the model as meta.json's keys)."""
        out = {"model": self.declared.meta_entries(),
               "effects": [e.as_dict() for e in self.effects]}
        for name in ("runs", "sensors", "hum", "drift", "shaker", "static_test"):
            value = getattr(self, name)
            out[name] = None if value is None else dataclasses.asdict(value)
        out.update(sample_rate_hz=self.sample_rate_hz, seed=self.seed, accuracy=self.accuracy,
                   description=self.description)
        return out


def load_config(path) -> SyntheticMeasurementConfig:
    """Read a JSON configuration file (errors name the file and the key)."""
    return SyntheticMeasurementConfig.from_dict(read_json(path), where=str(Path(path)))
