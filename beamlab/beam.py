r"""Normal modes of the slewing Euler–Bernoulli beam with a hub inertia (thesis §3.1).

The beam of length :math:`L`, flexural rigidity :math:`EI` and mass per length :math:`\rho`
is clamped to a rigid hub of inertia :math:`I_h` that turns freely. Separating
:math:`v(x,t) = \sum_i q_i(t)\,\phi_i(x)` (eq. 3.9) in the PDE (3.1) with the boundary
conditions :math:`\phi(0) = 0`, :math:`EI\phi''(0) = -\omega^2 I_h \phi'(0)` (the hub equation
3.2), :math:`\phi''(L) = \phi'''(L) = 0` gives the characteristic equation (3.7)

.. math:: \frac{I_h k^3}{\rho}(1 + \cos kL\cosh kL) + (\sin kL\cosh kL - \cos kL\sinh kL) = 0

and :math:`\omega_i = k_i^2\sqrt{EI/\rho}` (3.8). Its limits are the clamped-free beam
(:math:`I_h\to\infty`: :math:`1 + \cos kL\cosh kL = 0`) and the pinned-free beam
(:math:`I_h = 0`: :math:`\tan kL = \tanh kL`).

Numerics. The thesis writes the shapes with :math:`\sinh` and :math:`\cosh` (3.3–3.6), which
overflow and cancel catastrophically for high modes. Here a shape is
:math:`\phi(x) = a\sin kx + b\cos kx + c\,e^{-kx} + d\,e^{-k(L-x)}`, the same function space,
whose boundary-condition matrix has entries of order one for any :math:`kL`; the
characteristic equation is divided by :math:`\cosh kL\,(1 + I_h k^3/\rho)`, which keeps it
bounded from :math:`I_h = 0` to :math:`I_h\to\infty`.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .params import Testbed, check_count

__all__ = ["Modes", "modes", "characteristic", "characteristic_roots", "boundary_matrix",
           "gauss_legendre", "mode_basis", "NORMALISATIONS", "HubInertiaSweep",
           "hub_inertia_sweep", "frequency_scale_hz"]

#: Mode-shape scalings: ``"unit_modal_mass"`` makes every a_i = 1 (eq. 3.11, as Fig. 3.3 and
#: Table 3.1); ``"unit_tip"`` makes every φ_i(L) = 1 m per metre of modal amplitude, so that a_i·ρ
#: is the modal mass in kg.
NORMALISATIONS = ("unit_modal_mass", "unit_tip")


def _inertia_ratio(params: Testbed) -> float:
    """μ = I_h / (ρL³): the hub's inertia relative to the beam's (dimensionless)."""
    return params.hub_inertia / (params.mass_per_length * params.length**3)


def characteristic(kl: np.ndarray, inertia_ratio: float) -> np.ndarray:
    r"""Eq. 3.7 divided by :math:`\cosh kL\,(1 + \beta)`, :math:`\beta = \mu (kL)^3`.

    Parameters
    ----------
    kl : array_like
        Dimensionless wavenumbers :math:`kL`.
    inertia_ratio : float
        :math:`\mu = I_h/(\rho L^3)`, ``math.inf`` for the clamped-free limit.

    Returns
    -------
    numpy.ndarray
        The scaled left-hand side of eq. 3.7 [1] at each kL, bounded for large kL; its
        zeros are the roots.
    """
    kl = np.asarray(kl, dtype=float)
    beta = inertia_ratio * kl**3
    g = 1.0 if np.isinf(inertia_ratio) else beta / (1.0 + beta)
    s, c = np.sin(kl), np.cos(kl)
    return g * (1.0 / np.cosh(kl) + c) + (1.0 - g) * (s - c * np.tanh(kl))


@lru_cache(maxsize=256)
def characteristic_roots(inertia_ratio: float, n: int) -> np.ndarray:
    """The first ``n`` positive roots kL of :func:`characteristic` (eq. 3.7; cached: pure in
    μ, n).

    Parameters
    ----------
    inertia_ratio : float
        μ = I_h/(ρL³) [1]; 0 gives the pinned-free, ``inf`` the clamped-free roots.
    n : int
        How many roots (≥ 0).

    Returns
    -------
    numpy.ndarray
        The roots kL [1], read-only.
    """
    if n == 0:
        return np.zeros(0)
    # Root i lies between the clamped-free root (≈ (i − ½)π) and the pinned-free root
    # (≈ (i + ¼)π): a scan of π/32 steps from 1 brackets each one exactly once.
    step = np.pi / 32
    hi = (n + 1.5) * np.pi
    while True:
        grid = np.arange(1.0, hi, step)
        f = characteristic(grid, inertia_ratio)
        idx = np.nonzero(np.signbit(f[:-1]) != np.signbit(f[1:]))[0]
        if idx.size >= n:
            break
        hi *= 2.0
    a, b = grid[idx[:n]].copy(), grid[idx[:n] + 1].copy()
    fa = characteristic(a, inertia_ratio)
    # Vectorised bisection: 60 halvings of a π/32 bracket reach machine precision.
    for _ in range(60):
        m = 0.5 * (a + b)
        fm = characteristic(m, inertia_ratio)
        left = np.signbit(fm) == np.signbit(fa)
        a = np.where(left, m, a)
        fa = np.where(left, fm, fa)
        b = np.where(left, b, m)
    out = 0.5 * (a + b)
    out.setflags(write=False)
    return out


def boundary_matrix(kl: float, inertia_ratio: float) -> np.ndarray:
    """The boundary conditions (φ(0) = 0, the hub equation 3.2, φ''(L) = φ'''(L) = 0) on
    the coefficients (a, b, c, d) of
    :func:`mode_basis`, each row scaled to entries of order one.

    Parameters
    ----------
    kl : float
        A root kL [1] (see :func:`characteristic_roots`).
    inertia_ratio : float
        μ = I_h/(ρL³) [1] (``inf``: clamped).

    Returns
    -------
    numpy.ndarray, shape (4, 4)
        Singular at a root; its null vector is the mode's coefficients.
    """
    e = np.exp(-kl)
    beta = inertia_ratio * kl**3
    g = 1.0 if np.isinf(inertia_ratio) else beta / (1.0 + beta)
    s, c = np.sin(kl), np.cos(kl)
    return np.array([
        [0.0, 1.0, 1.0, e],                     # φ(0) = 0
        [g, -(1.0 - g), 1.0 - 2.0 * g, e],      # (1−g)φ''(0)/k² + g φ'(0)/k = 0 (hub, eq. 3.2)
        [-s, -c, e, 1.0],                       # φ''(L) = 0
        [-c, s, -e, 1.0],                       # φ'''(L) = 0
    ])


