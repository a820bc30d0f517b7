"""Every input a user can give, declared once: its unit, its range, what it means and where it goes.

Loading (`case.py`), validation (`schema.py`), the hand-over to a solver's dataclasses (`runner.py`), the
test conditions and the mechanisms that read them, and `rockcut mechanisms` all read these tables. A key
that is not declared here is refused; a declared key either reaches the solver or compare code named by
its `to`, or is refused with a message naming the field and the method that cannot model it.
"""
from __future__ import annotations

from dataclasses import dataclass

from . import units
from .schema import Choice, Description, Integer, Number, Text, TextList, Vector

WATER_STATES = ("dry", "humid", "seepage", "saturated")
CLASSES = ("easy", "middle", "difficult")
FIDELITIES = ("smoke", "coarse", "paper")

# ------------------------------------------------------------------------------------------ layers.toml
STUDY_FIELDS = {
    "name": Text(required=False, meaning="the study's name, printed in reports", to="description"),
    "reference": Description("where the study's numbers come from"),
    "default_layer": Text(required=False, meaning="the layer a command runs when none is named"),
    "layer_order": TextList(required=False, meaning="the order of the layers in every table"),
}
LAYER_FIELDS = {
    "position": Text(meaning="where the layer sits in the deposit", to="description"),
    "lithology": Text(meaning="rock type", to="description"),
    "sampling": Description("how the specimens were sampled"),
    "joint_spacing_level": Description("the joint spacing class in words (Table 6)"),
    "water_state": Choice(WATER_STATES, meaning="water in the rock mass's joints (Table 2); not a specimen's state",
                          to="description"),
    "density_g_cm3": Number(1.0, 6.0, low_open=True, unit="g/cm3", meaning="bulk density (calibration target)",
                            si=units.G_CM3, to="calibrate.density"),
    "ucs_mpa": Number(0.0, 500.0, low_open=True, unit="MPa", meaning="uniaxial compressive strength, dry",
                      si=units.MPA, to="calibrate.ucs"),
    "e_gpa": Number(0.0, 300.0, low_open=True, unit="GPa", meaning="Young's modulus", si=units.GPA,
                    to="calibrate.young"),
    "poisson": Number(0.0, 0.5, high_open=True, meaning="Poisson's ratio", to="calibrate.poisson"),
    "softening_coefficient": Number(0.0, 1.0, low_open=True, meaning="K_R = saturated UCS / dry UCS; read by the "
                                    "moisture mechanism", to="condition"),
    "bts_mpa": Number(0.0, 100.0, low_open=True, unit="MPa", meaning="Brazilian tensile strength, dry",
                      si=units.MPA, to="calibrate.bts"),
    "fracture_toughness_mpa_m05": Number(0.0, 20.0, low_open=True, required=False, unit="MPa m^0.5",
                                         meaning="mode-I fracture toughness K_Ic; absent: 0.145 x BTS (Whittaker et "
                                         "al. 1992). Its fracture energy K_Ic^2 (1 - nu^2) / E goes to femcut always "
                                         "and to demcut with [model] dem_bonds = \"softening\"",
                                         si=units.MPA, to="compare.fracture_energy"),
    "cohesion_mpa": Number(0.0, 250.0, low_open=True, unit="MPa", meaning="Mohr-Coulomb cohesion (triaxial, Eq. 4)",
                           si=units.MPA, to="calibrate.cohesion"),
    "friction_angle_deg": Number(0.0, 90.0, low_open=True, high_open=True, unit="deg",
                                 meaning="Mohr-Coulomb friction angle (triaxial, Eq. 3)", to="calibrate.friction_angle_deg"),
    "thickness_min_m": Number(0.0, 1e4, required=False, unit="m", meaning="layer thickness, least", to="description"),
    "thickness_max_m": Number(0.0, 1e4, required=False, unit="m", meaning="layer thickness, most", to="description"),
    "thickness_mean_m": Number(0.0, 1e4, required=False, unit="m", meaning="layer thickness, mean", to="description"),
    "published_fmax_kn": Number(0.0, 100.0, low_open=True, required=False, unit="kN",
                                meaning="the study's F-bar-max (Table 6), shown beside ours"),
    "published_se_kwh_m3": Number(0.0, 1e3, low_open=True, required=False, unit="kWh/m3",
                                  meaning="the study's SE (Table 6), used by the strict class rule"),
    "published_icr_m3_h": Number(0.0, 1e4, low_open=True, required=False, unit="m3/h",
                                 meaning="the study's ICR (Table 6), shown beside ours"),
    "published_class": Choice(CLASSES, required=False, meaning="the study's cuttability class (Table 6)"),
}
LAYER_SUBTABLES = ("joint_sets", "micro_properties", "paper_simulation", "field")
JOINT_FIELDS = {
    "count": Integer(0, 100000, meaning="joints counted on the scan line", to="description"),
    "scan_line_m": Number(0.0, 1e4, low_open=True, unit="m", meaning="scan-line length", to="description"),
    "spacing_mm": Number(0.0, 1e5, low_open=True, unit="mm", meaning="mean joint spacing (Table 2)"),
    "level": Text(meaning="spacing class in words", to="description"),
}
MICRO_FIELDS = {
    "block_size_mm": Number(0.0, 100.0, low_open=True, unit="mm", meaning="DEM particle size of the study's model",
                            si=units.MM, to="start.particle_size"),
    "block_density_kg_m3": Number(500.0, 10000.0, unit="kg/m3", meaning="DEM particle density", to="start.density"),
    "friction_coefficient": Number(0.0, 5.0, meaning="DEM particle friction", to="start.friction_coefficient"),
    "effective_modulus_gpa": Number(0.0, 500.0, low_open=True, unit="GPa", meaning="DEM contact modulus",
                                    si=units.GPA, to="start.effective_modulus"),
    "stiffness_ratio_kn_ks": Number(0.1, 100.0, meaning="DEM normal/shear stiffness", to="start.stiffness_ratio"),
    "bond_friction_angle_deg": Number(0.0, 90.0, high_open=True, unit="deg", meaning="DEM bond friction angle",
                                      to="start.bond_friction_angle_deg"),
    "bond_cohesion_mpa": Number(0.0, 1e3, low_open=True, unit="MPa", meaning="DEM bond cohesion", si=units.MPA,
                                to="start.bond_cohesion"),
    "bond_tensile_strength_mpa": Number(0.0, 1e3, low_open=True, unit="MPa", meaning="DEM bond tensile strength",
                                        si=units.MPA, to="start.bond_tensile_strength"),
}
SIMULATION_FIELDS = {
    "block_mm": Vector(3, Number(1.0, 1000.0, unit="mm"), meaning="the study's simulated block", to="description"),
    "n_blocks": Integer(1, 10 ** 9, required=False, meaning="particles in the study's model", to="description"),
    "tip_angle_deg": Number(30.0, 150.0, required=False, unit="deg", meaning="the study's pick", to="description"),
    "attack_angle_deg": Number(0.0, 180.0, required=False, unit="deg", meaning="the study's attack angle (its "
                               "convention: 90 = pick normal to the surface)", to="description"),
    "velocity_m_s": Number(0.0, 100.0, low_open=True, unit="m/s", meaning="the study's simulated cutting speed"),
    "depth_of_cut_mm": Number(0.0, 100.0, low_open=True, unit="mm", meaning="the study's depth of cut"),
    "travel_mm": Number(0.0, 1000.0, low_open=True, unit="mm", meaning="the study's cutting displacement"),
    "fmax_kn": Number(0.0, 100.0, low_open=True, unit="kN", meaning="the study's simulated F-bar-max"),
    "fmax_min_kn": Number(0.0, 100.0, required=False, unit="kN", meaning="least simulated cycle peak", to="description"),
    "fmax_max_kn": Number(0.0, 100.0, required=False, unit="kN", meaning="largest simulated cycle peak", to="description"),
    "fmean_kn": Number(0.0, 100.0, low_open=True, unit="kN", meaning="the study's simulated mean cutting force"),
    "fnormal_mean_kn": Number(-100.0, 100.0, unit="kN", meaning="the study's simulated mean normal force"),
    "fside_mean_kn": Number(-100.0, 100.0, unit="kN", meaning="the study's simulated mean side force"),
    "volume_cm3": Number(0.0, 1e4, low_open=True, unit="cm3", meaning="the study's simulated cut volume"),
    "se_kwh_m3": Number(0.0, 1e3, low_open=True, unit="kWh/m3", meaning="the study's simulated SE"),
    "icr_m3_h": Number(0.0, 1e4, low_open=True, unit="m3/h", meaning="the study's predicted ICR"),
    "energy_transfer_ratio": Number(0.0, 1.0, low_open=True, meaning="Eq. 6 k the study used"),
    "cutting_power_kw": Number(0.0, 1e4, low_open=True, unit="kW", meaning="Eq. 6 P the study used"),
}
FIELD_RATE_FIELDS = {
    "daily_advance_m": Number(0.0, 1e3, low_open=True, unit="m", meaning="field advance per day", to="description"),
    "cutting_hours_per_day": Number(0.0, 24.0, low_open=True, unit="h", meaning="cutting hours per day",
                                    to="description"),
    "roadway_width_m": Number(0.0, 100.0, low_open=True, unit="m", meaning="roadway width", to="description"),
    "roadway_height_m": Number(0.0, 100.0, low_open=True, unit="m", meaning="roadway height", to="description"),
    "cutting_rate_m3_h": Number(0.0, 1e4, low_open=True, unit="m3/h", meaning="field cutting rate, beside ICR"),
}

