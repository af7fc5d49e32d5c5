"""Physical sense of the drive-train simulation (beamlab.drivetrain): energy, stiction,
backlash, compliance; options validation; determinism."""
import numpy as np
import pytest

import beamlab
from beamlab import drivetrain as dt
from beamlab import pzt_paper
from beamlab.drivetrain import DriveTrainOptions
from beamlab.responses import TimeResponse

P = beamlab.testbed("rpi_pzt1994")


def Opt(**kw) -> DriveTrainOptions:
    """Options of a test manoeuvre on the paper's simulated plant (4 modes, its PZT sites)."""
    kw.setdefault("n_modes", pzt_paper.SIM_MODES)
    kw.setdefault("pzt_positions_m", pzt_paper.pzt_sites_m(P))
    return DriveTrainOptions(**kw)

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
    e = dt.energy(P, r)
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
        s, t = r.strain1, r.t_s
        i = np.nonzero(np.signbit(s[:-1]) != np.signbit(s[1:]))[0]
        tz = t[i] - s[i] * (t[i + 1] - t[i]) / (s[i + 1] - s[i])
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
    """Same options, same numbers; the PD slew ends within a degree of 90 deg; Table A's
    stiction leaves a larger error but below the PD loop's stuck band
    mu_s / (k_motor k_amp k_p)."""
    o = pzt_paper.case_options(P, "none", use_pzt=False, duration_s=20.0)
    a = dt.simulate(P, o)
    b = dt.simulate.__wrapped__(P, o)
    np.testing.assert_array_equal(a.states, b.states)
    assert isinstance(a, TimeResponse) and a.options == o and a.reference_rad == np.pi / 2
    assert a.signal_names == ("hub_rad", "motor_rad", "tip_angle_rad", "tip_m", "strain1",
                              "motor_v", "pzt_v")
    np.testing.assert_array_equal(a.hub_rad, a.states[:, 0])
    err = np.degrees(np.pi / 2 - a.tip_angle_rad[-1])
    assert 0 < err < 1.0
    s = pzt_paper.slew(P, "none", use_pzt=False, stiction=True, duration_s=20.0)
    band = MU_S / (P.amp_motor_gain_nm_per_v * P.other["pd_proportional_gain"].value)
    err_s = np.degrees(np.pi / 2 - s.hub_rad[-1])
    assert err < err_s < band
    assert np.all(np.abs(a.motor_v) <= 10.0 + 1e-12)


def test_added_friction_needs_a_gear_ratio():
    """Figs 13-14's added 2.271 N m: a direct drive (2.049 N m at 10 V) never moves the hub;
    a ratio just below the break-away ratio does not either, one just above does, and a
    geared PD loop creeps towards the error at which its torque equals the sliding friction,
    (mu_d + added) / (N k_motor k_amp k_p), never past it."""
    n_free = pzt_paper.breakaway_gear_ratio(P)
    t_max = P.amp_motor_gain_nm_per_v * P.other["command_voltage_max"].value
    mu = MU_S + P.other["added_friction"].value
    assert n_free == pytest.approx(mu / t_max) and n_free > 1
    direct = pzt_paper.slew(P, "stiction", use_pzt=False, duration_s=5.0)
    assert direct.options.added_friction_nm == P.other["added_friction"].value
    assert np.max(np.abs(direct.hub_rad)) < 1e-15
    assert np.all(direct.motor_v == 10.0)              # saturated, and still stuck
    below = pzt_paper.slew(P, "stiction", use_pzt=False, duration_s=2.0,
                           gear_ratio=0.98 * n_free)
    assert np.max(np.abs(below.hub_rad)) < 1e-15
    above = pzt_paper.slew(P, "stiction", use_pzt=False, duration_s=2.0,
                           gear_ratio=1.05 * n_free)
    assert above.hub_rad[-1] > 1e-3
    N = 20.0
    geared = pzt_paper.slew(P, "stiction", use_pzt=False, duration_s=20.0, gear_ratio=N)
    mu_d = P.other["dynamic_friction"].value + P.other["added_friction"].value
    e_slide = mu_d / (N * P.amp_motor_gain_nm_per_v * P.other["pd_proportional_gain"].value)
    err = np.degrees(np.pi / 2 - geared.hub_rad)
    assert np.all(err > e_slide) and np.all(np.diff(geared.hub_rad) >= 0)
    assert err[-1] < 1.2 * e_slide
    assert dt.slew_completed_fraction(geared) == pytest.approx(
        np.mean(geared.tip_angle_rad[geared.t_s >= 19.0]) / (np.pi / 2))


