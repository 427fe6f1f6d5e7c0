"""A graph without the recorder (what `nmloop bench` times as `graph_unrecorded`)."""
from __future__ import annotations

from conftest import next_domain_id

from neuromuscular_bringup.graph import GraphRun
from neuromuscular_bringup.scenarios import PLANT, lockstep_participants, load_scenario


def test_a_plant_alone_and_unrecorded_waits_for_nobody():
    s = load_scenario("arm-passive", None, [])
    assert lockstep_participants(s, with_recorder=False) == [""]
    assert lockstep_participants(s)[0].startswith("bag_recorder:")


def test_a_plant_alone_and_unrecorded_runs_to_its_end(tmp_path):
    s = load_scenario("arm-passive", None, [f"{PLANT}.duration=0.02"])
    GraphRun(s, tmp_path / "run", domain_id=next_domain_id(), record=False).run()
