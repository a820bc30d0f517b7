"""The rock as femcut sees it: isotropic elasticity degraded by a tensile and a shear damage variable.

Everything is SI. `Material` must round-trip through JSON (docs/solver-api.md), so it holds plain floats
only; derived constants (Lame parameters, Drucker-Prager a and k, onset strains) live in `kernel_params`.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

# Whittaker et al. (1992): sigma_t [MPa] ~ 6.88 K_Ic [MPa m^0.5], i.e. K_Ic ~ 0.145 sigma_t.
KIC_PER_TENSILE_STRENGTH = 0.145  # m^0.5
# Compressive (crushing) fracture energy as a multiple of the tensile one. Concrete data put G_c at
# 50-250 G_f (Nakamura & Higai 2001; Vonk 1992); we take the low end of that range for brittle rock.
DEFAULT_GC_OVER_GF = 50.0
MAX_STRENGTH_COV = 1.0
# Hoek's intact-rock m spans about 4 (claystone) to 33 (granite); 100 leaves room for UCS/BTS ratios of any rock.
MAX_HOEK_BROWN_M = 100.0


def fracture_energy_estimate(tensile_strength: float, young: float, poisson: float) -> float:
    """G_f [J/m2] = K_Ic^2 (1 - nu^2) / E with K_Ic = 0.145 sigma_t (plane strain, LEFM)."""
    kic = KIC_PER_TENSILE_STRENGTH * (tensile_strength / 1e6) * 1e6  # Pa m^0.5
    return kic * kic * (1.0 - poisson * poisson) / young


@dataclasses.dataclass(frozen=True)
class Material:
    """Constitutive parameters of one rock layer (SI).

    tensile_strength and cohesion are the model's parameters, fitted by `calibrate`; they start at the
    lab's BTS and c. fracture_energy is G_f (crack band); compressive_fracture_energy is G_c.
    """

    density: float
    young: float
    poisson: float
    tensile_strength: float
    cohesion: float
    friction_angle_deg: float
    fracture_energy: float
    compressive_fracture_energy: float
    critical_damage: float = 0.99       # erosion when d_t or d_c reaches this
    strain_limit: float = 0.25          # erosion when the largest principal strain passes this
    crack_damage: float = 0.9           # an element counts as a (tensile / shear) crack past this damage
    # A fully cracked element is an open crack only while it is stretched; closed, it still carries
    # compression through s_-. Eroding it at d_t = d_crit (the classic rule) removes the rock that the pick
    # is pressing on. Default: tensile damage never erodes; cracked elements leave the connectivity
    # (fragments are what the cracks cut off) and erode at the strain limit once they gape.
    erode_on_tensile_damage: bool = False
    # Crushed rock under a pick is comminuted but confined: it still carries pressure, not shear or
    # tension. Off (the default) the shear damage d_c scales the whole compressive stress s_- and an
    # element erodes at d_c = d_crit, so the crushed core pushes on nothing. On, d_c removes only the
    # deviatoric part of s_-, down to cohesionless friction; tension is kept as (1 - d_t) s_+ until d_c
    # reaches d_crit and is then gone; and a crushed element stays until it reaches the strain limit or
    # inverts: the core keeps pressing on the rock around it.
    crushed_keeps_pressure: bool = False
    # Seeded strength heterogeneity (heterogeneity.py): the coefficient of variation of the strength of 1 mm3
    # of rock; each element's tensile strength and cohesion get a Weibull factor of mean 1 drawn from the run's
    # seed. 0: uniform rock (the default).
    strength_cov: float = 0.0
    # The onset of shear damage. 0 (the default): the Drucker-Prager cone on cohesion and friction_angle_deg.
    # m > 0: Hoek-Brown's intact-rock envelope s1 = s3 + fc sqrt(m s3 / fc + 1), with fc the same uniaxial
    # strength (`compressive_strength`), so that the calibration fits the same cohesion; its strength grows
    # with the confinement as sqrt(s3), not linearly. friction_angle_deg still sets the residual friction of
    # crushed rock and a joint-free element's tensile side is Rankine's in both.
    hoek_brown_m: float = 0.0
    # True: the onset is Mohr-Coulomb's own line s1 = fc + k s3 on s-, k = (1 + sin phi) / (1 - sin phi): the
    # Drucker-Prager cone's slope in triaxial compression, but, like Hoek-Brown, blind to s2 (the cone is open
    # in equibiaxial compression for phi > 36.87 deg; this line crushes there at the UCS).
    mohr_coulomb_onset: bool = False

    def __post_init__(self):
        if not 0.0 <= self.strength_cov <= MAX_STRENGTH_COV:
            raise ValueError(f"Material.strength_cov = {self.strength_cov!r} must be in [0, {MAX_STRENGTH_COV}]")
        if not 0.0 <= self.hoek_brown_m <= MAX_HOEK_BROWN_M:
            raise ValueError(f"Material.hoek_brown_m = {self.hoek_brown_m!r} must be in [0, {MAX_HOEK_BROWN_M}]")
        if self.mohr_coulomb_onset and self.hoek_brown_m > 0.0:
            raise ValueError(f"Material.mohr_coulomb_onset = True with hoek_brown_m = {self.hoek_brown_m!r}: "
                             "one shear envelope at a time (hoek_brown_m must be 0)")

    @classmethod
    def from_lab(cls, *, density, young, poisson, bts, cohesion, friction_angle_deg,
                 gc_over_gf=DEFAULT_GC_OVER_GF, **extra) -> "Material":
        gf = fracture_energy_estimate(bts, young, poisson)
        return cls(density=float(density), young=float(young), poisson=float(poisson),
                   tensile_strength=float(bts), cohesion=float(cohesion),
                   friction_angle_deg=float(friction_angle_deg), fracture_energy=float(gf),
                   compressive_fracture_energy=float(gc_over_gf * gf), **extra)

    # --- derived quantities ------------------------------------------------------------------------
    @property
    def lame(self) -> tuple[float, float]:
        e, nu = self.young, self.poisson
        return e * nu / ((1 + nu) * (1 - 2 * nu)), e / (2 * (1 + nu))

    @property
    def p_wave_speed(self) -> float:
        e, nu, rho = self.young, self.poisson, self.density
        return math.sqrt(e * (1 - nu) / (rho * (1 + nu) * (1 - 2 * nu)))

    @property
    def drucker_prager(self) -> tuple[float, float]:
        """(a, k) of f = a I1 + sqrt(J2) - k fitted to Mohr-Coulomb's compressive meridian."""
        s = math.sin(math.radians(self.friction_angle_deg))
        c = math.cos(math.radians(self.friction_angle_deg))
        a = 2 * s / (math.sqrt(3) * (3 - s))
        k = 6 * self.cohesion * c / (math.sqrt(3) * (3 - s))
        return a, k

    @property
    def compressive_strength(self) -> float:
        """Uniaxial strength of the Drucker-Prager cone = Mohr-Coulomb 2 c cos(phi) / (1 - sin(phi))."""
        a, k = self.drucker_prager
        return k / (1 / math.sqrt(3) - a)

    @property
    def max_element_size(self) -> float:
        """Crack band limit h < 2 E G_f / ft^2 (beyond it an element would snap back)."""
        return 2 * self.young * self.fracture_energy / self.tensile_strength ** 2

    def kernel_params(self, elastic: bool = False) -> np.ndarray:
        """Flat float64 vector the numba kernels read (index names in `P_*` below)."""
        lam, mu = self.lame
        a, k = self.drucker_prager
        out = np.zeros(N_PARAMS)
        out[P_LAMBDA], out[P_MU], out[P_E] = lam, mu, self.young
        out[P_FT], out[P_GF] = self.tensile_strength, self.fracture_energy
        out[P_DP_A], out[P_FC], out[P_GC] = a, self.compressive_strength, self.compressive_fracture_energy
        out[P_DCRIT], out[P_STRAIN_LIMIT] = self.critical_damage, self.strain_limit
        out[P_CRACK_D] = self.crack_damage
        out[P_ELASTIC] = 1.0 if elastic else 0.0
        out[P_ERODE_T] = 1.0 if self.erode_on_tensile_damage else 0.0
        out[P_CRUSH_P] = 1.0 if self.crushed_keeps_pressure else 0.0
        out[P_HB_M] = self.hoek_brown_m
        if self.mohr_coulomb_onset:
            sin_phi = math.sin(math.radians(self.friction_angle_deg))
            out[P_MC_K] = (1.0 + sin_phi) / (1.0 - sin_phi)
        # P_J_TAN, P_J_COH: the joints mechanism's friction (tan phi_j) and cohesion, set by Simulation.set_joints
        return out


(P_LAMBDA, P_MU, P_E, P_FT, P_GF, P_DP_A, P_FC, P_GC, P_DCRIT, P_STRAIN_LIMIT, P_CRACK_D, P_ELASTIC,
 P_ERODE_T, P_CRUSH_P, P_J_TAN, P_J_COH, P_HB_M, P_MC_K) = range(18)
N_PARAMS = 18
