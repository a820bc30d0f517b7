"""Softening bonds (Material.fracture_energy > 0): a bond that loses its stiffness gradually past its peak, so that breaking it costs a
fracture energy per unit bond area, instead of breaking at its peak stress and releasing only its elastic
energy.

Why: a perfectly brittle bonded packing has a toughness of about sigma_b sqrt(pi R) (0.2-0.3 MPa m^0.5 at
R = 0.5 mm), which falls with particle size and lies below the rock's. The rock's own toughness K_Ic
(or its fracture energy G = K_Ic^2 (1 - nu^2) / E) is the physics that sets the force at which a chip
crack runs, so it should be an input, not a by-product of the resolution.

The law (linear softening in the bond's own deformation, the usual bilinear cohesive law):
- The bond's stresses are computed with its undamaged stiffness (the trial stresses); its failure index
  zeta is the larger of sigma / sigma_b (tension and bending) and tau / (c_b - sigma_n tan phi_b) (shear
  and twist), the parallel bond's two criteria.
- Up to zeta = 1 nothing changes. Past it the bond carries (1 - D) of its trial forces and moments, with
  D = mu (zeta - 1) / (zeta (mu - 1)): the carried stress then falls linearly from the peak at zeta = 1 to
  zero at zeta = mu, where the bond breaks (into a contact, as a brittle one). D never decreases. A
  compressive normal force is carried whole (a crack closes).
- The ductility mu = 2 G_b E_b / (sigma_b^2 L) makes the energy spent per unit bond area from the peak
  to rupture in pure tension G_b (the area under the softening branch, 1/2 sigma_b delta_c). Where mu <= 1
  the bond is brittle anyway (its elastic energy at the peak already exceeds G_b).
  Shear failure softens over the same mu, so it spends its own energy (no mode-II fracture energy is
  modelled).
- The energy a growing D takes from the bond (dD times its undamaged tensile, shear and bending energy)
  is counted with the bond-break energy, so the energy balance still closes.
G_b is the rock's fracture energy divided by the bond area that crosses a unit plane of the packing
(sum of A_b L_b / 2 over the bonds, per unit volume: a plane crosses a bond of length L at random
orientation with probability L / 2 per unit area), so that cutting the packing along a plane costs the
rock's G whatever the grain size.
"""
from __future__ import annotations

import numpy as np
from numba import njit

TENSILE, SHEAR = 1, 2


@njit(cache=True, inline="always", error_model="numpy")
def failure_index(sigma, tau, sigma_n, tensile, cohesion, tan_phi):
    """(zeta, mode): the larger of the tensile and the shear index of a bond, and which one it is."""
    zt = sigma / tensile
    cap = cohesion - sigma_n * tan_phi
    zs = tau / cap if cap > 0.0 else 1e300
    if zt >= zs:
        return zt, TENSILE
    return zs, SHEAR


@njit(cache=True, inline="always", error_model="numpy")
def ductility(bond_fracture_energy, bond_modulus, tensile, length):
    """mu = rupture opening / peak opening, at least 1."""
    return max(1.0, 2.0 * bond_fracture_energy * bond_modulus / (tensile * tensile * length))


@njit(cache=True, inline="always", error_model="numpy")
def damage_at(zeta, mu):
    """D of the linear softening branch at failure index zeta (1 at and past rupture)."""
    if zeta <= 1.0:
        return 0.0
    if zeta >= mu:
        return 1.0
    return mu * (zeta - 1.0) / (zeta * (mu - 1.0))


# A softened bond whose carried stress has fallen below this share of its peak no longer holds its grains
# together in the fragment search: at 0.1 its opening has gone nine tenths of the way from the peak to
# rupture. Without it a chip stayed tied to the block by bonds carrying almost nothing (layer bU, coarse:
# the indentation force fell to 0.1 kN after 1.3 mm, and no chip was ever found).
HOLDING_SHARE = 0.1


def residual_share(damage, bond_ductility):
    """The stress a softened bond carries, as a share of its peak: (mu - zeta) / (mu - 1) on the linear
    branch, with zeta = mu / (mu - D (mu - 1)) the failure index at which the damage D was reached."""
    mu = np.maximum(bond_ductility, 1.0 + 1e-12)
    return (1.0 - damage) * mu / (mu - damage * (mu - 1.0))


@njit(cache=True)
def _ductilities(bond_fracture_energy, bond_modulus, tensile, length):
    """`ductility` of each bond (the kernel's own formula, over arrays)."""
    out = np.empty(len(tensile))
    for k in range(len(tensile)):
        out[k] = ductility(bond_fracture_energy, bond_modulus, tensile[k], length[k])
    return out


def holding(sim):
    """Mask over the bonds: True where a bond still holds its grains together (intact, and when softening
    carrying at least HOLDING_SHARE of its peak)."""
    from .. import laws
    nb = sim.nb
    ok = sim.kind[:nb] == laws.INTACT
    gf = sim.par[laws.GF]
    if gf > 0.0:
        i, j = sim.ii[:nb], sim.jj[:nb]
        mu = _ductilities(gf, sim.par[laws.EB], sim.sig_t[:nb], sim.rad[i] + sim.rad[j])
        ok &= residual_share(sim.damage[:nb], mu) >= HOLDING_SHARE
    return ok


def bond_area_per_plane(sim, porosity):
    """Bond area that a unit plane of the packing crosses (sum of A_b L_b / 2 per unit bulk volume), m^2/m^2;
    the bulk volume is the grains' volume / (1 - porosity), whatever the specimen's shape."""
    from .. import laws
    nb = sim.nb
    i, j = sim.ii[:nb], sim.jj[:nb]
    rb = sim.par[laws.LAMBDA] * np.minimum(sim.rad[i], sim.rad[j])
    length = np.linalg.norm(sim.pos[j] - sim.pos[i], axis=1)
    volume = float((4.0 / 3.0 * np.pi * sim.rad ** 3).sum() / (1.0 - porosity))
    return float((np.pi * rb ** 2 * length).sum() / (2.0 * volume))


def apply(sim, fracture_energy, porosity):
    """Bonds of the built packing soften with the rock's fracture energy G (J/m2, Material.fracture_energy);
    0 leaves them brittle. Returns the bonds' own fracture energy G_b."""
    from .. import laws
    if fracture_energy <= 0.0:
        sim.par[laws.GF] = 0.0
        return 0.0
    area = bond_area_per_plane(sim, porosity)
    sim.par[laws.GF] = fracture_energy / area
    sim.bond_area_per_plane = area
    return float(sim.par[laws.GF])
