"""Hover trim (seed 000 Sec. III.B) against the closed forms of seed 000.

SFTC, constant alpha, x_h = 0: mean lift = rho A I21 <phi'^2> sin(2 alpha) / 2, with
<phi'^2> = 2 pi^2 Phi^2 / T^2 (harmonic) or 16 Phi^2 / T^2 (triangular), so
  harmonic:   alpha = 1/2 asin(m g T^2 / (pi^2 rho A I21 Phi^2))
  triangular: alpha = 1/2 asin(m g T^2 / (8 rho A I21 Phi^2))
Here I21 = 2 S R^2 r2^2 (definition of r2) and A = C_La / 2 are computed by hand.
"""

import math
import re
from dataclasses import replace

import numpy as np
import pytest

import flapdyn
from flapdyn.aero.quasi_steady import quasi_steady_loads
from flapdyn.errors import InputError
from flapdyn.studies.trim import trim

# seed-000 hawkmoth (eq. 15)
R, S, R2 = 0.0519, 947.8e-6, 0.525
M_BODY, G, RHO = 1.648e-3, 9.81, 1.225
F0, PHI0 = 26.3, math.radians(60.5)


def lift_factor():
    ar = R * R / S
    cla = math.pi * ar / (1 + math.sqrt((ar / 2) ** 2 + 1))     # a0 = 2 pi
    return cla / 2


I21 = 2 * S * R**2 * R2**2
C = {"harmonic": math.pi**2, "triangular": 8.0}   # <phi'^2> T^2 / Phi^2 / 2


def closed_alpha(waveform, f=F0, phi=PHI0, mass=M_BODY, rho=RHO):
    return 0.5 * math.asin(mass * G / f**2 / (C[waveform] * rho * lift_factor() * I21 * phi**2))


def lift_ratio(waveform, alpha, f=F0, phi=PHI0):
    """mean lift / weight at constant alpha."""
    return C[waveform] * RHO * lift_factor() * I21 * phi**2 * f**2 * math.sin(2 * alpha) / (M_BODY * G)


def hawk(waveform="harmonic", **over):
    return flapdyn.load_flyer("hawkmoth", overrides={"kinematics.stroke.waveform": waveform, **over})


@pytest.mark.parametrize("waveform", ["harmonic", "triangular"])
def test_sftc_alpha_matches_closed_form(waveform):
    res = trim(hawk(waveform), "sftc", "alpha", sensitivity=False)
    assert res.success
    assert res.values["alpha"] == pytest.approx(closed_alpha(waveform), abs=1e-8)
    # the trimmed flyer carries the solved pitch on both half-strokes
    p = res.flyer.kinematics.pitch
    assert p.downstroke == p.upstroke == res.values["alpha"]
    assert res.lift_to_weight == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("waveform,deg", [("harmonic", 24.5), ("triangular", 34.4)])
def test_hawkmoth_trim_angles_from_design(waveform, deg):
    res = trim(hawk(waveform), "sftc", "alpha", sensitivity=False)
    assert math.degrees(res.values["alpha"]) == pytest.approx(deg, abs=0.06)


@pytest.mark.parametrize("waveform", ["harmonic", "triangular"])
@pytest.mark.parametrize("f,phi_deg,mass", [(30.0, 56.0, 1.648e-3), (26.3, 60.5, 1.2e-3)])
def test_sftc_alpha_closed_form_other_conditions(waveform, f, phi_deg, mass):
    fl = hawk(waveform, **{"kinematics.frequency": f, "kinematics.stroke.amplitude_deg": phi_deg,
                           "body.mass": mass})
    res = trim(fl, "sftc", "alpha", sensitivity=False)
    assert res.values["alpha"] == pytest.approx(closed_alpha(waveform, f, math.radians(phi_deg), mass), abs=1e-8)


def test_density_sensitivity_matches_closed_form():
    res = trim(hawk("harmonic"), "sftc", "alpha")
    d = res.sensitivity["per_percent_air_density"]["alpha"]
    expected = math.degrees(closed_alpha("harmonic", rho=1.01 * RHO) - closed_alpha("harmonic"))
    assert d == pytest.approx(expected, rel=1e-6)
    assert d < 0      # more air, less angle needed


