"""The public API is documented: every name of ``flapdyn.__all__`` and every public function and
class of the documented subpackages (the API reference's modules, MODULES below) has a real
numpydoc docstring -- not empty, not the signature a dataclass or NamedTuple is given
automatically -- with a one-line summary and a Parameters section that lists every parameter of
its signature (for dataclasses and NamedTuples the fields may be listed under Attributes
instead). Every public name of ``flapdyn`` resolves (the lazy ``_PUBLIC`` map points at real
objects), and every documented module imports.

Docstrings are parsed with ``numpydoc.docscrape`` (the parser of the Sphinx build; in the test
extra), with its warnings as errors.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import re
import warnings

import pytest
from numpydoc.docscrape import NumpyDocString

import flapdyn

MODULES = (
    "flapdyn.models.flyer", "flapdyn.models.kinematics", "flapdyn.models.wing", "flapdyn.models.body",
    "flapdyn.models.flight", "flapdyn.models.species", "flapdyn.models.rig",
    "flapdyn.aero.loads", "flapdyn.aero.registry", "flapdyn.aero.quasi_steady", "flapdyn.aero.unsteady",
    "flapdyn.aero.surrogate",
    "flapdyn.errors",
    "flapdyn.studies.trim", "flapdyn.studies.derivatives", "flapdyn.studies.simulation",
    "flapdyn.studies.static_stability", "flapdyn.studies.rig", "flapdyn.systems.rig",
    "flapdyn.studies.surrogate.fit", "flapdyn.studies.surrogate.design", "flapdyn.studies.surrogate.identify",
    "flapdyn.studies.surrogate.sources", "flapdyn.studies.surrogate.study", "flapdyn.studies.surrogate.runs",
    "flapdyn.studies.surrogate.table", "flapdyn.studies.surrogate.kinematic_trim",
    "flapdyn.studies.surrogate.hindwings",
    "flapdyn.experiments.markers.files", "flapdyn.experiments.markers.setup",
    "flapdyn.experiments.markers.kinematics", "flapdyn.experiments.markers.moments",
    "flapdyn.experiments.markers.report", "flapdyn.experiments.markers.synthetic",
    "flapdyn.experiments.rig.serial", "flapdyn.experiments.rig.tracker", "flapdyn.experiments.rig.log",
    "flapdyn.experiments.rig.classify",
    "flapdyn.studies.budget", "flapdyn.studies.kapitza", "flapdyn.studies.speed_stability",
    "flapdyn.studies.reduced_order",
)

RECORD_SECTIONS = ("Parameters", "Other Parameters", "Attributes")
CALL_SECTIONS = ("Parameters", "Other Parameters")


def _public_objects() -> dict:
    """'module.qualname' -> object for every name to document."""
    out = {}
    for name in flapdyn.__all__:
        obj = getattr(flapdyn, name)
        out[f"{obj.__module__}.{obj.__qualname__}"] = obj
    for module_name in MODULES:
        module = importlib.import_module(module_name)
        for name, obj in vars(module).items():
            if name.startswith("_") or not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            if getattr(obj, "__module__", None) == module_name:       # defined here, not imported
                out[f"{module_name}.{obj.__qualname__}"] = obj
    return out


OBJECTS = _public_objects()


def _is_namedtuple(obj) -> bool:
    return inspect.isclass(obj) and issubclass(obj, tuple) and hasattr(obj, "_fields")


def _is_record(obj) -> bool:
    return dataclasses.is_dataclass(obj) or _is_namedtuple(obj)


def _own_docstring(obj) -> str:
    """The object's own docstring (a class's, not its base class's), dedented."""
    doc = obj.__dict__.get("__doc__") if inspect.isclass(obj) else obj.__doc__
    return inspect.cleandoc(doc) if isinstance(doc, str) else ""


