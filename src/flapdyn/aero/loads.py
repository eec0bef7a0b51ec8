"""The load-model contract: the one seam every source of aerodynamic loads plugs into
(DESIGN.md "Load models").

A load model is an object made for one flyer. It returns the loads X, Z [N] and M [N m] of both
wings in body axes (x forward, z down, M nose up) at body states chi = (u, w, q, theta) and
times t, vectorized and complex-step safe (chi may be complex; every abs, sign, hypot branches
on the real part, numerics.complex_step). It owns its parameters (validated, with their origin:
the flyer file's ``[aero.<name>]`` table, a value given in code, or the model's default), its
name and reference, and it says what it needs from the kinematics (``kinematics_order``: 1 for
angles and rates, 2 for accelerations too; ``check_flyer`` refuses kinematics it cannot take).

Writing a model means subclassing LoadModel and implementing one method, ``evaluate(chi, ks)``:
the loads at states chi (..., 4) and kinematic states ks whose arrays broadcast against
chi.shape[:-1] (the result has the broadcast shape). From it the base class gives

- ``loads(chi, t)``: every state at every time, (..., nt) for chi (..., 4) and t (nt,);
- ``paired_loads(chi, t)``: state k at time t_k (integrators and simulations);
- ``stack(models)``: the batched form for B flyers at their own times t_b = phase T_b
  (``BatchedLoads``; a model may override it with array code over the batch, as the
  blade-element models do, aero/blade_element.py).

Register a model by name with aero.registry.register_load_model (or the ``flapdyn.load_models``
entry-point group of an installed package); docs/python-api.md shows a complete example.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import ClassVar, Mapping, NamedTuple

import numpy as np

from flapdyn.errors import InputError, require_number


class Loads(NamedTuple):
    """Aerodynamic loads of both wings in body axes (x forward, z down, M nose up).

    Parameters
    ----------
    X : numpy.ndarray
        Axial force X [N], positive forward.
    Z : numpy.ndarray
        Normal force Z [N], positive down.
    M : numpy.ndarray
        Pitching moment M about the centre of mass [N m], positive nose up.
    """

    X: np.ndarray
    Z: np.ndarray
    M: np.ndarray


@dataclass(frozen=True)
class Parameter:
    """One load-model parameter: default, allowed range, unit, meaning and the source of the default.

    Attributes
    ----------
    name : str
        Parameter name (the key in the flyer file's ``[aero.<model>]`` table).
    default : float
        Default value [``unit``].
    low, high : float or None
        Allowed range [``unit``]; None: unbounded on that side.
    unit : str
        Unit of the value (SI; "" for dimensionless).
    description : str
        What the parameter means.
    source : str
        Where the default comes from.
    low_open, high_open : bool
        True where the bound itself is excluded (the range is closed by default).
    """

    name: str
    default: float
    low: float | None = None
    high: float | None = None
    unit: str = ""
    description: str = ""
    source: str = ""
    low_open: bool = False
    high_open: bool = False

    def check(self, field: str, value) -> float:
        """The value as a float, checked against the range.

        Parameters
        ----------
        field : str
            Dotted field name the error message names.
        value : float
            The value [``unit``].

        Returns
        -------
        float
            ``value``.

        Raises
        ------
        InputError
            If ``value`` is not a finite number within the range.
        """
        return require_number(field, value, low=self.low, high=self.high, low_open=self.low_open,
                              high_open=self.high_open, unit=self.unit)

    def as_dict(self) -> dict:
        """The parameter as a plain dict (JSON outputs, ``flapdyn loads``)."""
        return {"name": self.name, "default": self.default, "low": self.low, "high": self.high,
                "low_open": self.low_open, "high_open": self.high_open, "unit": self.unit,
                "description": self.description, "source": self.source}


def map_kinematics(ks, fn):
    """Apply ``fn`` to every array of a KinematicState (fields that are None stay None).

    Parameters
    ----------
    ks : KinematicState
        Evaluated kinematics.
    fn : callable
        Function of one array returning an array.

    Returns
    -------
    KinematicState
        A state of the same type with ``fn`` applied to each array.
    """
    return type(ks)(*(None if v is None else fn(v) for v in ks))


class LoadModel:
    """Base class of load models, made for one flyer (module docstring).

    Subclasses set the class attributes (``name``, ``title``, ``reference``, ``parameters``,
    ``kinematics_order``, ``requirements``) and implement :meth:`evaluate`; the base class gives
    :meth:`loads`, :meth:`paired_loads`, :meth:`for_flyer`, :meth:`stack` and the provenance
    (:meth:`describe`, :meth:`attrs`).

    Parameters
    ----------
    flyer : Flyer
        The flyer the model is made for.
    parameters : mapping of str to float, optional
        Parameter values given in code [each parameter's unit]; they take precedence over the
        flyer file's ``[aero.<name>]`` table, which takes precedence over the defaults.

    Attributes
    ----------
    flyer : Flyer
        The flyer.
    values : dict
        Parameter name -> resolved value [SI].
    origins : dict
        Parameter name -> where the value came from ("given", "flyer file (key)", "default (...)").

    Raises
    ------
    InputError
        If a parameter is unknown or out of range, or the flyer's kinematics are ones the model
        cannot take (:meth:`check_flyer`).
    """

    name: ClassVar[str] = ""               # registry key: flyer files ([aero] model = ...), --loads
    title: ClassVar[str] = ""              # one line: what the model is
    reference: ClassVar[str] = ""          # the publication it implements
    parameters: ClassVar[tuple[Parameter, ...]] = ()
    kinematics_order: ClassVar[int] = 1    # 2: evaluate needs ks.ddphi and ks.ddeta
    requirements: ClassVar[str] = "any stroke and pitch law"
    argument_help: ClassVar[str | None] = None   # what NAME:ARGUMENT gives (a model made from a file), or None
    fixed_kinematics: ClassVar[bool] = False     # True: holds only at the kinematics it was made at (no trim)

    def __init__(self, flyer, parameters: Mapping[str, float] | None = None):
        self.flyer = flyer
        self._given = dict(parameters or {})
        self.values, self.origins = self._resolve(flyer, self._given)
        self.check_flyer(flyer)
        self.bind()

    def bind(self) -> None:
        """Hook: precompute what depends on self.flyer and self.values (called on construction
        and by for_flyer); keep nothing else per flyer on the instance."""

    # ------------------------------------------------------------------ what a model implements
    def evaluate(self, chi, ks) -> Loads:
        """Loads at states chi (..., 4) [m/s, m/s, rad/s, rad] and kinematic states ks (arrays
        broadcasting against chi.shape[:-1]); returns arrays of the broadcast shape."""
        raise NotImplementedError

    def check_flyer(self, flyer) -> None:
        """Raise InputError (naming the field) for a flyer this model cannot represent."""

    def range_notes(self, chi) -> list[str]:
        """Where body states chi (..., 4) leave the states this model was made for (a surrogate's
        identified range); [] for a model valid everywhere."""
        return []

    def power(self, chi, t) -> np.ndarray:
        """Aerodynamic power of flapping [W] at chi (..., 4) and t (nt,) -> (..., nt); optional."""
        raise InputError("aero.model", self.name, "this load model gives no flapping power; the power curve "
                         "needs a model that does (flapdyn loads)")

    # ------------------------------------------------------------------ given by the base class
    def kinematics(self, t, order: int | None = None):
        """The flyer's kinematic state at times t, to the order this model needs.

        Parameters
        ----------
        t : array_like
            Times [s].
        order : int, optional
            1 or 2; default ``kinematics_order``.

        Returns
        -------
        KinematicState
            Angles [rad], rates [rad/s] (and accelerations [rad/s^2] at order 2).
        """
        order = order or self.kinematics_order
        k = self.flyer.kinematics
        return k.evaluate(t) if order == 1 else k.evaluate(t, order=order)

    def loads(self, chi, t) -> Loads:
        """Loads at every state and every time.

        Parameters
        ----------
        chi : array_like
            Body states (..., 4): (u, w, q, theta) [m/s, m/s, rad/s, rad]; may be complex.
        t : array_like
            Times (nt,) [s].

        Returns
        -------
        Loads
            X, Z [N] and M [N m], arrays (..., nt).
        """
        chi = np.asarray(chi)
        return self.evaluate(chi[..., None, :], self.kinematics(np.asarray(t, dtype=float)))

    def paired_loads(self, chi, t) -> Loads:
        """Loads at state chi[k] and time t[k].

        Parameters
        ----------
        chi : array_like
            Body states (..., 4) [m/s, m/s, rad/s, rad].
        t : array_like
            Times [s] broadcasting against ``chi.shape[:-1]``.

        Returns
        -------
        Loads
            X, Z [N] and M [N m] of the broadcast shape.
        """
        return self.evaluate(np.asarray(chi), self.kinematics(np.asarray(t, dtype=float)))

    def for_flyer(self, flyer) -> "LoadModel":
        """The same model (class, given parameters, options) for another flyer.

        Used for a trim trial or a study point; the flyer-file values are the new flyer's.

        Parameters
        ----------
        flyer : Flyer
            The other flyer.

        Returns
        -------
        LoadModel
            A new model of the same class.

        Raises
        ------
        InputError
            If the new flyer's parameters or kinematics are invalid for this model.
        """
        new = object.__new__(type(self))        # a shallow copy (copy.copy is slower, and trims make many)
        new.__dict__.update(self.__dict__)
        new.flyer = flyer
        if flyer.aero is not self.flyer.aero:    # other [aero] data: resolve the parameters again
            new.values, new.origins = self._resolve(flyer, self._given)
        new.check_flyer(flyer)
        new.bind()
        return new

    @classmethod
    def stack(cls, models) -> "BatchedLoads":
        """The batched form of several models of this class (generic: one member at a time).

        Parameters
        ----------
        models : sequence of LoadModel
            Models of this class, one per flyer.

        Returns
        -------
        BatchedLoads
            The batch.
        """
        return BatchedLoads(models)

    def describe(self) -> dict:
        """Which model made a result, with its parameters and where each came from (reports,
        JSON ``loads``, NetCDF/Zarr attributes)."""
        return {"model": self.name, "title": self.title, "reference": self.reference,
                "parameters": dict(self.values), "parameter_sources": dict(self.origins)}

    def attrs(self) -> dict:
        """describe() as flat NetCDF/Zarr attributes (strings; the parameters as JSON)."""
        return {"loads_model": self.name, "loads_title": self.title, "loads_reference": self.reference,
                "loads_parameters": json.dumps(self.values), "loads_parameter_sources": json.dumps(self.origins)}

    def summary(self) -> str:
        """One line: the model and its parameter values."""
        values = ", ".join(f"{k} {v:g}" for k, v in self.values.items())
        return f"{self.name} ({self.title})" + (f", {values}" if values else "")

    # ------------------------------------------------------------------ parameters
    @classmethod
    def field(cls, parameter: str) -> str:
        """The dotted flyer field of a parameter: aero.<model>.<parameter>."""
        return f"aero.{cls.name}.{parameter}"

    @classmethod
    def _resolve(cls, flyer, given: Mapping) -> tuple[dict, dict]:
        known = {p.name: p for p in cls.parameters}
        from_file = getattr(getattr(flyer, "aero", None), "parameters", {}).get(cls.name, {})
        citations = (getattr(flyer, "sources", {}) or {}).get("citations", {})
        for where, table in (("flyer file", from_file), ("given", given)):
            for key, value in table.items():
                if key not in known:
                    allowed = ", ".join(known) or "none"
                    raise InputError(cls.field(key), value, f"not a parameter of the {cls.name} load model "
                                     f"({where}); its parameters: {allowed}")
        values, origins = {}, {}
        for name, p in known.items():
            if name in given:
                values[name], origins[name] = p.check(cls.field(name), given[name]), "given"
            elif name in from_file:
                cite = citations.get(cls.field(name), {})
                values[name] = p.check(cls.field(name), from_file[name])
                origins[name] = ("set over the flyer file" if cite.get("override") else
                                 "flyer file" + (f" ({cite['source']})" if cite.get("source") else ""))
            else:
                values[name], origins[name] = float(p.default), "default" + (f" ({p.source})" if p.source else "")
        return values, origins


class BatchedLoads:
    """Loads of B flyers at once, each at its own times t_b = phase T_b.

    Generic form: each member's own ``evaluate`` in turn; a model class may return a subclass with
    array code over the batch from :meth:`LoadModel.stack`.

    Parameters
    ----------
    models : sequence of LoadModel
        One model per flyer (B >= 1).

    Attributes
    ----------
    models : tuple of LoadModel
        The members.
    batch : int
        B, the number of members.
    periods : numpy.ndarray
        Flapping period T_b of each member [s], shape (B,).

    Raises
    ------
    ValueError
        If ``models`` is empty.
    """

    def __init__(self, models):
        self.models = tuple(models)
        self.batch = len(self.models)
        if not self.models:
            raise ValueError("a batch needs at least one load model")
        self.periods = np.array([m.flyer.kinematics.period for m in self.models])

    def kinematics(self, phase):
        """Kinematic states (arrays (B, nt)) at t_b = phase * T_b.

        The order is the highest any member needs; members without elevation get theta = 0 when
        others have one.

        Parameters
        ----------
        phase : array_like
            Phases (nt,) as fractions of each member's period [-].

        Returns
        -------
        KinematicState
            Arrays (B, nt) [rad, rad/s, rad/s^2].
        """
        return self.kinematics_at(self._times(phase))

    def kinematics_at(self, times):
        """Kinematic states (arrays (B, nt)) at each member's own times (as :meth:`kinematics`).

        Parameters
        ----------
        times : sequence of array_like
            Per member, its times (nt,) [s].

        Returns
        -------
        KinematicState
            Arrays (B, nt) [rad, rad/s, rad/s^2].
        """
        order = max(m.kinematics_order for m in self.models)
        states = [m.kinematics(np.asarray(t, dtype=float), order) for m, t in zip(self.models, times)]
        if len({getattr(s, "theta", None) is None for s in states}) > 1:   # some with elevation, some without
            from flapdyn.models.kinematics import with_zero_elevation

            states = [with_zero_elevation(s) for s in states]
        return type(states[0])(*(None if vals[0] is None else np.stack(vals) for vals in zip(*states)))

    def evaluate(self, chi, ks) -> Loads:
        """Loads at states chi and kinematic states ks, batch axis first.

        Parameters
        ----------
        chi : array_like
            Body states (B, ..., 4) [m/s, m/s, rad/s, rad].
        ks : KinematicState
            Arrays (B, ...) broadcasting against ``chi`` member by member.

        Returns
        -------
        Loads
            X, Z [N] and M [N m], arrays (B, ...).
        """
        chi = np.asarray(chi)
        parts = [m.evaluate(chi[b], map_kinematics(ks, lambda v, b=b: v[b])) for b, m in enumerate(self.models)]
        return Loads(*(np.stack([p[i] for p in parts]) for i in range(3)))

    def loads(self, chi, phase) -> Loads:
        """Loads at every state and every phase.

        Parameters
        ----------
        chi : array_like
            Body states (B, ..., 4) [m/s, m/s, rad/s, rad].
        phase : array_like
            Phases (nt,) as fractions of each member's period [-].

        Returns
        -------
        Loads
            X, Z [N] and M [N m], arrays (B, ..., nt).
        """
        return self.loads_at(chi, self._times(phase))

    def _times(self, phase) -> list:
        """Each member's times t_b = phase * T_b [s]."""
        phase = np.asarray(phase, dtype=float)
        return [phase * period for period in self.periods]

    def loads_at(self, chi, times) -> Loads:
        """:meth:`loads` at each member's own times (B sequences of nt times [s]): on each
        member's cycle quadrature, for instance, to the last bit as one flyer's loads there."""
        chi = np.asarray(chi)
        ks = self.kinematics_at(times)
        lead = (self.batch,) + (1,) * (chi.ndim - 2)
        return self.evaluate(chi[..., None, :], map_kinematics(ks, lambda v: v.reshape(lead + v.shape[-1:])))


def stack_loads(models) -> BatchedLoads:
    """The batched form of several load models.

    Their class's own (array code) when they share a class, else the generic one (which is also
    the fastest for a single model).

    Parameters
    ----------
    models : sequence of LoadModel
        One model per flyer.

    Returns
    -------
    BatchedLoads
        The batch.
    """
    kinds = {type(m) for m in models}
    return next(iter(kinds)).stack(models) if len(kinds) == 1 and len(models) > 1 else BatchedLoads(models)


def require_smooth_kinematics(model: type[LoadModel] | LoadModel, flyer) -> None:
    """Refuse strokes and pitch laws whose rates jump, for models that need accelerations.

    An instantaneous reversal or flip has an impulsive acceleration.

    Parameters
    ----------
    model : LoadModel or type of LoadModel
        The model (its ``name`` goes into the message).
    flyer : Flyer
        The flyer whose kinematics are checked.

    Raises
    ------
    InputError
        Naming ``kinematics.pitch.rotation_fraction`` for an instantaneous flip, or
        ``kinematics.stroke.waveform`` for a triangular stroke.
    """
    k = flyer.kinematics
    pitch, stroke = k.pitch, k.stroke
    if getattr(pitch, "rotation_fraction", None) == 0.0:
        raise InputError("kinematics.pitch.rotation_fraction", 0.0,
                         f"the {model.name} load model needs a smooth pitch law (its added mass and apparent "
                         "inertia need eta''): use rotation phases (rotation_fraction > 0, e.g. 0.25 as Sun et al. "
                         "2007) or the Fourier pitch law")
    if getattr(stroke, "waveform", "") == "triangular":
        raise InputError("kinematics.stroke.waveform", "triangular",
                         f"the {model.name} load model needs a smooth stroke (its added mass needs phi''): use the "
                         "harmonic or Fourier stroke")

