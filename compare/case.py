"""Loading a study folder: its layers, its measured specimens and its test set-ups, all validated.

A study folder (e.g. cases/chuanyandong) holds
- layers.toml: the rock layers (Tables 1-3, 5, 6 of the reference study), user units in the key names;
- indentation.csv: one row per tested specimen (the measured-data layout, docs/measured-data.md);
- setups.toml: the pick, the indentation and linear-cut set-ups, the roadheader and the fidelity levels.
Everything is checked here, before any work starts.
"""
from __future__ import annotations

import csv
import dataclasses
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from .errors import CaseError, RockcutError
from .inputs import (FIDELITIES, FIDELITY_FIELDS, FIELD_RATE_FIELDS, JOINT_FIELDS, LAYER_FIELDS, LAYER_SUBTABLES,
                     MICRO_FIELDS, MODEL_FIELDS, OPTIONAL_SETUP_SECTIONS, SETUP_SECTIONS, SIMULATION_FIELDS,
                     SPECIMEN_FIELDS, SPECIMEN_PROPERTY_FIELDS, STUDY_FIELDS, INDENTATION_FIELDS, LINEAR_CUT_FIELDS)
from .schema import check_option_value, check_table, unknown_key_message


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
    model_overrides: tuple = ()  # sorted (key, value) pairs of --model, already merged into setups["model"]

    def layer(self, name):
        if name not in self.layers:
            raise CaseError(self.folder / "layers.toml", "layers", name,
                            f"no such layer: expected one of {', '.join(self.layers)}")
        return self.layers[name]

    @property
    def model(self):
        """The [model] switches of setups.toml with --model applied (empty when the study has none)."""
        return self.setups.get("model", {})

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


def read_text(path):
    """A study file as text: UTF-8 (a byte-order mark is accepted and dropped), else a one-line error."""
    if not path.is_file():
        raise CaseError(path, "<file>", None, "missing: the study folder must contain this file")
    data = path.read_bytes()
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise CaseError(path, f"line {line}", f"byte 0x{data[exc.start]:02x}",
                        "not UTF-8: save the file as UTF-8 (study files must be UTF-8 text)") from None


def _read_toml(path):
    text = read_text(path)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(path, "<syntax>", str(exc), "expected valid TOML") from None


def load_layers(path):
    """Read and check layers.toml; return (study table, {name: Layer})."""
    path = Path(path)
    data = _read_toml(path)
    unknown = [k for k in data if k not in ("study", "layers")]
    if unknown:
        raise CaseError(path, unknown[0], data[unknown[0]], "unknown table: expected [study] and [layers.NAME]")
    study = check_table(path, "study.", data.get("study", {}), STUDY_FIELDS)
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
        props = check_table(path, where, table, LAYER_FIELDS, allow=LAYER_SUBTABLES)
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


def load_specimens(path, layers, unknown_columns="refuse"):
    """Read and check a measured-data CSV; return its Specimen rows.

    `unknown_columns` is "refuse" (the study's own file: a misspelt column must not pass silently) or
    "keep" (a user's measured data, whose extra columns are candidate covariates). Errors name the line as
    an editor counts it.
    """
    path = Path(path)
    text = read_text(path)
    numbered = [(i, ln) for i, ln in enumerate(text.splitlines(), start=1)
                if ln.strip() and not ln.lstrip().startswith("#")]
    if not numbered:
        raise CaseError(path, "<header>", None, "expected a header row and one row per specimen")
    reader = csv.DictReader([ln for _, ln in numbered], delimiter=_delimiter(numbered[0][1]))
    header_line = numbered[0][0]
    if len(set(reader.fieldnames)) != len(reader.fieldnames):
        twice = next(c for c in reader.fieldnames if reader.fieldnames.count(c) > 1)
        raise CaseError(path, f"line {header_line}.{twice}", None, "the column is named twice")
    known = {"layer", *SPECIMEN_FIELDS, *SPECIMEN_PROPERTY_FIELDS}
    unknown = [c for c in reader.fieldnames if c not in known]
    if unknown and unknown_columns == "refuse":
        raise CaseError(path, f"line {header_line}.{unknown[0]}", None,
                        "unknown column" + unknown_key_message(unknown[0], {k: None for k in known})[len("unknown key"):])
    # the layer-property columns may be left out (they are then the layer's); where given they must agree
    needed = ["layer", *SPECIMEN_FIELDS]
    missing = [c for c in needed if c not in reader.fieldnames and
               (c not in SPECIMEN_FIELDS or SPECIMEN_FIELDS[c].required)]
    if missing:
        raise CaseError(path, missing[0], None, "missing column")
    specimens, seen = [], {}
    for (line_no, _), row in zip(numbered[1:], reader):
        where = f"line {line_no}."
        if None in row or None in row.values():
            raise CaseError(path, f"line {line_no}", None,
                            f"expected {len(reader.fieldnames)} cells, as the header on line {header_line} has")
        layer = (row.get("layer") or "").strip()
        if layer not in layers:
            raise CaseError(path, where + "layer", layer, f"expected one of {', '.join(layers)}")
        values = {k: _csv_value(v or "") for k, v in row.items() if k != "layer" and k in known}
        extra = {k: _csv_value(v or "") for k, v in row.items() if k not in known and k is not None}
        blanks = {k for k, v in values.items() if v is None}
        checked = check_table(path, where, {k: v for k, v in values.items() if v is not None and k in SPECIMEN_FIELDS},
                              SPECIMEN_FIELDS)
        for prop in SPECIMEN_PROPERTY_FIELDS:
            want = layers[layer].properties[prop]
            if prop not in reader.fieldnames:
                checked[prop] = want
                continue
            got = LAYER_FIELDS[prop].check(path, where + prop, values.get(prop))
            if not math.isclose(got, want, rel_tol=1e-9, abs_tol=1e-12):
                raise CaseError(path, where + prop, got, f"must equal layers.toml's {layer}.{prop} = {want}")
            checked[prop] = got
        for k in blanks:
            checked[k] = None
        name = checked.pop("specimen")
        if name in seen:
            raise CaseError(path, where + "specimen", name, f"duplicate: line {seen[name]} has the same specimen id")
        seen[name] = line_no
        checked.update(extra)
        specimens.append(Specimen(layer, name, checked.pop("test"), checked.pop("fmax_kn"), checked))
    if not specimens:
        raise CaseError(path, f"line {header_line}", None, "a header and no specimen rows: expected one row per specimen")
    return tuple(specimens)


