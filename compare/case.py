"""Loading a study folder: its layers, its measured specimens and its test set-ups, all validated.

A study folder (e.g. cases/chuanyandong) holds
- layers.toml: the rock layers (Tables 1-3, 5, 6 of the reference study), user units in the key names;
- indentation.csv: one row per tested specimen (DESIGN.md section 7);
- setups.toml: the pick, the indentation and linear-cut set-ups, the roadheader and the fidelity levels.
Everything is checked here, before any work starts.
"""
from __future__ import annotations

import csv
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from .errors import CaseError
from .schema import Choice, Integer, Number, Text, Vector, check_table

WATER_STATES = ("dry", "humid", "seepage", "saturated")
CLASSES = ("easy", "middle", "difficult")
FIDELITIES = ("smoke", "coarse", "paper")

LAYER_FIELDS = {
    "position": Text(),
    "lithology": Text(),
    "water_state": Choice(WATER_STATES),
    "density_g_cm3": Number(1.0, 6.0, low_open=True, unit="g/cm3"),
    "ucs_mpa": Number(0.0, 500.0, low_open=True, unit="MPa"),
    "e_gpa": Number(0.0, 300.0, low_open=True, unit="GPa"),
    "poisson": Number(0.0, 0.5, high_open=True),
    "softening_coefficient": Number(0.0, 1.0, low_open=True),
    "bts_mpa": Number(0.0, 100.0, low_open=True, unit="MPa"),
    "cohesion_mpa": Number(0.0, 250.0, low_open=True, unit="MPa"),
    "friction_angle_deg": Number(0.0, 90.0, low_open=True, high_open=True, unit="deg"),
    "thickness_min_m": Number(0.0, 1e4, required=False, unit="m"),
    "thickness_max_m": Number(0.0, 1e4, required=False, unit="m"),
    "thickness_mean_m": Number(0.0, 1e4, required=False, unit="m"),
    "published_fmax_kn": Number(0.0, 100.0, low_open=True, required=False, unit="kN"),
    "published_se_kwh_m3": Number(0.0, 1e3, low_open=True, required=False, unit="kWh/m3"),
    "published_icr_m3_h": Number(0.0, 1e4, low_open=True, required=False, unit="m3/h"),
    "published_class": Choice(CLASSES, required=False),
}
JOINT_FIELDS = {
    "count": Integer(0, 100000),
    "scan_line_m": Number(0.0, 1e4, low_open=True, unit="m"),
    "spacing_mm": Number(0.0, 1e5, low_open=True, unit="mm"),
    "level": Text(),
}
MICRO_FIELDS = {
    "block_size_mm": Number(0.0, 100.0, low_open=True, unit="mm"),
    "block_density_kg_m3": Number(500.0, 10000.0, unit="kg/m3"),
    "friction_coefficient": Number(0.0, 5.0),
    "effective_modulus_gpa": Number(0.0, 500.0, low_open=True, unit="GPa"),
    "stiffness_ratio_kn_ks": Number(0.1, 100.0),
    "bond_friction_angle_deg": Number(0.0, 90.0, high_open=True, unit="deg"),
    "bond_cohesion_mpa": Number(0.0, 1e3, low_open=True, unit="MPa"),
    "bond_tensile_strength_mpa": Number(0.0, 1e3, low_open=True, unit="MPa"),
}
SIMULATION_FIELDS = {
    "velocity_m_s": Number(0.0, 100.0, low_open=True, unit="m/s"),
    "depth_of_cut_mm": Number(0.0, 100.0, low_open=True, unit="mm"),
    "travel_mm": Number(0.0, 1000.0, low_open=True, unit="mm"),
    "fmax_kn": Number(0.0, 100.0, low_open=True, unit="kN"),
    "fmean_kn": Number(0.0, 100.0, low_open=True, unit="kN"),
    "fnormal_mean_kn": Number(-100.0, 100.0, unit="kN"),
    "fside_mean_kn": Number(-100.0, 100.0, unit="kN"),
    "volume_cm3": Number(0.0, 1e4, low_open=True, unit="cm3"),
    "se_kwh_m3": Number(0.0, 1e3, low_open=True, unit="kWh/m3"),
    "icr_m3_h": Number(0.0, 1e4, low_open=True, unit="m3/h"),
    "energy_transfer_ratio": Number(0.0, 1.0, low_open=True),
    "cutting_power_kw": Number(0.0, 1e4, low_open=True, unit="kW"),
}
FIELD_RATE_FIELDS = {
    "daily_advance_m": Number(0.0, 1e3, low_open=True, unit="m"),
    "cutting_hours_per_day": Number(0.0, 24.0, low_open=True, unit="h"),
    "roadway_width_m": Number(0.0, 100.0, low_open=True, unit="m"),
    "roadway_height_m": Number(0.0, 100.0, low_open=True, unit="m"),
    "cutting_rate_m3_h": Number(0.0, 1e4, low_open=True, unit="m3/h"),
}
SPECIMEN_FIELDS = {
    "specimen": Text(),
    "test": Choice(("indentation",)),
    "specimen_mm": Number(0.0, 1000.0, low_open=True, unit="mm"),
    "tip_angle_deg": Number(30.0, 150.0, unit="deg"),
    "tip_radius_mm": Number(0.0, 20.0, required=False, unit="mm"),
    "edge_distance_mm": Number(0.0, 500.0, low_open=True, unit="mm"),
    "attack_angle_deg": Number(-90.0, 90.0, unit="deg"),
    "confining_stress_mpa": Number(0.0, 500.0, required=False, unit="MPa"),
    "loading_rate_mm_s": Number(0.0, 1e5, low_open=True, required=False, unit="mm/s"),
    "water_state": Choice(WATER_STATES),
    "joint_spacing_mm": Number(0.0, 1e5, low_open=True, required=False, unit="mm"),
    "fmax_kn": Number(0.0, 100.0, low_open=True, unit="kN"),
}
# the layer's properties repeated on each specimen row: they must agree with layers.toml
SPECIMEN_PROPERTY_FIELDS = ("density_g_cm3", "ucs_mpa", "e_gpa", "poisson", "softening_coefficient",
                            "bts_mpa", "cohesion_mpa", "friction_angle_deg")

