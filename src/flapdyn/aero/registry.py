"""Load models by name: the built-in ones, those registered in code, and those of installed
packages (entry-point group ``flapdyn.load_models``, each entry a LoadModel subclass).

``load_model(flyer)`` builds the model the flyer's file names (``[aero] model = ...``, default
``quasi_steady``) with its ``[aero.<name>]`` parameters; ``as_load_model`` accepts a flyer or a
model, so every entry point takes either. A model made from something takes it after a colon:
``surrogate:FILE.nc`` (the class says what in ``argument_help``).
"""

from __future__ import annotations

import importlib
from os import PathLike
from typing import Mapping

from flapdyn.aero.loads import LoadModel
from flapdyn.errors import InputError

DEFAULT_MODEL = "quasi_steady"
ENTRY_POINT_GROUP = "flapdyn.load_models"
BUILTIN = {                                  # name -> "module:class", imported when first asked for
    "quasi_steady": "flapdyn.aero.quasi_steady:QuasiSteadyModel",
    "unsteady": "flapdyn.aero.unsteady:UnsteadyModel",
    "surrogate": "flapdyn.aero.surrogate:SurrogateModel",
}
_registered: dict[str, type[LoadModel]] = {}
_plugins: dict | None = None                 # entry-point name -> entry point, listed once, loaded when asked for


def _identity(cls) -> tuple[str, str]:
    """Module and qualified name, with a script's two names for itself (__main__ in the process
    that runs it, __mp_main__ in the worker processes that import it) taken as one."""
    module = "__main__" if cls.__module__ == "__mp_main__" else cls.__module__
    return module, cls.__qualname__


def register_load_model(cls: type[LoadModel]) -> type[LoadModel]:
    """Make a LoadModel subclass known by its ``name``; usable as a class decorator.

    Registering another class under a taken name (a built-in one included) is refused;
    registering the same class again (a module imported twice) keeps the first.

    Parameters
    ----------
    cls : type
        A :class:`~flapdyn.aero.loads.LoadModel` subclass whose ``name`` is a Python identifier.

    Returns
    -------
    type
        The registered class (``cls``, or the class registered first under the same identity).

    Raises
    ------
    TypeError
        If ``cls`` is not a LoadModel subclass.
    ValueError
        If its name is not an identifier, is a built-in model's, or is taken by another class.

    Examples
    --------
    >>> from flapdyn import LoadModel, register_load_model
    >>> @register_load_model                                  # doctest: +SKIP
    ... class MyModel(LoadModel):
    ...     name = "my_model"
    ...     def evaluate(self, chi, ks): ...
    """
    if not (isinstance(cls, type) and issubclass(cls, LoadModel)):
        raise TypeError(f"{cls!r} is not a LoadModel subclass")
    if not cls.name or not cls.name.isidentifier():
        raise ValueError(f"{cls.__name__}.name = {cls.name!r}: a load model needs a name that is a Python identifier")
    if cls.name in BUILTIN and tuple(BUILTIN[cls.name].split(":")) != (cls.__module__, cls.__qualname__):
        raise ValueError(f"{cls.name!r} is the name of a built-in load model ({BUILTIN[cls.name]}); choose another")
    taken = _registered.get(cls.name)
    if taken is not None and taken is not cls:
        if _identity(taken) != _identity(cls):
            raise ValueError(f"a load model named {cls.name!r} is already registered "
                             f"({taken.__module__}.{taken.__qualname__})")
        return taken
    _registered[cls.name] = cls
    return cls


def _entry_points() -> dict:
    """The installed plugins' entry points by name (listed, not loaded: a broken plugin matters
    only to the commands that ask for it)."""
    global _plugins
    if _plugins is None:
        from importlib.metadata import entry_points

        _plugins = {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP) if ep.name not in BUILTIN}
    return _plugins


def model_names() -> list[str]:
    """Names of every known load model: built-in, registered in code, and installed plugins.

    Returns
    -------
    list of str
        The names, built-in ones first, without duplicates.
    """
    return list(dict.fromkeys([*BUILTIN, *_registered, *_entry_points()]))