# ------------------------------------------------------------------------------ test conditions
# A condition describes a test; with its mechanism off it is recorded and changes nothing. The default is
# the base model's condition (the reference study's lab tests: dry, unconfined, intact, a new pick).
CONDITION_FIELDS = {
    "confining_stress_mpa": Number(0.0, 500.0, required=False, unit="MPa", to="condition",
                                   meaning="lateral confining stress on the specimen (read by confinement)"),
    "water_state": Choice(WATER_STATES, required=False, to="condition",
                          meaning="the specimen's water state (read by moisture)"),
    "joint_spacing_mm": Number(0.0, 1e5, low_open=True, required=False, unit="mm", to="condition",
                               meaning="spacing of persistent planar joints (read by joints)"),
    "joint_dip_deg": Number(0.0, 90.0, required=False, unit="deg", to="condition",
                            meaning="joint plane's angle from the horizontal, 90 = vertical (read by joints)"),
    "joint_strike_deg": Number(-180.0, 180.0, required=False, unit="deg", to="condition",
                               meaning="joint's horizontal line from +y towards +x, 0 = parallel to the near free "
                                       "face (read by joints)"),
    "tip_radius_mm": Number(0.0, 20.0, low_open=True, required=False, unit="mm", to="condition",
                            meaning="radius of the pick's spherical tip (read by wear)"),
    "loading_rate_mm_s": Number(0.0, 1e5, low_open=True, required=False, unit="mm/s", to="condition",
                                meaning="the test's loading rate, not the simulated pick speed (read by rate)"),
}
CONDITION_DEFAULTS = {"confining_stress_mpa": 0.0, "water_state": "dry", "joint_spacing_mm": None,
                      "joint_dip_deg": 90.0, "joint_strike_deg": 0.0, "tip_radius_mm": None,
                      "loading_rate_mm_s": None}

