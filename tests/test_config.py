"""Config schema, loader and build: defaults, units, overrides, one-line errors naming the key path."""

from __future__ import annotations

import csv
import json
from dataclasses import fields
from importlib import resources
from pathlib import Path

import pytest

from suspbench.config.build import build_experiment, pulse_for, road_for
from suspbench.config.loader import load_config, loads_config
from suspbench.config.schema import PAPER_BOUNDS, Config, VehicleConfig
from suspbench.config.sweep import expand, job_id
from suspbench.errors import UserError
from suspbench.paper import PAPER_VALUES
from suspbench.physics import library
from suspbench.physics.road import ISO_CLASSES
from suspbench.physics.vehicle import PAPER_VEHICLE, VehicleParams

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def load(text: str, *overrides: str) -> Config:
    return loads_config(text, list(overrides), source="t.yaml")


# --------------------------------------------------------------------------- defaults


def test_defaults_are_the_papers_conditions():
    cfg = Config()
    assert cfg.road.model == "filtered"
    assert cfg.road.road_class == "C"
    assert cfg.road.gd0 is None
    assert cfg.road.speed == 20 / 3.6
    assert (cfg.road.coherence, cfg.road.scale, cfg.road.n00, cfg.road.rear_delay) == (
        0.0,
        1.0,
        0.011,
        "wheelbase",
    )
    p = cfg.pulse
    assert (p.shape, p.height, p.length, p.speed, p.settle) == ("cosine", 0.05, 5.0, 20 / 3.6, 3.0)
    o = cfg.optimise
    assert (o.method, o.constraints) == ("pso", "paper")
    assert (o.pso.inertia, o.pso.d1, o.pso.d2) == (0.7298, 1.49618, 1.49618)
    assert (o.pso.particles, o.pso.iterations, o.pso.velocity_clamp) == (40, 100, 0.2)
    assert (o.pso.boundary, o.pso.init) == ("reflect", "lhs")
    assert o.bounds == {"C1": (0, 10e-3), "L1": (0, 0.1), "R1": (0, 5000), "R2": (0, 5000), "R3": (0, 5000)}
    assert o.scaling == dict.fromkeys(PAPER_BOUNDS, "log")
    assert o.objective.terms == {"body_acc": 1, "sws_lr": 1, "dtl_lr": 1, "sws_rr": 1, "dtl_rr": 1}
    assert [(c.name, c.road and c.road.speed, c.pulse and c.pulse.speed) for c in cfg.evaluate] == [
        ("random_20mps", 20.0, None),
        ("random_20kmh", 20 / 3.6, None),
        ("pulse_20kmh", None, 20 / 3.6),
    ]
    assert (cfg.suspension.layout, cfg.suspension.network) == ("series", "bridge_a")
    assert cfg.suspension.values == PAPER_VALUES["bridge_a"]


@pytest.mark.parametrize("text", ["", "  \n\n", "# nothing\n  # at all\n", "null\n", "~"])
def test_empty_file_is_an_error(text):
    with pytest.raises(UserError) as exc:
        load(text)
    msg = str(exc.value)
    assert exc.value.path == "t.yaml"
    assert "the file is empty" in msg and "\n" not in msg
    with pytest.raises(UserError, match="the file is empty"):  # overrides do not make a blank file a config
        load(text, "road.class=D")


def test_explicit_empty_mapping_is_the_default_config():
    assert load("{}").model_dump(exclude={"name"}) == Config().model_dump(exclude={"name"})
    assert load("# all defaults\n{}\n") == Config()


def test_paper_vehicle_preset_matches_physics():
    cfg = load("vehicle: paper")
    assert VehicleParams(**cfg.vehicle.params()) == PAPER_VEHICLE
    assert set(VehicleConfig.model_fields) - {"preset"} == {f.name for f in fields(VehicleParams)}


def test_vehicle_overrides_with_units():
    cfg = load("vehicle: {preset: paper, ms: 1700 kg, kr: 25 kN/m, cr: 1.2 kN*s/m, lead: 10 mm}")
    v = cfg.vehicle
    assert (v.ms, v.kr, v.cr, v.lead) == (1700.0, 25000.0, 1200.0, 0.01)
    assert v.kf == PAPER_VEHICLE.kf  # the rest from the preset
    assert load("vehicle: {ms: 1700}").vehicle.preset == "paper"


