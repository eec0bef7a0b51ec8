"""The plain way: the seed-000 model written as a script would write it, one time step and one
blade element at a time in scalar Python, in the seed's own lift/drag form

    l = 1/2 rho A c |v|^2 sin 2a + rho Gamma |v| sgn(U),  d = rho A c |v|^2 sin^2 a,
    a = alpha_eta + alpha_i, alpha_i = atan(w_eff / |U|),
    H' = d cos(alpha_i) - l sin(alpha_i), V' = l cos(alpha_i) + d sin(alpha_i),
    X' = -sgn(U) H' cos(phi), Z' = -V',
    M' = -Z' (dx c cos(phi) cos(eta) + x_h + r sin(phi)) - X' dx c sin(eta) + tau_v cos(phi)

(seed 000 eqs 2-7 before linearization), trimmed with scipy brentq and differentiated by
central finite differences. `flapdyn bench` times it against the array code; the tests use it
as an independent check of the vector (normal-force) form in flapdyn.aero.quasi_steady.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from flapdyn.models.flyer import Flyer

TIME_STEPS = 200     # uniform midpoint steps per cycle
SPAN_ELEMENTS = 50   # blade elements per wing (seed 001 M&M uses 50)


def section_loads(flyer: Flyer, chi, r, c, phi, dphi, eta, deta, mu1: float = 0.2, mu2: float = 0.2):
    """X', Z', M' of one wing's blade element per unit span, at one section and one instant.

    Parameters
    ----------
    flyer : Flyer
        Its air density and lift factor, hinge and chord position.
    chi : sequence of float
        Body state (u, w, q, theta) [m/s, m/s, rad/s, rad].
    r, c : float
        Spanwise station [m] and chord there [m].
    phi, dphi, eta, deta : float
        Stroke angle [rad], its rate [rad/s], wing pitch [rad], its rate [rad/s].
    mu1, mu2 : float, optional
        Viscous damping constants of the quasi-steady model [1].

    Returns
    -------
    tuple of float
        X', Z' [N/m] and M' [N] in body axes.

    References
    ----------
    .. [1] Taha, H. E., Hajj, M. R. & Nayfeh, A. H. (2014). Longitudinal flight dynamics of
       hovering MAVs/insects. J. Guid. Control Dyn. 37(3), 970-978 (seed 000), eqs 2-7.
    """
    rho, A = flyer.environment.air_density, flyer.lift_factor
    x_h, dx, x0 = flyer.body.hinge_offset, flyer.body.cp_offset, flyer.body.hinge_chord_fraction
    u, w, q = chi[0], chi[1], chi[2]
    U = r * dphi + u * math.cos(phi)
    w_eff = w - q * (x_h + r * math.sin(phi))
    if U == 0.0:
        return 0.0, 0.0, 0.0
    sgn = 1.0 if U > 0 else -1.0
    speed = math.hypot(U, w_eff)
    alpha_i = math.atan(w_eff / abs(U))
    alpha = (eta if U > 0 else math.pi - eta) + alpha_i
    omega = deta + q * math.cos(phi)
    gamma = math.pi * c * c * (0.75 - x0) * omega
    lift = 0.5 * rho * A * c * speed**2 * math.sin(2 * alpha) + rho * gamma * speed * sgn
    drag = rho * A * c * speed**2 * math.sin(alpha) ** 2
    H = drag * math.cos(alpha_i) - lift * math.sin(alpha_i)
    V = lift * math.cos(alpha_i) + drag * math.sin(alpha_i)
    X = -sgn * H * math.cos(phi)
    Z = -V
    tau = -math.pi / 16 * rho * c**4 * (mu1 * flyer.kinematics.frequency + mu2 * abs(omega)) * omega
    M = -Z * (dx * c * math.cos(phi) * math.cos(eta) + x_h + r * math.sin(phi)) - X * dx * c * math.sin(eta) \
        + tau * math.cos(phi)
    return X, Z, M


def _damping_constants(flyer: Flyer) -> dict:
    """mu1, mu2 of the flyer's quasi-steady model ([aero.quasi_steady] or the defaults)."""
    from flapdyn.aero.quasi_steady import QuasiSteadyModel

    return QuasiSteadyModel(flyer).values