PICK_FIELDS = {
    "tip_angle_deg": Number(30.0, 150.0, unit="deg"),
    "tip_radius_mm": Number(0.0, 20.0, unit="mm"),
    "friction": Number(0.0, 2.0),
}
INDENTATION_FIELDS = {
    "specimen_mm": Vector(3, Number(1.0, 1000.0, unit="mm")),
    "edge_distance_mm": Number(0.0, 500.0, low_open=True, unit="mm"),
    "attack_angle_deg": Number(-90.0, 90.0, unit="deg"),
    "max_depth_mm": Number(0.0, 100.0, low_open=True, unit="mm"),
    "velocity_m_s": Number(0.0, 100.0, low_open=True, unit="m/s"),
    "drop_fraction": Number(0.0, 1.0, low_open=True, high_open=True),
    "min_chip_volume_mm3": Number(0.0, 1e6, low_open=True, unit="mm3"),
}
LINEAR_CUT_FIELDS = {
    "block_mm": Vector(3, Number(1.0, 1000.0, unit="mm")),
    "depth_of_cut_mm": Number(0.0, 100.0, low_open=True, unit="mm"),
    "velocity_m_s": Number(0.0, 100.0, low_open=True, unit="m/s"),
    "travel_mm": Number(0.0, 1000.0, low_open=True, unit="mm"),
    "steady_from_mm": Number(0.0, 1000.0, unit="mm"),
    "drop_fraction": Number(0.0, 1.0, low_open=True, high_open=True),
}
ROADHEADER_FIELDS = {
    "energy_transfer_ratio": Number(0.0, 1.0, low_open=True),
    "cutting_power_kw": Number(0.0, 1e4, low_open=True, unit="kW"),
}
FIDELITY_FIELDS = {"resolution_mm": Number(0.05, 50.0, unit="mm")}


