"""flapdyn: flight dynamics and stability of flapping flyers.

Layers (docs/architecture.md): models -> aero -> systems -> analysis -> studies -> interfaces.
The public API below is what the documentation's API reference lists; each name is imported
lazily (on first use) so that ``flapdyn --help`` does not load NumPy or SciPy.

Units are SI throughout (inputs in degrees end in ``_deg``); the longitudinal state is
chi = (u, w, q, theta) [m/s, m/s, rad/s, rad] in body axes (x forward, z down, pitch nose up).

Examples
--------
>>> import flapdyn
>>> report = flapdyn.analyze("hawkmoth")   # trim, derivatives, every stability method
>>> print(report.stability.verdict_text()[:61])
UNSTABLE by Floquet of the true periodic orbit (largest expon
"""

__version__ = "0.1.0"

# public name -> (module, attribute); grouped as the API reference groups them
_PUBLIC = {
    # flyers and their data
    "load_flyer": ("flapdyn.models.species", "load_flyer"),
    "list_species": ("flapdyn.models.species", "list_species"),
    "Flyer": ("flapdyn.models.flyer", "Flyer"),
    "FlightCondition": ("flapdyn.models.flight", "FlightCondition"),
    # load models
    "load_model": ("flapdyn.aero.registry", "load_model"),
    "register_load_model": ("flapdyn.aero.registry", "register_load_model"),
    "LoadModel": ("flapdyn.aero.loads", "LoadModel"),
    "Loads": ("flapdyn.aero.loads", "Loads"),
    # the whole report
    "analyze": ("flapdyn.studies.report", "analyze"),
    "Analysis": ("flapdyn.studies.report", "Analysis"),
    # its parts
    "trim": ("flapdyn.studies.trim", "trim"),
    "TrimResult": ("flapdyn.studies.trim", "TrimResult"),
    "complex_step_derivatives": ("flapdyn.studies.derivatives", "complex_step_derivatives"),
    "StabilityDerivatives": ("flapdyn.studies.derivatives", "StabilityDerivatives"),
    "averaged_system": ("flapdyn.studies.averaged", "averaged_system"),
    "AveragedSystem": ("flapdyn.studies.averaged", "AveragedSystem"),
    "stability_report": ("flapdyn.studies.stability", "stability_report"),
    "StabilityReport": ("flapdyn.studies.stability", "StabilityReport"),
    # periodic systems and the methods on them
    "PeriodicSystem": ("flapdyn.systems.periodic", "PeriodicSystem"),
    "hover_system": ("flapdyn.systems.hover", "hover_system"),
    "averaged_equilibrium": ("flapdyn.analysis.averaging", "averaged_equilibrium"),
    "periodic_orbit": ("flapdyn.analysis.floquet", "periodic_orbit"),
    "linear_floquet": ("flapdyn.analysis.floquet", "linear_floquet"),
    "FloquetResult": ("flapdyn.analysis.floquet", "FloquetResult"),
    # simulation
    "simulate_flyer": ("flapdyn.studies.simulation", "simulate_flyer"),
    "disturbance": ("flapdyn.studies.simulation", "disturbance"),
    "classify_runs": ("flapdyn.studies.simulation", "classify_runs"),
    # forward-flight static stability (Taylor & Thomas 2002)
    "static_pitch_stability": ("flapdyn.studies.static_stability", "static_pitch_stability"),
    "StaticStability": ("flapdyn.studies.static_stability", "StaticStability"),
    # parameter studies
    "run_sweep": ("flapdyn.studies.sweep.runner", "run_sweep"),
    "open_sweep": ("flapdyn.studies.sweep.runner", "open_sweep"),
    "GridDesign": ("flapdyn.studies.sweep.design", "GridDesign"),
    "run_scaling": ("flapdyn.studies.sweep.papers", "run_scaling"),
    # errors
    "InputError": ("flapdyn.errors", "InputError"),
    "NumericalFailure": ("flapdyn.errors", "NumericalFailure"),
}

__all__ = list(_PUBLIC)


def __getattr__(name):
    try:
        module, attribute = _PUBLIC[name]
    except KeyError:
        raise AttributeError(f"module 'flapdyn' has no attribute {name!r}") from None
    import importlib
    value = getattr(importlib.import_module(module), attribute)
    globals()[name] = value
    return value


def __dir__():
    return sorted(list(globals()) + __all__)
