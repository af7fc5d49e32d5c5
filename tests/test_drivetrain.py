"""Physical sense of the drive-train simulation (beamlab.drivetrain): energy, stiction,
backlash, compliance; options validation; determinism."""
import numpy as np
import pytest

import beamlab
from beamlab import drivetrain as dt
from beamlab.drivetrain import DriveTrainOptions as Opt

P = beamlab.testbed("rpi_pzt1994")
MU_S = P.other["static_friction"].value
B = P.other["backlash"].value
C = P.other["compliance"].value


@pytest.mark.parametrize("extra", [{}, {"stiction": True}, {"backlash_rad": B},
                                   {"compliance_rad_per_nm": C},
                                   {"stiction": True, "backlash_rad": B,
                                    "compliance_rad_per_nm": C}])
def test_energy_does_not_grow_without_input(extra):
    """Free vibration from a 5 mm tip deflection, no torque: the energy never rises (beyond
    1e-9 of its start) and decays."""
    r = dt.simulate(P, Opt(open_loop_torque_nm=0.0, initial_tip_m=5e-3, duration_s=2.0, **extra))
    e = r.energy()
    assert np.max(np.diff(e)) <= 1e-9 * e[0]
    assert e[-1] < 0.6 * e[0]


def test_hub_sticks_below_static_friction():
    """A constant motor torque of 0.95 mu_static leaves the hub exactly still; 1.05 moves it."""
    stuck = dt.simulate(P, Opt(open_loop_torque_nm=0.95 * MU_S, stiction=True, duration_s=1.0))
    assert np.max(np.abs(stuck.hub_rad)) < 1e-15
    moving = dt.simulate(P, Opt(open_loop_torque_nm=1.05 * MU_S, stiction=True, duration_s=1.0))
    assert moving.hub_rad[-1] > 1e-3
    # The same torque without stiction moves the hub further than with it (dynamic friction).
    free = dt.simulate(P, Opt(open_loop_torque_nm=1.05 * MU_S, duration_s=1.0))
    assert free.hub_rad[-1] > moving.hub_rad[-1]


def test_backlash_dead_zone_has_the_stated_width():
    """From mid-gap, the hub first moves when the rotor is b/2 ahead; a reversed torque carries
    the rotor across the whole gap b before the hub is pushed back."""
    assert dt.deadzone([-B, -B / 2, 0.0, B / 2, B], B).tolist() == [-B / 2, 0, 0, 0, B / 2]
    r = dt.simulate(P, Opt(open_loop_torque_nm=0.05, backlash_rad=B, duration_s=0.3))
    gap = r.motor_rad - r.hub_rad
    first = int(np.argmax(np.abs(r.hub_rad) > 1e-12))
    assert first > 0 and abs(gap[first - 1]) <= B / 2 + 1e-9
    assert gap[first] == pytest.approx(B / 2, abs=0.05 * B)
    # Contact holds: the twist stays at b/2 plus the contact's elastic deflection.
    k = P.other["backlash_contact_stiffness"].value
    assert gap[-1] == pytest.approx(B / 2 + 0.05 / k, rel=0.05)
    with pytest.raises(ValueError, match="4.0 mrad"):
        Opt(backlash_rad=5e-3)


def test_compliance_lowers_the_first_frequency_as_predicted():
    """Motor held: the compliant drive lowers mode 1 below the rigid (clamped hub) value, and
    the simulated strain oscillates at the linear model's predicted frequency."""
    freqs = {}
    for c in (0.0, C):
        o = Opt(open_loop_torque_nm=0.0, initial_tip_m=5e-3, duration_s=4.0, motor_locked=True,
                compliance_rad_per_nm=c)
        r = dt.simulate(P, o)
        s = r.strain1
        i = np.nonzero(np.signbit(s[:-1]) != np.signbit(s[1:]))[0]
        tz = r.t[i] - s[i] * (r.t[i + 1] - r.t[i]) / (s[i + 1] - s[i])
        measured = (len(tz) - 1) / (2 * (tz[-1] - tz[0]))
        predicted = dt.first_frequency_hz(P, o)
        assert measured == pytest.approx(predicted, rel=2e-3)
        freqs[c] = predicted
    assert freqs[C] < freqs[0.0]
    # Softer drives lower it further (the prediction alone: a mode-1 start no longer excites
    # one mode when the hub swings on a soft spring).
    soft = [dt.first_frequency_hz(P, Opt(motor_locked=True, compliance_rad_per_nm=f * C))
            for f in (1, 10, 100)]
    assert soft[0] == pytest.approx(freqs[C]) and soft[2] < soft[1] < soft[0]
    # Rigid and locked: the clamped-free beam at the hub radius (2.731 Hz, eq. 13).
    assert freqs[0.0] == pytest.approx(2.7309, rel=1e-3)


def test_slew_is_deterministic_and_reaches_the_set_point():
    """Same options, same numbers; the PD slew ends within a degree of 90 deg; stiction leaves a
    larger error but below the PD loop's stuck band mu_s / (k_motor k_amp k_p)."""
    o = dt.case_options(P, "none", False, duration_s=20.0)
    a = dt.simulate(P, o)
    b = dt.simulate.__wrapped__(P, o)
    np.testing.assert_array_equal(a.x, b.x)
    err = np.degrees(np.pi / 2 - a.tip_angle_rad[-1])
    assert 0 < err < 1.0
    s = dt.simulate(P, dt.case_options(P, "stiction", False, duration_s=20.0))
    band = MU_S / (P.amp_motor_gain_nm_per_v * P.other["pd_proportional_gain"].value)
    err_s = np.degrees(np.pi / 2 - s.hub_rad[-1])
    assert err < err_s < band
    assert np.all(np.abs(a.motor_v) <= 10.0 + 1e-12)


def test_pzts_reduce_residual_strain():
    """With the PZT loop the residual strain of the slew (second half) is smaller, within the
    assumed voltage limit."""
    rms = {}
    for use in (False, True):
        r = dt.simulate(P, dt.case_options(P, "none", use, duration_s=20.0))
        tail = r.t >= 10.0
        rms[use] = np.sqrt(np.mean(r.strain1[tail] ** 2))
        assert np.all(np.abs(r.pzt_v) <= P.other["pzt_voltage_limit"].value + 1e-9)
    assert rms[True] < 0.5 * rms[False]


def test_options_are_validated():
    with pytest.raises(ValueError, match="compliance_rad_per_nm"):
        Opt(compliance_rad_per_nm=-1.0)
    with pytest.raises(ValueError, match="dt_s"):
        Opt(dt_s=0.01)
    with pytest.raises(ValueError, match="sensor"):
        Opt(sensor="tip")
    with pytest.raises(ValueError, match="case"):
        dt.case_options(P, "gears", False)