def load_model_class(name: str) -> type[LoadModel]:
    """The model class registered as ``name``.

    Parameters
    ----------
    name : str
        Load-model name (without a ``:ARGUMENT``).

    Returns
    -------
    type
        The LoadModel subclass.

    Raises
    ------
    InputError
        Naming ``aero.model`` if the name is unknown, or an installed plugin fails to load or
        gives a model of another name.
    """
    if name in _registered:
        return _registered[name]
    if name in BUILTIN:
        module, _, attr = BUILTIN[name].partition(":")
        return register_load_model(getattr(importlib.import_module(module), attr))
    plugin = _entry_points().get(name)
    if plugin is not None:
        try:
            cls = plugin.load()
        except Exception as exc:          # a plugin's own import error, whatever it is
            raise InputError("aero.model", name, f"the installed load model {plugin.value} fails to load "
                             f"({type(exc).__name__}: {exc})") from None
        if getattr(cls, "name", None) != name:
            raise InputError("aero.model", name, f"the entry point {name} = {plugin.value} gives a model named "
                             f"{getattr(cls, 'name', None)!r}; the two names must be the same")
        return register_load_model(cls)
    raise InputError("aero.model", name, f"unknown load model; known: {', '.join(model_names())} (flapdyn loads)")


def available_load_models() -> tuple[list[type[LoadModel]], dict]:
    """The model classes that load, and the installed plugins that do not.

    Returns
    -------
    models : list of type
        LoadModel subclasses that load.
    broken : dict
        Name -> reason, for plugins that fail to load.
    """
    models, broken = [], {}
    for n in model_names():
        try:
            models.append(load_model_class(n))
        except InputError as exc:
            broken[n] = exc.allowed
    return models, broken


def unregister_load_model(name: str) -> None:
    """Forget a model registered in code (a built-in one comes back when next asked for).

    Parameters
    ----------
    name : str
        Load-model name; unknown names are ignored.
    """
    _registered.pop(name, None)


def user_model(name: str) -> type[LoadModel] | None:
    """The class of a model registered beyond the built-in ones, or None for a built-in model.

    A study sends it to its workers, which register it too.

    Parameters
    ----------
    name : str
        Load-model name.

    Returns
    -------
    type or None
        The LoadModel subclass, or None if ``name`` is built in.

    Raises
    ------
    InputError
        If the name is unknown.
    """
    return None if name in BUILTIN else load_model_class(name)


def load_model(flyer, name: str | None = None, parameters: Mapping[str, float] | None = None) -> LoadModel:
    """The load model ``name`` for ``flyer``, with the file's parameters and ``parameters`` on top.

    Every ``[aero.<model>]`` table of the file is checked (names and ranges), so a misspelt
    model or parameter fails here with one line.

    Parameters
    ----------
    flyer : Flyer
        The flyer the model is made for.
    name : str, optional
        Load-model name, or ``NAME:ARGUMENT`` for a model made from something (e.g.
        ``surrogate:FILE.nc``); default the one the flyer's file names (``[aero] model``).
    parameters : mapping of str to float, optional
        Parameter values [each parameter's unit] that override the file's.

    Returns
    -------
    LoadModel
        The model.

    Raises
    ------
    InputError
        If a model or parameter name is unknown, a value is out of range, or the flyer's
        kinematics are ones the model cannot take.

    Examples
    --------
    >>> import flapdyn
    >>> moth = flapdyn.load_flyer("hawkmoth")
    >>> flapdyn.load_model(moth).name
    'quasi_steady'
    """
    setup = flyer.aero
    for other in setup.parameters:             # every table the file gives, used now or not
        if other not in model_names():
            raise InputError(f"aero.{other}", "{...}", f"a parameter table of no known load model; known: "
                             f"{', '.join(model_names())} (flapdyn loads)")
        load_model_class(other)._resolve(flyer, {})
    base, argument = split_model_name(name or setup.model)
    cls = load_model_class(base)
    if argument is None:
        return cls(flyer, parameters)
    return cls(flyer, parameters, argument=argument)


