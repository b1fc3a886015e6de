"""BlueROV2 rigid-body and hydrodynamic parameters (frozen dataclass).

Values come from the paper's Table "BlueROV2 hydrodynamic and rigid-body parameters". Values the
table
omits are taken from the UUV-Simulator BlueROV2 description that the paper's numbers come from:
``Z_|w|w = -36.99``, ``K_|p|p = M_|q|q = -1.55`` (same as ``N_|r|r``), ``z_g = 0.02 m`` (centre
of gravity
below the centre of buoyancy, which is the body origin) and neutral buoyancy (``B = W``).

Sign conventions
----------------
* Added-mass entries are stored as **positive magnitudes** (the paper's table lists them
positive, as the
  UUV-Simulator does), so ``M_A = diag(X_udot, ..., N_rdot)`` is positive semi-definite. The paper's
  appendix writes ``M_A = -diag(...)`` with Fossen's negative-derivative convention; both
  describe the
  same physics.
* Damping derivatives keep Fossen's sign (negative), ``D(nu) = -diag(lin + quad * |nu|)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

__all__ = ["BlueROV2Params", "GRAVITY", "NET_BUOYANCY_SCALE"]

GRAVITY: float = 9.81
"""Gravitational acceleration, m/s^2."""

NET_BUOYANCY_SCALE: float = 0.1
"""Net-buoyancy error of :meth:`BlueROV2Params.perturbed` per unit ``fraction``, as a fraction of
the plant's weight: at ``fraction = 0.3`` the buoyancy is ``W (1 +- 0.03)`` (+-3.3 N), the trim
a pilot leaves on a ballasted BlueROV2. The fraction applied to B itself (+-33 N) is a vehicle that
sinks or floats away, which no allocation of one vertical thruster (F2,4,5) can hold level."""


def _check_positive(name: str, value: float) -> None:
    if not np.isfinite(value) or value <= 0.0:
        raise ValueError(f"BlueROV2Params.{name} must be finite and > 0, got {value!r}")


@dataclass(frozen=True)
class BlueROV2Params:
    """Rigid-body and hydrodynamic parameters of a BlueROV2 (SI units).

    Parameters
    ----------
    mass : float
        Dry mass m, kg.
    inertia : tuple of 3 float
        Principal moments of inertia about the centre of gravity (I_x, I_y, I_z), kg m^2.
    added_mass : tuple of 6 float
        Added-mass magnitudes (X_udot, Y_vdot, Z_wdot, K_pdot, M_qdot, N_rdot), kg and kg m^2 (>=
        0).
    linear_damping : tuple of 6 float
        (X_u, Y_v, Z_w, K_p, M_q, N_r), N s/m and N m s/rad (<= 0, Fossen sign).
    quadratic_damping : tuple of 6 float
        (X_|u|u, Y_|v|v, Z_|w|w, K_|p|p, M_|q|q, N_|r|r), N s^2/m^2 and N m s^2/rad^2 (<= 0).
    r_g : tuple of 3 float
        Centre of gravity in the body frame relative to the body origin (= centre of buoyancy), m.
    r_b : tuple of 3 float
        Centre of buoyancy in the body frame, m.
    buoyancy : float or None
        Buoyancy force B, N. ``None`` means neutral buoyancy (B = W = m g).
    gravity : float
        Gravitational acceleration, m/s^2.
    """

    mass: float = 11.26
    inertia: tuple[float, float, float] = (0.30, 0.63, 0.58)
    added_mass: tuple[float, float, float, float, float, float] = (1.72, 0.0, 5.47, 0.0, 1.25, 0.40)
    linear_damping: tuple[float, float, float, float, float, float] = (
        -11.74,
        -20.00,
        -31.87,
        -25.00,
        -44.91,
        -5.00,
    )
    quadratic_damping: tuple[float, float, float, float, float, float] = (
        -18.18,
        -21.66,
        -36.99,
        -1.55,
        -1.55,
        -1.55,
    )
    r_g: tuple[float, float, float] = (0.0, 0.0, 0.02)
    r_b: tuple[float, float, float] = (0.0, 0.0, 0.0)
    buoyancy: float | None = None
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        _check_positive("mass", self.mass)
        _check_positive("gravity", self.gravity)
        for name, n in (
            ("inertia", 3),
            ("added_mass", 6),
            ("linear_damping", 6),
            ("quadratic_damping", 6),
            ("r_g", 3),
            ("r_b", 3),
        ):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (n,) or not np.all(np.isfinite(arr)):
                raise ValueError(
                    f"BlueROV2Params.{name} must be {n} finite numbers, got {getattr(self, name)!r}"
                )
        for i, v in enumerate(self.inertia):
            _check_positive(f"inertia[{i}]", v)
        for i, v in enumerate(self.added_mass):
            if v < 0.0:
                raise ValueError(f"BlueROV2Params.added_mass[{i}] must be >= 0, got {v!r}")
        for name in ("linear_damping", "quadratic_damping"):
            for i, v in enumerate(getattr(self, name)):
                if v > 0.0:
                    raise ValueError(
                        f"BlueROV2Params.{name}[{i}] must be <= 0 (Fossen sign), got {v!r}"
                    )
        if self.buoyancy is not None:
            _check_positive("buoyancy", self.buoyancy)

    def perturbed(self, rng: np.random.Generator, fraction: float) -> BlueROV2Params:
        """A plant that differs from this model: each coefficient times ``1 + U(-f, f)``.

        Drawn from ``rng`` in this order: mass, inertia (3), added mass (6), linear damping (6),
        quadratic damping (6), the CG offset ``r_g`` (3, i.e. the restoring lever ``z_g``) and
        the net buoyancy. Buoyancy is ``W_plant (1 + f NET_BUOYANCY_SCALE U(-1, 1))`` (see
        :data:`NET_BUOYANCY_SCALE`); signs (Fossen's) are kept, zero entries stay zero.

        Parameters
        ----------
        rng : numpy.random.Generator
            The only source of randomness.
        fraction : float
            Relative error bound ``f`` in [0, 1) (0.3 = +-30 %).

        Returns
        -------
        BlueROV2Params
        """
        if not np.isfinite(fraction) or not 0.0 <= fraction < 1.0:
            raise ValueError(f"fraction = {fraction!r} is outside the limit [0, 1)")

        def scaled(values: tuple[float, ...]) -> tuple[float, ...]:
            k = 1.0 + rng.uniform(-fraction, fraction, len(values))
            return tuple(float(v * s) for v, s in zip(values, k, strict=True))

        mass = scaled((self.mass,))[0]
        inertia = scaled(self.inertia)
        added = scaled(self.added_mass)
        lin = scaled(self.linear_damping)
        quad = scaled(self.quadratic_damping)
        r_g = scaled(self.r_g)
        trim = 1.0 + fraction * NET_BUOYANCY_SCALE * float(rng.uniform(-1.0, 1.0))
        return BlueROV2Params(
            mass=mass,
            inertia=inertia,  # type: ignore[arg-type]
            added_mass=added,  # type: ignore[arg-type]
            linear_damping=lin,  # type: ignore[arg-type]
            quadratic_damping=quad,  # type: ignore[arg-type]
            r_g=r_g,  # type: ignore[arg-type]
            r_b=self.r_b,
            buoyancy=mass * self.gravity * trim,
            gravity=self.gravity,
        )

    # ------------------------------------------------------------------ derived values
    @property
    def weight(self) -> float:
        """Weight W = m g, N."""
        return self.mass * self.gravity

    @property
    def buoyancy_force(self) -> float:
        """Buoyancy B, N (= W when neutral)."""
        return self.weight if self.buoyancy is None else float(self.buoyancy)

    @property
    def z_g(self) -> float:
        """Vertical offset of the centre of gravity below the body origin, m."""
        return float(self.r_g[2])

    @cached_property
    def rigid_body_mass_matrix(self) -> NDArray[np.float64]:
        """M_RB (6x6) at the body origin, Fossen (2011) eq. 3.44.

        The paper's appendix prints the ``m z_g`` couplings in the (X, N) and (Y, M) slots; that
        is a typo.
        For an offset ``r_g`` Fossen gives ``[[m I, -m S(r_g)], [m S(r_g), I_g - m S(r_g)^2]]``,
        i.e.
        ``m z_g`` couples surge with pitch and ``-m z_g`` couples sway with roll.
        """
        m = self.mass
        s = _skew(np.asarray(self.r_g, dtype=float))
        ig = np.diag(np.asarray(self.inertia, dtype=float))
        out = np.zeros((6, 6))
        out[:3, :3] = m * np.eye(3)
        out[:3, 3:] = -m * s
        out[3:, :3] = m * s
        out[3:, 3:] = ig - m * s @ s
        return out

    @cached_property
    def added_mass_matrix(self) -> NDArray[np.float64]:
        """M_A = diag(added_mass) (6x6), positive semi-definite."""
        return np.diag(np.asarray(self.added_mass, dtype=float))

    @cached_property
    def mass_matrix(self) -> NDArray[np.float64]:
        """Total mass matrix M = M_RB + M_A (6x6, symmetric positive definite)."""
        return self.rigid_body_mass_matrix + self.added_mass_matrix

    @cached_property
    def mass_matrix_inv(self) -> NDArray[np.float64]:
        """Inverse of the total mass matrix."""
        return np.linalg.inv(self.mass_matrix)

    @property
    def effective_mass(self) -> NDArray[np.float64]:
        """Diagonal of M (6,): mass plus added mass per DOF, kg / kg m^2."""
        return np.diag(self.mass_matrix).copy()

    @cached_property
    def packed(self) -> NDArray[np.float64]:
        """Flat float64 vector consumed by the compiled dynamics kernel.

        Layout: ``M_inv`` (36, row-major), ``M`` (36), linear damping (6), quadratic damping (6),
        W, B, r_g (3), r_b (3), ``M_A`` (36, row-major, for the relative-velocity terms); 128
        values.
        """
        return np.concatenate(
            [
                self.mass_matrix_inv.ravel(),
                self.mass_matrix.ravel(),
                np.asarray(self.linear_damping, dtype=float),
                np.asarray(self.quadratic_damping, dtype=float),
                [self.weight, self.buoyancy_force],
                np.asarray(self.r_g, dtype=float),
                np.asarray(self.r_b, dtype=float),
                self.added_mass_matrix.ravel(),
            ]
        ).astype(np.float64)

    def steady_speed(self, dof: int, force: float) -> float:
        """Steady speed that the damping predicts for a constant generalised force on one DOF.

        Solves ``-(lin + quad |v|) v = force`` for v (decoupled DOF, no restoring force).

        Parameters
        ----------
        dof : int
            0..5 (u, v, w, p, q, r).
        force : float
            Generalised force, N or N m.

        Returns
        -------
        float
            Speed, m/s or rad/s.
        """
        if not 0 <= dof <= 5:
            raise ValueError(f"dof must be in 0..5, got {dof!r}")
        a = -self.quadratic_damping[dof]
        b = -self.linear_damping[dof]
        f = abs(force)
        if a == 0.0:
            v = f / b if b > 0 else float("inf")
        else:
            v = (-b + np.sqrt(b * b + 4.0 * a * f)) / (2.0 * a)
        return float(np.sign(force) * v)


def _skew(a: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
