"""Inputs of demcut: frozen dataclasses, SI units (m, N, Pa, kg, s; angles in degrees where `_deg`).

`Material` holds the bonded-particle micro-parameters (what calibration fits). The set-ups hold the
geometry and numerics of one test. All round-trip through JSON via dataclasses.asdict.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .mechanisms import contact_damping as _contact_damping


@dataclass(frozen=True)
class Material:
    """Micro-parameters of the parallel-bond sphere model (Potyondy & Cundall 2004 style).

    Defaults are Table 5 of the seed paper (layer b): E 3.0 GPa, kn/ks 2, mu 0.2, c 11 MPa,
    sigma_t 7 MPa, phi 20 deg, rho 2740 kg/m3.
    """
    density: float = 2740.0                 # particle (solid) density, kg/m3
    contact_modulus: float = 3.0e9          # E_c: kn = pi rmin^2 E_c / (r1 + r2)
    stiffness_ratio: float = 2.0            # kn/ks for contacts and bonds
    friction: float = 0.2                   # particle-particle Coulomb friction coefficient
    bond_modulus: float = 3.0e9             # E_b: kn_b = E_b / (r1 + r2) per unit bond area
    bond_tensile_strength: float = 7.0e6    # sigma_b, Pa
    bond_cohesion: float = 11.0e6           # c_b, Pa
    bond_friction_angle_deg: float = 20.0   # phi_b: shear strength c_b - sigma_n tan(phi_b), sigma_n tension +
    bond_radius_multiplier: float = 1.0     # lambda: R_b = lambda min(r1, r2)
    moment_contribution: float = 1.0        # beta: bending/twist moments enter the peak bond stresses
    # Interaction range: pairs closer than gamma (r1 + r2) are bonded. gamma > 1 bonds near (not only
    # touching) neighbours, raising coordination and the UCS/BTS ratio (the known sphere-model trap).
    bond_range: float = 1.2
    strength_scatter: float = 0.0           # relative std of per-bond strengths (normal, clipped > 0)
    # the rock's fracture energy G = K_Ic^2 (1 - nu^2) / E, J/m2. > 0: bonds soften past their peak so that a
    # crack costs G whatever the grain size (mechanisms/softening.py); 0: brittle bonds (the reference
    # study's PFC3D parallel bond)
    fracture_energy: float = 0.0
    # mu_r: rolling resistance at contacts, the normal force's lever arm (a fraction of R_r = r1 r2 / (r1 + r2))
    # at which two touching grains start to roll over each other (mechanisms/rolling.py); 0: none (free spheres,
    # the reference study's PFC3D contact)
    rolling_resistance: float = 0.0
    # "parallel_bond" (the reference study's PFC3D bond) or "flat_joint": four-element interfaces that break one
    # element at a time and keep pressing where they have not opened (mechanisms/flat_joint.py)
    bond_law: str = "parallel_bond"
    # flat joints only: the share of the interfaces' elements left unbonded (slits) at installation, [0, 0.9]
    slit_fraction: float = 0.0


@dataclass(frozen=True)
class Pick:
    tip_angle_deg: float = 80.0    # full cone angle; half-angle alpha = 40 deg
    # Not given in the paper; 0.5 mm is a sharp new pick (a documented default: docs/physics.md).
    tip_radius: float = 0.5e-3
    friction: float = 0.2          # pick-rock Coulomb friction (Table 5's mu as default)


@dataclass(frozen=True)
class IndentationSetup:
    specimen_size: tuple = (0.06, 0.06, 0.06)
    edge_distance: float = 9e-3        # pick axis to the near free face (x = 0)
    max_depth: float = 4e-3
    velocity: float = 0.5
    resolution: float = 2e-3           # mean particle diameter in the zone under the pick, m
    # (x, y, z) extent of the modelled region (x from the free face, pick centred in y, base at z = 0);
    # None = 28 x 28 x 24 mm, see the convergence run in demcut/README.md.
    model_region: tuple | None = None
    # the packing is made for this (larger) region and cropped to model_region, so that regions of
    # different size share their grains (None: pack the model region itself)
    pack_region: tuple | None = (0.040, 0.040, 0.032)
    seed: int = 0
    local_damping: float = 0.7         # Cundall local damping (PFC3D default, the paper's code)
    # the grains' normal dashpot, a ratio of critical damping in [0, 0.2] (mechanisms/contact_damping.py)
    contact_damping: float = 0.0
    grade_factor: float = 2.0          # particles grow to this multiple of the zone size away from it
    grade_length: float = 6e-3         # distance over which they grow
    mass_scaling: float = 1.0          # density multiplier (dt grows by its square root)
    dt_safety: float = 0.7           # fraction of the stable step's bound (timestep.py)
    record_every: int = 200            # steps per recorded sample (one compiled chunk)
    vtk_snapshots: int = 4
    # The test ends at the first chip, as in the lab (single cycle to first chip): a chip is a body
    # detached from the block of at least min_chip_volume bulk volume (the contract's field,
    # docs/solver-api.md; the study's 10 mm3, about a 2.2 mm cube: smaller pieces are debris). After
    # the chip the run stops once the force falls below (1 - drop_fraction) x its peak so far (the
    # drop is then on record), or after `after_chip` of travel, whichever comes first; the force
    # maximum before it is fmax. Without a chip by max_depth it stops there.
    stop_at_chip: bool = True
    min_chip_volume: float = 10e-9
    drop_fraction: float = 0.3
    after_chip: float = 0.2e-3

    def __post_init__(self):
        _contact_damping.check(type(self).__name__, self.contact_damping)


@dataclass(frozen=True)
class LinearCutSetup:
    block_size: tuple = (0.04, 0.04, 0.02)
    depth_of_cut: float = 2e-3
    velocity: float = 1.0
    travel: float = 20e-3
    resolution: float = 2e-3
    seed: int = 0
    local_damping: float = 0.7
    contact_damping: float = 0.0       # as IndentationSetup.contact_damping
    grade_factor: float = 2.0
    grade_length: float = 6e-3
    zone_half_width: float = 6e-3      # fine zone: |y - y_pick| < this, z > top - zone_depth
    zone_depth: float = 6e-3
    mass_scaling: float = 1.0
    dt_safety: float = 0.7           # fraction of the stable step's bound (timestep.py)
    record_every: int = 200
    vtk_snapshots: int = 4
    # a detached body of at least this bulk volume is a chip (RunResult.info chip_volumes_m3), as in the
    # indentation; smaller ones are debris
    min_chip_volume: float = 10e-9

    def __post_init__(self):
        _contact_damping.check(type(self).__name__, self.contact_damping)
