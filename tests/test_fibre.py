"""The fibre report's sensor, beam + motor model and nonlinear slews (beamlab.fibre)."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import beamlab
from beamlab import fibre, fibre_report
from beamlab.fibre_report import compensator, report_gains
from beamlab.responses import TimeResponse

P = beamlab.testbed("vt_fiber1989")


def test_intensity_and_output_are_bounded_and_periodic():
    """Eq. 6: 0 <= I <= I_p; eq. 12: |I_f| <= I_p/2, periodic in the integrated strain."""
    g = np.linspace(-20, 20, 2001)
    i = fibre.intensity(g, peak_intensity=3.0)
    assert i.min() >= 0 and i.max() <= 3.0
    out = fibre.fibre_output(g, peak_intensity=3.0)
    assert np.abs(out).max() <= 1.5 + 1e-12
    np.testing.assert_allclose(fibre.fibre_output(g + 2 * np.pi, peak_intensity=3.0), out,
                               atol=1e-12)
    # at quadrature (270 deg) the output is (I_p/2) sin(dGamma): eq. 12
    np.testing.assert_allclose(out, 1.5 * np.sin(g), atol=1e-12)
    # the DC-removed intensity is eq. 6 minus I_p/2
    np.testing.assert_allclose(
        out, fibre.intensity(fibre.QUADRATURE_PHASE_RAD + g, peak_intensity=3.0) - 1.5,
        atol=1e-12)
    # quadrature is the steepest operating point
    slopes = [abs(fibre.fibre_output(1e-6, operating_phase_rad=p0)
                  - fibre.fibre_output(0.0, operating_phase_rad=p0)) / 1e-6
              for p0 in np.linspace(0, 2 * np.pi, 73)]
    assert max(slopes) == pytest.approx(0.5, rel=1e-4)
    with pytest.raises(ValueError, match="peak_intensity"):
        fibre.intensity(0.0, peak_intensity=-1)


def test_linear_range():
    """1 - sin x / x = e at the edge of the linear range, increasing with e."""
    for e in (0.01, 0.05, 0.1):
        x = fibre.linear_range(e)
        assert 1 - math.sin(x) / x == pytest.approx(e, abs=1e-12)
    assert fibre.linear_range(0.01) < fibre.linear_range(0.05) < fibre.linear_range(0.1)
    with pytest.raises(ValueError, match="relative_error"):
        fibre.linear_range(1.5)


def test_clamped_modes_are_eq_23():
    """Roots of 1 + cos kl cosh kl = 0 (eq. 25), int psi^2 = l (eq. 29), psi(l) = +-2."""
    cm = fibre.clamped_modes(P, 4)
    L = P.length
    for i, k in enumerate(cm.wavenumber):
        root = brentq(lambda z: 1 + np.cos(z) * np.cosh(z), (i + 0.3) * np.pi, (i + 0.8) * np.pi)
        assert k * L == pytest.approx(root, rel=1e-10)
    z = np.linspace(0, L, 4001)
    psi = cm.shape(z)
    np.testing.assert_allclose(np.trapezoid(psi**2, z), L, rtol=1e-5)
    np.testing.assert_allclose(cm.tip, [2, -2, 2, -2], rtol=1e-8)
    # eq. 23 with C_n = 1 directly for mode 1
    k = cm.wavenumber[0]
    eps = (np.cos(k * L) + np.cosh(k * L)) / (np.sin(k * L) + np.sinh(k * L))
    direct = np.cosh(k * z) - np.cos(k * z) - eps * (np.sinh(k * z) - np.sin(k * z))
    np.testing.assert_allclose(psi[0], direct, atol=1e-9)
    np.testing.assert_allclose(cm.coupling[0], P.mass_per_length * np.trapezoid(z * direct, z),
                               rtol=1e-6)
    row = fibre.sensor_row(cm, fibre_gain=2.0)
    assert row[0] == 0.0 and row[1:] == pytest.approx(2 * cm.tip_slope)


def test_plant_structure_and_convergence():
    """Eqs 35-47: named signals; the constrained expansion converges to the unconstrained
    modes of a hub with J_h + J_m (beamlab.modes) as N grows."""
    sys = fibre.fibre_plant(P, 6)
    assert sys.input_labels == ["e_a"]
    assert sys.output_labels == ["pot", "tach", "fibre", "tip", "tip_slope"]
    assert sys.state_labels[:2] == ["theta", "r1"]
    ev = np.linalg.eigvals(sys.A)
    assert np.max(ev.real) <= 1e-9                        # back-EMF: stable or marginal
    up = np.sort(ev[ev.imag > 1e-6].imag)
    jm = P.other["rotor_inertia"].value
    free = beamlab.modes(P.replace(hub_inertia=P.hub_inertia + jm), 3).omega_rad_s[1:]
    np.testing.assert_allclose(up[:2], free[:2], rtol=6e-3)   # from above, slowly (0.2 %, 0.5 % at N = 6)
    assert np.all(up[:2] > free[:2])
    # the rigid pole of the back-EMF damping: -K_t K_b / (R_a M_eff)
    mc = fibre.motor_constants(P)
    no_emf = fibre.fibre_plant(P, 3, back_emf=False)
    assert np.max(np.abs(np.linalg.eigvals(no_emf.A).real)) < 1e-8
    assert mc.back_emf_damping == pytest.approx(0.288**2 / 5.2)
    with pytest.raises(ValueError, match="viscous_friction_nms"):
        fibre.fibre_plant(P, 3, viscous_friction_nms=-1.0)
    with pytest.raises(ValueError, match="rotor_inertia|armature"):
        fibre.fibre_plant(beamlab.testbed("hughes1992"), 3)


def test_pd_loop_dc_gain():
    """With the position loop closed the hub follows theta_ref (type-1 loop)."""
    kp, kv, _ = report_gains(P)
    cl = fibre.pd_loop(fibre.fibre_plant(P, 3), kp_v_rad=kp, kv_v_s_rad=kv)
    assert cl.input_labels == ["theta_ref", "v"]
    A, B, C = (np.asarray(m) for m in (cl.A, cl.B, cl.C))
    dc = -C @ np.linalg.solve(A, B)
    assert dc[0, 0] == pytest.approx(1.0, rel=1e-9)       # pot / theta_ref
    assert dc[2, 0] == pytest.approx(0.0, abs=1e-9)       # no static strain


def test_deadband_and_saturation():
    e = np.linspace(-5, 5, 101)
    d = fibre.deadband(e, width_v=2.0)
    assert np.all(d[np.abs(e) <= 2.0] == 0)
    np.testing.assert_allclose(d[e > 2], e[e > 2] - 2)
    np.testing.assert_allclose(d[e < -2], e[e < -2] + 2)
    assert np.all(np.abs(fibre.saturate(e, limit_v=3.0)) <= 3.0)
    assert np.all(fibre.saturate(e, limit_v=None) == e)
    with pytest.raises(ValueError, match="width_v"):
        fibre.deadband(e, width_v=-1)


KP, KV, K = report_gains(P)


def _slews(slew_deg, **kw):
    return fibre.simulate_slews(P, np.radians(slew_deg), kp_v_rad=KP, kv_v_s_rad=KV,
                                loop_gain=K, compensator=compensator(),
                                fringe_elongation_m=fibre_report.FRINGE_ELONGATION_M,
                                n_modes=fibre_report.DESIGN_MODES,
                                duration_s=kw.pop("duration_s", 4.0), dt_s=kw.pop("dt_s", 1e-3),
                                **kw)


def test_no_motion_below_the_deadband():
    """A slew whose first command k_p * slew is inside the deadband never moves the motor."""
    slew = 0.9 * 2.0 / KP                              # rad: k_p slew = 1.8 V < 2 V
    r = _slews(np.degrees([slew, slew]), closed=[False, True], deadband_v=2.0)
    assert np.all(r.motor_v == 0) and np.all(r.hub_rad == 0) and np.all(r.tip_m == 0)
    moved = _slews(np.degrees(slew), closed=False, deadband_v=0.0)
    assert np.abs(moved.hub_rad).max() > 0.5 * slew


def test_fibre_signal_bounded_and_linear_for_small_slews():
    """The sine sensor's output stays in [-1, 1] (units of I_p/2); a small slew keeps the
    phase inside the 5 % linear range, where sine and linear models agree; a large one
    leaves it."""
    r = _slews([0.5, 30.0], closed=True)
    assert np.abs(r.fibre).max() <= 1.0 + 1e-12
    small, large = np.abs(r.fibre_linear).max(axis=1)
    assert small < fibre.linear_range(0.05) < large
    lin = _slews(0.5, closed=True, sine_sensor=False)
    np.testing.assert_allclose(r.tip_m[0], lin.tip_m[0], atol=0.05 * np.abs(lin.tip_m).max())
    np.testing.assert_allclose(r.fibre[0], np.sin(r.fibre_linear[0]), atol=1e-12)


def test_closed_loop_damps_small_slews():
    """In the linear range the fibre loop shortens the ringing (sec. 4.2, Figs 11-12); the
    hub ends at the slew (position loop)."""
    r = _slews([1.0, 1.0], closed=[False, True], duration_s=8.0)
    late = r.t_s > 4.0
    ring_open, ring_closed = np.ptp(r.tip_m[:, late], axis=1)
    assert ring_closed < 0.5 * ring_open
    assert r.hub_rad[1, -1] == pytest.approx(math.radians(1.0), rel=0.05)


def test_saturation_limits_the_motor_and_batch_shapes():
    r = _slews(np.array([5.0, 10.0])[:, None], closed=np.array([False, True])[None, :],
               saturation_v=3.0)
    assert r.fibre.shape[0] == 4 and np.abs(r.motor_v).max() <= 3.0 + 1e-12
    # the batch in C order of the broadcast shape, described in info
    assert r.info["shape"] == (2, 2)
    np.testing.assert_allclose(r.slew_rad, np.radians([5.0, 5.0, 10.0, 10.0]))
    np.testing.assert_array_equal(r.closed, [False, True, False, True])
    np.testing.assert_array_equal(r.saturation_v, 3.0)
    # the motor voltage is the command saturated, then through the deadband (0 V here)
    np.testing.assert_allclose(r.motor_v, np.clip(r.voltage_v, -3.0, 3.0), atol=1e-12)
    with pytest.raises(ValueError, match="saturation_v"):
        _slews(1.0, saturation_v=0.0)
    with pytest.raises(ValueError, match="deadband_v"):
        _slews(1.0, deadband_v=-1.0)


def test_fibre_does_not_import_the_design_module():
    """The model module takes the compensator, gains and fringe as arguments: it imports
    neither phase_compensation (which imports it) nor the design module fibre_report."""
    import ast
    import inspect
    tree = ast.parse(inspect.getsource(fibre))
    imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert not imported & {"phase_compensation", "fibre_report"}
    assert "fibre" in {
        n.module for n in ast.walk(ast.parse(inspect.getsource(
            __import__("beamlab.phase_compensation", fromlist=["x"])))) if isinstance(n, ast.ImportFrom)}


def test_simulate_slews_needs_a_compensator():
    with pytest.raises(ValueError, match="compensator = 'eq50'"):
        fibre.simulate_slews(P, 0.1, kp_v_rad=KP, kv_v_s_rad=KV, loop_gain=K, compensator="eq50",
                             fringe_elongation_m=fibre_report.FRINGE_ELONGATION_M, n_modes=3,
                             duration_s=1.0, dt_s=1e-3)


def test_slews_are_one_time_response():
    """simulate_slews returns the workbook's one time-response type: signals (batch, time)
    with units in their names, the batch in info; the explorer's grid is the same model."""
    r = _slews([1.0, 2.0], closed=True, deadband_v=[0.0, 2.0], duration_s=0.5, record_every=10)
    assert isinstance(r, TimeResponse)
    assert r.signal_names == ("fibre", "fibre_linear", "tip_m", "hub_rad", "voltage_v",
                              "motor_v")
    assert r.t_s.shape == (51,) and r.dt_s == pytest.approx(0.01)
    assert all(r[name].shape == (2, 51) for name in r.signal_names)
    np.testing.assert_allclose(r.deadband_v, [0.0, 2.0])
    assert r.n_modes == fibre_report.DESIGN_MODES and r.loop_gain == K
    assert not r.hub_rad.flags.writeable and not r.closed.flags.writeable
    # the motor voltage is the dead zone of the (unsaturated) command, per batch element
    np.testing.assert_allclose(r.motor_v[1], fibre.deadband(r.voltage_v[1], width_v=2.0))
    same = fibre_report.report_slews(P, np.radians([1.0, 2.0]), deadband_v=[0.0, 2.0],
                                     duration_s=0.5, record_every=10)
    np.testing.assert_array_equal(same.tip_m, r.tip_m)