def test_table2_values_by_default_and_merged_overrides():
    for name, vals in PAPER_VALUES.items():
        assert load(f"suspension: {{network: {name}}}").suspension.values == vals
    cfg = load("suspension: {network: sp_d, values: {R1: 2.9k, C1: 5 mF}}")
    assert cfg.suspension.values == {**PAPER_VALUES["sp_d"], "R1": 2900.0, "C1": 5e-3}
    assert load("suspension: {values: paper}").suspension.values == PAPER_VALUES["bridge_a"]


def test_inline_network_with_units_and_spice_values():
    cfg = load(
        """
suspension:
  network:
    netlist: |
      * a series RC
      R1 p x 2.9k
      C1 x n 8 mF
    port: [p, n]
"""
    )
    net = cfg.suspension.network_netlist()
    assert net.port == ("p", "n")
    assert [(e.name, e.value) for e in net.elements] == [("R1", 2900.0), ("C1", 8e-3)]
    assert cfg.suspension.values == {}


def test_inline_layout_extra_element_needs_a_value():
    layout = '{netlist: "k w v\\nc w x\\nb x v\\nm x v\\nk2 x v"}'
    with pytest.raises(UserError) as exc:
        load(f"suspension: {{layout: {layout}}}")
    assert exc.value.path == "suspension.values.k2"
    cfg = load(f"suspension: {{layout: {layout}, values: {{k2: 10 kN/m}}}}")
    assert cfg.suspension.values["k2"] == 10000.0


def test_road_options_and_units():
    cfg = load(
        "road: {model: iso8608, class: D, gd0: 1e-4 m^3, speed: 72 km/h, coherence: 99.6 %, n00: 0.011 1/m}"
    )
    r = cfg.road
    assert (r.model, r.road_class, r.gd0, r.speed, r.coherence) == ("iso8608", "D", 1e-4, 20.0, 0.996)


def test_bounds_merge_into_eq16_and_null_drops():
    cfg = load("optimise: {bounds: {R1: [0, 3 kohm], R3: null, b: [0, 500 kg]}, scaling: {R1: linear}}")
    o = cfg.optimise
    assert o.bounds["R1"] == (0.0, 3000.0)
    assert o.bounds["R3"] is None
    assert o.bounds["C1"] == (0.0, 0.01)
    assert o.bounds["b"] == (0.0, 500.0)
    assert set(o.active_bounds) == {"C1", "L1", "R1", "R2", "b"}
    assert o.scaling == {"C1": "log", "L1": "log", "R1": "linear", "R2": "log", "b": "log"}


def test_road_class_in_either_case():
    lower, upper = load("road: {class: c}"), load("road: {class: C}")
    assert lower.road.road_class == "C"
    assert lower == upper and job_id(lower) == job_id(upper)
    assert load("{}", "road.class=d").road.road_class == "D"
    cfg = load("evaluate: [{name: x, road: {class: e}}]")
    assert cfg.evaluate[0].road.road_class == "E"
    assert road_for(cfg, cfg.evaluate[0].road).gd0 == ISO_CLASSES["E"]
    jobs = expand(load("sweep: {road.class: [b, C]}"))
    assert [j.swept["road.class"] for j in jobs] == ["B", "C"]


def test_plausible_values_at_the_ceiling_are_accepted():
    cfg = load("suspension: {values: {C1: 1 F, L1: 100 H, R1: 1 Gohm}}", "optimise.bounds.C1=[0, 1 F]")
    assert (cfg.suspension.values["C1"], cfg.suspension.values["L1"]) == (1.0, 100.0)
    assert cfg.optimise.bounds["C1"] == (0.0, 1.0)
    assert load("suspension: {values: {R1: 5 Mohm}}").suspension.values["R1"] == 5e6  # no M/m trap for R


def test_objective_terms_replace_the_default():
    cfg = load("optimise: {objective: {terms: {body_acc: 2, roll_acc: 0.5}}}")
    assert cfg.optimise.objective.terms == {"body_acc": 2.0, "roll_acc": 0.5}


# --------------------------------------------------------------------------- round trip


