"""An episode's MCAP file, read back by a reader nobody here wrote (the `mcap` package from
PyPI): every message decodes, validates against its channel's schema (Foxglove's published ones
for the scene, the pose and the lidar), and the poses are the trace to the bit."""

import json
import subprocess

import jsonschema
import numpy as np
import pytest
from mcap.reader import make_reader

import potential_fields as pf
from conftest import ROOT

SCHEMAS = ROOT / "crates" / "reports" / "src" / "mcap" / "schemas"


def read(path):
    """Every message, by topic: (schema name, schema text, log time, decoded message)."""
    topics = {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            assert channel.message_encoding == "json"
            assert schema.encoding == "jsonschema"
            decoded = json.loads(message.data)
            topics.setdefault(channel.topic, []).append((schema.name, schema.data.decode(), message.log_time, decoded))
    return topics


def check_schemas(topics):
    """Each message validates against its channel's schema; Foxglove's are the published files."""
    validators = {}
    for messages in topics.values():
        for name, text, _, decoded in messages:
            if name not in validators:
                schema = json.loads(text)
                jsonschema.Draft7Validator.check_schema(schema)
                if name.startswith("foxglove."):
                    published = (SCHEMAS / f"{name.removeprefix('foxglove.')}.json").read_text()
                    assert text == published, name
                validators[name] = jsonschema.Draft7Validator(schema)
            errors = list(validators[name].iter_errors(decoded))
            assert not errors, f"{name}: {errors[0].message}"
    return set(validators)


def poses(topics, run):
    xy = [(m["pose"]["position"]["x"], m["pose"]["position"]["y"]) for _, _, _, m in topics[f"/{run}/pose"]]
    return np.array(xy)


def test_an_episode_among_moving_obstacles_reads_back_whole(tmp_path):
    episode = pf.run(ROOT / "bench-scenarios" / "mfile_move1_diag_headon.json", "mouton")
    other = pf.run(ROOT / "bench-scenarios" / "mfile_move1_diag_headon.json", "wilschut/as-printed")
    path = episode.to_mcap(tmp_path / "e.mcap", other)
    topics = read(path)
    names = check_schemas(topics)
    assert {"foxglove.SceneUpdate", "foxglove.PoseInFrame", "potential_fields.Command"} <= names
    steps = len(episode.trace["x"])
    for run, e in [("mouton", episode), ("wilschut_as-printed", other)]:
        n = len(e.trace["x"])
        for topic in ["scene", "pose", "command", "flags"]:
            assert len(topics[f"/{run}/{topic}"]) == n, (run, topic)
        # Positions to the bit, and log times from the simulated clock.
        xy = poses(topics, run)
        assert np.array_equal(xy[:, 0].view(np.uint64), e.trace["x"].view(np.uint64))
        assert np.array_equal(xy[:, 1].view(np.uint64), e.trace["y"].view(np.uint64))
        times = [t for _, _, t, _ in topics[f"/{run}/pose"]]
        assert times == [round(t * 1e9) for t in e.trace["t"]]
        (metrics,) = topics[f"/{run}/metrics"]
        assert metrics[3]["metrics"]["steps"] == e.metrics["steps"]
        assert metrics[3]["metrics"]["reached"] == e.metrics["reached"]
        # The moving obstacle moves with the scene.
        scene = topics[f"/{run}/scene"]
        moving = [next(x for x in m["entities"] if x["id"] == f"{run}/obstacles") for _, _, _, m in scene]
        assert moving[0]["cylinders"][0]["pose"] != moving[-1]["cylinders"][0]["pose"]
    assert steps > 10
    assert "/mouton/lidar" not in topics


def test_a_lidar_episode_carries_its_scans_and_what_the_planner_perceived(tmp_path):
    s = json.loads((ROOT / "bench-scenarios" / "mfile_move1_diag_headon.json").read_text())
    s["sensing"] = {"lidar": {}}
    file = tmp_path / "lidar.json"
    file.write_text(json.dumps(s))
    episode = pf.run(file, "wilschut")
    topics = read(episode.to_mcap(tmp_path / "lidar.mcap"))
    check_schemas(topics)
    n = len(episode.trace["x"])
    (run,) = [t[1:-len("/pose")] for t in topics if t.endswith("/pose")]
    assert run.startswith("wilschut")
    scans = topics[f"/{run}/lidar"]
    assert len(scans) == n  # one scan a step: the planner runs every step here
    first = scans[0][3]
    assert len(first["ranges"]) == 720
    assert all(r == 0 or 0.1 <= r <= 30 for r in first["ranges"])
    assert first["end_angle"] > first["start_angle"]
    assert len(topics[f"/{run}/perceived"]) == n


def test_the_command_line_writes_the_same_file(tmp_path, compare):
    scenario = ROOT / "bench-scenarios" / "ch8_2_2_three_obstacles.json"
    out = tmp_path / "cli.mcap"
    subprocess.run([str(compare), "run", str(scenario), "--planner", "mouton", "--mcap", str(out)], check=True, capture_output=True)
    mine = pf.run(scenario, "mouton").to_mcap(tmp_path / "py.mcap")
    assert out.read_bytes() == mine.read_bytes()
    topics = read(out)
    flags = [set(m["flags"]) for _, _, _, m in topics["/mouton/flags"]]
    assert any(flags), "Mouton raises flags in the pocket"


def test_episodes_of_different_scenarios_are_refused(tmp_path):
    a = pf.run(ROOT / "bench-scenarios" / "ch8_1_one_obstacle.json", "mouton")
    b = pf.run(ROOT / "bench-scenarios" / "ch8_2_2_three_obstacles.json", "mouton")
    with pytest.raises(pf.InputError, match="different scenarios"):
        a.to_mcap(tmp_path / "x.mcap", b)
    assert not (tmp_path / "x.mcap").exists()
