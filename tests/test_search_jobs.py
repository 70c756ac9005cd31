"""Search jobs: the ``structures`` section, network labels, kind bounds and the network columns."""

from __future__ import annotations

import pytest

from suspbench.config.loader import loads_config
from suspbench.config.schema import KIND_BOUNDS, Config
from suspbench.config.sweep import expand
from suspbench.errors import UserError


def load(text: str) -> Config:
    return loads_config(text)


RC = '"R1 a c\\nC1 c b"'  # YAML double-quoted text
RL = '"R1 a b\\nL1 a b"'


def test_unnamed_inline_netlists_get_distinct_labels_named_ones_their_name():
    a = load(f"suspension: {{network: {{netlist: {RC}}}}}").suspension.network_name
    b = load(f"suspension: {{network: {{netlist: {RL}}}}}").suspension.network_name
    assert a.startswith("inline-") and b.startswith("inline-") and a != b
    # comments and spacing are not part of the network; a value is
    a2 = load(
        'suspension: {network: {netlist: "* rc; x\\nR1   a c;  C1 c b;\\n# x"}}'
    ).suspension.network_name
    assert a2 == a
    a3 = load('suspension: {network: {netlist: "R1 a c 1k\\nC1 c b"}}').suspension.network_name
    assert a3 != a
    named = load(f"suspension: {{network: {{name: my_net, netlist: {RC}}}}}").suspension
    assert named.network_name == "my_net"
    assert (
        "name"
        not in load(f"suspension: {{network: {{netlist: {RC}}}}}").model_dump()["suspension"]["network"]
    )
    with pytest.raises(UserError) as exc:
        load(f"suspension: {{network: {{name: bridge_a, netlist: {RC}}}}}")
    assert exc.value.path == "suspension.network.name" and "built-in" in exc.value.expected


def test_network_elements_take_kind_bounds_and_need_no_values():
    cfg = load('suspension: {network: {netlist: "R4 a c\\nL2 c b\\nC7 a b"}}')
    b = cfg.optimise.active_bounds
    assert (b["R4"], b["L2"], b["C7"]) == (KIND_BOUNDS["R"], KIND_BOUNDS["L"], KIND_BOUNDS["C"])
    assert cfg.optimise.scaling["R4"] == "log"
    cfg = load('{suspension: {network: {netlist: "R4 a b"}}, optimise: {kind_bounds: {R: [1 ohm, 2 kohm]}}}')
    assert cfg.optimise.active_bounds["R4"] == (1.0, 2000.0)
    assert cfg.optimise.active_bounds["R1"] == (0.0, 5000.0)  # a named bound (Eq. 16) is kept
    with pytest.raises(UserError) as exc:
        load("optimise: {kind_bounds: {k: [0, 1]}}")
    assert exc.value.path == "optimise.kind_bounds.k"
    # the default kind bounds are implicit in the dump: plain configs keep their job ids
    assert "kind_bounds" not in Config().model_dump(mode="json")["optimise"]
    assert "structures" not in Config().model_dump(mode="json")


def test_baseline_layout_tunes_the_damper_by_name():
    cfg = load(
        "{suspension: {layout: passive, network: null}, optimise: {bounds: {c: [0.1 kN*s/m, 10 kN*s/m]}}}"
    )
    assert cfg.optimise.active_bounds["c"] == (100.0, 10000.0)


def test_structures_list_expands_one_job_per_network_with_labels():
    cfg = load(
        f"""
structures:
  networks: [bridge_a, {{name: my_rc, netlist: {RC}}}, {{netlist: {RL}}}]
  baseline: {{c: [0.1 kN*s/m, 10 kN*s/m]}}
sweep:
  suspension.layout: [series, parallel]
  optimise.constraints: [paper, none]
"""
    )
    jobs = expand(cfg)
    nets = [j.swept["suspension.network"] for j in jobs]
    assert len(jobs) == 3 * 2 * 2 + 2  # the baseline once per constraints (the layout does not matter)
    assert nets[:4] == ["bridge_a"] * 4 and nets[4:8] == ["my_rc"] * 4
    assert nets[8].startswith("inline-") and nets[-2:] == [None, None]
    base = [j for j in jobs if j.config.suspension.layout == "passive"]
    assert {j.config.optimise.constraints for j in base} == {"paper", "none"}
    assert all(j.config.suspension.network is None and "c" in j.config.optimise.active_bounds for j in base)
    assert all("c" not in j.config.optimise.active_bounds for j in jobs if j not in base)
    assert len({j.job_id for j in jobs}) == len(jobs)


@pytest.mark.parametrize(
    ("text", "path", "fragment"),
    [
        ("structures: {}", "structures", "elements"),
        ("structures: {networks: [bridge_q]}", "structures.networks.0", "built-in network"),
        ("structures: [bridge_a, bridge_a]", "structures.networks.1", "used once"),
        (
            "{structures: [bridge_a], sweep: {suspension.network: [sp_d]}}",
            "sweep.suspension.network",
            "structures",
        ),
        ("structures: {networks: [bridge_a], baseline: {b: [0, 1]}}", "structures.baseline.b", "'c'"),
        ("structures: 5", "structures", "element budget"),
    ],
)
def test_bad_structures_input_names_the_key(text, path, fragment):
    with pytest.raises(UserError) as exc:
        expand(load(text))
    assert exc.value.path == path and fragment in exc.value.expected


def test_search_config_expands_65_networks_per_cell():
    pytest.importorskip("suspbench.physics.structures")
    from suspbench.config.loader import load_config

    jobs = expand(load_config("configs/search.yaml"))
    nets = [j for j in jobs if j.config.suspension.layout_name != "passive"]
    ids = {j.swept["suspension.network"] for j in nets}
    assert len(ids) == 65  # one L, one C, at most three R: the searched class
    cells = {
        (j.config.suspension.layout_name, j.config.vehicle.b, j.config.optimise.constraints) for j in nets
    }
    assert len(cells) == 2 * 2 * 2
    per_cell = {c: 0 for c in cells}
    for j in nets:
        per_cell[(j.config.suspension.layout_name, j.config.vehicle.b, j.config.optimise.constraints)] += 1
    variants = len(nets) // (65 * 8)
    assert set(per_cell.values()) == {65 * variants} and len(nets) == 65 * 8 * variants
    base = [j for j in jobs if j.config.suspension.layout_name == "passive"]
    assert base and all("c" in j.config.optimise.active_bounds for j in base)


def test_identify_fills_the_network_columns():
    pytest.importorskip("suspbench.physics.structures")
    from suspbench.config.search import network_info
    from suspbench.physics.netlist import parse_netlist

    info = network_info(parse_netlist("R9 x c\nC3 x d\nL7 c d\nR2 c y\nR5 d y", port=("x", "y")))
    assert info["network_builtin"] == "bridge_a" and info["network_class"] == "bridge"
    assert info["network_degree"] == 2 and info["network_netlist"].count("\n") >= 4
    assert network_info(None) == dict.fromkeys(info)