def split_model_name(name: str) -> tuple[str, str | None]:
    """Split ``NAME`` or ``NAME:ARGUMENT`` into (NAME, ARGUMENT or None).

    Parameters
    ----------
    name : str
        Model name, optionally with an argument (e.g. ``surrogate:FILE.nc``).

    Returns
    -------
    tuple of (str, str or None)
        The base name and the argument.

    Raises
    ------
    InputError
        If an argument is given to a model that takes none, or the base name is unknown.
    """
    base, sep, argument = str(name).partition(":")
    if not sep:
        return base, None
    cls = load_model_class(base)
    if getattr(cls, "argument_help", None) is None:
        raise InputError("aero.model", name, f"the {base} load model takes no argument after ':'")
    return base, argument


def fixed_kinematics(name: str) -> bool:
    """Whether the model ``name`` holds only for the kinematics it was made at (a surrogate).

    A trim, which changes the kinematics, cannot use such a model.

    Parameters
    ----------
    name : str
        Load-model name, optionally ``NAME:ARGUMENT``.

    Returns
    -------
    bool
        True for a fixed-kinematics model.

    Raises
    ------
    InputError
        If the name is unknown.
    """
    return bool(getattr(load_model_class(split_model_name(name)[0]), "fixed_kinematics", False))


def fixed_kinematics_values(flyer_name: str, values: dict, model_name) -> tuple[dict, str]:
    """The flyer values a model holds at: the made-at values for a fixed-kinematics model.

    For a fixed-kinematics model made from a file (a surrogate, ``surrogate:FILE.nc``) these are
    the values of the flyer it was made at, in place of the file's ``values``, since it holds only
    at those kinematics (run untrimmed).

    Parameters
    ----------
    flyer_name : str
        Name of the flyer being analysed.
    values : dict
        Flat dotted flyer values (SI, ``*_deg`` in degrees).
    model_name : str or None
        Load-model name, optionally ``NAME:ARGUMENT``.

    Returns
    -------
    values : dict
        The values to build the flyer from (``values`` itself for any other model).
    note : str
        Why the flyer is not trimmed ("" for any other model).

    Raises
    ------
    InputError
        If the model was made for another flyer.
    """
    if not isinstance(model_name, str) or not model_name or not fixed_kinematics(model_name):
        return values, ""
    base, argument = split_model_name(model_name)
    if not argument:
        return values, ""                   # the model itself says what it needs
    made_for, made_at = load_model_class(base).flyer_values(argument)
    if made_for != flyer_name:
        raise InputError("--loads", model_name, f"made for the flyer {made_for!r}, not {flyer_name!r}: analyze "
                         f"{made_for}, or fit one for {flyer_name} (flapdyn surrogate fit {flyer_name} ...)")
    return {**made_at, "aero.model": model_name}, (f"not trimmed: the {base} load model holds at the kinematics it "
                                                   f"was made at ({argument}), which are used as they are")


def as_load_model(subject) -> LoadModel:
    """A LoadModel as it is, a Flyer as the model its file names (:func:`load_model`).

    Parameters
    ----------
    subject : LoadModel, Flyer or str
        A model, a flyer, or the name of a shipped flyer or the path of a flyer file
        (read by :func:`flapdyn.load_flyer`).

    Returns
    -------
    LoadModel
        The model.

    Raises
    ------
    InputError
        As :func:`load_model` and :func:`flapdyn.load_flyer`; ``subject`` of another type.
    """
    if isinstance(subject, LoadModel):
        return subject
    if isinstance(subject, (str, PathLike)):
        from flapdyn.models.species import load_flyer
        subject = load_flyer(str(subject))
    from flapdyn.models.flyer import Flyer
    if not isinstance(subject, Flyer):
        raise InputError("flyer", type(subject).__name__, "allowed: a Flyer, a LoadModel, or a flyer name or file path")
    return load_model(subject)
