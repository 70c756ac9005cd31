"""Results store: atomic parts, tolerant reading, typed Parquet tables with units."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from suspbench.runner import store
from suspbench.runner.executors import execute
from tests import runner_fake_jobs as fake

FN = "tests.runner_fake_jobs:deterministic_job"


def _write_jobs(out, jobs, fn=FN):
    for job in jobs:
        store.write_part(out, store.make_part(job, execute(fn, job)))


def test_write_part_is_atomic_and_leaves_no_temp(tmp_path):
    job = fake.make_job(1)
    path = store.write_part(tmp_path, store.make_part(job, execute(FN, job)))
    assert path == tmp_path / "parts" / "job001.json"
    assert sorted(p.name for p in (tmp_path / "parts").iterdir()) == ["job001.json"]
    part = json.loads(path.read_text())
    assert part["job_id"] == "job001" and part["job"]["status"] == "done"
    assert part["swept"] == job["swept"] and part["config"] == job["config"]
    assert part["provenance"]["suspbench_version"]


def test_write_part_goes_through_fsynced_temp_and_rename(tmp_path, monkeypatch):
    calls = []
    real_replace, real_fsync = store.os.replace, store.os.fsync

    def fsync(fd):
        calls.append(("fsync", fd))
        real_fsync(fd)

    def replace(src, dst):
        src, dst = map(str, (src, dst))
        calls.append(("replace", src, dst))
        assert not store.Path(dst).exists()  # nothing at the final name before the rename
        assert store.Path(src).parent == store.Path(dst).parent  # same directory: rename is atomic
        assert store.Path(src).name.startswith(".") and src.endswith(".tmp")
        json.loads(store.Path(src).read_text())  # complete before it gets its final name
        real_replace(src, dst)

    monkeypatch.setattr(store.os, "fsync", fsync)
    monkeypatch.setattr(store.os, "replace", replace)
    job = fake.make_job(1)
    store.write_part(tmp_path, store.make_part(job, execute(FN, job)))
    kinds = [c[0] for c in calls]
    assert "replace" in kinds and kinds.index("fsync") < kinds.index("replace")
    assert calls[kinds.index("replace")][2].endswith("parts/job001.json")


def test_atomic_open_keeps_old_file_on_error(tmp_path):
    target = tmp_path / "x.json"
    target.write_text("old")
    with pytest.raises(RuntimeError), store.atomic_open(target) as fh:
        fh.write(b"half a new fi")
        raise RuntimeError("crash while writing")
    assert target.read_text() == "old"
    assert list(tmp_path.iterdir()) == [target]


def test_temp_and_truncated_parts_are_not_results(tmp_path):
    jobs = [fake.make_job(i) for i in range(3)]
    _write_jobs(tmp_path, jobs[:1])
    parts = tmp_path / "parts"
    good = (parts / "job000.json").read_text()
    # a writer killed before its rename leaves a complete-looking temp file: never a result
    (parts / ".job001.json.k3j2.tmp").write_text(good.replace("job000", "job001"))
    # a part cut short (e.g. copied by hand, disk full): ignored with a warning
    (parts / "job002.json").write_text(good.replace("job000", "job002")[: len(good) // 2])
    assert [p.name for p in store.iter_part_paths(tmp_path)] == ["job000.json", "job002.json"]
    with pytest.warns(store.PartWarning, match="job002.json") as record:
        assert store.done_ids(tmp_path) == {"job000"}
    assert not [w for w in record if ".tmp" in str(w.message)]  # temp files are not even looked at
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", store.PartWarning)
        tables = store.assemble(tmp_path)
    assert tables["jobs"].column("job_id").to_pylist() == ["job000"]


@pytest.mark.parametrize(
    "mutate, reason",
    [
        (lambda p: p.update(job_id="other"), "does not match"),
        (lambda p: p.update(format=99), "format"),
        (lambda p: p["job"].update(status="running"), "status"),
        (lambda p: p.pop("metrics"), "metrics"),
    ],
)
def test_invalid_parts_are_ignored_with_warning(tmp_path, mutate, reason):
    _write_jobs(tmp_path, [fake.make_job(0)])
    path = tmp_path / "parts" / "job000.json"
    part = json.loads(path.read_text())
    mutate(part)
    path.write_text(json.dumps(part))
    with pytest.warns(store.PartWarning, match=reason):
        assert store.done_ids(tmp_path) == set()


def test_failed_parts_are_not_done(tmp_path):
    jobs = [fake.make_job(0), fake.make_job(1, fail=True)]
    _write_jobs(tmp_path, jobs, fn="tests.runner_fake_jobs:failing_job")
    assert store.done_ids(tmp_path) == {"job000"}
    assert {p.stem for p in store.iter_part_paths(tmp_path)} == {"job000", "job001"}


def test_assemble_types_units_and_sorting(tmp_path):
    jobs = [fake.make_job(i) for i in (4, 1, 3, 0, 2)]
    _write_jobs(tmp_path, jobs)
    store.assemble(tmp_path, jobs)
    files = {t: pq.read_table(tmp_path / f"{t}.parquet") for t in store.ALL_TABLES}
    jt = files["jobs"]
    expect = {
        "job_id": pa.string(),
        "sweep.suspension.network": pa.string(),
        "sweep.optimise.seed": pa.int64(),
        "sweep.road.speed": pa.float64(),
        "status": pa.string(),
        "seed": pa.int64(),
        "objective": pa.float64(),
        "feasible": pa.bool_(),
        "evaluations": pa.int64(),
        "physics_version": pa.string(),
        "config_json": pa.string(),
    }
    for name, type_ in expect.items():
        assert jt.schema.field(name).type == type_, name
    # what differs between two runs of the same job is in provenance.parquet, by job id
    assert not set(store.VOLATILE_COLUMNS) & set(jt.column_names)
    pt = files["provenance"]
    volatile = {
        "job_id": pa.string(),
        "wall_s": pa.float64(),
        "started": pa.timestamp("us", tz="UTC"),
        "finished": pa.timestamp("us", tz="UTC"),
        "git_commit": pa.string(),
        "numpy_version": pa.string(),
        "platform": pa.string(),
    }
    for name, type_ in volatile.items():
        assert pt.schema.field(name).type == type_, name
    assert pt.column("job_id").to_pylist() == jt.column("job_id").to_pylist()
    assert pt.schema.metadata[b"suspbench.table"] == b"provenance"
    assert jt.column_names[:4] == [
        "job_id",
        "sweep.suspension.network",
        "sweep.optimise.seed",
        "sweep.road.speed",
    ]
    assert jt.column("job_id").to_pylist() == [f"job{i:03d}" for i in range(5)]
    assert jt.column("sweep.optimise.seed").to_pylist() == [0, 1, 2, 3, 4]
    assert json.loads(jt.column("config_json")[2].as_py()) == fake.make_job(2)["config"]
    assert jt.schema.metadata[b"suspbench.table"] == b"jobs"

    # every column of every table states its unit, in the file and in SCHEMA
    for name, table in files.items():
        schema_cols = {c.name: c for c in store.SCHEMA[name]}
        for f in table.schema:
            assert f.metadata and f.metadata[b"unit"], (name, f.name)
            if f.name in schema_cols:
                c = schema_cols[f.name]
                assert f.metadata[b"unit"].decode() == c.unit
                assert f.type == store._ARROW_TYPES[c.type]
            else:
                assert f.name.startswith("sweep.") and f.metadata[b"unit"].decode() == store.SWEEP_UNIT
        assert set(schema_cols) <= set(table.column_names)
    m = files["metrics"]
    assert m.schema.field("speed_mps").metadata[b"unit"] == b"m/s"
    assert m.schema.field("change_pct").metadata[b"unit"] == b"%"
    assert files["provenance"].schema.field("wall_s").metadata[b"unit"] == b"s"
    assert m.schema.field("speed_mps").type == pa.float64()
    assert files["history"].schema.field("iteration").type == pa.int64()

    # rows sorted by job id, then natural keys; metrics in canonical order within a condition/case
    md = m.to_pandas()
    assert md["job_id"].is_monotonic_increasing
    one = md[(md.job_id == "job000") & (md.condition == "random_20mps") & (md.case == "optimised")]
    assert list(one.metric) == ["body_acc", "sws_lf", "dtl_lf"]
    assert list(md[md.job_id == "job000"].condition.unique()) == ["pulse_20kmh", "random_20mps"]
    pdf = files["parameters"].to_pandas()
    assert list(pdf[pdf.job_id == "job001"].element) == ["C1", "L1", "R1", "R2", "R10"]
    hdf = files["history"].to_pandas()
    assert list(hdf[hdf.job_id == "job003"].iteration) == list(range(6))
    assert hdf.groupby("job_id").size().tolist() == [6] * 5
    assert md.change_pct[md.case == "passive"].isna().all()
    assert md.road_class[md.excitation == "pulse"].isna().all()


def test_empty_tables_have_the_schema(tmp_path):
    tables = store.assemble(tmp_path, jobs=[fake.make_job(0)])
    for name in store.TABLES:
        t = pq.read_table(tmp_path / f"{name}.parquet")
        assert t.num_rows == 0
        assert t.schema.equals(tables[name].schema)
        for c in store.SCHEMA[name]:
            assert t.schema.field(c.name).type == store._ARROW_TYPES[c.type]
    assert pq.read_table(tmp_path / "jobs.parquet").schema.field("sweep.optimise.seed").type == pa.int64()
    assert store.assemble(tmp_path / "nothing")["metrics"].num_rows == 0


def test_sweep_column_types(tmp_path):
    jobs = []
    for i, (a, b, c) in enumerate([(True, 1, "x"), (False, 2.5, 3), (None, 4, [1, 2])]):
        job = fake.make_job(i)
        job["swept"] = {"flag": a, "num": b, "mixed": c}
        jobs.append(job)
    _write_jobs(tmp_path, jobs)
    jt = store.assemble(tmp_path, jobs)["jobs"]
    assert jt.schema.field("sweep.flag").type == pa.bool_()
    assert jt.schema.field("sweep.num").type == pa.float64()
    assert jt.schema.field("sweep.mixed").type == pa.string()
    assert jt.column("sweep.flag").to_pylist() == [True, False, None]
    assert jt.column("sweep.mixed").to_pylist() == ["x", "3", "[1, 2]"]


def test_sweep_values_come_from_the_current_jobs(tmp_path):
    """A part computed when the config swept fewer axes (same id, hence same config) gets the current
    config's value of a newly swept axis, not a gap."""
    old = fake.make_job(0)
    old["swept"] = {"seed": 0}
    _write_jobs(tmp_path, [old])
    now = [dict(old, swept={"seed": 0, "constraints": "none"}), fake.make_job(1)]
    now[1]["swept"] = {"seed": 0, "constraints": "paper"}
    _write_jobs(tmp_path, now[1:])
    jt = store.assemble(tmp_path, now)["jobs"]
    assert jt.column("sweep.constraints").to_pylist() == ["none", "paper"]
    assert store.assemble(tmp_path)["jobs"].column("sweep.constraints").to_pylist() == [None, "paper"]