# ------------------------------------------------------------------------------ measured rows (CSV)
SPECIMEN_FIELDS = {
    "specimen": Text(meaning="specimen id, unique in the file"),
    "test": Choice(("indentation",), meaning="the test the row measured"),
    "specimen_mm": Number(0.0, 1000.0, low_open=True, unit="mm", meaning="cube edge", to="description"),
    "tip_angle_deg": Number(30.0, 150.0, unit="deg", meaning="the pick's tip angle", to="description"),
    "edge_distance_mm": Number(0.0, 500.0, low_open=True, unit="mm", meaning="indentation point to the near face",
                               to="description"),
    "attack_angle_deg": Number(-90.0, 90.0, unit="deg", meaning="pick axis from the face normal", to="description"),
    "joint_spacing_level": Description("joint spacing class in words"),
    **CONDITION_FIELDS,
    "fmax_kn": Number(0.0, 100.0, low_open=True, unit="kN", meaning="measured peak force to the first chip"),
}
# the layer's properties repeated on each specimen row: they must agree with layers.toml
SPECIMEN_PROPERTY_FIELDS = ("density_g_cm3", "ucs_mpa", "e_gpa", "poisson", "softening_coefficient",
                            "bts_mpa", "cohesion_mpa", "friction_angle_deg")