def test_dump_round_trips_and_is_json():
    cfg = load((CONFIGS / "paper.yaml").read_text())
    dump = cfg.model_dump(mode="json")
    json.dumps(dump, allow_nan=False)
    assert dump["road"]["class"] == "C"  # aliases on output
    assert "zip" in dump and "zip_groups" not in dump
    again = Config.model_validate(dump)
    assert again.model_dump(mode="json") == dump
    assert again == cfg


# --------------------------------------------------------------------------- overrides


def test_set_overrides():
    cfg = load(
        "vehicle: paper",
        "road.speed=15 m/s",
        "road.class=D",
        "vehicle.ms=1700 kg",
        "evaluate.0.road.speed=10",
    )
    assert cfg.road.speed == 15.0
    assert cfg.road.road_class == "D"
    assert cfg.vehicle.ms == 1700.0
    assert cfg.evaluate[0].road.speed == 10.0
    cfg = load("{}", 'road.speed="72 km/h"', "pulse.height=0.1", "optimise.pso.particles=10")
    assert (cfg.road.speed, cfg.pulse.height, cfg.optimise.pso.particles) == (20.0, 0.1, 10)
    cfg = load("{}", "sweep.road.speed=[20 km/h, 72 km/h]")
    assert cfg.sweep == {"road.speed": ["20 km/h", "72 km/h"]}


THREE_CONDITIONS = """
road: {speed: 3, class: C}
evaluate: [{name: a, road: {}}, {name: b, road: {}}, {name: c, pulse: {}}]
"""


@pytest.mark.parametrize(
    ("override", "path", "fragment"),
    [
        ("road.speed", "--set", "dotted.path=value"),
        ("road speed=3", "--set", "dotted.path=value"),
        ("road.colour=red", "road.colour", "no key 'colour'"),
        ("road.coherence=1.5", "road.coherence", "[0, 1]"),
        ("road.speed.x=1", "--set road.speed.x", "a mapping"),
        ("road.speed=[1, 2", "--set road.speed:1", "valid YAML"),
        ("evaluate.7.road.speed=1", "--set evaluate.7.road.speed", "an index below 3"),
    ],
)
def test_bad_overrides(override, path, fragment):
    with pytest.raises(UserError) as exc:
        load(THREE_CONDITIONS, override)
    assert exc.value.path == path
    assert fragment in str(exc.value)


# --------------------------------------------------------------------------- bad input: one-line errors