def test_assemble_keeps_the_jobs_of_earlier_runs(tmp_path):
    """Results accumulate: parts of jobs outside this run's matrix stay in the tables, with their own
    swept values; this run's jobs set the sweep columns."""
    jobs = [fake.make_job(i) for i in range(3)]
    _write_jobs(tmp_path, jobs)
    t = store.assemble(tmp_path, jobs[:2])
    assert t["jobs"].column("job_id").to_pylist() == ["job000", "job001", "job002"]
    assert set(t["metrics"].column("job_id").to_pylist()) == {"job000", "job001", "job002"}
    assert t["jobs"].column("sweep.road.speed").to_pylist() == [20.0, 21.0, 22.0]
    assert store.assemble(tmp_path)["jobs"].num_rows == 3


def test_assemble_keeps_table_rows_without_parts(tmp_path):
    """Tables checked out or copied without their parts keep their jobs when new jobs are added."""
    jobs = [fake.make_job(i) for i in range(3)]
    _write_jobs(tmp_path, jobs[:2])
    before = store.assemble(tmp_path, jobs[:2])
    for p in (tmp_path / "parts").iterdir():
        p.unlink()
    _write_jobs(tmp_path, jobs[2:])
    after = store.assemble(tmp_path, jobs[2:])
    assert after["jobs"].column("job_id").to_pylist() == ["job000", "job001", "job002"]
    for name in store.TABLES:
        old = before[name].to_pylist()
        assert [r for r in after[name].to_pylist() if r["job_id"] != "job002"] == old, name
    # a part of a job replaces its row
    _write_jobs(tmp_path, jobs[:1])
    again = store.assemble(tmp_path, jobs[:1])
    assert again["jobs"].column("job_id").to_pylist() == ["job000", "job001", "job002"]
    assert again["metrics"].to_pylist() == after["metrics"].to_pylist()


