"""Fuzz: no config text, mapping, override or netlist makes loading (or job expansion) raise anything but
UserError. Examples per test: env SUSPBENCH_FUZZ_EXAMPLES (default 200; `make fuzz` uses 1000)."""

from __future__ import annotations

import copy
import json
import os

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from suspbench.config.loader import loads_config, set_path, validate_config
from suspbench.config.sweep import expand
from suspbench.errors import UserError

pytestmark = pytest.mark.fuzz

FUZZ = settings(
    max_examples=int(os.environ.get("SUSPBENCH_FUZZ_EXAMPLES", "200")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
    derandomize=False,
)

KEYS = [
    "name",
    "vehicle",
    "suspension",
    "road",
    "pulse",
    "optimise",
    "evaluate",
    "sweep",
    "zip",
    "preset",
    "ms",
    "kr",
    "cr",
    "b",
    "lead",
    "layout",
    "network",
    "values",
    "netlist",
    "port",
    "model",
    "class",
    "gd0",
    "speed",
    "coherence",
    "scale",
    "n00",
    "rear_delay",
    "shape",
    "height",
    "length",
    "settle",
    "dt",
    "method",
    "seed",
    "pso",
    "de",
    "bounds",
    "scaling",
    "objective",
    "terms",
    "constraints",
    "particles",
    "iterations",
    "boundary",
    "init",
    "R1",
    "C1",
    "L1",
    "k",
    "c",
    "body_acc",
    "road.speed",
    "suspension.network",
    "x",
    "",
]
PATHS = [
    "name",
    "vehicle",
    "vehicle.ms",
    "vehicle.preset",
    "vehicle.lead",
    "suspension.layout",
    "suspension.network",
    "suspension.network.netlist",
    "suspension.network.port",
    "suspension.values",
    "suspension.values.R1",
    "suspension.values.C1",
    "suspension.values.k",
    "road",
    "road.class",
    "road.speed",
    "road.coherence",
    "road.gd0",
    "road.model",
    "road.rear_delay",
    "road.scale",
    "road.n00",
    "pulse.height",
    "pulse.shape",
    "pulse.dt",
    "optimise.method",
    "optimise.seed",
    "optimise.pso.particles",
    "optimise.pso.velocity_clamp",
    "optimise.bounds.R1",
    "optimise.bounds.C1",
    "optimise.bounds",
    "optimise.scaling.R1",
    "optimise.objective.terms",
    "optimise.objective.terms.body_acc",
    "evaluate",
    "evaluate.0.road.speed",
    "evaluate.1.pulse",
    "sweep",
    "zip",
    "sweep.road.speed",
    "sweep.suspension.network",
    "sweep.road.colour",
    "sweep.evaluate.0.name",
]
UNITS = [
    "",
    " m",
    " mm",
    " km/h",
    " m/s",
    " kg",
    " kg*m^2",
    " N/m",
    " kN*s/m",
    " mF",
    " mH",
    " ohm",
    " kΩ",
    " s",
    " ms",
    " Hz",
    " 1/m",
    " m^3",
    " N*m/A",
    " V*s/rad",
    " %",
    " furlong",
    "^2",
    " m/",
    " (kg",
]
WORDS = [
    "paper",
    "series",
    "passive",
    "parallel",
    "bridge_a",
    "sp_f",
    "filtered",
    "iso8608",
    "eq17",
    "C",
    "Z",
    "cosine",
    "triangle",
    "pso",
    "de",
    "reflect",
    "lhs",
    "log",
    "linear",
    "wheelbase",
    "track",
    "none",
    "null",
]

numbers = st.one_of(
    st.integers(-(10**30), 10**30),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 0.5, 1.5, 2, 40, 100, 5000, 1e-3, 1e300, 2**63, 2**64]),
)
quantities = st.builds(
    lambda n, u: f"{n}{u}", st.one_of(numbers, st.text(max_size=4)), st.sampled_from(UNITS)
)
netlists = st.lists(
    st.builds(
        lambda name, n1, n2, v: f"{name} {n1} {n2} {v}".strip(),
        st.sampled_from(["R1", "R2", "C1", "L1", "X1", "k", "c", "m", "b", "r3", "R1", ""]),
        st.sampled_from(["a", "b", "c", "d", "w", "v", "x"]),
        st.sampled_from(["a", "b", "c", "d", "w", "v", "x"]),
        st.one_of(
            st.just(""), quantities, st.sampled_from(["1k", "8m", "1meg", "1M", "-2", "8 mF", "2.9kohm"])
        ),
    ),
    max_size=7,
).map("\n".join)
scalars = st.one_of(
    st.none(), st.booleans(), numbers, quantities, st.sampled_from(WORDS), st.text(max_size=12), netlists
)
values = st.recursive(
    scalars,
    lambda children: st.one_of(
        st.lists(children, max_size=4),
        st.dictionaries(
            st.one_of(st.sampled_from(KEYS), st.text(max_size=6), st.integers(-2, 2)), children, max_size=5
        ),
    ),
    max_leaves=12,
)

BASE = {
    "name": "fuzz",
    "suspension": {"layout": "series", "network": "bridge_a", "values": {"R1": "2.9 kohm", "C1": "8 mF"}},
    "road": {"class": "C", "speed": "20 km/h", "coherence": 0.5},
    "pulse": {"height": "50 mm"},
    "optimise": {"bounds": {"R1": [0, "5000 ohm"]}, "pso": {"particles": 10}},
    "evaluate": [{"name": "a", "road": {"speed": "72 km/h"}}, {"name": "b", "pulse": {}}],
    "sweep": {"road.class": ["B", "C"]},
}


def _check(load):
    """Run ``load``: a success must expand to JSON-able jobs; a failure must be a one-line UserError."""
    try:
        cfg = load()
    except UserError as err:
        assert "\n" not in str(err)
        return
    try:
        jobs = expand(cfg)
    except UserError as err:
        assert "\n" not in str(err)
        return
    for job in jobs[:3]:
        json.dumps(job.to_dict(), allow_nan=False)


@FUZZ
@given(st.text(max_size=300))
def test_random_text(text):
    _check(lambda: loads_config(text))


@FUZZ
@given(values)
def test_random_documents(doc):
    _check(lambda: loads_config(yaml.safe_dump(doc, allow_unicode=True) if doc is not None else ""))
    _check(lambda: validate_config(doc))


@FUZZ
@given(st.lists(st.tuples(st.sampled_from(PATHS), values), min_size=1, max_size=4))
def test_mutated_valid_config(mutations):
    doc = copy.deepcopy(BASE)

    def load():
        for path, value in mutations:
            set_path(doc, path, value)
        return validate_config(doc)

    _check(load)


@FUZZ
@given(
    st.lists(
        st.builds(
            lambda p, v: f"{p}={v}",
            st.one_of(st.sampled_from(PATHS), st.text(max_size=10)),
            st.one_of(quantities, st.sampled_from(WORDS), st.text(max_size=10)),
        ),
        max_size=3,
    )
)
def test_random_overrides(overrides):
    _check(lambda: loads_config(yaml.safe_dump(BASE), overrides))


@FUZZ
@given(
    netlists,
    st.lists(st.sampled_from(["a", "b", "c", "p", "1"]), min_size=0, max_size=3),
    st.sampled_from(["network", "layout"]),
)
def test_random_netlists(text, port, where):
    spec = {"netlist": text} if where == "layout" else {"netlist": text, "port": port}
    doc = {"suspension": {where: spec, "values": {}}}
    _check(lambda: validate_config(doc))


def test_the_base_document_is_valid():
    assert len(expand(validate_config(copy.deepcopy(BASE)))) == 2