BAD = [
    # negative values
    ("vehicle: {ms: -1659}", "vehicle.ms", "> 0"),
    ("vehicle: {cr: -1.5 kN*s/m}", "vehicle.cr", ">= 0"),
    ("road: {speed: -20 km/h}", "road.speed", "> 0"),
    ("pulse: {height: -5 mm}", "pulse.height", "> 0"),
    ("suspension: {values: {R1: -2908 ohm}}", "suspension.values.R1", ">= 0"),
    ("suspension: {values: {C1: -8m}}", "suspension.values.C1", ">= 0"),
    ("optimise: {bounds: {R1: [-1, 5000]}}", "optimise.bounds.R1.0", ">= 0"),
    # unknown network, layout, road class, preset
    ("suspension: {network: bridge_z}", "suspension.network", "bridge_a"),
    ("suspension: {layout: diagonal}", "suspension.layout", "series"),
    ("road: {class: Z}", "road.class", "'A', 'B'"),
    ("road: {class: cc}", "road.class", "(either case)"),
    ("evaluate: [{name: x, road: {class: J}}]", "evaluate.0.road.class", "'H'"),
    ("vehicle: truck", "vehicle.preset", "paper"),
    ("road: {model: eq18}", "road.model", "eq17"),
    # implausible element values: an SI-prefix slip (mega for milli) gets a hint
    ("suspension: {values: {C1: 8 MF}}", "suspension.values.C1", "did you mean '8 mF'?"),
    ("suspension: {values: {L1: 100 MH}}", "suspension.values.L1", "did you mean '100 mH'?"),
    ("suspension: {values: {C1: 8meg}}", "suspension.values.C1", "did you mean '8m'?"),
    ("suspension: {values: {C1: 2 F}}", "suspension.values.C1", "at most 1 F (2 F is implausible"),
    ("suspension: {values: {C1: 8000000}}", "suspension.values.C1", "at most 1 F"),
    ("optimise: {bounds: {C1: [0, 10 MF]}}", "optimise.bounds.C1.1", "did you mean '10 mF'?"),
    ("suspension: {network: {netlist: 'C1 a b 8 MF'}}", "suspension.network.netlist, line 1 (C1)", "8 mF"),
    ("suspension: {network: {netlist: 'L1 a b 5meg'}}", "suspension.network.netlist, line 1 (L1)", "'5m'"),
    ("vehicle: {winding_l: 5 MH}", "vehicle.winding_l", "did you mean '5 mH'?"),
    ("vehicle: {b: 308 Mg}", "vehicle.b", "at most 100000 kg"),
    ("vehicle: {lead: 5 Mm}", "vehicle.lead", "did you mean '5 mm'?"),
    ("vehicle: {ms: 1659 Mg}", "vehicle.ms", "at most 100000 kg"),
    ("pulse: {dt: 1 Ms}", "pulse.dt", "did you mean '1 ms'?"),
    ("suspension: {values: {R1: 2 Gohm}}", "suspension.values.R1", "at most 1e+09 ohm"),
    # coherence outside [0, 1]
    ("road: {coherence: 1.5}", "road.coherence", "[0, 1]"),
    ("road: {coherence: -0.1}", "road.coherence", "[0, 1]"),
    ("evaluate: [{name: x, road: {coherence: 2}}]", "evaluate.0.road.coherence", "[0, 1]"),
    # units of the wrong dimension
    ("road: {speed: 20 kg}", "road.speed", "that is a mass"),
    ("vehicle: {ms: 20 km/h}", "vehicle.ms", "that is a speed"),
    ("suspension: {values: {C1: 8 mH}}", "suspension.values.C1", "that is an inductance"),
    ("optimise: {bounds: {L1: [0, 100 mF]}}", "optimise.bounds.L1.1", "that is a capacitance"),
    ("pulse: {settle: 3 m}", "pulse.settle", "that is a length"),
    ("road: {gd0: 256e-6 m^2}", "road.gd0", "displacement PSD"),
    # unknown keys
    ("road: {colour: red}", "road.colour", "no key 'colour'"),
    ("roads: {speed: 3}", "roads", "did you mean 'road'"),
    ("optimise: {pso: {particle: 40}}", "optimise.pso.particle", "did you mean 'particles'"),
    ("suspension: {values: {R9: 1k}}", "suspension.values.R9", "an element of the layout or network"),
    ("optimise: {objective: {terms: {body: 1}}}", "optimise.objective.terms.body", "body_acc"),
    # netlists: unknown letter, dangling node, port not in netlist, missing value
    ("suspension: {network: {netlist: 'X1 a b 1k'}}", "suspension.network.netlist, line 1", "R, L, C"),
    (
        'suspension: {network: {netlist: "R1 a b 1k\\nR2 a c 1k"}}',
        "suspension.network.netlist, element R2",
        "dangling",
    ),
    ("suspension: {network: {netlist: 'R1 a b 1k', port: [a, z]}}", "suspension.network.port", "a node"),
    (
        "{suspension: {network: {netlist: 'R1 a b'}}, optimise: {bounds: {R1: null}}}",
        "suspension.values.R1",
        "a value for element R1",
    ),
    ("suspension: {network: {netlist: 'R1 a b 5 kg'}}", "suspension.network.netlist, line 1 (R1)", "a mass"),
    # other shapes
    ("road: [1, 2]", "road", "a mapping"),
    ("optimise: {pso: {particles: 1.5}}", "optimise.pso.particles", "an integer"),
    ("optimise: {seed: -1}", "optimise.seed", "an integer >= 0"),
    ("optimise: {bounds: {R1: [5000, 0]}}", "optimise.bounds.R1", "lower < upper"),
    ("optimise: {method: ga}", "optimise.method", "'pso', 'de' or 'multistart'"),
    ("evaluate: [{name: x}]", "evaluate.0", "'road' and/or 'pulse'"),
    ("evaluate: [{name: x, road: {}}, {name: x, pulse: {}}]", "evaluate.1.name", "unique"),
    ("name: 'a b'", "name", "matching"),
]


@pytest.mark.parametrize(("text", "path", "fragment"), BAD, ids=[b[1] + ":" + b[2] for b in BAD])
def test_bad_input_is_one_line_naming_the_key(text, path, fragment):
    with pytest.raises(UserError) as exc:
        load(text)
    msg = str(exc.value)
    assert exc.value.path == path, msg
    assert fragment in msg
    assert "\n" not in msg
    assert msg.startswith(f"{path}: got ")


