"""The JSON Schema of the config (`suspbench schema`, for editors) accepts everything the loader accepts:
every shipped config, the shorthand forms (presets, quantity strings, names, inline netlists, sweep/zip),
and every random variation of a valid config that the loader accepts. Where feasible it also rejects
what the loader rejects."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import jsonschema
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st
from typer.testing import CliRunner

from suspbench.cli import app
from suspbench.config.loader import loads_config, read_yaml, set_path, validate_config
from suspbench.config.schema import Config
from suspbench.config.sweep import expand
from suspbench.errors import UserError
from tests.test_fuzz_config import BASE, FUZZ, PATHS, values

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


@pytest.fixture(scope="module")
def validator():
    res = CliRunner().invoke(app, ["schema"])  # the schema a user gets
    assert res.exit_code == 0, res.output
    schema = json.loads(res.stdout)
    assert schema == Config.model_json_schema(mode="validation")
    cls = jsonschema.validators.validator_for(schema)
    assert cls is jsonschema.Draft202012Validator  # the declared $schema
    cls.check_schema(schema)
    return cls(schema)


def _schema_errors(validator, doc) -> list[str]:
    return [f"{list(e.absolute_path)}: {e.message}" for e in validator.iter_errors(doc)]


def _loader_accepts(doc) -> bool:
    try:
        expand(validate_config(copy.deepcopy(doc)))
    except UserError:
        return False
    return True


@pytest.mark.parametrize("path", sorted(CONFIGS.glob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_config_validates(validator, path):
    doc = read_yaml(path.read_text(encoding="utf-8"), str(path))
    loads_config(path.read_text(encoding="utf-8"), source=str(path))  # the loader accepts it...
    assert _schema_errors(validator, doc) == []  # ...and so does the schema


ACCEPTED = [
    "vehicle: paper",
    "vehicle: {preset: paper, ms: 1700 kg, kr: 25 kN/m, lead: 10 mm}",
    "road: {class: c, speed: 20 km/h, coherence: 99.6 %, gd0: 256e-6 m^3, n00: 0.011 1/m}",
    "road: {speed: 5.5, gd0: null}",
    "pulse: {height: 50 mm, length: 5 m, speed: 20 km/h, settle: 3 s, dt: 1 ms}",
    "suspension: {layout: parallel, network: sp_d, values: paper}",
    "suspension: {network: bridge_b, values: {R1: 2.9k, C1: 5 mF, L1: 0.0175}}",
    "suspension: {layout: passive, network: null}",
    r'suspension: {network: {netlist: "R1 p x 2.9k\nC1 x n 8 mF", port: [p, n]}}',
    r'suspension: {layout: {netlist: "k w v\nc w x\nb x v\nm x v\nk2 x v"}, values: {k2: 10 kN/m}}',
    "suspension:\n  network:\n    netlist: |\n      * series RC\n      R1 p x 2.9k\n      C1 x n 8 mF\n"
    "    port: [p, n]",
    "optimise: {bounds: {R1: [0, 3 kohm], R3: null, b: [0, 500 kg]}, scaling: {R1: linear}}",
    "optimise: {method: de, seed: 3, de: {maxiter: 10, popsize: 5, tol: 1e-3}}",
    "optimise: {pso: {particles: 10, iterations: 5, velocity_clamp: null, stall_iterations: 3}}",
    "optimise: {objective: {terms: {body_acc: 2, roll_acc: 50 %}}, constraints: none}",
    "evaluate: [{name: a, road: {}}, {name: b, road: {class: d, speed: 72 km/h}, pulse: {speed: 10 m/s}}]",
    "sweep: {suspension.network: [bridge_a, sp_f], road.speed: [20 km/h, 72 km/h]}",
    "zip: [{road.class: [B, C], road.speed: [20 km/h, 50 km/h]}]",
    "sweep: {suspension.network: [bridge_a, {netlist: 'R1 a b 1k'}]}",
    "name: my.run-1",
    "structures: 'L=1,C=1,R=0..1'",
    "structures: [bridge_a, {name: rc, netlist: 'R1 a b 1k'}]",
    "structures: {elements: 'C=1,R=1', baseline: {c: [0.1 kN*s/m, 10 kN*s/m]}}",
    "{}",
]


@pytest.mark.parametrize("text", ACCEPTED)
def test_shorthand_forms_are_accepted_by_both(validator, text):
    doc = yaml.safe_load(text)
    assert _loader_accepts(doc), text
    assert _schema_errors(validator, doc) == []


REJECTED = [
    ("road: {colour: red}", "unknown key"),
    ("roads: {speed: 3}", "unknown section"),
    ("vehicle: truck", "unknown preset"),
    ("vehicle: 3", "a number for a section"),
    ("road: {class: Z}", "unknown class"),
    ("road: {speed: -5}", "negative SI number"),
    ("road: {coherence: 1.5}", "coherence above 1"),
    ("road: {speed: [1, 2]}", "a list for a quantity"),
    ("road: {speed: true}", "a boolean for a quantity"),
    ("suspension: {network: bridge_z}", "unknown network"),
    ("suspension: {layout: diagonal}", "unknown layout"),
    ("suspension: {network: {port: [a, b]}}", "netlist missing"),
    ("suspension: {values: [1, 2]}", "values as a list"),
    ("optimise: {method: ga}", "unknown method"),
    ("optimise: {pso: {particles: 1.5}}", "a fractional count"),
    ("optimise: {pso: {particles: 1}}", "too few particles"),
    ("optimise: {seed: -1}", "negative seed"),
    ("optimise: {bounds: {R1: [0]}}", "a bound with one end"),
    ("optimise: {scaling: {R1: cubic}}", "unknown scaling"),
    ("optimise: {objective: {terms: {body: 1}}}", "unknown metric"),
    ("optimise: {objective: {terms: {}}}", "no terms"),
    ("evaluate: [{road: {}}]", "a condition without a name"),
    ("evaluate: {name: a}", "a mapping for the list"),
    ("sweep: {road.speed: 3}", "a sweep value that is not a list"),
    ("sweep: {road.speed: []}", "an empty sweep list"),
    ("zip: [{}]", "an empty zip group"),
    ("sweep: {'road speed': [1, 2]}", "a sweep key that is not a dotted path"),
    ("name: 'a b'", "a name with a space"),
]


@pytest.mark.parametrize(("text", "why"), REJECTED, ids=[r[1] for r in REJECTED])
def test_what_the_loader_rejects_the_schema_rejects(validator, text, why):
    doc = yaml.safe_load(text)
    assert not _loader_accepts(doc), why
    assert _schema_errors(validator, doc), why


def test_rejections_the_schema_cannot_see_are_the_loaders():
    """Bad units, bad netlists and unknown element keys need the loader: the schema accepts the shape."""
    v = jsonschema.Draft202012Validator(Config.model_json_schema(mode="validation"))
    for text in [
        "road: {speed: 20 kg}",  # a string: the units are the loader's business
        "suspension: {network: {netlist: 'X1 a b 1k'}}",
        "optimise: {bounds: {R9: [0, 1 kohm]}}",
        "suspension: {values: {C1: 8 MF}}",
    ]:
        doc = yaml.safe_load(text)
        assert v.is_valid(doc) and not _loader_accepts(doc), text


@FUZZ
@given(st.lists(st.tuples(st.sampled_from(PATHS), values), min_size=1, max_size=4))
def test_any_variation_the_loader_accepts_the_schema_accepts(validator, mutations):
    doc = copy.deepcopy(BASE)
    try:
        for path, value in mutations:
            set_path(doc, path, value)
    except UserError:
        return
    if _loader_accepts(doc):
        assert _schema_errors(validator, doc) == [], mutations
