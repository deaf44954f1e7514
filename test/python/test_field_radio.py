"""The test bed's radio (bodyguards.field.radio): eq:com on the ground truth as nftables rules per host."""

import pytest

from bodyguards.field.radio import NftRadio, blocked_pairs, ruleset
from conftest import ascii_grid

# A hall with a wall across it, open at the top: 10 x 5 cells of 1 m.
HALL = ascii_grid(["##########",
                   "#........#",
                   "#...#....#",
                   "#...#....#",
                   "##########"])
ADDRESSES = {"operator": "10.0.0.1", "robot_0": "10.0.0.2", "robot_1": "10.0.0.3"}


def test_pairs_out_of_range_or_sight_are_blocked():
    positions = {"operator": (1.5, 2.5), "robot_0": (2.5, 2.5), "robot_1": (6.5, 2.5)}
    # robot_1 is behind the wall from both; the other two are 1 m apart.
    behind = {frozenset(("operator", "robot_1")), frozenset(("robot_0", "robot_1"))}
    assert blocked_pairs(HALL, positions, 5.0) == behind
    assert blocked_pairs(HALL, positions, 0.5) == {frozenset(p) for p in (("operator", "robot_0"),
                                                                           ("operator", "robot_1"),
                                                                           ("robot_0", "robot_1"))}


def test_a_host_drops_what_arrives_from_blocked_peers_and_loses_a_share_of_the_rest():
    blocked = {frozenset(("operator", "robot_1"))}
    script = ruleset("operator", ADDRESSES, blocked, 0.2)
    assert "hook input" in script and "ip saddr 10.0.0.3 drop" in script  # dropped as it arrives, as over a radio
    assert "ip saddr 10.0.0.2 numgen random mod 100 < 20 drop" in script
    assert "10.0.0.1" not in script  # never itself
    assert "drop" not in ruleset("robot_0", ADDRESSES, blocked, 0.0)
    with pytest.raises(ValueError, match="loss"):
        ruleset("operator", ADDRESSES, blocked, 1.0)


def test_rules_change_only_when_the_links_do():
    applied = []
    radio = NftRadio({n: (f"ns_{n}", a) for n, a in ADDRESSES.items()}, HALL, 5.0,
                     apply=lambda ns, script: applied.append(ns))
    near = {"operator": (1.5, 2.5), "robot_0": (2.5, 2.5), "robot_1": (3.0, 1.5)}
    assert radio.update(near) and len(applied) == 3
    assert not radio.update({**near, "robot_0": (2.6, 2.5)})  # moved, same links
    assert radio.update({**near, "robot_1": (6.5, 2.5)}) and len(applied) == 6
    assert radio.links()[frozenset(("operator", "robot_1"))] is False
    assert radio.changes == 2