def test_several_errors_say_how_many_more():
    with pytest.raises(UserError) as exc:
        load("road: {speed: 1, class: Q, model: x}\npulse: {shape: y}")
    assert exc.value.path == "road.model"  # the first error, in field order
    assert str(exc.value).endswith("(+2 more errors)")
    with pytest.raises(UserError) as exc:
        load("road: {speed: 1 kg, class: Q}")
    assert str(exc.value).endswith("(+1 more error)")


@pytest.mark.parametrize(
    ("text", "line"),
    [
        ("road:\n  speed: 20 km/h\n class: C\n", 3),
        ("road: {speed: 3\n", 2),
        ("name: x\nroad:\n  speed: [1, 2\n", 4),
        ("road:\n  speed: 1\n  speed: 2\n", 3),  # duplicate key
        ("\tname: x\n", 1),
    ],
)
def test_malformed_yaml_names_file_and_line(text, line):
    with pytest.raises(UserError) as exc:
        load(text)
    assert exc.value.path == f"t.yaml:{line}"
    assert "valid YAML" in str(exc.value)
    assert "\n" not in str(exc.value)


def test_top_level_must_be_a_mapping():
    with pytest.raises(UserError, match="a YAML mapping"):
        load("- 1\n- 2\n")


def test_load_config_files(tmp_path):
    p = tmp_path / "my exp.yaml"
    p.write_text("road: {class: D}\n")
    cfg = load_config(p, ["road.speed=72 km/h"])
    assert cfg.name == "my_exp"
    assert (cfg.road.road_class, cfg.road.speed) == ("D", 20.0)
    with pytest.raises(UserError, match="an existing config file"):
        load_config(tmp_path / "missing.yaml")
    with pytest.raises(UserError, match="not a directory"):
        load_config(tmp_path)
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(b"name: \xff\xfe\n")
    with pytest.raises(UserError, match="UTF-8"):
        load_config(bad)
    bad.write_text("road: {speed: [\n")
    with pytest.raises(UserError) as exc:
        load_config(bad)
    assert exc.value.path == f"{bad}:2"


def test_json_schema():
    schema = Config.model_json_schema(mode="validation")
    json.dumps(schema)
    props = schema["properties"]
    assert {"name", "vehicle", "suspension", "road", "pulse", "optimise", "evaluate", "sweep", "zip"} <= set(
        props
    )
    road = schema["$defs"]["RoadConfig"]
    assert road["additionalProperties"] is False
    speed = road["properties"]["speed"]
    assert {"type": "string"} in speed["anyOf"]
    assert "20 km/h" in speed["description"]
    assert road["properties"]["class"]["enum"] == list("ABCDEFGHabcdefgh")  # either case


# --------------------------------------------------------------------------- shipped configs


def _table2() -> dict[str, dict[str, float]]:
    text = resources.files("suspbench").joinpath("data/paper_tables.csv").read_text(encoding="utf-8")
    out: dict[str, dict[str, float]] = {}
    for row in csv.DictReader(text.splitlines()):
        if row["table"] == "2":
            out.setdefault(row["network"], {})[row["metric"]] = float(row["value_si"])
    return out


def test_bridge_a_config_writes_out_table2():
    """configs/bridge_a.yaml lists its element values; they are Table 2's column (a)."""
    cfg = load_config(CONFIGS / "bridge_a.yaml")
    assert cfg.name == "bridge_a" and cfg.suspension.network == "bridge_a"
    assert cfg.suspension.values == _table2()["bridge_a"]


@pytest.mark.parametrize("network", list(library.NETWORKS))
def test_every_paper_network_runs_from_bridge_a_at_its_table2_values(network):
    """``--set suspension.network=N --set suspension.values=paper`` on configs/bridge_a.yaml: network N at
    its Table 2 column, everything else the paper's single-network experiment."""
    cfg = load_config(CONFIGS / "bridge_a.yaml", [f"suspension.network={network}", "suspension.values=paper"])
    assert cfg.suspension.network == network
    assert cfg.suspension.layout == "series"
    assert cfg.suspension.values == _table2()[network]
    assert (cfg.road.road_class, cfg.road.speed) == ("C", 20 / 3.6)
    assert cfg.optimise == Config().optimise
    assert not cfg.is_matrix