@lru_cache(maxsize=64)
def gauss_legendre(n_points: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre nodes and weights on [−1, 1] (cached: building them is O(n³)).

    Parameters
    ----------
    n_points : int
        The number of nodes.

    Returns
    -------
    nodes, weights : numpy.ndarray
        Read-only arrays of ``n_points`` each.
    """
    nodes, weights = np.polynomial.legendre.leggauss(n_points)
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


def mode_basis(kl: np.ndarray, xi: np.ndarray, derivative: int) -> np.ndarray:
    """d^m/dξ^m of [sin λξ, cos λξ, e^{−λξ}, e^{−λ(1−ξ)}] divided by λ^m (the basis of the
    mode shapes, the hyperbolic terms written as decaying exponentials for accuracy at
    large λ).

    Parameters
    ----------
    kl : numpy.ndarray, shape (n,)
        The roots λ = kL [1].
    xi : numpy.ndarray, shape (nx,)
        Positions x/L [1].
    derivative : int
        The order m of the derivative in ξ.

    Returns
    -------
    numpy.ndarray, shape (4, n, nx)
    """
    lam = kl[:, None]
    arg = lam * xi[None, :]
    phase = derivative * np.pi / 2
    return np.stack([
        np.sin(arg + phase),
        np.cos(arg + phase),
        (-1.0) ** derivative * np.exp(-arg),
        np.exp(-lam * (1.0 - xi[None, :])),
    ])


@dataclass(frozen=True, eq=False)
class Modes:
    """The rigid-body mode and the first flexible modes of a beam with hub inertia.

    Index 0 is the rigid-body mode (φ_0 ∝ x, ω_0 = 0); index i ≥ 1 the i-th flexible mode
    (i nodes along the beam besides the hub). Built by :func:`modes`.

    Attributes
    ----------
    params : Testbed
        The parameter set.
    kl : ndarray
        Dimensionless roots k_i L of eq. 3.7 (0 for the rigid mode).
    wavenumber : ndarray
        k_i [rad/m].
    omega_rad_s, freq_hz : ndarray
        Natural frequencies ω_i = k_i²√(EI/ρ) (eq. 3.8) [rad/s] and ω_i/2π [Hz].
    modal_mass : ndarray
        a_i = ⟨φ_i, φ_i⟩ + (I_h/ρ) φ_i'(0)² of eq. 3.11, in the chosen normalisation [m⁻¹·m³ = m²
        per unit amplitude² for ``unit_tip``; 1 for ``unit_modal_mass``].
    input_gain : ndarray
        b_i = φ_i'(0)/(a_i ρ), the torque input gain of eqs 3.12 and 3.14 [1/(kg·m) per unit
        modal amplitude].
    normalisation : str
        One of :data:`NORMALISATIONS`.
    """

    params: Testbed
    kl: np.ndarray
    coefficients: np.ndarray  # (n_flex, 4) in the basis of mode_basis, normalised
    rigid_scale: float        # φ_0(x) = rigid_scale · x
    modal_mass: np.ndarray
    normalisation: str
    hub_slope: np.ndarray     # φ_i'(0), computed to full relative precision (see modes())

    @property
    def n_flex(self) -> int:
        """Number of flexible modes."""
        return len(self.kl) - 1

    @property
    def wavenumber(self) -> np.ndarray:
        return self.kl / self.params.length

    @property
    def omega_rad_s(self) -> np.ndarray:
        p = self.params
        return self.wavenumber**2 * np.sqrt(p.flexural_rigidity / p.mass_per_length)

    @property
    def freq_hz(self) -> np.ndarray:
        return self.omega_rad_s / (2 * np.pi)

    def shape(self, x, *, derivative: int = 0) -> np.ndarray:
        """φ_i^{(m)}(x) for every mode, shape ``(n_flex + 1, len(x))`` [SI: m⁻ᵐ per metre].

        Parameters
        ----------
        x : array_like
            Positions along the beam [m], 0 ≤ x ≤ L.
        derivative : {0, 1, 2, 3}
            Order of the x-derivative (1: slope, 2: curvature w'' of eq. 3.25, 3: shear).

        Returns
        -------
        numpy.ndarray, shape (n_flex + 1, len(x))
            Row i is φ_i^{(m)} at each x (row 0 the rigid-body mode, φ_0 ∝ x).

        Raises
        ------
        ValueError
            If ``derivative`` is not 0–3 or an x lies off the beam [0, L].
        """
        if derivative not in (0, 1, 2, 3):
            raise ValueError(f"derivative = {derivative!r}: must be 0, 1, 2 or 3")
        x = np.atleast_1d(np.asarray(x, dtype=float))
        L = self.params.length
        if np.any(~np.isfinite(x)) or np.any(x < 0) or np.any(x > L * (1 + 1e-12)):
            bad = x[~np.isfinite(x) | (x < 0) | (x > L * (1 + 1e-12))][0]
            raise ValueError(f"x = {bad!r} m lies outside the beam [0, {L!r}] m")
        out = np.empty((self.n_flex + 1, x.size))
        rigid = self.rigid_scale * x if derivative == 0 else (
            np.full(x.size, self.rigid_scale) if derivative == 1 else np.zeros(x.size))
        out[0] = rigid
        if self.n_flex:
            flex_kl = self.kl[1:]
            basis = mode_basis(flex_kl, x / L, derivative)            # (4, n, nx)
            scale = (flex_kl / L) ** derivative                   # d/dx = (λ/L)·d/d(λξ)
            out[1:] = np.einsum("jn,jnx->nx", self.coefficients.T, basis) * scale[:, None]
        return out

    def slope_at_hub(self) -> np.ndarray:
        """φ_i'(0) for every mode: the hub-angle row of eq. 3.22 [rad per unit amplitude].

        Taken from the hub condition where the hub is heavy (see :func:`modes`), so it keeps
        its relative precision even where it is tiny; ``shape(0, 1)`` agrees in absolute terms.

        Returns
        -------
        numpy.ndarray, shape (n_flex + 1,)
            φ_i'(0) [rad per unit modal amplitude], read-only.
        """
        return self.hub_slope

    @property
    def input_gain(self) -> np.ndarray:
        return self.slope_at_hub() / (self.modal_mass * self.params.mass_per_length)

    def gram(self, *, n_points: int | None = None) -> np.ndarray:
        """The matrix ⟨φ_i, φ_j⟩ + (I_h/ρ) φ_i'(0) φ_j'(0) of eq. 3.11 by Gauss–Legendre
        quadrature: diagonal (= a_i) by orthogonality, identity for ``unit_modal_mass``.

        Parameters
        ----------
        n_points : int, optional
            Quadrature nodes; default enough for the highest mode (2 k_n L + 64).

        Returns
        -------
        numpy.ndarray, shape (n_flex + 1, n_flex + 1)
            The Gram matrix, a_i on the diagonal in the modes' normalisation.
        """
        L = self.params.length
        n_points = n_points or int(2 * self.kl[-1]) + 64
        nodes, weights = gauss_legendre(n_points)
        x = 0.5 * L * (nodes + 1.0)
        phi = self.shape(x)
        slope = self.slope_at_hub()
        hub = self.params.hub_inertia / self.params.mass_per_length
        return (phi * (0.5 * L * weights)) @ phi.T + hub * np.outer(slope, slope)


def modes(params: Testbed, n: int, normalisation: str = "unit_modal_mass") -> Modes:
    """The rigid-body mode plus ``n`` flexible modes of the beam with hub inertia.

    Implements eqs 3.3–3.11 of the thesis (seed 000): roots of the characteristic equation
    (3.7), frequencies (3.8), shapes and their derivatives, modal masses (3.11) and the
    torque input gains b_i = φ_i'(0)/(a_i ρ) of eq. 3.12.

    Parameters
    ----------
    params : Testbed
        From :func:`beamlab.testbed`; any hub inertia ≥ 0 (0 is the pinned-free beam; a very
        large one approaches the clamped-free beam).
    n : int
        Number of flexible modes, ≥ 1 (50 and more are fine).
    normalisation : {"unit_modal_mass", "unit_tip"}
        ``"unit_modal_mass"`` (a_i = 1, as Fig. 3.3 and Table 3.1, signed so that
        φ_i'(0) > 0 and hence b_i > 0) or ``"unit_tip"`` (φ_i(L) = 1).

    Returns
    -------
    Modes
        Roots, frequencies [Hz, rad/s], shapes, modal masses a_i and input gains b_i of modes
        0 … n.

    Raises
    ------
    TypeError
        If ``params`` is not a :class:`~beamlab.params.Testbed`.
    ValueError
        If ``n`` is not a whole number ≥ 1 or ``normalisation`` is unknown.

    Examples
    --------
    >>> import beamlab
    >>> m = beamlab.modes(beamlab.testbed("hughes1992"), 3)
    >>> [round(f, 2) for f in m.freq_hz]
    [0.0, 2.83, 7.42, 19.06]
    """
    if not isinstance(params, Testbed):
        raise TypeError(f"params must be a beamlab Testbed (from beamlab.testbed), "
                        f"not {type(params).__name__}")
    check_count("n", n, minimum=1, unit="flexible modes")
    if normalisation not in NORMALISATIONS:
        raise ValueError(f"normalisation = {normalisation!r}: choose one of {NORMALISATIONS}")
    n = int(n)
    mu = _inertia_ratio(params)
    kl_flex = characteristic_roots(mu, n)
    L = params.length
    hub = params.hub_inertia / params.mass_per_length       # I_h/ρ [m³]

    coeffs = np.empty((n, 4))
    for i, lam in enumerate(kl_flex):
        # The null vector of the boundary-condition matrix at the root (smallest singular).
        coeffs[i] = np.linalg.svd(boundary_matrix(lam, mu))[2][-1]

    # Normalise with the weighted norm of eq. 3.11 (Gauss–Legendre on [0, L]).
    nodes, weights = gauss_legendre(int(2 * kl_flex[-1]) + 64)
    xi = 0.5 * (nodes + 1.0)
    phi = np.einsum("nj,jnx->nx", coeffs, mode_basis(kl_flex, xi, 0))
    at_hub = lambda m: np.einsum("nj,jn->n", coeffs, mode_basis(kl_flex, np.zeros(1), m)[:, :, 0])
    slope_direct, curvature = at_hub(1), at_hub(2)           # φ_ξ/λ and φ_ξξ/λ² at ξ = 0
    # A heavy hub makes φ'(0) a tiny difference of order-one numbers; the hub condition
    # φ_ξξ/λ² + β φ_ξ/λ = 0 gives it from the curvature to full relative precision.
    beta = mu * kl_flex**3
    with np.errstate(divide="ignore", invalid="ignore"):
        slope_hub = np.where(beta > 1.0, -curvature / beta, slope_direct)
    slope = slope_hub * kl_flex / L                           # φ'(0) [1/m per unit amplitude]
    tip = np.einsum("nj,jn->n", coeffs, mode_basis(kl_flex, np.ones(1), 0)[:, :, 0])
    norm2 = (phi**2) @ (0.5 * L * weights) + hub * slope**2

    rigid_norm2 = L**3 / 3 + hub                              # φ_0 = x
    if normalisation == "unit_modal_mass":
        # Sign: φ'(0) > 0 (so b_i > 0); only an infinite hub makes it vanish, then φ(L) > 0.
        ref = np.where(slope != 0.0, slope, tip)
        scale = np.sign(ref) / np.sqrt(norm2)
        rigid_scale = 1.0 / np.sqrt(rigid_norm2)
    else:
        scale = 1.0 / tip
        rigid_scale = 1.0 / L
    coeffs = coeffs * scale[:, None]
    modal_mass = np.concatenate([[rigid_norm2 * rigid_scale**2], norm2 * scale**2])
    hub_slope = np.concatenate([[rigid_scale], slope * scale])
    kl = np.concatenate([[0.0], kl_flex])
    for arr in (kl, coeffs, modal_mass, hub_slope):
        arr.setflags(write=False)
    return Modes(params=params, kl=kl, coefficients=coeffs, rigid_scale=float(rigid_scale),
                 modal_mass=modal_mass, normalisation=normalisation, hub_slope=hub_slope)


@dataclass(frozen=True, eq=False)
class HubInertiaSweep:
    """Flexible-mode frequencies as the hub inertia varies, with the two limits.

    ``freq_hz[j, i]`` is flexible mode i+1 at ``hub_inertia[j]``; ``pinned_hz`` and
    ``clamped_hz`` are the I_h = 0 and I_h → ∞ limits (Table 1.1's two extremes).
    """

    hub_inertia: np.ndarray
    freq_hz: np.ndarray
    pinned_hz: np.ndarray
    clamped_hz: np.ndarray


def frequency_scale_hz(params: Testbed) -> float:
    """√(EI/ρ)/(2πL²): frequency [Hz] = (k_i L)² × this (eq. 3.8, eq. 1.1).

    Parameters
    ----------
    params : Testbed
        The beam (EI [N·m²], ρ [kg/m], L [m]).

    Returns
    -------
    float
        The scale [Hz].
    """
    return float(np.sqrt(params.flexural_rigidity / params.mass_per_length)
                 / (2 * np.pi * params.length**2))


def hub_inertia_sweep(params: Testbed, hub_inertia, *, n: int = 4) -> HubInertiaSweep:
    """Frequencies of the first ``n`` flexible modes for each hub inertia [kg·m²] given.

    Only the roots of eq. 3.7 are needed, so this skips the shapes (cheap for many values).

    Parameters
    ----------
    params : Testbed
        The beam; its own hub inertia is not used.
    hub_inertia : array_like, shape (k,)
        Hub inertias I_h [kg·m²], finite and ≥ 0.
    n : int
        Flexible modes (≥ 1).

    Returns
    -------
    HubInertiaSweep
        ``freq_hz`` (k, n) [Hz] and the pinned-free and clamped-free limits [Hz].

    Raises
    ------
    ValueError
        If ``hub_inertia`` is not a non-empty 1-D array of finite values ≥ 0 (and for an
        ``n`` that is not a whole number ≥ 1).
    """
    hub_inertia = np.asarray(hub_inertia, dtype=float)
    if hub_inertia.ndim != 1 or hub_inertia.size == 0 or np.any(~np.isfinite(hub_inertia)) \
            or np.any(hub_inertia < 0):
        raise ValueError("hub_inertia must be a non-empty 1-D array of finite values ≥ 0 kg m^2")
    check_count("n", n, minimum=1, unit="flexible modes")
    scale = frequency_scale_hz(params)
    rho_l3 = params.mass_per_length * params.length**3
    kl = np.array([characteristic_roots(float(ih / rho_l3), int(n)) for ih in hub_inertia])
    return HubInertiaSweep(hub_inertia=hub_inertia, freq_hz=scale * kl**2,
                           pinned_hz=scale * characteristic_roots(0.0, int(n))**2,
                           clamped_hz=scale * characteristic_roots(float("inf"), int(n))**2)
