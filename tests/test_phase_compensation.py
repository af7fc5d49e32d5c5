"""Departure angles, required phase, compensator phase and root loci (App. A of the fibre
report), and the fibre testbed's design of sec. 4.1."""
import numpy as np
import pytest
import control as ct

import beamlab
from beamlab import phase_compensation as pc

P = beamlab.testbed("vt_fiber1989")


def test_report_factors_rebuild_the_printed_expressions():
    """Eq. 7 from its quadratics; eq. 10's lead factors; eq. 8 = 1/eq. 7."""
    lag = pc.report_tf(7)
    s = 1.1j
    assert complex(lag(s)) == pytest.approx((s**2 + 6.6 * s + 21.6) / (s**2 + 0.44 * s + 0.098))
    assert complex(pc.report_tf(8)(s)) == pytest.approx(1 / complex(lag(s)))
    c10 = pc.report_tf(10)
    assert complex(c10(2j)) == pytest.approx(150 * (4j + 1) / ((0.1j + 1) * (0.2j + 1)))
    k, z, p = pc.report_factors(9)
    assert k == -2.3 and len(z) == 4 and len(p) == 4
    G = pc.report_compensator()
    assert complex(G(0)) == pytest.approx(2 / 210)
    with pytest.raises(ValueError, match="equation"):
        pc.report_factors(99)


def test_departure_angle_of_a_simple_pair():
    """One pair and one zero: phi = 180 + angle(zero) - 90, checked against the locus."""
    p0 = complex(-0.1, 2.0)
    z0 = -1.0
    loop = ct.tf([1, -z0], np.real(np.poly([p0, np.conj(p0)])))
    d = pc.departure_angles(loop)
    expected = pc.wrap_deg(180 + np.degrees(np.angle(p0 - z0)) - 90)
    assert d.angle_deg[0] == pytest.approx(float(expected))
    # the locus leaves in that direction
    rl = pc.root_locus(loop, [0.0, 1e-5])
    step = rl.poles[1] - rl.poles[0]
    j = int(np.argmin(np.abs(rl.poles[0] - p0)))
    assert np.degrees(np.angle(step[j])) == pytest.approx(d.angle_deg[0], abs=0.1)
    # a negative gain turns it by 180 degrees
    assert pc.departure_angles(loop, -1).angle_deg[0] == pytest.approx(
        float(pc.wrap_deg(expected + 180)))
    with pytest.raises(ValueError, match="gain_sign"):
        pc.departure_angles(loop, 2)


def test_departure_angles_from_state_space_match_locus():
    """The fibre loop (a state space with a negative high-frequency gain) departs as computed."""
    kp, kv, _ = pc.report_gains(P)
    loop = pc.loop_system(P, 3, kp, kv)
    d = pc.departure_angles(loop, 1)
    rl = pc.root_locus(loop, [0.0, 1e-3])
    for pole, angle in zip(d.poles, d.angle_deg):
        j = int(np.argmin(np.abs(rl.poles[0] - pole)))
        step = rl.poles[1, j] - rl.poles[0, j]
        assert np.degrees(np.angle(step)) == pytest.approx(angle, abs=0.5)


def test_required_and_compensator_phase():
    """Eq. 6: 180 - (-14) = 194 = -166; eq. 4: arg C at the pole's frequency; the printed
    lag network gives -136.9 deg at 1.1 rad/s."""
    assert float(pc.required_phase(-14.0)) == pytest.approx(-166.0)
    assert float(pc.compensator_phase(pc.report_tf(7), 1.1)[0]) == pytest.approx(-136.88, abs=0.01)
    G = pc.report_compensator()
    w = np.array([5.0, 31.0])
    direct = np.degrees(np.angle((2 + 1j * w) / ((7 + 1j * w) * (30 + 1j * w))))
    np.testing.assert_allclose(pc.compensator_phase(G, w), direct)
    np.testing.assert_allclose(pc.compensator_phase((1.0, [-2.0], [-7.0, -30.0]), w), direct)


def test_compensator_phase_approximates_the_change_in_departure():
    """App. A eq. 4: for a lightly damped pole the change of departure angle with C is close to
    arg C(j omega_i)."""
    kp, kv, _ = pc.report_gains(P)
    plant = pc.loop_system(P, 3, kp, kv)
    G = pc.report_compensator()
    before = pc.departure_angles(plant, 1)
    after = pc.departure_angles(pc.loop_system(P, 3, kp, kv, G), 1)
    change = pc.wrap_deg(after.angle_deg[:3] - before.angle_deg[:3])
    approx = pc.compensator_phase(G, before.freq_rad_s[:3])
    np.testing.assert_allclose(change, approx, atol=3.0)


def test_recorded_gains_are_the_inference():
    """data/vt_fiber1989.toml's three gains are what infer_report_gains computes (to their
    printed six figures)."""
    recorded = pc.report_gains(P)
    np.testing.assert_allclose(pc.infer_report_gains(P), recorded, rtol=1e-5)


def test_report_design_numbers():
    d = pc.report_design(P, 3)
    assert d.uncompensated[0].imag == pytest.approx(5.0, abs=1e-4)
    assert d.required_deg[1] == pytest.approx(-45.0, abs=1e-3)
    assert np.all(d.zeta_compensated[:2] > d.zeta_uncompensated[:2])
    d6 = pc.report_design(P, 6)
    # the 3-mode design behaves the same on the 6-mode model for the low modes
    np.testing.assert_allclose(d6.zeta_compensated[:2], d.zeta_compensated[:2], rtol=0.01)
    assert np.all(np.abs(d6.point_change_percent[3:]) < 0.1)


def test_root_locus_tracks_branches():
    kp, kv, k = pc.report_gains(P)
    loop = pc.loop_system(P, 3, kp, kv, pc.report_compensator())
    gains = np.linspace(0, 1.3 * k, 200)
    rl = pc.root_locus(loop, gains)
    assert rl.poles.shape == (200, loop.nstates)
    steps = np.abs(np.diff(rl.poles, axis=0)).max()
    assert steps < 5.0                                    # continuous branches
    with pytest.raises(ValueError, match="SISO"):
        pc.root_locus(ct.ss(np.eye(2) * -1, np.eye(2), np.eye(2), 0), gains)