@pytest.mark.parametrize("waveform", ["harmonic", "triangular"])
def test_amplitude_and_frequency_trims_invert_alpha_trim(waveform):
    base = hawk(waveform)
    a = trim(base, "sftc", "alpha", sensitivity=False).values["alpha"]
    fixed = hawk(waveform, **{"kinematics.pitch.downstroke_deg": math.degrees(a),
                              "kinematics.pitch.upstroke_deg": math.degrees(a)})
    # start both from wrong values
    amp = trim(fixed.replace(kinematics=replace(fixed.kinematics,
                                                stroke=fixed.kinematics.stroke.with_amplitude(math.radians(40)))),
               "sftc", "amplitude", sensitivity=False)
    assert amp.success
    assert amp.values["amplitude"] == pytest.approx(PHI0, rel=1e-9)
    freq = trim(fixed.replace(kinematics=replace(fixed.kinematics, frequency=18.0)), "sftc", "frequency",
                sensitivity=False)
    assert freq.success
    assert freq.values["frequency"] == pytest.approx(F0, rel=1e-9)
    # closed forms at another pitch: Phi^2 f^2 sin(2 alpha) = m g / (C rho A I21)
    alpha = math.radians(40.0)
    other = hawk(waveform, **{"kinematics.pitch.downstroke_deg": 40.0, "kinematics.pitch.upstroke_deg": 40.0})
    k = M_BODY * G / (C[waveform] * RHO * lift_factor() * I21 * math.sin(2 * alpha))
    assert trim(other, "sftc", "amplitude", sensitivity=False).values["amplitude"] == pytest.approx(
        math.sqrt(k) / F0, rel=1e-8)
    assert trim(other, "sftc", "frequency", sensitivity=False).values["frequency"] == pytest.approx(
        math.sqrt(k) / PHI0, rel=1e-8)


@pytest.mark.parametrize("waveform", ["harmonic", "triangular"])
def test_frequency_too_low_reports_shortfall_and_minimum(waveform):
    f = 20.0
    res = trim(hawk(waveform, **{"kinematics.frequency": f}), "sftc", "alpha")
    assert not res.success
    assert res.values == {}
    # largest lift at alpha = 45 deg: (f / f_min)^2 of the weight
    f_min = math.sqrt(M_BODY * G / (C[waveform] * RHO * lift_factor() * I21 * PHI0**2))
    short = 1 - (f / f_min) ** 2
    assert short > 0
    assert "\n" not in res.reason
    m = re.search(r"([0-9.]+) % short", res.reason)
    assert m and float(m.group(1)) == pytest.approx(100 * short, abs=0.051)
    m = re.search(r"at least ([0-9.]+) Hz", res.reason)
    assert m and float(m.group(1)) == pytest.approx(f_min, rel=5e-4)
    m = re.search(r"alpha = ([0-9.]+) deg", res.reason)
    assert m and float(m.group(1)) == pytest.approx(45.0, abs=0.051)
    assert res.info["minimum_frequency"] == pytest.approx(f_min, rel=1e-7)
    assert res.info["shortfall"] == pytest.approx(short, rel=1e-7)
    # just above the minimum it trims (near 45 deg)
    ok = trim(hawk(waveform, **{"kinematics.frequency": 1.001 * f_min}), "sftc", "alpha", sensitivity=False)
    assert ok.success and math.degrees(ok.values["alpha"]) == pytest.approx(45.0, abs=2.5)


def test_sftc_with_hinge_offset_raises():
    fl = flapdyn.load_flyer("hawkmoth", overrides={"body.hinge_offset": 0.005})
    with pytest.raises(InputError) as exc:
        trim(fl, "sftc", "alpha")
    assert exc.value.field == "body.hinge_offset"
    assert "body.hinge_offset" in str(exc.value) and "0.005" in str(exc.value)
    with pytest.raises(InputError, match="body.hinge_offset"):
        trim(flapdyn.load_flyer("hawkmoth_sun"), "sftc")


def test_aftc_hawkmoth_sun_balances():
    fl = flapdyn.load_flyer("hawkmoth_sun")
    res = trim(fl, sensitivity=False)
    assert res.method == "aftc"
    assert set(res.solved_for) == {"alpha_d", "alpha_u", "offset"}
    assert res.success
    assert max(abs(x) for x in res.residual) < 1e-9
    # independent check: finer time and span quadrature of the trimmed flyer's loads
    tr = res.flyer
    t, w = tr.kinematics.cycle_quadrature(48)
    X, Z, M = (np.dot(w, x) for x in quasi_steady_loads(tr, np.zeros(4), t, span_nodes=96))
    W = tr.weight
    assert abs(X / W) < 1e-8 and abs(Z / W + 1) < 1e-8 and abs(M / (W * tr.wing.length)) < 1e-8
    # the solution is what the trimmed flyer holds
    k = tr.kinematics
    assert k.pitch.downstroke == res.values["alpha_d"] and k.pitch.upstroke == res.values["alpha_u"]
    assert k.stroke.offset == res.values["offset"]
    assert k.frequency == F0 and k.stroke.amplitude == pytest.approx(PHI0)


