"""The force surrogate of seed 002 (eqs 5-6) as a load model.

Seed 002 writes the aerodynamic forces and the pitching torque of a flapping flyer near its trim
state as periodic functions of time plus linear and quadratic terms in the body's perturbation,

    F_i(t; p) = F_ie(t) + sum_j C_ij(t) p_j + sum_j D_ij(t) p_j^2,     i = X, Z, M,  j = u, w, q,

with every coefficient a Fourier series of order h (10 in the seed) in the wingbeat phase t / T,

    F_ie(t) = sum_{n=0..h} a_in cos(2 pi n t / T) + b_in sin(2 pi n t / T),   (C_ij, D_ij alike),

and the perturbation made dimensionless with the reference speed and the mean chord,
p = (du / U_ref, dw / U_ref, dq C_m / U_ref), U_ref = 2 Phi_pp f R (the mean wingtip speed;
Phi_pp the peak-to-peak stroke, twice flapdyn's amplitude). There are no cross terms.

Here the surrogate is stored and evaluated in flapdyn's body axes (x forward, z down, M nose up,
about the centre of mass of the fitted flyer); seed 002's own axes (x_b aft, z_b up) are mapped
once, where data come in (studies/surrogate/table.py). The perturbation is the body state minus
the reference (trim) state, chi - chi_ref. ``SurrogateModel`` (registered as ``surrogate``, made
with ``--loads surrogate:FILE.nc`` or ``load_model(flyer, "surrogate:FILE.nc")``) holds only for
the kinematics and wing it was identified at: it refuses a flyer whose wing moves otherwise, and
a trim that would change the kinematics. A centre of mass moved along the body x axis (another
body.hinge_offset) is the moment shift of seed 002 Sec. 2.3, M' = M - dx_h Z, exact for the
loads at q = 0 (the q terms keep the fitted lever arm). The file format is written by
``write_surrogate`` and read by ``read_surrogate`` (NetCDF, CF-1.10; docs/surrogate.md).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from typing import ClassVar, NamedTuple

import numpy as np

from flapdyn.aero.loads import BatchedLoads, LoadModel, Loads
from flapdyn.errors import InputError

SEED_002 = ("Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering hawkmoth (seed "
            "002; its authors and journal are not in the extracted text), eqs 5-6 (the surrogate), Sec. 2.3 (trim)")
OUTPUTS = ("X", "Z", "M")
AXES = ("u", "w", "q")
PARTS = ("cos", "sin")
KINEMATIC_CHECK_PHASES = np.arange(16) / 16.0     # where a flyer's wing motion is compared with the fitted one
KINEMATIC_TOLERANCE = 1e-9                         # rad


@dataclass(frozen=True)
class Surrogate:
    """Identified coefficients of the seed-002 force surrogate (eqs 5-6), in flapdyn body axes.

    F_i(t; p) = F_ie(t) + sum_j C_ij(t) p_j + sum_j D_ij(t) p_j^2 with every coefficient a Fourier
    series in the wingbeat phase t / T, and p = (du / U_ref, dw / U_ref, dq C_m / U_ref) the
    dimensionless perturbation from ``reference_state`` (module docstring).

    Attributes
    ----------
    equilibrium : numpy.ndarray
        Fourier coefficients of F_ie(t), shape (3, h+1, 2) (output X, Z, M; harmonic; cos/sin part;
        the sin part of harmonic 0 is 0) [N, N, N m].
    linear : numpy.ndarray
        Fourier coefficients of C_ij(t), shape (3, 3, h+1, 2) (output, axis u, w, q, harmonic,
        part) [N or N m per unit p].
    quadratic : numpy.ndarray
        Fourier coefficients of D_ij(t), shape (3, 3, h+1, 2) [N or N m per unit p^2].
    period : float
        Wingbeat period T [s].
    u_ref : float
        Reference speed U_ref = 2 Phi_pp f R [m/s].
    chord : float
        Mean chord C_m [m].
    reference_state : numpy.ndarray
        chi_ref = (u, w, q, theta) the perturbation is measured from, shape (4,)
        [m/s, m/s, rad/s, rad].
    ranges : numpy.ndarray
        Smallest and largest dimensionless perturbation of each axis the fit saw, shape (3, 2) [-].
    hinge_offset : float
        x_h of the fitted flyer [m].
    wing_motion : numpy.ndarray
        The fitted flyer's stroke, pitch and elevation angles at KINEMATIC_CHECK_PHASES, shape
        (3, 16) [rad].
    flyer_name : str
        Name of the fitted flyer.
    flyer_values : dict
        The fitted flyer's flat dotted flyer-file values (JSON-safe; SI, ``*_deg`` in degrees).
    attrs : dict
        Provenance (source, design, residuals summary).
    runs : xarray.Dataset or None
        The identification runs (histories, residuals) when read from a file.

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Eqs 5-6.
    """

    equilibrium: np.ndarray
    linear: np.ndarray
    quadratic: np.ndarray
    period: float
    u_ref: float
    chord: float
    reference_state: np.ndarray
    ranges: np.ndarray
    hinge_offset: float
    wing_motion: np.ndarray
    flyer_name: str = ""
    flyer_values: dict = field(default_factory=dict)
    attrs: dict = field(default_factory=dict)
    runs: object = None                     # the runs' Dataset (histories, residuals) when read from a file

    @property
    def harmonics(self) -> int:
        """Order h of the Fourier series."""
        return self.equilibrium.shape[1] - 1

    @property
    def scales(self) -> np.ndarray:
        """Dimensional size of one unit of p: (U_ref, U_ref, U_ref / C_m) [m/s, m/s, rad/s]."""
        return np.array([self.u_ref, self.u_ref, self.u_ref / self.chord])

    def dimensionless(self, chi) -> np.ndarray:
        """Dimensionless perturbation p of body states.

        Parameters
        ----------
        chi : array_like
            Body states (..., 4) [m/s, m/s, rad/s, rad].

        Returns
        -------
        numpy.ndarray
            p (..., 3) = ((u - u_ref) / U_ref, (w - w_ref) / U_ref, (q - q_ref) C_m / U_ref) [-].
        """
        chi = np.asarray(chi)
        return (chi[..., :3] - self.reference_state[:3]) / self.scales

    def evaluate(self, p, phase) -> np.ndarray:
        """Loads at dimensionless perturbations and wingbeat phases (complex-step safe: a polynomial in p).

        Parameters
        ----------
        p : array_like
            Dimensionless perturbations (..., 3) [-].
        phase : array_like
            Wingbeat phases t / T [-], broadcasting against ``p.shape[:-1]``.

        Returns
        -------
        numpy.ndarray
            Loads (..., 3): X, Z [N] and M [N m].
        """
        phase = np.asarray(phase, dtype=float)
        n = np.arange(self.harmonics + 1)
        angle = 2.0 * np.pi * phase[..., None] * n                          # (..., h+1)
        basis = np.stack([np.cos(angle), np.sin(angle)], axis=-1)           # (..., h+1, 2)
        Fe = np.einsum("...nk,ink->...i", basis, self.equilibrium)
        C = np.einsum("...nk,ijnk->...ij", basis, self.linear)
        D = np.einsum("...nk,ijnk->...ij", basis, self.quadratic)
        p = np.asarray(p)
        return Fe + np.einsum("...ij,...j->...i", C, p) + np.einsum("...ij,...j->...i", D, p * p)

    def body_loads(self, chi, phase) -> Loads:
        """Loads at body states and wingbeat phases, about the fitted flyer's centre of mass.

        Parameters
        ----------
        chi : array_like
            Body states (..., 4) [m/s, m/s, rad/s, rad].
        phase : array_like
            Wingbeat phases t / T [-], broadcasting against ``chi.shape[:-1]``.

        Returns
        -------
        Loads
            X, Z [N] and M [N m].
        """
        chi = np.asarray(chi)
        shape = np.broadcast_shapes(chi.shape[:-1], np.shape(phase))
        F = self.evaluate(np.broadcast_to(self.dimensionless(chi), shape + (3,)), np.broadcast_to(phase, shape))
        return Loads(F[..., 0], F[..., 1], F[..., 2])

    def series(self, term: str, phase) -> np.ndarray:
        """One term's coefficient functions at the given phases.

        Parameters
        ----------
        term : {"equilibrium", "linear", "quadratic"}
            The term.
        phase : array_like
            Wingbeat phases t / T (nt,) [-].

        Returns
        -------
        numpy.ndarray
            Equilibrium (nt, 3) [N, N, N m], or linear / quadratic (nt, 3, 3) per unit p or p^2.
        """
        n = np.arange(self.harmonics + 1)
        angle = 2.0 * np.pi * np.asarray(phase, dtype=float)[..., None] * n
        basis = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
        coeffs = {"equilibrium": self.equilibrium, "linear": self.linear, "quadratic": self.quadratic}[term]
        spec = "tnk,ink->ti" if term == "equilibrium" else "tnk,ijnk->tij"
        return np.einsum(spec, basis, coeffs)


def wing_motion(flyer) -> np.ndarray:
    """Stroke, pitch and elevation angles of a flyer at KINEMATIC_CHECK_PHASES.

    A surrogate holds only for a wing that moves the same.

    Parameters
    ----------
    flyer : Flyer
        The flyer.

    Returns
    -------
    numpy.ndarray
        Shape (3, 16): phi, eta, theta [rad] (theta = 0 without elevation).
    """
    k = flyer.kinematics
    ks = k.evaluate(KINEMATIC_CHECK_PHASES * k.period)
    theta = np.zeros_like(ks.phi) if ks.theta is None else ks.theta
    return np.real(np.stack([ks.phi, ks.eta, theta]))


class SurrogateState(NamedTuple):
    """What a surrogate needs of the kinematics: the wingbeat phase.

    Parameters
    ----------
    phase : numpy.ndarray
        Wingbeat phase t / T + start phase, mod 1 [-].
    """

    phase: np.ndarray


class SurrogateModel(LoadModel):
    """A :class:`Surrogate` behind the load-model contract (registered as ``surrogate``).

    It holds only for the kinematics and wing it was identified at: it refuses a flyer whose wing
    moves otherwise, and a trim that would change the kinematics. Another hinge offset is taken
    by the moment shift of seed 002 Sec. 2.3, M' = M - dx_h Z.

    Parameters
    ----------
    flyer : Flyer
        The flyer (its kinematics must be the fitted ones; mass and pitch inertia may differ).
    parameters : mapping, optional
        Unused (the surrogate has no parameters); accepted for the contract.
    argument : str, optional
        Path of the surrogate NetCDF file (``surrogate:PATH``); needed unless ``surrogate`` is given.
    surrogate : Surrogate, optional
        The surrogate object itself.
    start_phase : float
        Wingbeat phase t / T [-] at the body's t = 0 (seed 002 Sec. 3.2); taken mod 1; default 0.

    Raises
    ------
    InputError
        If ``start_phase`` is not finite, no surrogate or file is given, the file cannot be read,
        or the flyer's frequency, wing motion or flight condition differ from the fitted ones.

    References
    ----------
    .. [1] Effect of hindwings on the aerodynamics and passive dynamic stability of a hovering
       hawkmoth (seed 002; the stored text names neither its authors nor its journal).
       Eqs 5-6, Secs 2.3 and 3.2.
    """

    name = "surrogate"
    title = "Fourier + linear + quadratic force surrogate identified from a force source"
    reference = SEED_002
    requirements = ("the kinematics and wing the surrogate was identified at (any other body: mass, pitch inertia; "
                    "another hinge offset by the moment shift of seed 002 Sec. 2.3)")
    argument_help: ClassVar[str] = "the surrogate file: --loads surrogate:FILE.nc (flapdyn surrogate fit writes it)"
    fixed_kinematics: ClassVar[bool] = True

    def __init__(self, flyer, parameters=None, argument: str | None = None, surrogate: Surrogate | None = None,
                 start_phase: float = 0.0):
        if not (isinstance(start_phase, (int, float)) and math.isfinite(start_phase)):
            raise InputError("start_phase", start_phase, "a finite fraction of the period")
        self.start_phase = float(start_phase) % 1.0     # t = 0 of the body is this phase of the wingbeat (seed 002 Sec. 3.2)
        if surrogate is None:
            if not argument:
                raise InputError("aero.model", "surrogate", "give the surrogate file: surrogate:FILE.nc "
                                 "(flapdyn surrogate fit writes one)")
            surrogate = read_surrogate(argument)
        self.surrogate = surrogate
        self.argument = argument
        super().__init__(flyer, parameters)

    def bind(self) -> None:
        self._shift = self.flyer.body.hinge_offset - self.surrogate.hinge_offset     # dx_h [m]

    def check_flyer(self, flyer) -> None:
        s = self.surrogate
        T = flyer.kinematics.period
        if not math.isclose(T, s.period, rel_tol=1e-9):
            raise InputError("kinematics.frequency", flyer.kinematics.frequency,
                             f"the surrogate was identified at f = {1 / s.period:.6g} Hz; it holds only for the "
                             "kinematics it was fitted at (fit another: flapdyn surrogate fit)")
        worst = float(np.max(np.abs(wing_motion(flyer) - s.wing_motion)))
        if worst > KINEMATIC_TOLERANCE:
            raise InputError("kinematics", f"{math.degrees(worst):.3g} deg off", "the surrogate holds only for the "
                             "wing motion it was identified at (a trim or an override changed it): analyze with "
                             "--trim none, or fit a surrogate at these kinematics (flapdyn surrogate fit)")
        if not flyer.flight.hover and np.allclose(s.reference_state[:2], 0.0):
            raise InputError("flight.speed", flyer.flight.speed, "the surrogate was identified at hover")

    def kinematics(self, t, order: int | None = None) -> SurrogateState:
        return SurrogateState(np.mod(np.asarray(t, dtype=float) / self.surrogate.period + self.start_phase, 1.0))

    def started_at(self, phase: float) -> "SurrogateModel":
        """The same surrogate with the body's t = 0 at ``phase`` of the wingbeat.

        Parameters
        ----------
        phase : float
            Wingbeat phase t / T [-] (taken mod 1).

        Returns
        -------
        SurrogateModel
            A shallow copy with the new start phase.
        """
        new = object.__new__(type(self))
        new.__dict__.update(self.__dict__)
        new.start_phase = float(phase) % 1.0
        return new

    @classmethod
    def stack(cls, models) -> "SurrogateBatch":
        return SurrogateBatch(models)

    def evaluate(self, chi, ks) -> Loads:
        X, Z, M = self.surrogate.body_loads(chi, ks.phase)
        if self._shift:
            M = M - self._shift * Z                 # the hinge dx_h further forward of the CoM (Sec. 2.3)
        return Loads(X, Z, M)

    def describe(self) -> dict:
        out = super().describe()
        s = self.surrogate
        out.update(file=self.argument, source=s.attrs.get("source_kind", ""), harmonics=s.harmonics,
                   u_ref_m_s=s.u_ref, chord_m=s.chord, identified_ranges={a: list(map(float, s.ranges[j]))
                                                                         for j, a in enumerate(AXES)})
        return out

    def attrs(self) -> dict:
        out = super().attrs()
        out["loads_surrogate_file"] = str(self.argument or "")
        return out

    def summary(self) -> str:
        return f"{self.name} ({self.argument or 'in memory'}; from the {self.surrogate.attrs.get('source_kind', '?')} " \
               f"source, h = {self.surrogate.harmonics})"

    @classmethod
    def flyer_values(cls, argument: str) -> tuple[str, dict]:
        """Name and flat dotted values of the flyer the surrogate in ``argument`` was fitted to.

        Parameters
        ----------
        argument : str
            Path of the surrogate file.

        Returns
        -------
        tuple of (str, dict)
            Flyer name and its flyer-file values.
        """
        s = read_surrogate(argument)
        return s.flyer_name, dict(s.flyer_values)

    def range_notes(self, chi) -> list[str]:
        """Where body states leave the identified ranges of p (one note per axis).

        Parameters
        ----------
        chi : array_like
            Body states (..., 4) [m/s, m/s, rad/s, rad].

        Returns
        -------
        list of str
            Notes; empty when every state is inside.
        """
        s = self.surrogate
        p = np.real(s.dimensionless(np.asarray(chi)))
        notes = []
        for j, axis in enumerate(AXES):
            lo, hi = s.ranges[j]
            v = p[..., j]
            finite = v[np.isfinite(v)]
            slack = 1e-9 * max(1.0, abs(lo), abs(hi))            # a run started at the range's edge is inside
            outside = (finite < lo - slack) | (finite > hi + slack)
            if outside.any():
                frac = float(np.mean(outside))
                share = "under 1" if frac < 0.01 else f"{100 * frac:.0f}"
                notes.append(f"{axis} / {'U_ref' if axis != 'q' else '(U_ref / C_m)'} reached {finite.min():.3g} .. "
                             f"{finite.max():.3g}, outside the identified {lo:.3g} .. {hi:.3g} ({share} % of the "
                             "samples): the surrogate extrapolates there")
        return notes


class SurrogateBatch(BatchedLoads):
    """Surrogate models evaluated as one array computation when they share one Surrogate.

    For example one per start phase, or per body (mass, inertia, hinge offset); models of
    different surrogates are evaluated member by member.

    Parameters
    ----------
    models : sequence of SurrogateModel
        The members.
    """

    def __init__(self, models):
        super().__init__(models)
        self._shared = len({id(m.surrogate) for m in self.models}) == 1
        self._shift = np.array([m._shift for m in self.models])

    def evaluate(self, chi, ks) -> Loads:
        if not self._shared:
            return super().evaluate(chi, ks)
        X, Z, M = self.models[0].surrogate.body_loads(chi, ks.phase)
        shift = self._shift.reshape((-1,) + (1,) * (Z.ndim - 1))       # the batch axis first
        return Loads(X, Z, M - shift * Z)


# ---------------------------------------------------------------------------- the file format

def write_surrogate(s: Surrogate, path) -> None:
    """Write the surrogate as a CF-1.10 NetCDF file (read back by :func:`read_surrogate`).

    Parameters
    ----------
    s : Surrogate
        The surrogate.
    path : str or path-like
        Output file (written with the scipy NetCDF engine).
    """
    import xarray as xr

    h = s.harmonics
    coords = {"output": list(OUTPUTS), "axis": list(AXES), "term": ["linear", "quadratic"],
              "harmonic": np.arange(h + 1), "part": list(PARTS), "bound": ["low", "high"]}
    units = {"X": "N", "Z": "N", "M": "N m"}
    ds = xr.Dataset(
        {"equilibrium": (("output", "harmonic", "part"), s.equilibrium,
                         {"units": "N or N m (see output_units)", "long_name": "Fourier coefficients of the loads at "
                          "the reference (trim) state F_ie(t) (seed 002 eq. 6)"}),
         "perturbation": (("output", "term", "axis", "harmonic", "part"), np.stack([s.linear, s.quadratic], axis=1),
                          {"units": "N or N m per unit p (linear) or p^2 (quadratic)", "long_name": "Fourier "
                           "coefficients of C_ij(t) (linear) and D_ij(t) (quadratic) (seed 002 eq. 6)"}),
         "identified_range": (("axis", "bound"), s.ranges, {"units": "1", "long_name": "smallest and largest "
                              "dimensionless perturbation p of each axis in the fit"}),
         "reference_state": (("state",), s.reference_state, {"units": "m/s, m/s, rad/s, rad", "long_name":
                             "body state chi_ref = (u, w, q, theta) the perturbations are measured from"}),
         "wing_motion": (("angle", "check_phase"), s.wing_motion, {"units": "rad", "long_name": "stroke, pitch and elevation "
                         "angle of the fitted flyer at the check phases (a flyer must move its wing the same)"})},
        coords={**coords, "state": ["u", "w", "q", "theta"], "angle": ["phi", "eta", "theta"],
                "check_phase": KINEMATIC_CHECK_PHASES},
    )
    meanings = {"output": "load: X, Z [N] and M [N m] of both wings in flapdyn body axes (x forward, z down, M nose "
                          "up, about the centre of mass)",
                "axis": "perturbation component: p = (du / U_ref, dw / U_ref, dq C_m / U_ref)",
                "term": "linear C_ij(t) p_j or quadratic D_ij(t) p_j^2", "harmonic": "Fourier harmonic n of the "
                "wingbeat frequency", "part": "cos(2 pi n t / T) or sin(2 pi n t / T)", "bound": "low or high",
                "state": "body state component", "angle": "wing angle", "check_phase": "wingbeat phase t / T"}
    for name, text in meanings.items():
        ds[name].attrs.update(units="1", long_name=text)
    ds["output"].attrs["output_units"] = json.dumps(units)
    if s.runs is not None:
        ds = xr.merge([ds, s.runs], combine_attrs="override")
    import flapdyn

    ds.attrs = {"Conventions": "CF-1.10", "title": f"flapdyn force surrogate of {s.flyer_name} (seed 002 eqs 5-6)",
                "source": f"flapdyn {flapdyn.__version__}", "flapdyn_version": flapdyn.__version__,
                "flapdyn_surrogate": 1, "period_s": s.period, "frequency_hz": 1.0 / s.period, "u_ref_m_s": s.u_ref,
                "chord_m": s.chord, "hinge_offset_m": s.hinge_offset, "harmonics": h, "flyer": s.flyer_name,
                "flyer_values": json.dumps(s.flyer_values), "axes": "flapdyn body axes: x forward, z down, M nose up",
                "perturbation": "body velocity relative to still air minus the reference state, in body axes",
                **{k: (v if isinstance(v, (str, int, float)) else json.dumps(v)) for k, v in s.attrs.items()}}
    ds.to_netcdf(path, engine="scipy")


_CACHE: dict = {}


def read_surrogate(path) -> Surrogate:
    """Read a surrogate file written by :func:`write_surrogate` (cached by path, time and size).

    Parameters
    ----------
    path : str or path-like
        The NetCDF file.

    Returns
    -------
    Surrogate
        The surrogate, with the identification runs when the file has them.

    Raises
    ------
    InputError
        Naming the file if it cannot be read, is not NetCDF, is not a flapdyn surrogate file, or
        lacks a variable.
    """
    path = os.fspath(path)
    try:
        stat = os.stat(path)
    except OSError as exc:
        raise InputError("surrogate", path, f"cannot be read ({exc.strerror})") from None
    key = (os.path.abspath(path), stat.st_mtime_ns, stat.st_size)
    if key not in _CACHE:
        _CACHE.clear()
        _CACHE[key] = _read(path)
    return _CACHE[key]


def _read(path: str) -> Surrogate:
    import xarray as xr

    try:
        ds = xr.open_dataset(path, engine="scipy").load()
    except (OSError, ValueError, TypeError) as exc:
        raise InputError("surrogate", path, f"not a NetCDF file ({type(exc).__name__}: {exc})") from None
    if ds.attrs.get("flapdyn_surrogate") != 1:
        raise InputError("surrogate", path, "not a flapdyn surrogate file (flapdyn surrogate fit writes them)")
    try:
        pert = ds["perturbation"].transpose("output", "term", "axis", "harmonic", "part").values
        attrs = {k: v for k, v in ds.attrs.items() if k not in ("flyer_values",)}
        runs = ds[[v for v in ds.data_vars if "run" in ds[v].dims]] if "run" in ds.dims else None
        return Surrogate(
            equilibrium=ds["equilibrium"].transpose("output", "harmonic", "part").values,
            linear=pert[:, 0], quadratic=pert[:, 1], period=float(ds.attrs["period_s"]),
            u_ref=float(ds.attrs["u_ref_m_s"]), chord=float(ds.attrs["chord_m"]),
            reference_state=ds["reference_state"].values, ranges=ds["identified_range"].values,
            hinge_offset=float(ds.attrs["hinge_offset_m"]), wing_motion=ds["wing_motion"].values,
            flyer_name=str(ds.attrs.get("flyer", "")), flyer_values=json.loads(ds.attrs.get("flyer_values", "{}")),
            attrs=attrs, runs=runs)
    except KeyError as exc:
        raise InputError("surrogate", path, f"a surrogate file without {exc.args[0]!r}: written by another version?") \
            from None
