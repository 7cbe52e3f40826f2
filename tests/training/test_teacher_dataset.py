"""Privileged teacher and expert dataset: flight quality, format, manifest, corruption, resume."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from plant.episode import run_episode, spec_from_seed
from training.collect import CollectConfig, collect
from training.dataset import DatasetError, load_dataset
from training.teacher import LqrTeacher, TeacherConfig, TeacherController, discrete_lqr
from workflows.controllers import FcsController


def test_discrete_lqr_stabilizes_double_integrator():
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    K = discrete_lqr(A, B, np.eye(2), np.eye(1), 0.1)
    Ad = np.array([[1.0, 0.1], [0.0, 1.0]])
    Bd = np.array([[0.005], [0.1]])
    assert np.max(np.abs(np.linalg.eigvals(Ad - Bd @ K))) < 1.0


@pytest.mark.parametrize("scenario", ["nominal", "damaged_wing", "jammed_rudder"])
def test_teacher_flies_and_beats_fcs(scenario):
    spec = spec_from_seed(scenario, 1, steps=400)
    t = run_episode(spec, TeacherController())
    f = run_episode(spec, FcsController())
    assert not t.crashed, t.crash_reason
    assert t.ret > f.ret


def test_anchored_teacher_has_no_memory_and_flies():
    """With anchored shaping and no integral action the label is a function of the state, the
    set-points, the parameters and the design point alone: the same after any history."""
    from plant.env import EnvConfig, FtUavEnv
    from plant.schedule import Setpoints

    cfg = TeacherConfig(shaping="anchored", integral=False)
    env = FtUavEnv(EnvConfig(episode_steps=50, randomize=False))
    try:
        _, info = env.reset(seed=3)
        fresh, used = LqrTeacher(cfg), LqrTeacher(cfg)
        fresh.reset(env.trim_point, env.params)
        used.reset(env.trim_point, env.params)
        sp = info["setpoints"]
        far = Setpoints(sp.h_ft + 900.0, sp.psi_rad + 1.0, sp.vt_fps)
        for _ in range(30):  # a history of other set-points and steps
            used.act(info["state"], far, env.params)
            _, _, _, _, info = env.step(used.act(info["state"], far, env.params))
        st = info["state"]
        assert used.debug.redesigns == fresh.debug.redesigns  # same design point (the gain schedule)
        np.testing.assert_array_equal(used.act(st, far, env.params), fresh.act(st, far, env.params))
        ramp = LqrTeacher(TeacherConfig())
        ramp.reset(env.trim_point, env.params)
        assert not np.allclose(ramp.act(info["state"], far, env.params), fresh.act(info["state"], far, env.params))
    finally:
        env.close()
    r = run_episode(spec_from_seed("nominal", 1, steps=400), TeacherController(cfg))
    assert not r.crashed, r.crash_reason


def test_anchored_preset_flies_the_case_a_long_lead_crashed():
    """jammed_rudder seed 2 with an 84 deg turn at 20 s: with 5 s of lead the anchored teacher pulled
    -3 g at 20.5 s; the preset's 3 s lead flies it."""
    from workflows.controllers import make_builtin

    ctl = make_builtin("teacher_anchored")
    assert ctl.name == "teacher_anchored"
    r = run_episode(spec_from_seed("jammed_rudder", 2, steps=300, fault_time_s=10.0, setpoint_time_s=20.0), ctl)
    assert not r.crashed, r.crash_reason


