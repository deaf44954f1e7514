"""The one rule of communication events (bodyguards.agent.contacts)."""

import pytest

from bodyguards.agent.contacts import CONTACT, MEETING, RETURN, ContactClock, event_kind, return_rule


def test_a_contact_is_new_only_after_the_gap():
    clock = ContactClock(gap=10.0)
    pair = ("robot_0", "robot_1")
    assert clock.contact(pair, 0.0)
    assert not clock.contact(pair, 5.0)
    assert not clock.contact(pair, 15.0)  # 10 s since the last contact at 5 s: not more than the gap
    assert clock.contact(pair, 25.5)
    assert clock.contact(("operator", "robot_0"), 26.0)  # each pair on its own


def test_the_kind_says_whether_the_operator_is_in_it():
    assert event_kind(("robot_0", "operator")) == RETURN
    assert event_kind(("robot_2", "robot_0")) == MEETING


def test_a_negative_gap_is_refused():
    with pytest.raises(ValueError, match="event_gap"):
        ContactClock(gap=-1.0)


def test_a_return_events_rule_is_the_strategys_only_while_the_robot_comes_back():
    memory = {"return_rule": "optimisation"}
    assert return_rule("return", memory) == "optimisation"
    assert return_rule("wait", memory) == "optimisation"  # waiting at the meeting point for the operator
    assert return_rule("explore", memory) == CONTACT  # it came by while exploring
    assert return_rule("return", {}) == CONTACT
