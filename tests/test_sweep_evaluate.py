"""A study point evaluated in a batch equals the same point evaluated one by one through the
single-flyer layers, for every output, including failed points and their reasons."""

import numpy as np
import pytest

from flapdyn.studies.sweep.evaluate import evaluate_points
from flapdyn.studies.sweep.outputs import OUTPUTS, SweepOptions
from sweep_oracle import evaluate_one_by_one
from flapdyn.studies.sweep.points import FlyerTemplate, check_parameter, sweepable_fields
from flapdyn.errors import InputError


@pytest.fixture(scope="module")
def points():
    rng = np.random.default_rng(7)
    a = {"kinematics.frequency": rng.uniform(12.0, 90.0, 9), "body.hinge_chord_fraction": rng.uniform(0.05, 0.8, 9)}
    a["body.hinge_chord_fraction"][2] = 1.4           # invalid input
    a["kinematics.frequency"][4] = 10.0               # cannot lift the weight
    return FlyerTemplate("hawkmoth"), a


@pytest.mark.parametrize("level", ["averaged", "full"])
def test_batch_equals_one_by_one(points, level):
    template, a = points
    options = SweepOptions(level=level)
    batch, plain = evaluate_points(template, a, options), evaluate_one_by_one(template, a, options)
    assert set(batch) == set(plain) == {k for k, v in OUTPUTS.items() if level == "full" or not v.full_only}
    for name in batch:
        if batch[name].dtype.kind == "f":
            np.testing.assert_allclose(batch[name], plain[name], rtol=1e-9, atol=1e-9, err_msg=name)
        else:
            np.testing.assert_array_equal(batch[name], plain[name], err_msg=name)
    assert list(batch["status"][[2, 4]]) == [2, 1]
    assert "hinge_chord_fraction" in batch["reason"][2] and "frequency must be at least" in batch["reason"][4]
    ok = batch["status"] == 0
    assert ok.sum() >= 5 and np.isfinite(batch["leading_direct"][ok]).all() and np.isnan(batch["leading_direct"][~ok]).all()


def test_alias_sets_both_half_strokes_and_unknown_fields_are_refused():
    template = FlyerTemplate("hawkmoth")
    pitch = template.flyer({"kinematics.pitch.alpha_deg": 30.0}).kinematics.pitch
    assert pitch.downstroke == pitch.upstroke == pytest.approx(np.radians(30.0))
    assert "kinematics.frequency" in sweepable_fields()
    with pytest.raises(InputError, match="not a numeric flyer field"):
        check_parameter("kinematics.stroke.waveform")


def test_forward_flight_points_in_a_batch_equal_one_by_one():
    """Forward flight through the batched path (trim offsets in the batched hover system, AFTC
    trims per point, per-member Floquet refinement) gives the numbers of the points evaluated
    alone, and the plain single-flyer chain's where its plain Newton orbit stays near the trim
    state (1 m/s, body at 5 deg). Elsewhere plain Newton on SEGMENTS segments lands on a distant
    orbit (u +6.9 m/s, theta -95 deg at 0.5 m/s; u +7.1 m/s, theta -103 deg at 1.5 m/s with the
    body at 10 deg), and the study, like `flapdyn analyze`, keeps the nearest orbit its further
    attempts find: at 0.5 m/s damped Newton on every RK4 step, at 1.5 m/s damped Newton on
    SEGMENTS segments (regression values of this code, 2026-12-17: u -0.62 m/s, theta +5.0 deg,
    +2.78 1/s; u -2.1 m/s, theta +18 deg, +2.11 1/s)."""
    template = FlyerTemplate("hawkmoth", {"flight.speed": 1.0, "analysis.trim": "aftc",
                                          "analysis.trim_for": ["alpha_d", "alpha_u", "offset"]})
    a = {"flight.speed": np.array([0.5, 1.0, 1.5]), "flight.body_angle_deg": np.array([0.0, 5.0, 10.0])}
    options = SweepOptions(level="full")
    batch, plain = evaluate_points(template, a, options), evaluate_one_by_one(template, a, options)
    assert (batch["status"] == 0).all()
    alone = [evaluate_points(template, {k: v[i:i + 1] for k, v in a.items()}, options) for i in range(3)]
    for name in batch:
        for i in range(3):
            _same(batch[name][i], alone[i][name][0], name)
        _same(batch[name][1], plain[name][1], name)
    scale = np.array([3.03, 3.03, 3.03 / 0.01826, 1.0])        # U_ref, U_ref, U_ref / c, 1 (the study's scales)
    for i in (0, 2):
        assert np.max(np.abs(batch["orbit_mean"][i]) / scale) < 0.5 * np.max(np.abs(plain["orbit_mean"][i]) / scale)
    assert batch["orbit_mean"][0, 0] == pytest.approx(-0.622, abs=0.01)
    assert batch["orbit_mean"][0, 3] == pytest.approx(np.radians(5.04), abs=np.radians(0.5))
    assert batch["leading_floquet_orbit"][0] == pytest.approx(2.783, abs=0.01)
    assert batch["orbit_mean"][2, 3] == pytest.approx(np.radians(18.3), abs=np.radians(0.5))
    assert batch["leading_floquet_orbit"][2] == pytest.approx(2.112, abs=0.01)