# ------------------------------------------------------------------------------ setups.toml
PICK_FIELDS = {
    "tip_angle_deg": Number(30.0, 150.0, unit="deg", meaning="full cone angle", to="pick.tip_angle_deg"),
    "tip_radius_mm": Number(0.0, 20.0, unit="mm", meaning="spherical tip radius of a new pick", si=units.MM,
                            to="pick.tip_radius"),
    "friction": Number(0.0, 2.0, meaning="pick-rock Coulomb friction coefficient", to="pick.friction"),
}
INDENTATION_FIELDS = {
    "specimen_mm": Vector(3, Number(1.0, 1000.0, unit="mm"), meaning="cube size", si=units.MM,
                          to="setup.specimen_size"),
    "edge_distance_mm": Number(0.0, 500.0, low_open=True, unit="mm", meaning="pick axis to the near free face",
                               si=units.MM, to="setup.edge_distance"),
    # Both solvers drive the pick along the top face's normal; a tilted pick is refused (runner.refusals).
    "attack_angle_deg": Number(-90.0, 90.0, unit="deg", meaning="pick axis from the top face's normal",
                               to="refused-unless-0"),
    "max_depth_mm": Number(0.0, 100.0, low_open=True, unit="mm", meaning="depth limit if no chip separates",
                           si=units.MM, to="setup.max_depth"),
    "velocity_m_s": Number(0.0, 100.0, low_open=True, unit="m/s", meaning="simulated pick speed (a numerical "
                           "choice)", to="setup.velocity"),
    "drop_fraction": Number(0.0, 1.0, low_open=True, high_open=True, meaning="a force drop of this fraction of the "
                            "peak after the first chip ends the test", to="setup.drop_fraction"),
    "min_chip_volume_mm3": Number(0.0, 1e6, low_open=True, unit="mm3", meaning="smallest detached piece that is a "
                                  "chip", si=units.MM3, to="setup.min_chip_volume"),
    # A mesh setting: demcut has no mesh, so it does not read it (its grains are `resolution_mm` throughout).
    "fem_tip_resolution_mm": Number(0.01, 50.0, low_open=True, required=False, unit="mm", meaning="femcut only: element size of a "
                                    "zone bisected finer under the tip, within 3 mm of its axis and depth (off if "
                                    "absent)", si=units.MM, to="fem:setup.tip_resolution"),
}
LINEAR_CUT_FIELDS = {
    "block_mm": Vector(3, Number(1.0, 1000.0, unit="mm"), meaning="block size", si=units.MM,
                       to="setup.block_size"),
    "depth_of_cut_mm": Number(0.0, 100.0, low_open=True, unit="mm", meaning="depth of cut", si=units.MM,
                              to="setup.depth_of_cut"),
    "velocity_m_s": Number(0.0, 100.0, low_open=True, unit="m/s", meaning="simulated cutting speed",
                           to="setup.velocity"),
    "travel_mm": Number(0.0, 1000.0, low_open=True, unit="mm", meaning="cutting displacement", si=units.MM,
                        to="setup.travel"),
    "steady_from_mm": Number(0.0, 1000.0, unit="mm", meaning="start of the steady stage (mean forces)"),
    "drop_fraction": Number(0.0, 1.0, low_open=True, high_open=True, meaning="cycle end: a drop of this fraction "
                            "of the cycle's running peak"),
    # the indentation's rule for the cut's pieces (run info: n_fragments, chip_volumes_m3); absent, the solvers'
    # own default, the same 10 mm3
    "min_chip_volume_mm3": Number(0.0, 1e6, low_open=True, required=False, unit="mm3", meaning="smallest detached "
                                  "piece that counts as a chip of the cut", si=units.MM3, to="setup.min_chip_volume"),
}
ROADHEADER_FIELDS = {
    "energy_transfer_ratio": Number(0.0, 1.0, low_open=True, meaning="Eq. 6 k"),
    "cutting_power_kw": Number(0.0, 1e4, low_open=True, unit="kW", meaning="Eq. 6 P"),
}
FIDELITY_FIELDS = {"resolution_mm": Number(0.05, 50.0, unit="mm", meaning="particle diameter or element size in "
                                           "the cutting zone", si=units.MM, to="setup.resolution")}
