"""Cited TOML flyer data: load by name (files shipped in flapdyn/data/flyers) or by path.

A value is either a plain literal or a table ``{ value = ..., source = "key", note = "..." }``;
``{ unknown = true, note = "..." }`` marks a number the source does not give. ``source`` names
an entry of the file's ``[sources]`` table. ``extends = "other"`` starts from another flyer
file and overrides what this one sets. All numbers are SI except keys ending in ``_deg``.
See docs/flyer-files.md for the full schema.
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from flapdyn.errors import InputError
from flapdyn.models import flyer_schema as schema
from flapdyn.models.body import Body
from flapdyn.models.flight import FlightCondition
from flapdyn.models.flyer import DEFAULT_TRIM_VARIABLES, AeroSetup, AnalysisDefaults, Environment, Flyer
from flapdyn.models.flyer_schema import LEGACY_AERO, Unknown  # noqa: F401 (Unknown: a public name here too)
from flapdyn.models.kinematics import (FourierElevation, FourierPitch, FourierStroke, HarmonicStroke, Kinematics,
                                       PiecewisePitch, TriangularStroke)
from flapdyn.models.wing import Elliptic, EllingtonBeta, Tabulated, Triangular, Wing

# The keys, types, bounds and defaults are the schema's (models/flyer_schema.py).
TABLES = {t for t in schema.TABLES if t} | set(schema.FREE_TABLES)
TABLE_VALUED = {s.key for s in schema.SPECS if s.kind == schema.TABLE}   # fields whose value is itself a table


@dataclass(frozen=True)
class FlyerFile:
    """The parsed, merged data of one flyer file: values by dotted key and their citations.

    Attributes
    ----------
    name : str
        Flyer name (the file's ``name``, else its stem).
    values : dict
        Dotted key (e.g. ``"kinematics.frequency"``) -> value, as written in the file (SI, except
        keys ending in ``_deg``), merged over the files it ``extends``.
    sources : dict
        Citation key -> reference text (the ``[sources]`` tables).
    citations : dict
        Dotted key -> ``{"source": key, "note": text}`` (and ``"unknown": True`` for a value the
        source does not give) for each cited value.
    origin : str
        Path of the file that was read.
    """

    name: str
    values: dict
    sources: dict
    citations: dict
    origin: str


def data_dir() -> Path:
    """Folder of the flyer files shipped with flapdyn (``flapdyn/data/flyers``).

    Returns
    -------
    pathlib.Path
        The folder.
    """
    return Path(str(resources.files("flapdyn") / "data" / "flyers"))


def list_species() -> list[dict]:
    """Name, species, description and path of every shipped flyer file.

    Returns
    -------
    list of dict
        One dict per file with keys ``name``, ``species``, ``description`` and ``path``, sorted by
        file name.
    """
    out = []
    for path in sorted(data_dir().glob("*.toml")):
        raw = read_flyer_file(path.stem)
        out.append({"name": raw.name, "species": raw.values.get("species", ""),
                    "description": raw.values.get("description", ""), "path": str(path)})
    return out


def _resolve(name_or_path: str) -> Path:
    text = str(name_or_path)
    p = Path(text)
    if text.endswith(".toml") or p.suffix or "/" in text:
        if p.is_dir():
            raise InputError("flyer", text, "a directory, not a flyer file")
        if not p.is_file():
            raise InputError("flyer", text, "no such TOML file")
        return p
    candidate = data_dir() / f"{text}.toml"
    if not candidate.is_file():
        if p.is_dir():
            raise InputError("flyer", text, "a directory, not a flyer file")
        names = ", ".join(sorted(x.stem for x in data_dir().glob("*.toml")))
        raise InputError("flyer", text, f"unknown species; known: {names} (or give a path to a .toml file)")
    return candidate


def _parse(path: Path) -> dict:
    try:
        data = path.read_bytes()
    except IsADirectoryError:
        raise InputError("flyer file", str(path), "a directory, not a flyer file") from None
    except OSError as exc:
        raise InputError("flyer file", str(path), f"cannot be read ({exc.strerror})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:   # tomllib would raise it with a traceback
        line = data.count(b"\n", 0, exc.start) + 1
        raise InputError("flyer file", str(path), f"not UTF-8 text (byte 0x{data[exc.start]:02x} at position "
                         f"{exc.start}, line {line}); save it as UTF-8") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError("flyer file", str(path), f"malformed TOML ({exc})") from None


def read_flyer_file(name_or_path: str, _seen: tuple = ()) -> FlyerFile:
    """Parse a flyer file (following ``extends``) into flat dotted keys with citations.

    Parameters
    ----------
    name_or_path : str or path-like
        A shipped flyer's name (see :func:`list_species`) or the path of a TOML file.

    Returns
    -------
    FlyerFile
        The merged values and citations (not yet validated against the schema).

    Raises
    ------
    InputError
        If the file is unknown, unreadable, not UTF-8 or malformed TOML, has an unknown key or a bad
        cited-value table, names a source it does not define, or its ``extends`` chain is circular.
    """
    path = _resolve(name_or_path)
    if str(path.resolve()) in _seen:
        raise InputError("extends", str(name_or_path), "circular extends chain")
    raw = _parse(path)
    base_values, base_sources, base_cites = {}, {}, {}
    parent = raw.get("extends")
    if parent is not None:
        if not isinstance(parent, str):
            raise InputError("extends", parent, "must be the name or path of another flyer file")
        target = str(path.parent / parent) if parent.endswith(".toml") else parent
        try:
            base = read_flyer_file(target, _seen + (str(path.resolve()),))
        except InputError as exc:
            if exc.field != "flyer":
                raise
            raise InputError("extends", parent, f"in {path.name}: {exc.allowed}") from None
        base_values, base_sources, base_cites = dict(base.values), dict(base.sources), dict(base.citations)
    values, sources, cites = _flatten(raw, path, inherited_sources=base_sources)
    base_values.update(values)
    base_sources.update(sources)
    base_cites.update(cites)
    base_values.pop("extends", None)
    name = str(values.get("name", path.stem))      # a child file is named by itself, not its parent
    return FlyerFile(name=name, values=base_values, sources=base_sources, citations=base_cites, origin=str(path))


def _flatten(raw: dict, path: Path, inherited_sources: dict | None = None):
    values, cites = {}, {}
    sources = raw.get("sources", {})
    if not isinstance(sources, dict) or not all(isinstance(v, str) for v in sources.values()):
        raise InputError("sources", sources, "must be a table of key = \"citation\" strings")

    def walk(table: dict, prefix: str):
        allowed = schema.table_keys(prefix)
        for key, val in table.items():
            dotted = f"{prefix}.{key}" if prefix else key
            if prefix == "" and key in ("sources",):
                continue
            if prefix == "" and key == "reported":
                if not isinstance(val, dict):
                    raise InputError("reported", val, "must be a table")
                for rk, rv in val.items():
                    v, cite = _leaf(f"reported.{rk}", rv)
                    values[f"reported.{rk}"] = v
                    cites[f"reported.{rk}"] = cite
                continue
            if isinstance(val, dict) and dotted in TABLES and dotted not in TABLE_VALUED \
                    and "value" not in val and "unknown" not in val:
                walk(val, dotted)
                continue
            if prefix == "aero" and isinstance(val, dict) and not {"value", "unknown"} & set(val):
                model_table(val, dotted)    # [aero.<model>]: that load model's parameters (the model checks them)
                continue
            if prefix == "aero" and dotted in LEGACY_AERO:
                dotted = LEGACY_AERO[dotted]
                given_twice(dotted, val)
                values[dotted], cites[dotted] = _leaf(dotted, val)
                continue
            if allowed is None or key not in allowed:
                subtables = sorted(t for t in TABLES if t.rpartition(".")[0] == prefix)
                listed = ", ".join(sorted(allowed or ()) + [f"[{t}]" for t in subtables])
                raise InputError(dotted, _peek(val), f"unknown key in {path.name}; allowed here: {listed}")
            v, cite = _leaf(dotted, val)
            values[dotted] = v
            cites[dotted] = cite

    def given_twice(dotted: str, val):
        if dotted in values:
            raise InputError(dotted, _peek(val), f"given twice in {path.name}: as [aero] {dotted.split('.')[-1]} (the "
                             f"older spelling) and in [aero.{dotted.split('.')[1]}]; keep one")

    def model_table(table: dict, prefix: str):
        if not prefix.split(".")[1].isidentifier():
            raise InputError(prefix, "{...}", "a load-model table is named [aero.<model>] after a model (flapdyn loads)")
        for key, val in table.items():
            dotted = f"{prefix}.{key}"
            if isinstance(val, dict) and not {"value", "unknown"} & set(val):
                raise InputError(dotted, "{...}", "load-model parameters are numbers or cited value tables")
            given_twice(dotted, val)
            values[dotted], cites[dotted] = _leaf(dotted, val)

    walk(raw, "")
    if "schema" in values:
        schema.check_field("schema", values["schema"])
    for dotted, cite in cites.items():
        src = cite.get("source")
        if src is not None and src not in sources and src not in (inherited_sources or {}):
            raise InputError(f"{dotted}.source", src,
                             f"names no entry of [sources] in {path.name} or in the files it extends")
    return values, sources, cites


def _peek(val):
    return "{...}" if isinstance(val, dict) else val


def _leaf(dotted: str, val):
    if isinstance(val, dict) and dotted in TABLE_VALUED and not ({"value", "unknown"} & set(val)):
        return val, {}
    if isinstance(val, dict):
        extra = set(val) - {"value", "source", "note", "unknown"}
        if extra:
            key = sorted(extra)[0]
            hint = " (values are SI; keys ending in _deg are degrees)" if key == "unit" else ""
            raise InputError(f"{dotted}.{key}", val[key],
                             f"a cited value table allows only value, source, note, unknown{hint}")
        if val.get("unknown") is True:
            return Unknown(str(val.get("note", ""))), {"source": val.get("source"), "note": val.get("note", ""),
                                                       "unknown": True}
        if "value" not in val:
            raise InputError(dotted, val, "a cited value table needs 'value' (or 'unknown = true')")
        return val["value"], {"source": val.get("source"), "note": val.get("note", "")}
    return val, {}


def load_flyer(name_or_path: str = "hawkmoth", overrides: dict | None = None) -> Flyer:
    """Build a Flyer from a shipped name or a TOML path.

    Parameters
    ----------
    name_or_path : str or path-like
        A shipped flyer's name (:func:`list_species`; default ``"hawkmoth"``) or the path of a
        TOML flyer file (docs/flyer-files.md).
    overrides : dict, optional
        Dotted key (e.g. ``"kinematics.frequency"``) -> value, applied before validation; values
        in the file's units (SI, degrees for keys ending in ``_deg``).

    Returns
    -------
    Flyer
        The validated flyer, SI units and radians inside; ``Flyer.sources`` records the file, its
        references and which values were overridden.

    Raises
    ------
    InputError
        If the file cannot be read or parsed, an override is not a flyer field, or a value fails
        the schema (unknown key, type, range, required field).

    Examples
    --------
    >>> import flapdyn
    >>> moth = flapdyn.load_flyer("hawkmoth", overrides={"kinematics.frequency": 26.0})
    >>> moth.kinematics.frequency
    26.0
    """
    data = read_flyer_file(name_or_path)
    return build_flyer(data.name, with_overrides(data.values, overrides), data)


def with_overrides(values: dict, overrides: dict | None) -> dict:
    """A copy of the flat dotted ``values`` with ``overrides`` applied.

    Parameters
    ----------
    values : dict
        Dotted key -> value, as in :attr:`FlyerFile.values`.
    overrides : dict or None
        Dotted key -> new value; each key must be a field of the schema or a load-model
        parameter ``aero.<model>.<parameter>``.

    Returns
    -------
    dict
        The new values (a deep copy; ``values`` is unchanged).

    Raises
    ------
    InputError
        If a key is not a flyer field that can be overridden.
    """
    values = copy.deepcopy(values)
    for key, val in (overrides or {}).items():
        key = LEGACY_AERO.get(key, key)
        if key not in schema.FIELDS and not schema.is_model_parameter(key):
            raise InputError(key, val, "not a flyer field that can be overridden")
        values[key] = val
    return values


def build_flyer(name: str, values: dict, data: FlyerFile | None = None) -> Flyer:
    """Validate flat dotted values against the schema and construct the Flyer.

    The checks are flyer_schema.validate_values: unknown values, types, ranges, required fields.

    Parameters
    ----------
    name : str
        Flyer name.
    values : dict
        Dotted key -> value (SI, degrees for keys ending in ``_deg``).
    data : FlyerFile, optional
        The file the values came from; its references and citations go into ``Flyer.sources``
        (values that differ from the file's are marked as overrides).

    Returns
    -------
    Flyer
        The validated flyer.

    Raises
    ------
    InputError
        If a value fails the schema.
    """
    v = schema.validate_values(values)
    sources = {}
    if data is not None:                # a value set over the file's (an override) loses the file's citation
        citations = {k: ({"override": True} if k in values and values[k] != data.values.get(k) else c)
                     for k, c in data.citations.items()}
        citations.update({k: {"override": True} for k in values if k not in data.values})
        sources = {"file": data.origin, "references": data.sources, "citations": citations}
    trim = v["analysis.trim"]
    trim_for = v["analysis.trim_for"]
    if trim_for is None:
        trim_for = DEFAULT_TRIM_VARIABLES[trim]
    elif isinstance(trim_for, str):
        trim_for = [trim_for]
    return Flyer(name=name, wing=_build_wing(v), body=_build_body(v), kinematics=_build_kinematics(v),
                 environment=Environment(air_density=v["environment.air_density"], gravity=v["environment.gravity"]),
                 aero=_build_aero(v), flight=_build_flight(v), defaults=AnalysisDefaults(trim=trim, trim_for=tuple(trim_for)),
                 description=v["description"], sources=sources)


def _build_body(v: dict) -> Body:
    return Body(mass=v["body.mass"], pitch_inertia=v["body.pitch_inertia"], hinge_offset=v["body.hinge_offset"],
                hinge_chord_fraction=v["body.hinge_chord_fraction"])


def _build_flight(v: dict) -> FlightCondition:
    return FlightCondition(speed=v["flight.speed"], climb_angle=math.radians(v["flight.climb_angle_deg"]),
                           body_angle=math.radians(v["flight.body_angle_deg"]),
                           stroke_plane_angle=math.radians(v["flight.stroke_plane_deg"]))


def _build_aero(v: dict) -> AeroSetup:
    """[aero] model and the [aero.<model>] parameter tables (numbers; the model checks names and
    ranges when it is built, aero.registry.load_model)."""
    tables: dict = {}
    for key, value in v.items():
        if key.startswith("aero.") and schema.is_model_parameter(key):
            _, model, parameter = key.split(".")
            tables.setdefault(model, {})[parameter] = value
    return AeroSetup(model=v["aero.model"], parameters=tables)


def _build_wing(v: dict) -> Wing:
    length, area = v["wing.length"], v["wing.area"]
    if area is None:
        area = v["wing.mean_chord"] * length
    law_name = v["wing.chord_law"]
    if law_name == "beta":
        law = EllingtonBeta(r1=v["wing.r1"], r2=v["wing.r2"])
    elif law_name == "elliptic":
        law = Elliptic()
    elif law_name == "triangular":
        law = Triangular()
    else:
        table = v["wing.chord_table"]
        law = Tabulated(r_hat=tuple(table["r_hat"]), chord_m=tuple(table["chord"]))
    return Wing(length=length, area=area, chord_law=law, lift_slope_2d=v["wing.lift_slope_2d"],
                lift_slope_override=v["wing.lift_slope"])


def _build_kinematics(v: dict) -> Kinematics:
    amplitude = v["kinematics.stroke.amplitude_deg"]
    offset_deg, phase_deg = v["kinematics.stroke.offset_deg"], v["kinematics.stroke.phase_deg"]
    if v["kinematics.stroke.waveform"] == "fourier":
        stroke = FourierStroke.from_series(v["kinematics.stroke.cos_deg"], v["kinematics.stroke.sin_deg"],
                                           offset_deg, phase_deg)
        if amplitude is not None:
            stroke = stroke.with_amplitude(math.radians(amplitude))
    else:
        cls = HarmonicStroke if v["kinematics.stroke.waveform"] == "harmonic" else TriangularStroke
        stroke = cls(amplitude=math.radians(amplitude), offset=math.radians(offset_deg), phase=math.radians(phase_deg))
    if v["kinematics.pitch.law"] == "piecewise":
        down = v["kinematics.pitch.downstroke_deg"]
        up = v["kinematics.pitch.upstroke_deg"]
        pitch = PiecewisePitch(math.radians(down), math.radians(down if up is None else up),
                               v["kinematics.pitch.rotation_fraction"])
    else:
        pitch = FourierPitch(mean=math.radians(v["kinematics.pitch.mean_deg"]),
                             cos_coeffs=tuple(math.radians(x) for x in v["kinematics.pitch.cos_deg"]),
                             sin_coeffs=tuple(math.radians(x) for x in v["kinematics.pitch.sin_deg"]),
                             phase=math.radians(v["kinematics.pitch.phase_deg"]))
    return Kinematics(frequency=v["kinematics.frequency"], stroke=stroke, pitch=pitch, elevation=_build_elevation(v))


def _build_elevation(v: dict) -> FourierElevation | None:
    """The [kinematics.elevation] law, or None (no elevation) when its mean and coefficients are all zero."""
    mean, a, b = (v[f"kinematics.elevation.{k}"] for k in ("mean_deg", "cos_deg", "sin_deg"))
    if mean == 0.0 and not any(a) and not any(b):
        return None
    return FourierElevation(mean=math.radians(mean), cos_coeffs=tuple(math.radians(x) for x in a),
                            sin_coeffs=tuple(math.radians(x) for x in b),
                            phase=math.radians(v["kinematics.elevation.phase_deg"]))