@dataclass(frozen=True)
class Layer:
    """One rock layer, in the user's units (as the study gives them)."""
    name: str
    properties: dict            # the checked fields of layers.toml, user units in the key names
    joint_sets: tuple = ()
    micro_properties: dict | None = None
    paper_simulation: dict | None = None
    field_rate: dict | None = None

    def __getattr__(self, key):
        props = object.__getattribute__(self, "properties")
        if key in props:
            return props[key]
        raise AttributeError(key)

    @property
    def ucs_bts_ratio(self):
        return self.ucs_mpa / self.bts_mpa

    @property
    def densest_joint_spacing_mm(self):
        return min((j["spacing_mm"] for j in self.joint_sets), default=math.nan)


@dataclass(frozen=True)
class Specimen:
    layer: str
    specimen: str
    test: str
    fmax_kn: float
    conditions: dict            # every other column of the row, checked


@dataclass(frozen=True)
class Study:
    folder: Path
    name: str
    layers: dict                # name -> Layer, in the study's order
    specimens: tuple            # Specimen rows of indentation.csv
    setups: dict                # checked setups.toml: pick, indentation, linear_cut, roadheader, fidelity
    default_layer: str = "b"

    def layer(self, name):
        if name not in self.layers:
            raise CaseError(self.folder / "layers.toml", "layers", name,
                            f"no such layer: expected one of {', '.join(self.layers)}")
        return self.layers[name]

    def specimens_of(self, layer):
        return [s for s in self.specimens if s.layer == layer]

    def test_setup(self, test, fidelity):
        """The set-up of `test` ('indentation' or 'linear_cut') at `fidelity`, overrides applied."""
        if fidelity not in self.setups["fidelity"]:
            raise CaseError(self.folder / "setups.toml", "fidelity", fidelity,
                            f"expected one of {', '.join(self.setups['fidelity'])}")
        base = dict(self.setups[test])
        level = self.setups["fidelity"][fidelity]
        base.update(level.get(test, {}))
        base["resolution_mm"] = level["resolution_mm"]
        return base


def _read_toml(path):
    if not path.is_file():
        raise CaseError(path, "<file>", None, "missing: the study folder must contain this file")
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(path, "<syntax>", str(exc), "expected valid TOML") from None


def load_layers(path):
    """Read and check layers.toml; return (study table, {name: Layer})."""
    path = Path(path)
    data = _read_toml(path)
    study = data.get("study", {})
    layers_table = data.get("layers")
    if not isinstance(layers_table, dict) or not layers_table:
        raise CaseError(path, "layers", layers_table, "missing: expected at least one [layers.NAME] table")
    order = study.get("layer_order", list(layers_table))
    if not isinstance(order, list) or set(order) != set(layers_table):
        raise CaseError(path, "study.layer_order", order, f"expected a list naming each layer once: {', '.join(layers_table)}")
    layers = {}
    for name in order:
        table = layers_table[name]
        where = f"layers.{name}."
        props = check_table(path, where, table, LAYER_FIELDS)
        joints = table.get("joint_sets", [])
        if not isinstance(joints, list):
            raise CaseError(path, where + "joint_sets", joints, "expected a list of [[joint_sets]] tables")
        joint_sets = tuple(check_table(path, f"{where}joint_sets[{i}].", j, JOINT_FIELDS)
                           for i, j in enumerate(joints))
        micro = table.get("micro_properties")
        micro = check_table(path, where + "micro_properties.", micro, MICRO_FIELDS) if micro is not None else None
        sim = table.get("paper_simulation")
        sim = check_table(path, where + "paper_simulation.", sim, SIMULATION_FIELDS) if sim is not None else None
        fr = table.get("field")
        fr = check_table(path, where + "field.", fr, FIELD_RATE_FIELDS) if fr is not None else None
        for key in ("joint_sets", "micro_properties", "paper_simulation", "field"):
            props.pop(key, None)
        layers[name] = Layer(name, props, joint_sets, micro, sim, fr)
    return study, layers


def _csv_value(text):
    """A CSV cell as a number where it is one; blank means not reported."""
    text = text.strip()
    if text == "":
        return None
    try:
        return float(text)
    except ValueError:
        return text