def _grids(flyer: Flyer, t, t_weights, r, r_weights):
    """Times and radii with their weights (uniform midpoints unless given) and the chords."""
    if t is None:
        n = TIME_STEPS
        t = [(i + 0.5) * flyer.kinematics.period / n for i in range(n)]
        t_weights = [1.0 / n] * n
    if r is None:
        R, n = flyer.wing.length, SPAN_ELEMENTS
        r = [(j + 0.5) * R / n for j in range(n)]
        r_weights = [R / n] * n
    return t, t_weights, r, r_weights, [float(flyer.wing.chord(rj)) for rj in r]


def mean_loads(flyer: Flyer, chi=(0.0, 0.0, 0.0, 0.0), t=None, t_weights=None, r=None, r_weights=None):
    """Cycle-mean loads of both wings by explicit loops over time steps and blade elements.

    Parameters
    ----------
    flyer : Flyer
    chi : sequence of float, optional
        Body state (u, w, q, theta) [m/s, m/s, rad/s, rad] (default hover, 0).
    t, t_weights, r, r_weights : array_like, optional
        Time nodes [s] and span nodes [m] with their weights (default TIME_STEPS uniform midpoints
        per cycle, SPAN_ELEMENTS blade elements).

    Returns
    -------
    tuple of float
        Mean X, Z [N] and M [N m].
    """
    t, t_weights, r, r_weights, chords = _grids(flyer, t, t_weights, r, r_weights)
    mu = _damping_constants(flyer)
    total = [0.0, 0.0, 0.0]
    for ti, wt in zip(t, t_weights):
        ks = flyer.kinematics.evaluate(np.array([ti]))
        phi, dphi, eta, deta = float(ks.phi[0]), float(ks.dphi[0]), float(ks.eta[0]), float(ks.deta[0])
        for rj, cj, wr in zip(r, chords, r_weights):
            X, Z, M = section_loads(flyer, chi, rj, cj, phi, dphi, eta, deta, mu["mu1"], mu["mu2"])
            total[0] += 2 * wt * wr * X
            total[1] += 2 * wt * wr * Z
            total[2] += 2 * wt * wr * M
    return tuple(total)


def trim_alpha(flyer: Flyer) -> Flyer:
    """SFTC trim of the mean angle of attack by brentq on the looped mean lift.

    Returns
    -------
    Flyer
        The flyer with the alpha that balances mean lift and weight.
    """
    from flapdyn.studies.trim import set_variable

    W = flyer.weight
    alpha = brentq(lambda a: -mean_loads(set_variable(flyer, "alpha", a))[1] - W, 1e-4, math.pi / 4, xtol=1e-12)
    return set_variable(flyer, "alpha", alpha)


def finite_difference_derivatives(flyer: Flyer, step: float = 1e-6) -> np.ndarray:
    """Cycle-averaged derivatives by central differences of the looped mean loads.

    Parameters
    ----------
    flyer : Flyer
    step : float, optional
        Difference step in u [m/s], w [m/s] and q [rad/s].

    Returns
    -------
    numpy.ndarray
        [[Xu, Xw, Xq], [Zu, Zw, Zq], [Mu, Mw, Mq]] per unit mass / pitch inertia [1/s, 1/s, m/s;
        ...; 1/(m s), 1/(m s), 1/s].
    """
    scale = np.array([1 / flyer.body.mass, 1 / flyer.body.mass, 1 / flyer.body.pitch_inertia])
    out = np.zeros((3, 3))
    for j in range(3):
        plus = [0.0] * 4
        minus = [0.0] * 4
        plus[j], minus[j] = step, -step
        out[:, j] = (np.array(mean_loads(flyer, plus)) - np.array(mean_loads(flyer, minus))) / (2 * step) * scale
    return out


