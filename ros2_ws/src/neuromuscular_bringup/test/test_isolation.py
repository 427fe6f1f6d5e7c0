"""Domains held per run (the domain_coordinator port scheme) and the run record."""
from __future__ import annotations

import json
import os

import pytest

from neuromuscular_bringup.isolation import (AUTO_DOMAINS, PORT_BASE, DomainInUse, RunInfo,
                                             explicit_domain, holder_of, parameters_digest,
                                             reserve_domain)
from neuromuscular_common.errors import BadInput

#: explicit domains these tests hold (outside the auto range, away from the graph tests')
DOMAIN = 211


def test_a_run_without_a_domain_gets_one_of_its_own(monkeypatch):
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    with reserve_domain() as a, reserve_domain() as b:
        assert a.domain_id in AUTO_DOMAINS and b.domain_id in AUTO_DOMAINS
        assert a.domain_id != b.domain_id
        assert not a.explicit


def test_a_second_run_on_an_explicit_domain_is_refused_naming_the_first(monkeypatch, tmp_path):
    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    info = RunInfo("forearm_case1-1-00000000", "forearm", "1", "forearm", "sha256:0", "v",
                   DOMAIN, str(tmp_path), os.getpid(), "now")
    with reserve_domain(DOMAIN) as held:
        held.publish(info)
        with pytest.raises(DomainInUse) as err:
            reserve_domain(DOMAIN)
        text = str(err.value)
        assert f"ROS domain {DOMAIN}" in text and "forearm_case1-1-00000000" in text
        assert str(tmp_path) in text
    with reserve_domain(DOMAIN):          # released: free again
        pass


def test_ros_domain_id_in_the_environment_is_an_explicit_domain(monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", str(DOMAIN))
    assert explicit_domain(None) == DOMAIN
    assert explicit_domain(5) == 5             # --domain-id wins
    with reserve_domain() as lease:
        assert lease.domain_id == DOMAIN and lease.explicit
    monkeypatch.setenv("ROS_DOMAIN_ID", "x")
    with pytest.raises(BadInput, match="ROS_DOMAIN_ID = 'x'"):
        explicit_domain(None)
    with pytest.raises(BadInput, match="0-232"):
        explicit_domain(300)


def test_a_domain_held_the_domain_coordinator_way_is_named_so(monkeypatch):
    import socket

    monkeypatch.delenv("ROS_DOMAIN_ID", raising=False)
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.bind(("127.0.0.1", PORT_BASE + DOMAIN + 1))
    try:
        assert "domain_coordinator" in holder_of(DOMAIN + 1, wait_s=0.0)
        with pytest.raises(DomainInUse, match=f"ROS domain {DOMAIN + 1} is in use"):
            reserve_domain(DOMAIN + 1)
    finally:
        s.close()


def test_the_run_record_round_trips_and_its_digest_is_that_of_the_parameters():
    a = parameters_digest({"arm_dynamics": {"step_size": 0.005, "body": "forearm"}})
    b = parameters_digest({"arm_dynamics": {"body": "forearm", "step_size": 0.005}})
    c = parameters_digest({"arm_dynamics": {"body": "forearm", "step_size": 0.001}})
    assert a == b != c and a.startswith("sha256:")
    info = RunInfo("r-1-2", "forearm", "1", "forearm", a, "v1", 17, "/o", 12, "t")
    assert RunInfo.from_json(info.to_json()) == info
    assert json.loads(info.to_json())["domain_id"] == 17