def test_aftc_on_symmetric_flyer_finds_sftc_solution():
    res = trim(hawk("harmonic"), "aftc", ("alpha_d", "alpha_u", "offset"), sensitivity=False)
    assert res.success
    assert res.values["alpha_d"] == pytest.approx(closed_alpha("harmonic"), abs=1e-8)
    assert res.values["alpha_u"] == pytest.approx(closed_alpha("harmonic"), abs=1e-8)
    assert res.values["offset"] == pytest.approx(0.0, abs=1e-8)


@pytest.mark.parametrize("waveform", ["harmonic", "triangular"])
def test_trim_none_reports_lift_to_weight(waveform):
    fl = hawk(waveform)                      # file pitch 30 deg
    res = trim(fl, "none")
    want = lift_ratio(waveform, math.radians(30.0))
    assert res.lift_to_weight == pytest.approx(want, rel=1e-8)
    assert res.success is False
    assert f"{want:.4f}" in res.reason and "lift / weight" in res.reason
    assert res.residual[1] == pytest.approx(1 - want, rel=1e-7)
    # a trimmed flyer passes the 'none' check
    trimmed = trim(fl, "sftc", "alpha", sensitivity=False).flyer
    again = trim(trimmed, "none")
    assert again.success and again.reason == "" and again.lift_to_weight == pytest.approx(1.0, abs=1e-9)


def test_bad_trim_requests_raise_input_error():
    fl = hawk()
    # library errors name the flyer fields (analysis.trim, analysis.trim_for); the CLI adds its flags
    for method, solve_for, field in (("bogus", None, "analysis.trim"), ("sftc", "wingspan", "analysis.trim_for"),
                                     ("sftc", ("alpha", "frequency"), "analysis.trim_for"),
                                     ("aftc", ("alpha_d", "alpha_u"), "analysis.trim_for")):
        with pytest.raises(InputError) as exc:
            trim(fl, method, solve_for)
        assert exc.value.field == field and "\n" not in str(exc.value)


def test_sftc_alpha_takes_the_closed_form_only_where_it_is_exact():
    """Constant angle per half-stroke (quasi-steady, hover): the mean lift is L(45 deg) sin 2 alpha,
    so alpha = asin(W / L(45)) / 2 (seed 000); with smooth rotations (rotation_fraction 0.25) that
    law no longer holds and the root finder balances the trim instead, to the same tolerance."""
    from flapdyn.models.species import load_flyer
    from flapdyn.studies.trim import BALANCE_TOL, mean_loads, set_variable

    f = load_flyer("hawkmoth")
    L45 = -mean_loads(set_variable(f, "alpha", math.pi / 4))[1]
    tr = trim(f, sensitivity=False)
    assert tr.values["alpha"] == pytest.approx(0.5 * math.asin(f.weight / L45), abs=1e-15)
    smooth = load_flyer("hawkmoth", {"kinematics.pitch.rotation_fraction": 0.25})
    L45 = -mean_loads(set_variable(smooth, "alpha", math.pi / 4))[1]
    tr = trim(smooth, sensitivity=False)
    assert tr.success and max(abs(r) for r in tr.residual) < BALANCE_TOL
    assert abs(tr.values["alpha"] - 0.5 * math.asin(smooth.weight / L45)) > 1e-6     # the law does not hold there


@pytest.mark.parametrize("name, value", [("alpha", 0.7), ("alpha_d", 0.4), ("alpha_u", 1.1)])
def test_pitch_trials_equal_the_validated_replace(name, value):
    """set_variable copies the kinematics and the flyer around a new pitch law without their
    checks (Flyer.with_pitch): the same flyer as dataclasses.replace at every level, and an angle
    out of the schema's range is still refused by the pitch law's own check."""
    from flapdyn.studies.trim import set_variable

    fl = flapdyn.load_flyer("hawkmoth_sun")
    pitch = fl.kinematics.pitch
    changes = {"alpha": {"downstroke": value, "upstroke": value}, "alpha_d": {"downstroke": value},
               "alpha_u": {"upstroke": value}}[name]
    want = fl.replace(kinematics=replace(fl.kinematics, pitch=replace(pitch, **changes)))
    got = set_variable(fl, name, value)
    assert got == want and got.kinematics == want.kinematics and hash(got.kinematics) == hash(want.kinematics)
    assert got.sources == fl.sources and fl.kinematics.pitch == pitch          # the original is untouched
    with pytest.raises(InputError, match="kinematics.pitch"):
        set_variable(fl, name, math.radians(120.0))