def averaged_eigenvalues(flyer: Flyer) -> np.ndarray:
    """The whole averaged hover job the plain way: trim, derivatives, matrix, eigenvalues.

    Returns
    -------
    numpy.ndarray
        The four eigenvalues [1/s] of the cycle-averaged system at the trim state.
    """
    trimmed = trim_alpha(flyer)
    A = np.zeros((4, 4))
    A[:3, :3] = finite_difference_derivatives(trimmed)
    A[0, 3] = -trimmed.environment.gravity
    A[3, 2] = 1.0
    return np.linalg.eigvals(A)


# --- the whole stability report the plain way: scipy integrators with a Python callback per step

def _plain_jacobian(system, x, t, step=1e-6):
    """dF/dx at one time by central differences of the system's right-hand side."""
    n = len(x)
    J = np.zeros((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = step
        J[:, j] = (system.rhs(x + e, np.array([t]))[0] - system.rhs(x - e, np.array([t]))[0]) / (2 * step)
    return J


def plain_lambda12(system, x, samples: int = 400):
    """Lambda_1 + Lambda_2 at x on a uniform grid.

    F and dF/dx per time step in a loop, the running integrals by scipy's cumulative trapezoid.

    Parameters
    ----------
    system : PeriodicSystem
    x : array_like
        State (n,) at which to average.
    samples : int, optional
        Uniform time samples per period.

    Returns
    -------
    numpy.ndarray
        (n, n) Jacobian of the second-order averaged field [1/s].
    """
    from scipy.integrate import cumulative_trapezoid

    T = system.period
    t = np.linspace(0.0, T, samples + 1)
    F = np.array([system.rhs(x, np.array([ti]))[0] for ti in t])
    J = np.array([_plain_jacobian(system, x, ti) for ti in t])
    V1 = cumulative_trapezoid(F, t, axis=0, initial=0.0)
    W1 = cumulative_trapezoid(J, t, axis=0, initial=0.0)
    bracket = np.einsum("tij,tj->ti", J, V1) - np.einsum("tij,tj->ti", W1, F)
    return np.trapezoid(F, t, axis=0) / T + 0.5 * np.trapezoid(bracket, t, axis=0) / T


def plain_floquet_hover(system, rtol: float = 1e-9):
    """Monodromy of the linear periodic system about hover by solve_ivp (RK45) on Phi' = A(t) Phi.

    Parameters
    ----------
    system : PeriodicSystem
    rtol : float, optional
        solve_ivp's relative tolerance.

    Returns
    -------
    numpy.ndarray
        (n, n) monodromy matrix.
    """
    from scipy.integrate import solve_ivp

    n = system.dimension
    x0 = np.zeros(n)
    rhs = lambda t, y: (_plain_jacobian(system, x0, t) @ y.reshape(n, n)).ravel()
    sol = solve_ivp(rhs, (0.0, system.period), np.eye(n).ravel(), rtol=rtol, atol=1e-12)
    return sol.y[:, -1].reshape(n, n)


def plain_periodic_orbit(system, rtol: float = 1e-10, fd_step: float = 1e-6):
    """Periodic orbit by scipy fsolve on x -> flow_T(x) - x, and its monodromy by central differences of the flow.

    Parameters
    ----------
    system : PeriodicSystem
    rtol : float, optional
        solve_ivp's relative tolerance.
    fd_step : float, optional
        Difference step of the monodromy (state units).

    Returns
    -------
    x : numpy.ndarray
        The orbit's state at t = 0.
    M : numpy.ndarray
        Its (n, n) monodromy matrix.
    """
    from scipy.integrate import solve_ivp
    from scipy.optimize import fsolve

    T = system.period
    rhs = lambda t, x: system.rhs(x, np.array([t]))[0]
    flow = lambda x: solve_ivp(rhs, (0.0, T), x, rtol=rtol, atol=1e-12).y[:, -1]
    x = fsolve(lambda x: flow(x) - x, np.zeros(system.dimension), xtol=1e-10)
    M = np.column_stack([(flow(x + fd_step * e) - flow(x - fd_step * e)) / (2 * fd_step)
                         for e in np.eye(system.dimension)])
    return x, M


def full_report(flyer: Flyer):
    """The full hover report the plain way: trim, derivatives, Lambda_1 + Lambda_2, both Floquet analyses.

    Returns
    -------
    tuple
        (Lambda_1 + Lambda_2 Jacobian at hover [1/s], Floquet multipliers about hover, the
        orbit's state at t = 0, the orbit's Floquet multipliers).
    """
    from flapdyn.systems.hover import hover_system

    trimmed = trim_alpha(flyer)
    finite_difference_derivatives(trimmed)
    system = hover_system(trimmed)
    x0 = np.zeros(4)
    step = 1e-6
    A12 = np.column_stack([(plain_lambda12(system, x0 + step * e) - plain_lambda12(system, x0 - step * e)) / (2 * step)
                           for e in np.eye(4)])
    M_hover = plain_floquet_hover(system)
    x_orbit, M_orbit = plain_periodic_orbit(system)
    return A12, np.linalg.eigvals(M_hover), x_orbit, np.linalg.eigvals(M_orbit)


def model_report(model, aero: str = "linearized", trim: bool = True):
    """The whole report for any load model (aero/loads.py) the plain way.

    The trim of the flyer file's variables by scipy least_squares on cycle-mean loads sampled at
    TIME_STEPS uniform midpoints, the derivatives by central differences of those means, then
    Lambda_2 and both Floquet analyses by SciPy loops as in :func:`full_report`.

    Parameters
    ----------
    model : LoadModel
    aero : {'linearized', 'full'}, optional
        The loads of the time-periodic system.
    trim : bool, optional
        False: the flyer as given (for a surrogate).

    Returns
    -------
    tuple
        (derivatives (3, 3), Lambda_1 + Lambda_2 Jacobian, multipliers about hover, orbit state,
        orbit multipliers).
    """
    from scipy.optimize import least_squares

    from flapdyn.studies.trim import BOUNDS, balance_residual, get_variable, set_variable
    from flapdyn.systems.hover import hover_system

    flyer = model.flyer
    names = flyer.defaults.trim_for
    t = (np.arange(TIME_STEPS) + 0.5) * flyer.kinematics.period / TIME_STEPS

    def bound(x):
        f = flyer
        for n, v in zip(names, x):
            f = set_variable(f, n, float(v))
        return model.for_flyer(f)

    def mean(m, chi):
        return np.array([np.mean(v) for v in m.loads(chi, t)])

    if trim:
        x0 = [get_variable(flyer, n) for n in names]
        lo, hi = zip(*(BOUNDS[n] for n in names))
        sol = least_squares(lambda x: balance_residual(bound(x).flyer, mean(bound(x), bound(x).flyer.trim_state())),
                            x0, bounds=(lo, hi), xtol=1e-12, ftol=1e-12)
        trimmed = bound(sol.x)
    else:
        trimmed = model
    chi0 = trimmed.flyer.trim_state()
    step = 1e-6
    derivatives = np.column_stack([(mean(trimmed, chi0 + step * e) - mean(trimmed, chi0 - step * e)) / (2 * step)
                                   for e in np.eye(4)[:3]])        # the work of the derivatives, timed
    system = hover_system(trimmed, aero)
    x = np.zeros(4)
    A12 = np.column_stack([(plain_lambda12(system, x + step * e) - plain_lambda12(system, x - step * e)) / (2 * step)
                           for e in np.eye(4)])
    M_hover = plain_floquet_hover(system)
    x_orbit, M_orbit = plain_periodic_orbit(system)
    return derivatives, A12, np.linalg.eigvals(M_hover), x_orbit, np.linalg.eigvals(M_orbit)


def plain_rk4(system, x0, cycles: int, steps_per_period: int = 100):
    """One run the plain way: the same RK4 steps, the right-hand side called at every stage.

    Parameters
    ----------
    system : PeriodicSystem
    x0 : array_like
        Initial state (n,), one run.
    cycles : int
        Periods to integrate.
    steps_per_period : int, optional
        RK4 steps per period.

    Returns
    -------
    numpy.ndarray
        (cycles * steps_per_period + 1, n) states at the step times.
    """
    from flapdyn.analysis.fixed_step import step_bounds

    bounds = step_bounds(system, steps_per_period)
    x = np.asarray(x0, dtype=float)
    path = [x]
    f = lambda t, y: system.rhs(y, np.array([t]))[0]
    for c in range(cycles):
        for a, b in zip(bounds[:-1], bounds[1:]):
            t, h = c * system.period + a, b - a
            k1 = f(t, x)
            k2 = f(t + h / 2, x + h / 2 * k1)
            k3 = f(t + h / 2, x + h / 2 * k2)
            k4 = f(t + h, x + h * k3)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            path.append(x)
    return np.array(path)


# --- the seed-001 refined unsteady model the plain way
# (flapdyn.aero.unsteady): each point of the wing moved as a 3-vector in body axes (x forward,
# y right, z down) by the rigid-body formulas, the body turning at q with u, w, q frozen; then the
# seed's wing-frame loads with alpha = atan(V_zw / V_xw) as printed; one section, one instant.

def _v_add(*vectors):
    return tuple(sum(parts) for parts in zip(*vectors))


def _v_scale(k, v):
    return tuple(k * x for x in v)


def _v_dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def _v_cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def unsteady_section_loads_scalar(flyer: Flyer, chi, r, c, phi, dphi, ddphi, eta, deta, ddeta, cd_0, cd_90):
    """X', Z', M' of one blade element by the seed-001 refined unsteady model, at one instant.

    Parameters
    ----------
    flyer : Flyer
    chi : sequence of float
        Body state (u, w, q, theta) [m/s, m/s, rad/s, rad].
    r, c : float
        Spanwise station [m] and chord there [m].
    phi, dphi, ddphi, eta, deta, ddeta : float
        Stroke and pitch angles [rad], rates [rad/s], accelerations [rad/s^2].
    cd_0, cd_90 : float
        Drag coefficients C_D0 and C_D(pi/2) [1].

    Returns
    -------
    tuple of float
        X', Z' [N/m] and M' [N].

    References
    ----------
    .. [1] Taha, H. E., Kiani, M., Hedrick, T. L. & Greeter, J. S. M. (2020). Vibrational control:
       a hidden stabilization mechanism in insect flight. Sci. Robot. 5, eabb1502 (seed 001),
       Materials and Methods.
    """
    rho, cla = flyer.environment.air_density, flyer.wing.lift_slope
    x0, dx = flyer.body.hinge_chord_fraction, flyer.body.cp_offset
    delta = flyer.flight.stroke_plane_tilt
    u, w, q = chi[0], chi[1], chi[2]
    e_s, e_y, n_up = (math.cos(delta), 0.0, math.sin(delta)), (0.0, 1.0, 0.0), (math.sin(delta), 0.0, -math.cos(delta))
    e_r = _v_add(_v_scale(math.sin(phi), e_s), _v_scale(math.cos(phi), e_y))      # out along the right wing
    e_t = _v_add(_v_scale(math.cos(phi), e_s), _v_scale(-math.sin(phi), e_y))     # downstroke direction
    x_w = _v_add(_v_scale(math.cos(eta), e_t), _v_scale(math.sin(eta), n_up))     # chord, to the leading edge
    z_w = _v_add(_v_scale(-math.sin(eta), e_t), _v_scale(math.cos(eta), n_up))
    root = (flyer.body.hinge_offset, 0.0, 0.0)
    arm_h = _v_scale(r, e_r)                                                      # hinge point from the root
    arm_m = _v_add(arm_h, _v_scale((x0 - 0.5) * c, x_w))                          # mid chord from the root
    body_v, body_w = (u, 0.0, w), (0.0, q, 0.0)
    wing_w = _v_add(_v_scale(dphi, n_up), _v_scale(deta, e_r))                    # relative to the body
    wing_dw = _v_add(_v_scale(ddphi, n_up), _v_scale(ddeta, e_r), _v_scale(deta * dphi, _v_cross(n_up, e_r)))
    hinge = _v_add(root, arm_h)
    mid = _v_add(root, arm_m)
    v_hinge = _v_add(body_v, _v_cross(body_w, hinge), _v_cross(wing_w, arm_h))
    a_mid = _v_add(_v_cross(body_w, body_v), _v_cross(body_w, _v_cross(body_w, mid)),
                   _v_scale(2.0, _v_cross(body_w, _v_cross(wing_w, arm_m))),
                   _v_cross(wing_dw, arm_m), _v_cross(wing_w, _v_cross(wing_w, arm_m)))
    V_x, V_z = _v_dot(v_hinge, x_w), _v_dot(v_hinge, z_w)
    omega = _v_dot(_v_add(body_w, wing_w), e_r)
    domega = _v_dot(_v_add(wing_dw, _v_cross(body_w, wing_w)), e_r)
    a_z = _v_dot(a_mid, z_w)
    alpha = math.atan2(V_z, V_x)     # atan(V_z / V_x) up to pi, which sin 2a, cos^2 a, sin^2 a do not see
    speed = math.hypot(V_x, V_z)
    gamma = -0.25 * c * cla * math.sin(2 * alpha) * speed + math.pi * c * c * (0.5 - dx) * omega
    F_v = 0.5 * rho * c * (cd_0 * math.cos(alpha) ** 2 + cd_90 * math.sin(alpha) ** 2) * speed
    m_a = math.pi / 4 * rho * c * c
    F_xw = -rho * gamma * V_z - F_v * V_x
    F_zw = rho * gamma * V_x - F_v * V_z - m_a * a_z
    M_yw = (rho * gamma * V_x - F_v * V_z) * c * dx + m_a / 6 * a_z * c - math.pi / 16 * rho * c**3 * V_x * omega \
        - math.pi / 128 * rho * c**4 * domega
    F = _v_add(_v_scale(F_xw, x_w), _v_scale(F_zw, z_w))
    return F[0], F[2], _v_cross(hinge, F)[1] + M_yw * e_r[1]


def unsteady_mean_loads(flyer: Flyer, chi=(0.0, 0.0, 0.0, 0.0), t=None, t_weights=None, r=None, r_weights=None,
                        cd_0=None, cd_90=None):
    """Cycle-mean loads of both wings by the refined unsteady model in explicit loops.

    Parameters
    ----------
    flyer : Flyer
    chi, t, t_weights, r, r_weights
        As for :func:`mean_loads`.
    cd_0, cd_90 : float, optional
        Drag coefficients (default: the flyer's [aero.unsteady] or the model's defaults).

    Returns
    -------
    tuple of float
        Mean X, Z [N] and M [N m].
    """
    if cd_0 is None or cd_90 is None:
        from flapdyn.aero.unsteady import UnsteadyModel

        values = UnsteadyModel(flyer).values
        cd_0 = values["cd_0"] if cd_0 is None else cd_0
        cd_90 = values["cd_90"] if cd_90 is None else cd_90
    t, t_weights, r, r_weights, chords = _grids(flyer, t, t_weights, r, r_weights)
    total = [0.0, 0.0, 0.0]
    for ti, wt in zip(t, t_weights):
        ks = flyer.kinematics.evaluate(np.array([ti]), order=2)
        angles = [float(v[0]) for v in (ks.phi, ks.dphi, ks.ddphi, ks.eta, ks.deta, ks.ddeta)]
        for rj, cj, wr in zip(r, chords, r_weights):
            loads = unsteady_section_loads_scalar(flyer, chi, rj, cj, *angles, cd_0, cd_90)
            for k in range(3):
                total[k] += 2 * wt * wr * loads[k]
    return tuple(total)


def surrogate_fit(flyer: Flyer, perturbations, samples: int = 200, harmonics: int = 10):
    """The seed-002 surrogate identification the plain way.

    Each run's loads at ``samples`` uniform times by scalar loops over the blade elements
    (:func:`section_loads`), the Fourier coefficients by explicit sums (the discrete Fourier
    transform of uniform samples), and C, D of each coefficient by the 2 x 2 normal equations of
    the runs along its axis.

    Parameters
    ----------
    flyer : Flyer
    perturbations : array_like
        (R, 3) constant perturbations (u, w, q) [m/s, m/s, rad/s], the first the reference run.
    samples : int, optional
        Uniform time samples per cycle.
    harmonics : int, optional
        Fourier harmonics h.

    Returns
    -------
    tuple of list
        (equilibrium coefficients, linear terms C, quadratic terms D).
    """
    t, _, r, r_weights, chords = _grids(flyer, None, None, None, None)
    t = [k * flyer.kinematics.period / samples for k in range(samples)]
    mu = _damping_constants(flyer)
    U = 4.0 * flyer.kinematics.stroke.amplitude * flyer.kinematics.frequency * flyer.wing.length
    scales = (U, U, U / flyer.wing.mean_chord)
    coeffs = []
    for p in perturbations:
        chi = (p[0], p[1], p[2], 0.0)
        history = []
        for ti in t:
            ks = flyer.kinematics.evaluate(np.array([ti]))
            phi, dphi, eta, deta = float(ks.phi[0]), float(ks.dphi[0]), float(ks.eta[0]), float(ks.deta[0])
            total = [0.0, 0.0, 0.0]
            for rj, cj, wr in zip(r, chords, r_weights):
                F = section_loads(flyer, chi, rj, cj, phi, dphi, eta, deta, mu["mu1"], mu["mu2"])
                for i in range(3):
                    total[i] += 2 * wr * F[i]
            history.append(total)
        run = []
        for i in range(3):
            row = [sum(h[i] for h in history) / samples]
            for n in range(1, harmonics + 1):
                row.append(2 / samples * sum(h[i] * math.cos(2 * math.pi * n * k / samples) for k, h in enumerate(history)))
                row.append(2 / samples * sum(h[i] * math.sin(2 * math.pi * n * k / samples) for k, h in enumerate(history)))
            run.append(row)
        coeffs.append(run)
    ref = coeffs[0]
    C = [[[0.0] * (2 * harmonics + 1) for _ in range(3)] for _ in range(3)]
    D = [[[0.0] * (2 * harmonics + 1) for _ in range(3)] for _ in range(3)]
    for j in range(3):
        rows = [(perturbations[k][j] / scales[j], coeffs[k]) for k in range(1, len(perturbations))
                if perturbations[k][j] != 0.0]
        s2 = sum(x ** 2 for x, _ in rows)
        s3 = sum(x ** 3 for x, _ in rows)
        s4 = sum(x ** 4 for x, _ in rows)
        det = s2 * s4 - s3 * s3
        for i in range(3):
            for c in range(2 * harmonics + 1):
                b1 = sum(x * (run[i][c] - ref[i][c]) for x, run in rows)
                b2 = sum(x * x * (run[i][c] - ref[i][c]) for x, run in rows)
                C[i][j][c] = (s4 * b1 - s3 * b2) / det
                D[i][j][c] = (s2 * b2 - s3 * b1) / det
    return ref, C, D