def test_collection_config_names_its_teacher(tmp_path):
    from training.collect import DaggerConfig
    from training.teacher import TEACHER_PRESETS

    with pytest.raises(DatasetError, match="teacher: teacher 'pid' is not one of ramp, anchored"):
        CollectConfig(teacher="pid")
    # a field added later does not change the identity of datasets collected before it existed
    assert CollectConfig(episodes=600, episode_steps=1000, seed=0).config_sha256() == (
        "8404f85a45143e089c105e5f45ffe5208a3ead7942a789fe4ff8c6351c8c8d7f")
    assert CollectConfig(teacher="anchored").config_sha256() != CollectConfig().config_sha256()
    assert DaggerConfig(teacher="anchored").config_sha256() != DaggerConfig().config_sha256()
    assert CollectConfig(airframe_sparse=0.5).config_sha256() != CollectConfig().config_sha256()
    with pytest.raises(DatasetError, match="design \\+ sparse"):
        CollectConfig(airframe_design=0.5, airframe_sparse=0.6)
    cols = {}
    for name in ("ramp", "anchored"):
        folder = tmp_path / name
        collect(CollectConfig(episodes=1, episode_steps=30, episodes_per_shard=1, seed=7, teacher=name), folder,
                workers=1, progress=False)
        m = json.loads((folder / "manifest.json").read_text())
        assert m["config"]["teacher"] == name
        assert m["teacher_config"]["shaping"] == TEACHER_PRESETS[name].shaping
        cols[name] = load_dataset(folder)
    # same episode (seed): same start, other labels
    np.testing.assert_array_equal(cols["ramp"].inputs[0], cols["anchored"].inputs[0])
    assert not np.allclose(cols["ramp"].labels, cols["anchored"].labels)


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ds") / "tiny"
    cfg = CollectConfig(episodes=3, episode_steps=60, episodes_per_shard=2, seed=5)
    collect(cfg, folder, workers=1, progress=False)
    return folder, cfg


def test_dataset_roundtrip_and_manifest(tiny_dataset):
    folder, cfg = tiny_dataset
    ds = load_dataset(folder)
    m = json.loads((folder / "manifest.json").read_text())
    assert ds.n_episodes == 3 and ds.n_steps == m["n_steps"] <= 180
    assert m["config"]["seed"] == 5 and len(m["shards"]) == 2 and all(len(s["sha256"]) == 64 for s in m["shards"])
    assert ds.inputs.shape == (ds.n_steps, 19) and ds.labels.shape == (ds.n_steps, 4)
    assert np.all(ds.labels[:, 3] >= 0) and np.all(np.abs(ds.labels[:, :3]) <= 1)
    assert np.all(ds.rewards <= 0) and np.all(ds.rewards >= -1)


def test_collection_is_reproducible_and_resumes(tiny_dataset, tmp_path):
    folder, cfg = tiny_dataset
    other = tmp_path / "again"
    collect(cfg, other, workers=1, progress=False)
    a = json.loads((folder / "manifest.json").read_text())
    b = json.loads((other / "manifest.json").read_text())
    assert a["dataset_sha256"] == b["dataset_sha256"]
    # interrupted run: drop the last shard from the manifest; the rerun collects only it
    m = json.loads((other / "manifest.json").read_text())
    kept = other / m["shards"][0]["file"]
    mtime = kept.stat().st_mtime_ns
    m["shards"] = m["shards"][:1]
    (other / "manifest.json").write_text(json.dumps(m))
    collect(cfg, other, workers=1, progress=False)
    assert kept.stat().st_mtime_ns == mtime
    assert json.loads((other / "manifest.json").read_text())["dataset_sha256"] == a["dataset_sha256"]
    with pytest.raises(DatasetError, match="another configuration"):
        collect(CollectConfig(episodes=4, episode_steps=60, episodes_per_shard=2, seed=5), other, workers=1,
                progress=False)