def test_assemble_warns_when_jobs_of_two_physics_versions_mix(tmp_path):
    jobs = [fake.make_job(i) for i in range(2)]
    _write_jobs(tmp_path, jobs)
    path = store.part_path(tmp_path, "job001")
    part = json.loads(path.read_text())
    part["provenance"]["physics_version"] = "0-old"
    path.write_text(json.dumps(part))
    with pytest.warns(store.MixedPhysicsWarning, match="1 of version 0-old"):
        t = store.assemble(tmp_path, jobs[:1])
    assert t["jobs"].column("job_id").to_pylist() == ["job000", "job001"]  # kept, not dropped


def test_normalise_result_coerces_and_rejects():
    job = fake.make_job(0)
    raw = fake.deterministic_job(job)
    raw["job"].update(seed=np.int64(7), objective=np.float64(0.5), feasible=np.bool_(True))
    raw["job"]["started"] = "2024-05-01T12:00:00Z"
    raw["history"][0]["iteration"] = 3.0
    raw["parameters"][0]["extra_key"] = 1
    out = store.normalise_result(job, raw)
    assert type(out["job"]["seed"]) is int and type(out["job"]["feasible"]) is bool
    assert out["job"]["started"] == "2024-05-01T12:00:00.000000+00:00"
    assert out["history"][0]["iteration"] == 3
    json.dumps(out)  # plain JSON-able
    for table, key, bad in [
        ("metrics", "value", "1.0"),
        ("history", "iteration", 1.5),
        ("job", "feasible", 1),
        ("job", "status", "running"),
        ("job", "job_id", "someone_else"),
    ]:
        broken = fake.deterministic_job(job)
        target = broken["job"] if table == "job" else broken[table][0]
        target[key] = bad
        with pytest.raises(ValueError, match=key):
            store.normalise_result(job, broken)
    with pytest.raises(ValueError, match="expected a dict"):
        store.normalise_result(job, [1, 2])


def test_unknown_result_keys_warn_but_stay_in_part(tmp_path):
    job = fake.make_job(0)
    part = store.make_part(job, execute(FN, job))
    part["metrics"][0]["surprise"] = 1.0
    store.write_part(tmp_path, part)
    with pytest.warns(UserWarning, match="surprise"):
        t = store.assemble(tmp_path)
    assert "surprise" not in t["metrics"].column_names


@pytest.mark.parametrize("bad", ["../x", ".hidden", "a/b", "", "x" * 201, 5])
def test_job_id_must_be_a_file_name(bad):
    with pytest.raises(ValueError, match="job_id"):
        store.check_job_id(bad)


def test_schema_markdown_lists_every_column():
    text = store.schema_markdown()
    for table, cols in store.SCHEMA.items():
        assert f"`{table}.parquet`" in text
        for c in cols:
            assert f"| `{c.name}` | {c.type} | {c.unit} |" in text
