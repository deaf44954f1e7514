"""sim_node's lockstep (bodyguards.graph.lockstep): the clock waits for agents that lag, not for silent ones."""

import pytest

from bodyguards.graph.lockstep import AgentTicks, LockstepConfig, wait_until_up, waiting_for

CONFIG = LockstepConfig(lockstep_lead=1.0, lockstep_wait=2.0)


def test_an_agent_more_than_the_lead_behind_holds_the_clock():
    ticks = {"operator": (10.0, 100.0), "robot_0": (8.5, 100.0), "robot_1": (9.0, 100.0)}
    assert waiting_for(ticks, 10.0, 100.5, CONFIG) == ["robot_0"]  # 1.5 s behind; robot_1 exactly at the lead
    assert waiting_for(ticks, 10.5, 100.5, CONFIG) == ["robot_0", "robot_1"]


def test_an_agent_silent_for_the_wait_is_not_waited_for():
    ticks = {"robot_0": (3.0, 100.0)}
    assert waiting_for(ticks, 10.0, 101.9, CONFIG) == ["robot_0"]
    assert waiting_for(ticks, 10.0, 102.0, CONFIG) == []  # a node that died, or hangs, does not stop the clock


def test_agents_never_heard_are_not_waited_for_and_lockstep_can_be_off():
    assert waiting_for({}, 10.0, 0.0, CONFIG) == []
    assert waiting_for({"robot_0": (0.0, 0.0)}, 10.0, 0.0, LockstepConfig(lockstep=False)) == []


def test_the_lead_and_wait_must_be_positive():
    with pytest.raises(ValueError, match="lockstep_lead"):
        LockstepConfig(lockstep_lead=0.0)
    with pytest.raises(ValueError, match="lockstep_wait"):
        LockstepConfig(lockstep_wait=-1.0)


def test_agent_ticks_keep_each_agents_latest_tick():
    ticks = AgentTicks(CONFIG)
    ticks.heard("robot_0", 5.0, 100.0)
    ticks.heard("robot_0", 4.5, 100.1)  # a late message never moves an agent back
    ticks.heard("operator", 6.0, 100.1)
    assert ticks.waiting(6.5, 100.2) == ["robot_0"]
    assert ticks.waiting(6.0, 100.2) == []


def test_by_default_the_clock_steps_on_from_a_time_only_once_every_agent_has_finished_its_tick_there():
    # Agents tick every 0.5 s of ROS time; a lead of a whole tick let them act a step late, which
    # at rate:=10 was most of what ROS added to the graph's reach times (docs/ros.md: parity).
    default = LockstepConfig()
    ticks = {"operator": (10.0, 100.0), "robot_0": (9.5, 100.0)}
    assert waiting_for(ticks, 10.0, 100.1, default) == ["robot_0"]  # one tick behind holds the clock
    ticks["robot_0"] = (10.0 - 1e-9, 100.1)  # its tick at 10 s, as a ROS stamp rounds it
    assert waiting_for(ticks, 10.0, 100.1, default) == []


class _Sub:
    """A tick subscription that connects at wall time ``at``."""

    def __init__(self, clock, at):
        self.clock, self.at = clock, at

    def get_num_connections(self):
        return int(self.clock() >= self.at)


def _fake_clock():
    now = [100.0]
    return (lambda: now[0]), (lambda dt: now.__setitem__(0, now[0] + dt))


def test_the_first_step_waits_for_a_node_that_comes_up_late_and_names_one_that_never_does():
    # A cave launch stood 627 s: operator_node came up ten mission seconds after the robots,
    # dropped their first packets, and heard nobody until a robot ran out of frontiers.
    clock, sleep = _fake_clock()
    subs = {"robot_0": _Sub(clock, 0.0), "operator": _Sub(clock, 101.5)}
    assert wait_until_up(subs, LockstepConfig(), clock, sleep) == []
    assert 101.5 <= clock() < 101.6  # it went on as soon as the operator was up
    subs["robot_1"] = _Sub(clock, 1e9)
    start = clock()
    assert wait_until_up(subs, LockstepConfig(lockstep_start=3.0), clock, sleep) == ["robot_1"]
    assert 3.0 <= clock() - start < 3.1
    assert wait_until_up(subs, LockstepConfig(lockstep=False), clock, sleep) == []
