"""Flyers of a parameter study: one base flyer file plus, per point, values for the swept
fields, given by the dotted keys of the flyer files (``kinematics.frequency``,
``body.hinge_chord_fraction``, ``kinematics.stroke.amplitude_deg``, ...; see docs/flyer-files.md)."""

from __future__ import annotations

import dataclasses
import math

from flapdyn.errors import InputError
from flapdyn.models import flyer_schema
from flapdyn.models.flyer import Flyer
from flapdyn.aero.registry import fixed_kinematics_values
from flapdyn.models.species import build_flyer, read_flyer_file, with_overrides

# Sweep names that set several flyer fields at once (the schema's; --pitch-deg on the command line).
ALIASES = flyer_schema.ALIASES
# Swept fields that are one attribute of one part of the Flyer, in the file's units (SI), with no
# rule across fields in the schema but the pitch radius of gyration (which Flyer checks itself):
# FlyerTemplate.flyers replaces them in the base flyer instead of validating the file per point.
DIRECT_FIELDS = {"kinematics.frequency": ("kinematics", "frequency"), "body.mass": ("body", "mass"),
                 "body.pitch_inertia": ("body", "pitch_inertia"), "body.hinge_offset": ("body", "hinge_offset"),
                 "body.hinge_chord_fraction": ("body", "hinge_chord_fraction"),
                 "environment.air_density": ("environment", "air_density"),
                 "environment.gravity": ("environment", "gravity")}


def sweepable_fields() -> list[str]:
    """The flyer fields a study can vary.

    Returns
    -------
    list of str
        The schema's sweepable numeric fields (dotted keys), the aliases that set several fields
        (``kinematics.pitch.alpha_deg``), and the parameters of every known load model
        (``aero.<model>.<parameter>``), sorted.
    """
    from flapdyn.aero.registry import available_load_models

    models = {cls.field(p.name) for cls in available_load_models()[0] for p in cls.parameters}
    return sorted(set(flyer_schema.sweepable_fields()) | set(ALIASES) | models)


def check_parameter(name: str) -> None:
    """InputError unless ``name`` is one of :func:`sweepable_fields`."""
    if name not in sweepable_fields():
        raise InputError("sweep parameter", name, "not a numeric flyer field; see `flapdyn sweep --list-fields`")


def check_model_fields(template, names) -> None:
    """Refuse a load-model parameter (aero.<model>.<parameter>) among ``names`` (the swept fields)
    or the template's fixed overrides when <model> is not the model the study uses: it would
    change nothing."""
    model = template.base.aero.model
    for name in list(names) + list(template.overrides):
        parts = name.split(".")
        if len(parts) == 3 and parts[0] == "aero" and parts[1] != model:
            raise InputError(name, template.overrides.get(name, "swept"), f"a parameter of the {parts[1]} load model, "
                             f"but the study uses {model}; select {parts[1]} (aero.model) or drop it")