def test_content_hash_names_the_values_not_the_parquet_writer(tiny_dataset, tmp_path):
    """A shard's content_sha256 is its columns' values: the same for the file written again by another
    writer setting (whose bytes, and so its sha256, differ), different when one value changes; the
    manifest's dataset_content_sha256 combines the shards' and is recorded beside the machine."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from training.dataset import dataset_content_hash, shard_content_sha256, table_content_sha256
    from training.provenance import sha256_file

    folder, _ = tiny_dataset
    m = json.loads((folder / "manifest.json").read_text())
    assert m["dataset_content_sha256"] == dataset_content_hash(m) and len(m["dataset_content_sha256"]) == 64
    assert m["machine"]["cpu"] and m["machine"]["packages"]["pyarrow"] == pa.__version__
    first = folder / m["shards"][0]["file"]
    assert shard_content_sha256(first) == m["shards"][0]["content_sha256"]
    table = pq.read_table(first)
    other = tmp_path / "snappy.parquet"
    pq.write_table(table, other, compression="snappy", row_group_size=7)
    assert sha256_file(other) != sha256_file(first)
    assert shard_content_sha256(other) == m["shards"][0]["content_sha256"]
    reward = table.column("reward").to_numpy().copy()
    reward[3] = np.nextafter(reward[3], np.float32(0.0))
    changed = table.set_column(table.schema.get_field_index("reward"), "reward", pa.array(reward, type=pa.float32()))
    assert table_content_sha256(changed) != m["shards"][0]["content_sha256"]
    # a shard without a content hash (written before they were recorded): the dataset has none
    m["shards"][1].pop("content_sha256")
    assert dataset_content_hash(m) is None


def test_corrupt_shard_and_manifest_are_refused(tiny_dataset, tmp_path):
    folder, _ = tiny_dataset
    bad = tmp_path / "bad"
    shutil.copytree(folder, bad)
    shard = sorted(bad.glob("shard-*.parquet"))[0]
    data = bytearray(shard.read_bytes())
    data[len(data) // 2] ^= 0xFF
    shard.write_bytes(bytes(data))
    with pytest.raises(DatasetError, match="sha256"):
        load_dataset(bad)
    (bad / "manifest.json").write_text("{not json")
    with pytest.raises(DatasetError, match="corrupt manifest"):
        load_dataset(bad)
    with pytest.raises(DatasetError, match="no manifest"):
        load_dataset(tmp_path / "nothing")


def test_code_state_ignores_what_pipelines_write(tmp_path):
    import subprocess

    from training.provenance import code_state

    git = lambda *a: subprocess.run(["git", "-C", str(tmp_path), "-c", "user.name=t", "-c", "user.email=t@t", *a],  # noqa: E731
                                    check=True, capture_output=True, text=True).stdout.strip()
    (tmp_path / "artifacts").mkdir()
    (tmp_path / "artifacts" / "dt.fmu").write_text("old")
    (tmp_path / "code.py").write_text("x = 1\n")
    git("init", "-q")
    git("add", ".")
    git("commit", "-qm", "c")
    assert code_state(tmp_path) == {"commit": git("rev-parse", "HEAD"), "dirty": False}
    (tmp_path / "artifacts" / "dt.fmu").write_text("new")  # a pipeline has just exported
    assert code_state(tmp_path)["dirty"] is False
    (tmp_path / "code.py").write_text("x = 2\n")
    assert code_state(tmp_path)["dirty"] is True
    assert code_state(tmp_path / "nowhere") == {"commit": None, "dirty": None}


def test_shards_written_before_newer_plant_parameters_still_load(tiny_dataset, tmp_path):
    """A shard without the privileged columns of parameters added to the plant later (the engine and
    actuator faults) loads beside today's shards; a shard without a column the loader needs, or
    with a column of the wrong type, is refused by name."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from training.dataset import JAM_COLS, PRIV_COLS
    from training.provenance import sha256_file

    folder, _ = tiny_dataset
    old = tmp_path / "old"
    shutil.copytree(folder, old)
    m = json.loads((old / "manifest.json").read_text())
    first = old / m["shards"][0]["file"]
    later = [c for c in PRIV_COLS if c.endswith((".rate_scale", ".float", ".runaway_norm")) or c.startswith("priv.engine")]
    assert later and not set(later) & set(JAM_COLS)

    def rewrite(table: pa.Table) -> None:
        pq.write_table(table, first)
        m["shards"][0]["sha256"] = sha256_file(first)
        (old / "manifest.json").write_text(json.dumps(m))

    t = pq.read_table(first)
    rewrite(t.drop_columns(later))
    ds, today = load_dataset(old), load_dataset(folder)
    np.testing.assert_array_equal(ds.inputs, today.inputs)
    np.testing.assert_array_equal(ds.jammed_channels, today.jammed_channels)
    rewrite(t.drop_columns(["in.h_ft"]))
    with pytest.raises(DatasetError, match="no column 'in.h_ft'"):
        load_dataset(old)
    rewrite(t.drop_columns([JAM_COLS[0]]))
    with pytest.raises(DatasetError, match=f"no column '{JAM_COLS[0]}'"):
        load_dataset(old)
    rewrite(t.set_column(t.schema.get_field_index("reward"), "reward", t.column("reward").cast(pa.float64())))
    with pytest.raises(DatasetError, match="column 'reward' is double"):
        load_dataset(old)