def _delimiter(header):
    """The CSV's delimiter, read from its header: a comma, else a semicolon or a tab (as spreadsheets write)."""
    for d in (",", ";", "\t"):
        if d in header:
            return d
    return ","


def load_setups(path):
    path = Path(path)
    data = _read_toml(path)
    unknown = [k for k in data if k not in (*SETUP_SECTIONS, "fidelity")]
    if unknown:
        raise CaseError(path, unknown[0], data[unknown[0]],
                        f"unknown table: expected {', '.join(SETUP_SECTIONS)} and fidelity")
    out = {}
    for section, spec in SETUP_SECTIONS.items():
        if section not in data and section in OPTIONAL_SETUP_SECTIONS:
            out[section] = {}
            continue
        if section not in data:
            raise CaseError(path, section, None, "missing: expected a table")
        out[section] = check_table(path, section + ".", data[section], spec)
    fidelity = data.get("fidelity")
    if not isinstance(fidelity, dict) or set(fidelity) != set(FIDELITIES):
        raise CaseError(path, "fidelity", sorted(fidelity) if isinstance(fidelity, dict) else fidelity,
                        f"expected exactly the levels {', '.join(FIDELITIES)}")
    out["fidelity"] = {}
    for level in FIDELITIES:
        table = check_table(path, f"fidelity.{level}.", fidelity[level], FIDELITY_FIELDS,
                            allow=("indentation", "linear_cut"))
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
    check_model(path, out["model"])
    lc = out["linear_cut"]
    if lc["steady_from_mm"] >= lc["travel_mm"]:
        raise CaseError(path, "linear_cut.steady_from_mm", lc["steady_from_mm"],
                        f"must be below linear_cut.travel_mm = {lc['travel_mm']}")
    return out


def check_model(path, model):
    """The rules of the [model] table that tie one switch to another (setups.toml and --model alike)."""
    if model.get("dem_slit_fraction") is not None and model.get("dem_bonds") != "flat_joint":
        raise CaseError(path, "model.dem_slit_fraction", model["dem_slit_fraction"],
                        f"only flat-joint bonds have slits: needs model.dem_bonds = \"flat_joint\" "
                        f"(is {model.get('dem_bonds', 'brittle')!r})")


def parse_model(pairs):
    """`["dem_bonds=flat_joint", "dem_slit_fraction=0.2"]` (the --model options) -> {key: checked value}.

    A key must be one of setups.toml's [model] switches (inputs.MODEL_FIELDS), with a value its declaration
    allows; anything else is refused with one line naming the option."""
    out = {}
    for text in pairs or ():
        if "=" not in text:
            raise RockcutError(f"--model {text!r}: expected KEY=VALUE, e.g. dem_bonds=flat_joint")
        key, raw = (t.strip() for t in text.split("=", 1))
        if key not in MODEL_FIELDS:
            raise RockcutError(f"--model {key}: {unknown_key_message(key, MODEL_FIELDS)}")
        if key in out:
            raise RockcutError(f"--model {key}: given twice")
        out[key] = check_option_value("--model", key, raw, MODEL_FIELDS[key])
    return out


def without_model(study, *keys):
    """The study with these [model] switches taken out, in this process only (a batch's workers read the study
    from its folder, which still has them): for a check that needs the model without one of them."""
    model = {k: v for k, v in study.model.items() if k not in keys}
    return dataclasses.replace(study, setups={**study.setups, "model": model})


def with_model(study, overrides):
    """The study with some of its [model] switches replaced (`rockcut ... --model KEY=VALUE`).

    The study's folder is left as it is: the switches given are merged over its setups.toml, checked together
    as setups.toml's are, and kept in `model_overrides`, so that a batch's workers, which read the study from
    its folder, apply the same ones (batch.Job.model) and every input hash covers them."""
    overrides = dict(overrides or {})
    if not overrides:
        return study
    model = {**study.model, **overrides}
    try:
        check_model("--model", model)
    except CaseError as exc:
        raise RockcutError(f"--model: {exc.field} = {exc.value!r}: {exc.allowed}") from None
    pairs = tuple(sorted({**dict(study.model_overrides), **overrides}.items()))
    return dataclasses.replace(study, setups={**study.setups, "model": model}, model_overrides=pairs)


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
