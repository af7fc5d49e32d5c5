"""Departure angles, required phase, compensator phase and root loci (App. A of the fibre
report; beamlab.phase_compensation), and the fibre testbed's design of sec. 4.1 built on them
(beamlab.fibre_report)."""
import ast
import inspect

import numpy as np
import pytest
import control as ct

import beamlab
from beamlab import fibre_report as fr
from beamlab import phase_compensation as pc

P = beamlab.testbed("vt_fiber1989")


def test_report_factors_rebuild_the_printed_expressions():
    """Eq. 7 from its quadratics; eq. 10's lead factors; eq. 8 = 1/eq. 7."""
    lag = fr.report_tf(7)
    s = 1.1j
    assert complex(lag(s)) == pytest.approx((s**2 + 6.6 * s + 21.6) / (s**2 + 0.44 * s + 0.098))
    assert complex(fr.report_tf(8)(s)) == pytest.approx(1 / complex(lag(s)))
    c10 = fr.report_tf(10)
    assert complex(c10(2j)) == pytest.approx(150 * (4j + 1) / ((0.1j + 1) * (0.2j + 1)))
    k, z, p = fr.report_factors(9)
    assert k == -2.3 and len(z) == 4 and len(p) == 4
    G = fr.compensator()
    assert complex(G(0)) == pytest.approx(2 / 210)
    with pytest.raises(ValueError, match="equation"):
        fr.report_factors(99)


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
    assert pc.departure_angles(loop, gain_sign=-1).angle_deg[0] == pytest.approx(
        float(pc.wrap_deg(expected + 180)))
    with pytest.raises(ValueError, match="gain_sign"):
        pc.departure_angles(loop, gain_sign=2)


def test_departure_angles_from_state_space_match_locus():
    """The fibre loop (a state space with a negative high-frequency gain) departs as computed."""
    kp, kv, _ = fr.report_gains(P)
    loop = pc.loop_system(P, 3, kp_v_rad=kp, kv_v_s_rad=kv)
    d = pc.departure_angles(loop, gain_sign=1)
    rl = pc.root_locus(loop, [0.0, 1e-3])
    for pole, angle in zip(d.poles, d.angle_deg):
        j = int(np.argmin(np.abs(rl.poles[0] - pole)))
        step = rl.poles[1, j] - rl.poles[0, j]
        assert np.degrees(np.angle(step)) == pytest.approx(angle, abs=0.5)


def test_required_and_compensator_phase():
    """Eq. 6: 180 - (-14) = 194 = -166; eq. 4: arg C at the pole's frequency; the printed
    lag network gives -136.9 deg at 1.1 rad/s."""
    assert float(pc.required_phase(-14.0)) == pytest.approx(-166.0)
    assert float(pc.compensator_phase(fr.report_tf(7), 1.1)[0]) == pytest.approx(-136.88, abs=0.01)
    G = fr.compensator()
    w = np.array([5.0, 31.0])
    direct = np.degrees(np.angle((2 + 1j * w) / ((7 + 1j * w) * (30 + 1j * w))))
    np.testing.assert_allclose(pc.compensator_phase(G, w), direct)
    np.testing.assert_allclose(pc.compensator_phase((1.0, [-2.0], [-7.0, -30.0]), w), direct)


def test_compensator_phase_approximates_the_change_in_departure():
    """App. A eq. 4: for a lightly damped pole the change of departure angle with C is close to
    arg C(j omega_i)."""
    kp, kv, _ = fr.report_gains(P)
    plant = pc.loop_system(P, 3, kp_v_rad=kp, kv_v_s_rad=kv)
    G = fr.compensator()
    before = pc.departure_angles(plant, gain_sign=1)
    after = pc.departure_angles(pc.loop_system(P, 3, kp_v_rad=kp, kv_v_s_rad=kv, compensator=G),
                                 gain_sign=1)
    change = pc.wrap_deg(after.angle_deg[:3] - before.angle_deg[:3])
    approx = pc.compensator_phase(G, before.freq_rad_s[:3])
    np.testing.assert_allclose(change, approx, atol=3.0)


def test_recorded_gains_are_the_inference():
    """data/vt_fiber1989.toml's three gains are what infer_report_gains computes (to their
    printed six figures)."""
    recorded = fr.report_gains(P)
    np.testing.assert_allclose(fr.infer_report_gains(P), recorded, rtol=1e-5)


def test_report_design_numbers():
    d = fr.report_design(P)
    assert d.uncompensated[0].imag == pytest.approx(5.0, abs=1e-4)
    assert d.required_deg[1] == pytest.approx(-45.0, abs=1e-3)
    assert np.all(d.zeta_compensated[:2] > d.zeta_uncompensated[:2])
    d6 = fr.report_design(P, n_modes=6)
    # the 3-mode design behaves the same on the 6-mode model for the low modes
    np.testing.assert_allclose(d6.zeta_compensated[:2], d.zeta_compensated[:2], rtol=0.01)
    assert np.all(np.abs(d6.point_change_percent[3:]) < 0.1)