# The model's physics where the evidence has not settled it (docs/physics.md): each a named switch, off by default
BOND_MODELS = ("brittle", "softening", "flat_joint")
CRUSHED_ROCK = ("erodes", "keeps_pressure")
FRAGMENTS = ("nodes", "faces")
SHEAR_ENVELOPES = ("drucker_prager", "hoek_brown", "mohr_coulomb")
BOND_FRICTION = ("start", "fitted")
MODEL_FIELDS = {
    "dem_bonds": Choice(BOND_MODELS, required=False, meaning="demcut's bonds: brittle (the reference study's "
                        "parallel bond; default), softening past their peak with the layer's fracture energy, or "
                        "flat_joint (brittle four-element interfaces that break element by element and keep pressing "
                        "where closed; the moment factor stays 1)", to="compare.calibration_inputs"),
    "dem_slit_fraction": Number(0.0, 0.9, required=False, meaning="with dem_bonds = \"flat_joint\": the share of "
                                "demcut's interfaces left unbonded at installation (Material.slit_fraction); absent: 0. "
                                "Set in the calibration's start. Refused with the other bond models",
                                to="compare.calibration_inputs"),
    "dem_rolling_resistance": Number(0.0, 1.0, required=False, meaning="demcut's rolling resistance mu_r at grain "
                                     "contacts (Material.rolling_resistance: the normal force's lever arm, a fraction of "
                                     "r1 r2 / (r1 + r2), at which two grains start to roll); absent: 0, free spheres "
                                     "(the reference study's contact). Set in the calibration's start, so the layer is "
                                     "calibrated with it", to="compare.calibration_inputs"),
    "dem_grain_friction": Number(0.0, 2.0, required=False, meaning="demcut's grain-grain Coulomb friction "
                                 "coefficient (Material.friction); absent: the layer's micro-properties, else Table "
                                 "5's 0.2 (a value fitted for Voronoi blocks, not spheres). Set in the calibration's "
                                 "start", to="compare.calibration_inputs"),
    "dem_bond_friction": Choice(BOND_FRICTION, required=False, meaning="demcut's bonds' friction angle: the "
                                "calibration start's (Table 5's 20 deg; default), or fitted with a virtual triaxial to "
                                "the layer's friction angle, a fourth calibration target beside UCS, BTS and E",
                                to="compare.calibration_inputs"),
    "dem_local_damping": Number(0.0, 0.99, required=False, meaning="demcut's Cundall local damping in the "
                                "indentation and the linear cut (IndentationSetup / LinearCutSetup.local_damping); "
                                "absent: 0.7, the reference study's (PFC3D's default). The calibration's virtual "
                                "tests keep their own", to="compare.build_inputs"),
    "dem_contact_damping": Number(0.0, 0.2, required=False, meaning="demcut's normal dashpot at bonds and grain "
                                  "contacts in the indentation and the linear cut, a ratio of critical damping "
                                  "(IndentationSetup / LinearCutSetup.contact_damping; a lone pair then rebounds "
                                  "with restitution 0.73 at 0.1, 0.53 at 0.2); absent: 0, none",
                                  to="compare.build_inputs"),
    "fem_brazilian_strip_deg": Number(0.0, 45.0, low_open=True, required=False, unit="deg", meaning="half-angle of "
                                      "the arc over which femcut's virtual Brazilian disc is loaded, in its "
                                      "calibration and in `rockcut lab`; absent: 6 deg. A narrow strip makes the "
                                      "disc fail from under it, so the fit's tensile strength exceeds the BTS",
                                      to="compare.calibration_inputs"),
    "fem_crushed_rock": Choice(CRUSHED_ROCK, required=False, meaning="femcut's crushed rock: erodes at full shear "
                               "damage (default), or keeps its pressure and cohesionless frictional shear and stays "
                               "(Material.crushed_keeps_pressure) in its calibration, runs and virtual lab tests",
                               to="compare.run_material"),
    "fem_strength_cov": Number(0.0, 1.0, required=False, meaning="femcut's seeded strength heterogeneity: the "
                               "coefficient of variation of the strength of 1 mm3 of rock (Material.strength_cov). "
                               "Each element's tensile strength and cohesion get a Weibull factor of mean 1 drawn "
                               "from the run's seed, with the spread an element of its volume averages to; absent "
                               "or 0: uniform rock. Set in the calibration's start, so the layer is calibrated "
                               "with it", to="compare.calibration_inputs"),
    "fem_shear_envelope": Choice(SHEAR_ENVELOPES, required=False, meaning="femcut's onset of shear damage: the "
                                 "Drucker-Prager cone on the layer's c and phi (default); Hoek-Brown's curved "
                                 "intact-rock envelope through the same UCS, with m = UCS/BTS - BTS/UCS from the "
                                 "layer's lab strengths, so that it also meets the BTS in uniaxial tension "
                                 "(Material.hoek_brown_m); or Mohr-Coulomb's line on c and phi, the cone's line in "
                                 "triaxial compression but blind to the intermediate stress "
                                 "(Material.mohr_coulomb_onset). Set in the calibration's start, so the layer is "
                                 "calibrated with it", to="compare.calibration_inputs"),
    "fem_fragments": Choice(FRAGMENTS, required=False, meaning="what holds femcut's rock together in its fragment "
                            "search: elements that share a node (default) or only elements that share a face, so "
                            "that a piece held to the block by nodes and edges alone is a chip "
                            "(IndentationSetup / LinearCutSetup.fragments_through)", to="compare.build_inputs"),
    "fem_debris_friction": Number(0.0, 2.0, required=False, meaning="femcut's eroded rock in the indentation and "
                                  "the linear cut: absent, it is deleted (default); a number keeps it as free "
                                  "masses in contact with the pick, the rock and each other, with this grain "
                                  "friction coefficient (IndentationSetup / LinearCutSetup.debris_friction)",
                                  to="compare.build_inputs"),
    "fem_min_speed_ratio": Number(0.0, 0.01, low_open=True, required=False, meaning="femcut's mass scaling in the "
                                  "indentation and the linear cut: where the pick's speed is below this fraction of "
                                  "the layer's bar-wave speed sqrt(E / rho) (Table 3's E and density), the density is "
                                  "scaled up until it is not (IndentationSetup / LinearCutSetup.mass_scaling = "
                                  "(ratio c / v)^2), so that a stiff layer runs as far from rest as the others in "
                                  "fewer steps; absent: the real density. The calibration's virtual tests keep it",
                                  to="compare.build_inputs"),
    "fem_toughness_mpa_m05": Number(0.0, 20.0, low_open=True, required=False, unit="MPa m^0.5",
                                    meaning="femcut's K_Ic for every layer that gives no fracture_toughness_mpa_m05 "
                                    "of its own: one toughness for all of them, not a multiple of their BTS; absent: "
                                    "0.145 x BTS (Whittaker et al. 1992). Its fracture energy K_Ic^2 (1 - nu^2) / E "
                                    "is calibrated with (docs/table4.md: one value fitted on four layers of the "
                                    "reference study predicts the fifth)", si=units.MPA,
                                    to="compare.calibration_inputs"),
}
SETUP_SECTIONS = {"pick": PICK_FIELDS, "indentation": INDENTATION_FIELDS, "linear_cut": LINEAR_CUT_FIELDS,
                  "roadheader": ROADHEADER_FIELDS, "model": MODEL_FIELDS}