def test_gear_ratio_scales_torque_and_reflects_the_rotor():
    """N multiplies the spindle torque and refers the rotor as N^2 I_motor: a constant motor
    torque accelerates the frictionless rigid hub at N tau / (I_tot + N^2 I_motor)."""
    i_m = P.other["motor_inertia"].value
    for N in (1.0, 10.0):
        lin = dt.linear_matrices(P, Opt(gear_ratio=N))
        i_tot = beamlab.pzt.pzt_model(P, 4, include_motor_inertia=False).J[0, 0]
        assert lin.M[0, 0] == pytest.approx(i_tot + N**2 * i_m, rel=1e-12)
        assert lin.B[0, 0] == N
        r = dt.simulate(P, Opt(open_loop_torque_nm=0.1, gear_ratio=N, duration_s=0.2))
        # θ(t) ≈ ½ a t² with the beam's flexible momentum a small correction early on
        a_exp = N * 0.1 / (i_tot + N**2 * i_m)
        viscous = P.other["viscous_friction"].value
        t = r.t_s[-1]
        tau = (i_tot + N**2 * i_m) / viscous              # viscous time constant
        theta = a_exp * tau * (t - tau * (1 - np.exp(-t / tau)))
        assert r.hub_rad[-1] == pytest.approx(theta, rel=0.02)
    two = dt.linear_matrices(P, Opt(compliance_rad_per_nm=C, gear_ratio=10.0))
    assert two.M[0, 0] == pytest.approx(100 * i_m) and two.Cd[0, 0] == 0.0
    f = dt.rotor_spring_frequency_hz(P, compliance_rad_per_nm=C, gear_ratio=10.0)
    assert pzt_paper.rotor_spring_hz(P, gear_ratio=10.0) == f
    i_tot = beamlab.pzt.pzt_model(P, 1, include_motor_inertia=False).J[0, 0]
    assert f == pytest.approx(np.sqrt(1 / C * (1 / (100 * i_m) + 1 / i_tot)) / (2 * np.pi))
    with pytest.raises(ValueError, match="gear_ratio"):
        Opt(gear_ratio=0.5)


def test_backlash_impact_is_located_in_time():
    """A rotor crossing the gap at v hits the flank at (b/2)/v, located to 1e-7 s inside a
    2 ms step; the damped contact lasts pi/omega_d and returns the rotor at -e v, e =
    exp(-zeta pi / sqrt(1 - zeta^2)) (Kelvin-Voigt contact on the rotor)."""
    v = 0.5
    o = Opt(open_loop_torque_nm=0.0, backlash_rad=B, initial_rotor_rate_rad_s=v,
            duration_s=0.03)
    r = dt.simulate(P, o)
    ev = r.contact_times_s
    lin = dt.linear_matrices(P, r.options)
    assert len(ev) >= 2
    assert ev[0] == pytest.approx(B / 2 / v, abs=1e-7)           # 4 ms: between samples
    k = P.other["backlash_contact_stiffness"].value
    zeta = P.other["backlash_contact_damping_ratio"].value
    i_m = P.other["motor_inertia"].value
    i_h = lin.M[1, 1]
    i_r = i_m * i_h / (i_m + i_h)
    wn = np.sqrt(k / i_r)
    z = 2 * zeta * np.sqrt(k * i_m) / (2 * np.sqrt(k * i_r))
    wd = wn * np.sqrt(1 - z**2)
    assert ev[1] - ev[0] == pytest.approx(np.pi / wd, rel=0.02)  # ~121 µs: < one 2 ms step
    assert ev[1] - ev[0] < 0.1 * o.dt_s
    assert dt.contact_substep_s(P, o) < (ev[1] - ev[0]) / 5
    nz = lin.M.shape[0]
    after = int(np.searchsorted(r.t_s, ev[1])) + 1
    rel_rate = r.states[after, nz] - r.states[after, nz + 1]
    e = np.exp(-z * np.pi / np.sqrt(1 - z**2))
    assert rel_rate == pytest.approx(-e * v, rel=0.03)
    # Energy lost in the impact, none gained anywhere.
    en = dt.energy(P, r)
    assert np.max(np.diff(en)) <= 1e-9 * en[0] and en[-1] < en[0]


def test_pzts_reduce_residual_strain():
    """With the PZT loop the residual strain of the slew (second half) is smaller, within the
    assumed voltage limit."""
    rms = {}
    for use in (False, True):
        r = pzt_paper.slew(P, "none", use_pzt=use, duration_s=20.0)
        tail = r.t_s >= 10.0
        rms[use] = np.sqrt(np.mean(r.strain1[tail] ** 2))
        assert rms[use] == dt.residual_strain_rms(r)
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
        pzt_paper.case_options(P, "gears", use_pzt=False)
    with pytest.raises(ValueError, match="n_modes"):
        DriveTrainOptions(n_modes=0)
    with pytest.raises(ValueError, match="pzt_gain"):
        Opt(pzt_gain=((1.0,) * 8,))                     # one row for two pairs
    with pytest.raises(ValueError, match="pzt_gain"):
        Opt(pzt_gain=((1.0,) * 12,) * 2)                # a 5-mode design on 4 modes
    with pytest.raises(ValueError, match="pd_gains"):
        Opt(pd_gains=(1.0,))
    with pytest.raises(TypeError):
        DriveTrainOptions(4)                            # keyword-only
    with pytest.raises(ValueError, match="added_friction_nm"):
        Opt(added_friction_nm=-1.0)
    with pytest.raises(ValueError, match="rotor_damping_nm_s"):
        Opt(rotor_damping_nm_s=-1.0)