def test_root_locus_tracks_branches():
    kp, kv, k = fr.report_gains(P)
    loop = pc.loop_system(P, 3, kp_v_rad=kp, kv_v_s_rad=kv,
                          compensator=fr.compensator())
    gains = np.linspace(0, 1.3 * k, 200)
    rl = pc.root_locus(loop, gains)
    assert rl.poles.shape == (200, loop.nstates)
    steps = np.abs(np.diff(rl.poles, axis=0)).max()
    assert steps < 5.0                                    # continuous branches
    with pytest.raises(ValueError, match="SISO"):
        pc.root_locus(ct.ss(np.eye(2) * -1, np.eye(2), np.eye(2), 0), gains)


# --- issue 10: the readings of App. A and the ranges over the unprinted gains ----------------

def _angle_condition(pole, zeros, poles, start_deg):
    """phi = start + sum angle(p - z) - sum angle(p - other poles), wrapped; by hand."""
    others = [q for q in poles if abs(q - pole) > 1e-12]
    a = start_deg + np.degrees(sum(np.angle(pole - z) for z in zeros)
                               - sum(np.angle(pole - q) for q in others))
    return float((a + 180) % 360 - 180)


def test_report_factors_is_cached_once():
    """The duplicated @lru_cache is gone: one cache, no cache inside it."""
    assert hasattr(fr.report_factors, "cache_info")
    assert not hasattr(fr.report_factors.__wrapped__, "cache_info")


def test_eq9_read_with_33_gives_the_printed_departure_angles():
    """Eq. 9 with (s+1.3)^2 + 33^2: the angle condition by hand gives the printed 85 and -92
    deg to within 1 deg (whole degrees); the literal 3.3^2 misses both by more than 35 deg."""
    from beamlab import published
    printed = [float(r["phi_deg"]) for r in published.load("vt_fiber1989_appA_departure_angles").rows
               if r["example"] == "slewing_beam"]
    zeros = [0, -1.15, -0.5 + 61j, -0.5 - 61j]
    read = [-0.4 + 4.8j, -0.4 - 4.8j, -1.3 + 33j, -1.3 - 33j]
    # gain -2.3 < 0 with k > 0: the condition starts from 0 deg
    by_hand = [_angle_condition(read[0], zeros, read, 0.0), _angle_condition(read[2], zeros, read, 0.0)]
    np.testing.assert_allclose(by_hand, printed, atol=1.0)
    k, z, p = fr.report_factors(9, reading="33")
    assert k == -2.3
    np.testing.assert_allclose(pc.departure_angles((z, p), gain_sign=-1).angle_deg, by_hand, atol=1e-9)
    literal = [-0.4 + 4.8j, -0.4 - 4.8j, -1.3 + 3.3j, -1.3 - 3.3j]
    lit = [_angle_condition(literal[0], zeros, literal, 0.0),
           _angle_condition(literal[2], zeros, literal, 0.0)]
    assert min(abs(float(pc.wrap_deg(a - b))) for a in lit for b in printed) > 35
    # the printed 3.3 rad/s pair is heavily damped (Remark 2 excludes it)
    assert pc.damping_ratio(-1.3 + 3.3j) > pc.DAMPED_LIMIT
    # eq. 10 adds phase at mode 1 and subtracts it at mode 2, as the text says
    c10 = pc.compensator_phase(fr.report_tf(10), [4.8, 33.0])
    assert c10[0] > 30 and c10[1] < -30
    with pytest.raises(ValueError, match="reading"):
        fr.report_factors(5, reading="33")