OPTIONAL_SETUP_SECTIONS = ("model",)
# K_Ic [MPa m^0.5] ~ BTS [MPa] / 6.88 (Whittaker et al. 1992), the estimate where a layer gives no toughness
TOUGHNESS_PER_BTS = 0.145


# ------------------------------------------------------------------------------ mechanisms
# rate_ref: the displacement rate of a standard UCS test (0.5-1 MPa/s on a 100 mm specimen of 3-8 GPa is
# 0.006-0.03 mm/s), the rate at which Table 3's strengths were measured (docs/mechanisms.md).
REFERENCE_LOADING_RATE_MM_S = 0.01
# Saturation of a water state: the exponent of K_R is theta times this (docs/mechanisms.md).
SATURATION = {"dry": 0.0, "humid": 0.5, "seepage": 0.75, "saturated": 1.0}


@dataclass(frozen=True)
class Theta:
    """A mechanism's one free parameter: user unit, default, allowed range, and the solver field it fills."""
    name: str
    field: str
    unit: str
    default: float
    low: float
    high: float
    meaning: str
    si: float = 1.0

    def rule(self):
        return Number(self.low, self.high, unit=self.unit, meaning=self.meaning, si=self.si, to="mechanism")


@dataclass(frozen=True)
class Mechanism:
    name: str
    reads: tuple            # condition columns it reads
    needs: tuple            # of those, the ones that must be given when it is on
    theta: Theta | None
    meaning: str

    def solver_fields(self, conditions, layer, theta, seed, pick_tip_radius_m):
        """The SI keyword arguments of the solver's dataclass for this mechanism."""
        c = {**CONDITION_DEFAULTS, **{k: v for k, v in conditions.items() if v is not None}}
        if self.name == "confinement":
            out = {"confining_stress": c["confining_stress_mpa"] * units.MPA}
        elif self.name == "moisture":
            out = {"softening_coefficient": layer.softening_coefficient, "saturation": SATURATION[c["water_state"]]}
        elif self.name == "joints":
            out = {"spacing": c["joint_spacing_mm"] * units.MM, "dip_deg": c["joint_dip_deg"],
                   "strike_deg": c["joint_strike_deg"], "seed": seed}
        elif self.name == "wear":
            r = c["tip_radius_mm"] * units.MM if c["tip_radius_mm"] is not None else pick_tip_radius_m
            out = {"tip_radius": r}
        elif self.name == "rate":
            out = {"loading_rate": c["loading_rate_mm_s"] * units.MM,
                   "reference_rate": REFERENCE_LOADING_RATE_MM_S * units.MM}
        else:                                           # pragma: no cover - the table below is closed
            raise KeyError(self.name)
        if self.theta is not None:
            out[self.theta.field] = (self.theta.default if theta is None else theta) * self.theta.si
        return out