class FlyerTemplate:
    """The base flyer of a study: a flyer file read once, with fixed overrides.

    Picklable, so dask workers build the flyers of their points without reading files.

    Parameters
    ----------
    flyer : str or path-like, optional
        A shipped flyer's name (default 'hawkmoth') or a TOML flyer file.
    overrides : dict, optional
        Dotted flyer field -> value fixed for the whole study (``--set``), in the file's units.

    Attributes
    ----------
    name : str
        The flyer's name.
    base : Flyer
        The flyer with the overrides (the point of an empty assignment).
    source : str
        ``flyer`` as given.

    Raises
    ------
    InputError
        If the file cannot be read or a value fails the flyer schema.
    """

    def __init__(self, flyer: str = "hawkmoth", overrides: dict | None = None):
        self.source = str(flyer)
        self.overrides = dict(overrides or {})
        data = read_flyer_file(flyer)
        self.name = data.name
        self._data = data
        values, self.note = fixed_kinematics_values(data.name, data.values, (overrides or {}).get(
            "aero.model", data.values.get("aero.model")))
        self._values = with_overrides(values, overrides)
        self.base = build_flyer(self.name, self._values, data)

    def flyer(self, assignment: dict) -> Flyer:
        """The flyer of one point: swept field -> value (finite; units of the field); InputError
        for a value the schema or the model does not accept."""
        if not assignment:
            return self.base
        values = dict(self._values)
        for key, value in assignment.items():
            value = float(value)
            if not math.isfinite(value):
                raise InputError(key, value, "must be a finite number")
            for field in ALIASES.get(key, (key,)):
                values[field] = value
        return build_flyer(self.name, values, self._data)

    def flyers(self, assignments: dict) -> list:
        """The flyers of a batch of points.

        Parameters
        ----------
        assignments : dict
            Swept field -> values (P,), in the fields' units.

        Returns
        -------
        list
            Per point, its Flyer, or the InputError that its values raise (as :meth:`flyer`).

        Notes
        -----
        Where every swept field is one attribute of one part of the flyer, in SI as the file
        gives it (DIRECT_FIELDS: the frequency, the body's mass, inertia and hinge, the air
        density, gravity), a point's flyer is the base flyer with those attributes replaced
        (``dataclasses.replace``, which runs the part's and the flyer's own checks: the schema's
        ranges and the pitch radius of gyration), not a schema validation of the whole file per
        point (about 4x faster). The first point of every batch that the short way accepts is
        also built the full way and must come out equal (fields and sources), else the rest of
        the batch takes the full way too; a point the short way refuses is built the full way,
        for its error.
        """
        n = len(next(iter(assignments.values()))) if assignments else 0
        direct = bool(assignments) and all(k in DIRECT_FIELDS for k in assignments)
        checked = False
        out: list = [None] * n
        for i in range(n):
            point = {k: v[i] for k, v in assignments.items()}
            fast = None
            if direct:
                try:
                    fast = self._replaced(point)
                except Exception:            # refused: the full way gives the point's error
                    fast = None
            if fast is not None and checked:
                out[i] = fast
                continue
            out[i] = self._full(point)
            if fast is not None:             # the first point built both ways: they must agree
                checked = isinstance(out[i], Flyer) and out[i] == fast and out[i].sources == fast.sources
                direct = checked
        return out

    def _full(self, point: dict):
        try:
            return self.flyer(point)
        except InputError as exc:
            return exc

    def _replaced(self, point: dict) -> Flyer:
        """The base flyer with the DIRECT_FIELDS of ``point`` replaced, its sources as
        species.build_flyer writes them."""
        parts: dict = {}
        sources = dict(self.base.sources)
        citations = dict(sources.get("citations", {}))
        file_values, file_citations = self._data.values, self._data.citations
        for key, value in point.items():
            x = float(value)
            if not math.isfinite(x):
                raise InputError(key, x, "must be a finite number")
            part, attribute = DIRECT_FIELDS[key]
            parts.setdefault(part, {})[attribute] = x
            if key not in file_values:
                citations[key] = {"override": True}
            elif key in file_citations:
                citations[key] = {"override": True} if x != file_values[key] else file_citations[key]
        if citations:
            sources["citations"] = citations
        changes = {part: dataclasses.replace(getattr(self.base, part), **attrs) for part, attrs in parts.items()}
        return dataclasses.replace(self.base, sources=sources, **changes)

    def base_value(self, name: str) -> float:
        """The base flyer's value of a sweep parameter (its first field for an alias)."""
        key = ALIASES.get(name, (name,))[0]
        value = self._values.get(key)
        parts = key.split(".")
        if value is None and len(parts) == 3 and parts[0] == "aero":     # a load-model parameter at its default
            from flapdyn.aero.registry import load_model_class

            value = next((p.default for p in load_model_class(parts[1]).parameters if p.name == parts[2]), None)
        return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else math.nan