def test_cofs_actuator_pair_hypothesis():
    """Eq. 5 with a proof-mass actuator pair: proper, and the fitted pair reproduces the two
    angles it was fitted to; checked by hand. Modes 3 and 4 then depart into the left half
    plane; C_lag brings mode 2 near 180 deg, C_lead sends it away."""
    pair = fr.fit_cofs_actuator()
    k, z, p = fr.cofs_factors(pair)
    assert len(z) == 9 and len(p) == 10                     # proper: 9 over 10
    structural = fr.report_factors(5)[2][::2]
    by_hand = [_angle_condition(q, z, p, 180.0) for q in structural]
    np.testing.assert_allclose(by_hand[:2], [-14.0, -145.0], atol=0.01)
    np.testing.assert_allclose(fr.cofs_departures(pair.omega_rad_s, pair.damping), by_hand,
                               atol=1e-9)
    assert all(abs(a) > 160 for a in by_hand[2:])           # leave to the left, near 180
    lag = fr.cofs_departures(pair.omega_rad_s, pair.damping, compensator=7)
    lead = fr.cofs_departures(pair.omega_rad_s, pair.damping, compensator=8)
    assert abs(float(pc.wrap_deg(lag[1] - 180))) < 10 < abs(float(pc.wrap_deg(lead[1] - 180)))
    # the literal eq. 5 leaves every mode to the right
    assert np.all(np.abs(fr.cofs_departures()) < 5)
    scan = fr.cofs_actuator_scan(tolerance_deg=5.0)
    assert scan.omega_rad_s.min() <= pair.omega_rad_s <= scan.omega_rad_s.max()
    lo, hi = scan.span("departure", 3, near_deg=180.0)
    assert lo <= 180 + float(pc.wrap_deg(by_hand[2] - 180)) <= hi
    with pytest.raises(ValueError, match="damping"):
        pc.ActuatorPair(4.0, 1.2)
    with pytest.raises(ValueError, match="omega_rad_s"):
        pc.ActuatorPair(-4.0, 0.5)


def test_stability_limit_of_a_triple_pole():
    """1 + k/(s+1)^3 = 0 reaches the imaginary axis at k = 8 (Routh)."""
    loop = ct.tf([1.0], [1.0, 3.0, 3.0, 1.0])
    assert pc.stability_limit(loop, k_max=100.0) == pytest.approx(8.0, rel=1e-6)
    assert pc.stability_limit(loop, k_max=5.0) == float("inf")
    with pytest.raises(ValueError, match="open loop"):
        pc.stability_limit(ct.tf([1.0], [1.0, -1.0]))


@pytest.fixture(scope="module")
def scans():
    return {"model": fr.report_damping_scan(P), "eq9": fr.slewing_beam_damping_scan()}


def test_damping_scan_agrees_with_direct_eigenvalues(scans):
    """At a few gains the tracked damping ratios are those of the closed-loop eigenvalues."""
    s = scans["model"]
    kp, kv, _ = fr.report_gains(P)
    for i in (100, 600, 1100):
        ev = pc.fibre_compensated_poles(P, 3, kp_v_rad=kp, kv_v_s_rad=kv, loop_gain=s.gains[i],
                                        compensator=fr.compensator())
        up = ev[(ev.imag > 1e-6) & (pc.damping_ratio(ev) < 0.5)]
        for m in range(2):
            near = up[np.argmin(np.abs(up.imag - [5.0, 33.8][m]))]
            assert pc.damping_ratio(near) == pytest.approx(s.zeta[i, m], rel=1e-6)
    assert s.stability_limit == pytest.approx(2563.2, abs=1.0)
    with pytest.raises(ValueError, match="reading"):
        s.change("percent")


def test_sixteen_points_is_out_of_reach_and_one_gain_misses_28(scans):
    """The verdicts of the damping rows, recomputed from the closed-loop polynomial: on the
    workbook's model no stable gain adds 16 points to mode 1; on eq. 9 (33 rad/s) with G the
    gain that adds 16 points to mode 1 adds 22-26 to mode 2, not 28; as % of itself 16 %
    brings mode 2 to about 62 %."""
    s = scans["model"]
    assert s.change_range(1, "points")[1] < 8.0
    assert 0 < s.gain_for_change(1, 16.0, "relative") < 200       # 16 % of itself: small gain
    kr, zr, pr = fr.report_factors(9, reading="33")
    num = np.polymul(kr * np.real(np.poly(zr)), [1.0, 2.0])
    den = np.polymul(np.real(np.poly(pr)), np.polymul([1.0, 7.0], [1.0, 30.0]))
    z0 = pc.damping_ratio(pr[pr.imag > 0][np.argsort(pr[pr.imag > 0].imag)])

    def zetas(k):
        r = np.roots(np.polyadd(den, k * num))
        up = r[r.imag > 1e-6]
        return [pc.damping_ratio(up[np.argmin(np.abs(up - q))]) for q in (-0.4 + 4.8j, -1.3 + 33j)]

    from scipy.optimize import brentq
    k16 = brentq(lambda k: 100 * (zetas(k)[0] - z0[0]) - 16.0, 1e-3, 3.0)
    assert k16 == pytest.approx(scans["eq9"].gain_for_change(1, 16.0, "points"), rel=1e-2)
    second = 100 * (zetas(k16)[1] - z0[1])
    assert 22 < second < 26
    k16r = brentq(lambda k: 100 * (zetas(k)[0] / z0[0] - 1) - 16.0, 1e-4, 2.0)
    assert 100 * (zetas(k16r)[1] / z0[1] - 1) > 50
    # the ratio 28/16 lies in the range over the stable gains under both readings
    for reading in pc.DAMPING_READINGS:
        lo, hi = scans["eq9"].ratio_range(reading)
        assert lo <= 1.75 <= hi


