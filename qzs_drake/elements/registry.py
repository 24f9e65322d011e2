"""The registry of elements and sensor terms: one class per file in ``qzs_drake/elements/``.

Every module of the package is imported once, on the first lookup, and each class it
defines with :func:`register` (elements) or :func:`register_sensor_term` is found here by
its ``TYPE``.  Adding an element is one new file in ``qzs_drake/elements/``: no list to
edit, no switch elsewhere.
"""

from __future__ import annotations

import importlib
import pkgutil

from qzs_drake.checks import ParameterError
from qzs_drake.elements.base import check_document_keys  # noqa: F401  (the element documents' key check)

ELEMENTS: dict = {}
SENSOR_TERMS: dict = {}
_DISCOVERED = False
_NOT_ELEMENT_MODULES = {"base", "registry"}


def register(cls):
    """Class decorator: an element class, found by its ``TYPE``."""
    if not cls.TYPE:
        raise TypeError(f"{cls.__name__}: an element needs a TYPE")
    if cls.TYPE in ELEMENTS and ELEMENTS[cls.TYPE] is not cls:
        raise TypeError(f"element type {cls.TYPE!r} registered twice ({ELEMENTS[cls.TYPE].__name__}, {cls.__name__})")
    ELEMENTS[cls.TYPE] = cls
    return cls


def register_sensor_term(cls):
    """Class decorator: a sensor term class, found by its ``TYPE``."""
    SENSOR_TERMS[cls.TYPE] = cls
    return cls


def discover() -> None:
    """Import every module of ``qzs_drake.elements`` (each registers its class)."""
    global _DISCOVERED
    if _DISCOVERED:
        return
    _DISCOVERED = True
    import qzs_drake.elements as package

    for info in pkgutil.iter_modules(package.__path__):
        if info.name not in _NOT_ELEMENT_MODULES and not info.name.startswith("_"):
            importlib.import_module(f"{package.__name__}.{info.name}")


def element_types() -> list:
    """Every registered element type, sorted."""
    discover()
    return sorted(ELEMENTS)


def sensor_term_types() -> list:
    discover()
    return sorted(SENSOR_TERMS)


def element_class(type_name: str, where: str = "element"):
    """The class of element type ``type_name``; ParameterError naming the known types."""
    discover()
    if not isinstance(type_name, str) or type_name not in ELEMENTS:
        raise ParameterError(f"{where}.type: unknown element type {type_name!r}; known: {sorted(ELEMENTS)}")
    return ELEMENTS[type_name]


def sensor_term_class(type_name: str, where: str = "sensor term"):
    discover()
    if not isinstance(type_name, str) or type_name not in SENSOR_TERMS:
        raise ParameterError(f"{where}.type: unknown sensor term {type_name!r}; known: {sorted(SENSOR_TERMS)}")
    return SENSOR_TERMS[type_name]


def make_element(type_name: str, name: str, between, **values_si):
    """An element of type ``type_name`` from SI values (``make_element("viscous", "damper",
    ("mass", "base"), c_n_s_per_m=50.0)``)."""
    options = {k: values_si.pop(k) for k in list(values_si) if k in element_class(type_name).OPTIONS}
    return element_class(type_name)(name, between, values_si, options)


def element_from_document(obj, where: str):
    """An element from its ``qzs-model/1`` object ``{"type": ..., "name": ..., "between": [...], ...}``."""
    if not isinstance(obj, dict):
        raise ParameterError(f"{where}: expected an element object, got {obj!r}")
    for key in ("type", "name", "between"):
        if key not in obj:
            raise ParameterError(f"{where}: missing required key {key!r}")
    return element_class(obj["type"], where).from_document(obj, where)


def sensor_term_from_document(obj, where: str):
    if not isinstance(obj, dict) or "type" not in obj:
        raise ParameterError(f"{where}: expected a sensor term object with a 'type', got {obj!r}")
    return sensor_term_class(obj["type"], where).from_document(obj, where)