MECHANISMS = {
    "confinement": Mechanism("confinement", ("confining_stress_mpa",), ("confining_stress_mpa",), None,
                             "a pressure on the specimen's four lateral faces, held while the pick loads"),
    "moisture": Mechanism("moisture", ("water_state", "softening_coefficient"), ("water_state",),
                          Theta("exponent", "exponent", "-", 1.0, 0.0, 3.0, "exponent of K_R at saturation"),
                          "strengths x K_R^(theta s); s: dry 0, humid 0.5, seepage 0.75, saturated 1"),
    "joints": Mechanism("joints", ("joint_spacing_mm", "joint_dip_deg", "joint_strike_deg"), ("joint_spacing_mm",),
                        Theta("joint friction angle", "friction_angle_deg", "deg", 30.0, 0.0, 60.0,
                              "friction angle of the joint planes"),
                        "persistent planar joints with no tensile strength, sliding with friction theta"),
    "wear": Mechanism("wear", ("tip_radius_mm",), (),
                      Theta("worn flat diameter", "flat_diameter", "mm", 0.0, 0.0, 10.0,
                            "diameter of a worn flat normal to the pick axis", si=units.MM),
                      "the pick's tip as its geometry: a sphere tangent to the cone, and a worn flat"),
    "rate": Mechanism("rate", ("loading_rate_mm_s",), ("loading_rate_mm_s",),
                      Theta("rate sensitivity", "sensitivity", "per decade", 0.05, 0.0, 0.3,
                            "strength gain per decade of loading rate"),
                      f"strengths x (1 + theta log10(rate / {REFERENCE_LOADING_RATE_MM_S:g} mm/s))"),
}


def declared_inputs():
    """Every declared input as (where, key, rule): the one list that `docs/inputs.md` and tests read."""
    out = []
    for where, spec in (("layers.toml [study]", STUDY_FIELDS), ("layers.toml [layers.L]", LAYER_FIELDS),
                        ("layers.toml [[layers.L.joint_sets]]", JOINT_FIELDS),
                        ("layers.toml [layers.L.micro_properties]", MICRO_FIELDS),
                        ("layers.toml [layers.L.paper_simulation]", SIMULATION_FIELDS),
                        ("layers.toml [layers.L.field]", FIELD_RATE_FIELDS),
                        ("measured CSV", SPECIMEN_FIELDS),
                        *((f"setups.toml [{s}]", spec) for s, spec in SETUP_SECTIONS.items()),
                        ("setups.toml [fidelity.F]", FIDELITY_FIELDS)):
        out.extend((where, key, rule) for key, rule in spec.items())
    for m in MECHANISMS.values():
        if m.theta is not None:
            out.append((f"--mechanism {m.name}=THETA", m.theta.name, m.theta.rule()))
    return out