def test_velocity_gain_scan_never_reaches_31_rad_s():
    """With the first pole held at 5 rad/s, no velocity gain puts the second at 31 rad/s or
    asks for less than 85 deg at the first."""
    s = fr.velocity_gain_scan(P)
    assert s.second_pole_rad_s.min() > 32.0
    assert s.required_deg[:, 0].min() > 85.0
    kp, kv, _ = fr.report_gains(P)
    i = int(np.argmin(np.abs(s.kv - kv)))
    assert s.kp[i] == pytest.approx(kp, rel=1e-5)
    with pytest.raises(ValueError, match="kv_v_s_rad"):
        pc.velocity_gain_scan(P, 3, first_pole_rad_s=5.0, kv_v_s_rad=(-1.0,))


def test_fibre_loop_gain_is_in_volt_seconds_per_radian():
    """G of eq. 50 is in 1/s, so the recorded k is in V s/rad; errors name that unit."""
    assert P.other["fibre_loop_gain"].unit == "V s/rad"
    with pytest.raises(ValueError, match="V s/rad"):
        fr.report_design(P, loop_gain=float("nan"))


def test_six_mode_losses_over_the_stable_gains():
    """The 6-mode check: mode 3 can lose the printed 0.5 point at some stable gain, mode 5
    never loses more than 0.01 point (printed 0.2); as % of itself both are reachable."""
    s6 = fr.report_damping_scan(P, n_modes=6)
    assert s6.change_range(3, "points")[0] < -0.5 < s6.change_range(3, "points")[1] + 1e-12
    assert s6.change_range(5, "points")[0] > -0.01
    assert s6.change_range(5, "relative")[0] < -0.1
    np.testing.assert_allclose(s6.stability_limit, fr.report_damping_scan(P).stability_limit,
                               rtol=1e-3)


def test_the_core_holds_no_choice_of_the_report():
    """phase_compensation is the algorithms: it reads no published table and holds none of the
    report's choices; fibre_report holds them (issue 11)."""
    tree = ast.parse(inspect.getsource(pc))
    imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)
                for a in n.names}
    assert "published" not in imported
    for name in ("report_factors", "report_gains", "report_design", "READINGS",
                 "cofs_actuator_scan", "VELOCITY_GAINS_V_S_RAD"):
        assert not hasattr(pc, name) and hasattr(fr, name), name


def test_velocity_gain_scan_is_the_core_scan_at_the_report_choices():
    """The design's scan is the core algorithm at the first phase target and the grid plus the
    recorded k_v; the recorded k_p solves the first target at the recorded k_v."""
    (w1, _), _ = fr.phase_targets()
    kp, kv, _ = fr.report_gains(P)
    s = fr.velocity_gain_scan(P)
    direct = pc.velocity_gain_scan(P, fr.DESIGN_MODES, first_pole_rad_s=w1,
                                   kv_v_s_rad=fr.VELOCITY_GAINS_V_S_RAD + (kv,))
    np.testing.assert_array_equal(s.kv, direct.kv)
    np.testing.assert_allclose(s.second_pole_rad_s, direct.second_pole_rad_s, rtol=1e-12)
    assert pc.position_gain_for_pole(P, 3, kv_v_s_rad=kv, first_pole_rad_s=w1) == \
        pytest.approx(kp, rel=1e-5)
    assert pc.uncompensated_poles(P, 3, kp_v_rad=kp, kv_v_s_rad=kv)[0].imag == \
        pytest.approx(w1, abs=1e-4)


def test_locus_gains_of_the_chapter():
    """The chapter's locus grids: geometric, from k = 0 where a state space allows it; eq. 5
    as printed (improper) starts at a non-zero gain; eq. 9 with C of eq. 10 runs to three times
    its stability limit."""
    model = fr.locus_gains("model")
    assert model[0] == 0.0 and model.size == 501 and np.all(np.diff(model) > 0)
    np.testing.assert_allclose(model[-1], 10 ** 3.6, rtol=1e-12)
    cofs = fr.locus_gains("cofs")
    assert cofs[0] > 0 and cofs.size == 400
    pc.root_locus(fr.report_tf(5), cofs)                       # improper: accepted from k > 0
    assert np.all(fr.locus_gains("slewing_beam_negative")[1:] < 0)
    lim = fr.slewing_beam_damping_scan(compensator=10).stability_limit
    assert fr.locus_gains("slewing_beam_c10")[-1] == pytest.approx(3 * lim, rel=1e-12)
    with pytest.raises(ValueError, match="locus"):
        fr.locus_gains("fig. 3")