def load_specimens(path, layers):
    path = Path(path)
    if not path.is_file():
        raise CaseError(path, "<file>", None, "missing: the study folder must contain this file")
    with open(path, newline="") as fh:
        lines = [ln for ln in fh if ln.strip() and not ln.lstrip().startswith("#")]
    reader = csv.DictReader(lines)
    if reader.fieldnames is None:
        raise CaseError(path, "<header>", None, "expected a header row")
    needed = ["layer", *SPECIMEN_FIELDS, *SPECIMEN_PROPERTY_FIELDS]
    missing = [c for c in needed if c not in reader.fieldnames and
               (c not in SPECIMEN_FIELDS or SPECIMEN_FIELDS[c].required)]
    if missing:
        raise CaseError(path, missing[0], None, "missing column")
    specimens = []
    for row_no, row in enumerate(reader, start=1):
        where = f"row {row_no}."
        layer = (row.get("layer") or "").strip()
        if layer not in layers:
            raise CaseError(path, where + "layer", layer, f"expected one of {', '.join(layers)}")
        values = {k: _csv_value(v or "") for k, v in row.items() if k != "layer"}
        blanks = {k for k, v in values.items() if v is None}
        checked = check_table(path, where, {k: v for k, v in values.items() if v is not None}, SPECIMEN_FIELDS)
        for prop in SPECIMEN_PROPERTY_FIELDS:
            rule = LAYER_FIELDS[prop]
            got = rule.check(path, where + prop, values.get(prop))
            want = layers[layer].properties[prop]
            if not math.isclose(got, want, rel_tol=1e-9, abs_tol=1e-12):
                raise CaseError(path, where + prop, got, f"must equal layers.toml's {layer}.{prop} = {want}")
            checked[prop] = got
        for k in blanks:
            checked[k] = None
        specimens.append(Specimen(layer, checked.pop("specimen"), checked.pop("test"), checked.pop("fmax_kn"), checked))
    return tuple(specimens)


def load_setups(path):
    path = Path(path)
    data = _read_toml(path)
    out = {}
    for section, spec in (("pick", PICK_FIELDS), ("indentation", INDENTATION_FIELDS),
                          ("linear_cut", LINEAR_CUT_FIELDS), ("roadheader", ROADHEADER_FIELDS)):
        if section not in data:
            raise CaseError(path, section, None, "missing: expected a table")
        out[section] = check_table(path, section + ".", data[section], spec)
    fidelity = data.get("fidelity")
    if not isinstance(fidelity, dict) or set(fidelity) != set(FIDELITIES):
        raise CaseError(path, "fidelity", sorted(fidelity) if isinstance(fidelity, dict) else fidelity,
                        f"expected exactly the levels {', '.join(FIDELITIES)}")
    out["fidelity"] = {}
    for level in FIDELITIES:
        table = check_table(path, f"fidelity.{level}.", fidelity[level], FIDELITY_FIELDS)
        for test, spec in (("indentation", INDENTATION_FIELDS), ("linear_cut", LINEAR_CUT_FIELDS)):
            if test in table:
                partial = {k: v for k, v in spec.items() if k in table[test]}
                unknown = set(table[test]) - set(spec)
                if unknown:
                    name = sorted(unknown)[0]
                    raise CaseError(path, f"fidelity.{level}.{test}.{name}", table[test][name],
                                    f"unknown override: expected one of {', '.join(spec)}")
                table[test] = check_table(path, f"fidelity.{level}.{test}.", table[test], partial)
        out["fidelity"][level] = table
    lc = out["linear_cut"]
    if lc["steady_from_mm"] >= lc["travel_mm"]:
        raise CaseError(path, "linear_cut.steady_from_mm", lc["steady_from_mm"],
                        f"must be below linear_cut.travel_mm = {lc['travel_mm']}")
    return out


def load_study(folder):
    """Read and check a whole study folder; raise CaseError on the first problem found."""
    folder = Path(folder)
    if not folder.is_dir():
        raise CaseError(folder, "<folder>", str(folder), "expected a study folder with layers.toml, indentation.csv, setups.toml")
    study, layers = load_layers(folder / "layers.toml")
    specimens = load_specimens(folder / "indentation.csv", layers)
    setups = load_setups(folder / "setups.toml")
    default = study.get("default_layer", next(iter(layers)))
    if default not in layers:
        raise CaseError(folder / "layers.toml", "study.default_layer", default, f"expected one of {', '.join(layers)}")
    return Study(folder, study.get("name", folder.name), layers, specimens, setups, default)