def _same(a, b, name):
    if np.asarray(a).dtype.kind == "f":
        np.testing.assert_allclose(a, b, rtol=1e-8, atol=1e-9, err_msg=name)
    else:
        np.testing.assert_array_equal(a, b, err_msg=name)

def _same_flyer(a, b):
    if isinstance(a, InputError) or isinstance(b, InputError):
        return type(a) is type(b) and str(a) == str(b)
    return a == b and a.sources == b.sources


@pytest.mark.parametrize("assignments", [
    # the frequency, body and environment: the base flyer with the attributes replaced
    {"kinematics.frequency": [25.0, 31.5, -2.0, 40.0], "body.mass": [0.0016, 0.0019, 0.0016, 0.02],
     "environment.air_density": [1.225, 1.0, 1.1, 1.2]},
    # the first point refused: the next one is the one built both ways
    {"body.hinge_chord_fraction": [1.4, 0.2, 0.35]},
    # a field with a conversion (degrees, an alias): every point the full way
    {"kinematics.pitch.alpha_deg": [20.0, 35.0], "kinematics.frequency": [25.0, 30.0]},
])
def test_a_batch_of_flyers_equals_the_flyers_built_one_by_one(assignments):
    """FlyerTemplate.flyers (the short way where the swept fields allow it) gives the flyers, their
    sources and the errors that FlyerTemplate.flyer gives point by point."""
    template = FlyerTemplate("hawkmoth", {"kinematics.stroke.waveform": "triangular"})
    a = {k: np.asarray(v) for k, v in assignments.items()}
    batch = template.flyers(a)
    for i, got in enumerate(batch):
        try:
            want = template.flyer({k: v[i] for k, v in a.items()})
        except InputError as exc:
            want = exc
        assert _same_flyer(got, want), i


def test_direct_fields_build_one_flyer_the_full_way_per_batch(monkeypatch):
    template = FlyerTemplate("hawkmoth")
    full = []
    real = template._full
    monkeypatch.setattr(template, "_full", lambda point: full.append(point) or real(point))
    a = {"kinematics.frequency": np.linspace(25.0, 40.0, 6), "body.hinge_chord_fraction": np.full(6, 0.3)}
    a["body.hinge_chord_fraction"][3] = 1.4                      # refused: built the full way for its error
    flyers = template.flyers(a)
    assert [type(f).__name__ for f in flyers] == ["Flyer"] * 3 + ["InputError"] + ["Flyer"] * 2
    assert [p["kinematics.frequency"] for p in full] == [a["kinematics.frequency"][0], a["kinematics.frequency"][3]]