def test_every_shipped_config_loads():
    names = sorted(p.name for p in CONFIGS.glob("*.yaml"))
    assert {"paper.yaml", "sweep_roads.yaml", "bridge_a.yaml", "search.yaml"} <= set(names)
    for p in CONFIGS.glob("*.yaml"):
        load_config(p)


# --------------------------------------------------------------------------- build


def test_build_experiment():
    cfg = load("road: {coherence: 0.5}")
    ex = build_experiment(cfg)
    rear = ex.car.struts["lr"]
    assert rear.network is not None and rear.network.names == ("R1", "C1", "L1", "R2", "R3")
    assert {k: rear.values[k] for k in ("R1", "C1")} == {"R1": 2908.0, "C1": 8e-3}
    assert (rear.values["k"], rear.values["c"], rear.values["b"]) == (22e3, 1.5e3, 308.0)
    assert ex.car.struts["rr"] == rear
    assert ex.passive.struts["lr"].network is None
    assert ex.passive.struts["lr"].layout.names == ("k", "c")
    assert ex.road.gd0 == ISO_CLASSES["C"] == 256e-6
    assert ex.road.speed == 20 / 3.6
    assert ex.road.coherence == 0.5
    assert ex.road.delay == pytest.approx((1.28 + 1.43) / (20 / 3.6), rel=1e-15)
    assert (ex.pulse.height, ex.pulse.length, ex.pulse.speed) == (0.05, 5.0, 20 / 3.6)
    assert ex.pulse.delay == pytest.approx(ex.road.delay, rel=1e-15)
    assert [(c.name, c.excitation, c.speed_mps, c.road_class) for c in ex.conditions] == [
        ("random_20mps", "random", 20.0, "C"),
        ("random_20kmh", "random", 20 / 3.6, "C"),
        ("pulse_20kmh", "pulse", 20 / 3.6, None),
    ]
    assert ex.conditions[0].road.delay == pytest.approx(2.71 / 20.0, rel=1e-15)
    assert ex.conditions[0].road.coherence == 0.5  # inherited


def test_road_for_overrides_and_delay_options():
    cfg = load("road: {gd0: 1e-4, rear_delay: track}")
    assert road_for(cfg).gd0 == 1e-4
    assert road_for(cfg).delay == pytest.approx(1.62 / (20 / 3.6), rel=1e-15)
    assert road_for(cfg, {"class": "D"}).gd0 == 1024e-6  # a class replaces an inherited gd0
    assert road_for(cfg, {"rear_delay": "none"}).delay == 0.0
    assert road_for(cfg, {"speed": "72 km/h"}).speed == 20.0
    assert pulse_for(cfg, {"speed": "36 km/h"}).delay == pytest.approx(1.62 / 10.0, rel=1e-15)


def test_build_passive_layout_ignores_the_network():
    ex = build_experiment(load("suspension: {layout: passive}"))
    assert ex.car.struts["lr"].network is None
    assert ex.car.struts["lr"] == ex.passive.struts["lr"]


def test_build_inline_network():
    cfg = load("suspension: {network: {netlist: 'R1 a b 1.5k'}, layout: parallel}")
    ex = build_experiment(cfg)
    assert ex.car.struts["lr"].network.element("R1").value == 1500.0
    assert ex.layout == "parallel" and ex.network.startswith("inline-")


def test_inline_specs_dump_and_round_trip_without_warnings():
    import warnings

    text = 'suspension: {layout: {netlist: "k w v\\nc w x\\nb x v\\nm x v"}, network: {netlist: "R1 a b 1k"}}'
    cfg = load(text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dump = cfg.model_dump(mode="json")
    assert dump["suspension"] == {
        "layout": {"netlist": "k w v\nc w x\nb x v\nm x v"},
        "network": {"netlist": "R1 a b 1k", "port": ["a", "b"]},
        "values": {},
    }
    assert Config.model_validate(dump) == cfg
    with pytest.raises(UserError, match="at most 16 elements"):
        load('suspension: {network: {netlist: "' + "\\n".join(f"R{i} a b 1k" for i in range(17)) + '"}}')
