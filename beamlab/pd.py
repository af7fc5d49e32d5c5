r"""Hub PD control designed on the rigid-body mode (thesis §4.4).

The rigid-body plant in controller units (D/A command in AD units to hub angle in AD units)
is :math:`a/(s(s+b))` with :math:`b = 1/\tau_0` (the measured hub friction pole) and
:math:`a` the product of the gain chain and the rigid mode's input and output gains. The PD
law :math:`u = r - (p\,y_h + d\,\dot y_h)` gives the closed loop
:math:`a(p+ds)/(s^2 + s(b + ad) + ap)` (eq. 4.14); choosing a pole pair of frequency
:math:`\omega_r` and damping ratio :math:`\zeta_r` (4.16–4.17) gives the design family

.. math:: p = \omega_r^2/a, \qquad d = (2\zeta_r\omega_r - b)/a \qquad (4.19\text{–}4.20),

with the smallest useful :math:`\omega_r = b/(2\zeta_r)` (4.23), where :math:`d` reaches 0.
On the full plant the same law is :math:`u = r - (p\,B_{shift}^T + d\,B^T)x` (4.25–4.27) in
the hub-angle normalisation, and :math:`A_{pd} = A - B(p\,B_{shift}^T + d\,B^T)` (4.29).
"""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

__all__ = ["RigidBodyPlant", "PDFamily", "rigid_body_plant", "pd_family", "minimum_omega_r",
           "pd_closed_loop"]


@dataclass(frozen=True)
class RigidBodyPlant:
    """The rigid-body plant a/(s(s+b)) in controller units (eq. 4.14)."""

    a: float   # [AD units of hub angle per AD unit of command, per s²]
    b: float   # [1/s], 1/τ_0


@dataclass(frozen=True)
class PDFamily:
    """PD gains p_i, d_i for a vector of rigid-body pole frequencies ω_r (eqs 4.19–4.20)."""

    omega_r_rad_s: np.ndarray
    zeta_r: float
    p: np.ndarray
    d: np.ndarray


def rigid_body_plant(sys: ct.StateSpace) -> RigidBodyPlant:
    """a and b of the rigid-body mode of a :func:`beamlab.plant` model.

    ``sys`` must have the ``hub_angle`` output; its units are those of the plant (``units="ad"``
    for the thesis's controller units). a = C_hub[0]·B[1], b = −A[1, 1].
    """
    if "hub_angle" not in sys.output_labels:
        raise ValueError("the plant has no 'hub_angle' output: build it with outputs "
                         "including 'hub_angle'")
    i = sys.output_labels.index("hub_angle")
    return RigidBodyPlant(a=float(sys.C[i, 0] * sys.B[1, 0]), b=float(-sys.A[1, 1]))


def minimum_omega_r(rigid: RigidBodyPlant, zeta_r: float = 1.0) -> float:
    """ω_r1 = b/(2ζ_r) [rad/s], below which d < 0 (eq. 4.23)."""
    return rigid.b / (2.0 * zeta_r)


def pd_family(rigid: RigidBodyPlant, omega_r_rad_s, zeta_r: float = 1.0) -> PDFamily:
    """The design family of eqs 4.19–4.20 for the given rigid-body pole frequencies [rad/s]."""
    w = np.atleast_1d(np.asarray(omega_r_rad_s, dtype=float))
    if not 0 < zeta_r:
        raise ValueError(f"zeta_r = {zeta_r!r}: the rigid-body damping ratio must be positive")
    if np.any(~np.isfinite(w)) or np.any(w <= 0):
        raise ValueError("omega_r_rad_s must be positive and finite (rad/s)")
    lowest = minimum_omega_r(rigid, zeta_r)
    if np.any(w < lowest * (1 - 1e-12)):
        raise ValueError(f"omega_r = {w.min()!r} rad/s is below the smallest useful "
                         f"{lowest:.4g} rad/s = b/(2 zeta_r) (eq. 4.23): d would be negative")
    return PDFamily(omega_r_rad_s=w, zeta_r=float(zeta_r), p=w**2 / rigid.a,
                    d=(2 * zeta_r * w - rigid.b) / rigid.a)


def pd_closed_loop(sys: ct.StateSpace, p: float, d: float) -> ct.StateSpace:
    """The PD-compensated plant Σ_pd (eqs 4.28–4.29): reference r in, the same outputs.

    u = r − (p·hub_angle + d·hub_rate); with ``normalisation="hub_angle"`` this is
    u = r − (p·B_shiftᵀ + d·Bᵀ)x of eq. 4.25.
    """
    for name in ("hub_angle", "hub_rate"):
        if name not in sys.output_labels:
            raise ValueError(f"the plant has no {name!r} output, which the PD law needs")
    if not (np.isfinite(p) and np.isfinite(d)):
        raise ValueError(f"p = {p!r}, d = {d!r}: the PD gains must be finite")
    C = sys.C
    K = p * C[sys.output_labels.index("hub_angle")] + d * C[sys.output_labels.index("hub_rate")]
    A_pd = sys.A - sys.B @ K[None, :]
    return ct.ss(A_pd, sys.B, C, sys.D, states=sys.state_labels, inputs=["reference"],
                 outputs=sys.output_labels, name=f"{sys.name}_pd")