def _parse(doc: str) -> tuple[list[str], dict]:
    """(summary lines, {section: [entry names]}) of a numpydoc docstring."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")          # an unknown section title or a bad layout fails
        parsed = NumpyDocString(doc)
    return list(parsed["Summary"]), {s: [p.name for p in parsed[s]] for s in RECORD_SECTIONS}


def _listed(names: list[str]) -> set[str]:
    """Each name of 'x, y : float' and '*args' entries, without the stars."""
    return {part.strip().lstrip("*") for entry in names for part in entry.split(",") if part.strip()}


def _signature_parameters(obj) -> list[str]:
    try:
        signature = inspect.signature(obj)
    except (TypeError, ValueError):             # a builtin without a signature
        return []
    return [p for p in signature.parameters if p not in ("self", "cls") and not p.startswith("_")]


def _problems(obj) -> list[str]:
    doc = _own_docstring(obj)
    if not doc.strip():
        return ["no docstring"]
    if _is_record(obj) and re.match(rf"{re.escape(obj.__name__)}\(", doc):
        return [f"only the generated signature {doc.splitlines()[0][:60]!r}"]
    try:
        summary, sections = _parse(doc)
    except Exception as exc:                    # numpydoc's warning or parse error
        return [f"not numpydoc: {exc}"]
    problems = []
    if len(summary) != 1:
        problems.append(f"the summary is {len(summary)} lines, not one (a blank line must follow it)")
    listed = _listed([n for s in (RECORD_SECTIONS if _is_record(obj) else CALL_SECTIONS) for n in sections[s]])
    missing = [p for p in _signature_parameters(obj) if p not in listed]
    if missing:
        where = "Parameters or Attributes" if _is_record(obj) else "Parameters"
        problems.append(f"{where} does not list {', '.join(missing)}")
    return problems


@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_every_public_name_has_a_numpydoc_docstring(name):
    problems = _problems(OBJECTS[name])
    assert not problems, f"{name}: " + "; ".join(problems)


@pytest.mark.parametrize("name", sorted(flapdyn.__all__))
def test_every_public_name_of_flapdyn_resolves(name):
    """The lazy map points at a real object: ``flapdyn.NAME`` is the module attribute it names, it
    is listed by dir(flapdyn) (what help(flapdyn) shows), and ``from flapdyn import NAME`` works."""
    module, attribute = flapdyn._PUBLIC[name]
    obj = getattr(flapdyn, name)
    assert obj is getattr(importlib.import_module(module), attribute)
    assert name in dir(flapdyn)
    namespace: dict = {}
    exec(f"from flapdyn import {name}", namespace)
    assert namespace[name] is obj


def test_star_import_gives_every_public_name():
    namespace: dict = {}
    exec("from flapdyn import *", namespace)
    assert set(flapdyn.__all__) <= set(namespace)


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        flapdyn.not_a_name  # noqa: B018


@pytest.mark.parametrize("module", MODULES)
def test_every_documented_module_imports_and_has_a_docstring(module):
    assert _own_docstring(importlib.import_module(module)).strip(), f"{module} has no module docstring"


def test_entry_points_take_a_flyer_name_and_refuse_other_types():
    """``flapdyn.analyze("hawkmoth")`` reads the shipped file, as ``load_flyer`` does; a value that
    is neither a flyer, a load model nor a name is one InputError naming the field."""
    by_name = flapdyn.trim("hawkmoth", sensitivity=False)
    by_flyer = flapdyn.trim(flapdyn.load_flyer("hawkmoth"), sensitivity=False)
    assert by_name.values["alpha"] == by_flyer.values["alpha"]
    with pytest.raises(flapdyn.InputError) as err:
        flapdyn.analyze(3.0)
    assert err.value.field == "flyer" and "\n" not in str(err.value)


def test_examples_in_docstrings_run_as_written():
    """The Examples sections of the entry points print what they say (doctest)."""
    import doctest
    for name in ("flapdyn", "flapdyn.models.species", "flapdyn.aero.registry", "flapdyn.studies.trim",
                 "flapdyn.studies.derivatives"):
        result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
        assert result.failed == 0, name
        assert result.attempted > 0, name


def test_the_api_reference_page_documents_every_public_name():
    """docs/api/flapdyn.rst has one autodoc directive per name of ``flapdyn.__all__`` (the module
    pages leave these names out, docs/conf.py, so a name missing here is missing from the site)."""
    from pathlib import Path
    page = (Path(__file__).resolve().parents[1] / "docs" / "api" / "flapdyn.rst").read_text()
    documented = set(re.findall(r"^\.\. auto(?:function|class|exception):: (\w+)$", page, flags=re.M))
    assert documented == set(flapdyn.__all__)
