"""Following a plan with a navigation stack (bodyguards.agent.following)."""

from __future__ import annotations

import pytest

from bodyguards.agent.following import StandingWatch, corners, next_goal, remaining

STRAIGHT = [(float(x), 0.5) for x in range(1, 6)]


@pytest.mark.parametrize("position, left", [
    ((0.2, 0.5), 5),   # before the start: all of it
    ((1.0, 0.5), 4),   # on the first waypoint
    ((2.4, 0.55), 3),  # on the leg 2 -> 3
    ((5.0, 0.5), 0),   # at the end
])
def test_remaining_drops_what_is_behind(position, left):
    assert len(remaining(STRAIGHT, position, tolerance=0.05, window=10.0)) == left


def test_remaining_looks_only_a_window_ahead():
    # An agent trimmed at every step is never far along; a leg far ahead that passes close
    # by is not where it is.
    assert len(remaining(STRAIGHT, (5.0, 0.5), tolerance=0.05, window=2.0)) == 2


def test_remaining_keeps_a_path_that_comes_back_past_the_agent():
    out_and_back = [(1.0, 0.0), (2.0, 0.0), (3.0, 0.0), (4.0, 0.0), (4.0, 1.0), (1.0, 1.0), (1.0, 0.2)]
    here = (1.05, 0.15)  # nearer the last leg than the first
    assert remaining(out_and_back, here, tolerance=0.05, window=1.5)[0] == (2.0, 0.0)
    assert remaining(out_and_back, here, tolerance=0.05, window=100.0) == ((1.0, 0.2),)


def test_corners_collapse_a_staircase_and_keep_real_turns():
    stairs = [(0.0, 0.0), (1.0, 0.0), (2.0, 1.0), (3.0, 1.0), (4.0, 2.0), (5.0, 2.0), (5.0, 6.0)]
    keep = corners(stairs, tolerance=0.5)
    assert keep[0] == 0 and keep[-1] == len(stairs) - 1
    assert 5 in keep  # the turn north
    assert len(keep) < len(stairs) - 2


def test_next_goal_keeps_the_current_one_until_close_then_moves_on():
    path = [(2.0, 0.0), (4.0, 0.0), (4.0, 4.0)]
    first = next_goal((0.0, 0.0), path, None, tolerance=0.1, lookahead=1.0)
    assert first == (4.0, 0.0)  # (2, 0) lies on the straight leg
    assert next_goal((2.5, 0.0), path[1:], first, 0.1, 1.0) == first
    assert next_goal((3.5, 0.0), path[1:], first, 0.1, 1.0) == (4.0, 4.0)
    assert next_goal((3.9, 3.5), [(4.0, 4.0)], (4.0, 4.0), 0.1, 1.0) == (4.0, 4.0)
    assert next_goal((4.0, 4.0), [], (4.0, 4.0), 0.1, 1.0) is None


def test_a_walker_standing_on_a_path_that_walks_is_sent_it_again_once_per_period():
    watch = StandingWatch(after=5.0)
    assert not watch.due(0.0, (1.0, 1.0), walking=True)  # its spot, from now
    assert not watch.due(4.5, (1.0, 1.02), walking=True)  # 2 cm: still standing, not yet 5 s
    assert watch.due(5.0, (1.0, 1.0), walking=True)  # 5 s on the spot: send the path again
    assert not watch.due(9.0, (1.0, 1.0), walking=True)  # once per period
    assert watch.due(10.0, (1.0, 1.0), walking=True)
    assert not watch.due(11.0, (1.5, 1.0), walking=True)  # it walks: a new spot
    assert not watch.due(17.0, (1.5, 1.0), walking=False)  # waiting, no path to walk: nothing to send
    assert not watch.due(23.0, (1.5, 1.0), walking=True)  # walking again: 5 s from now
    assert watch.due(28.0, (1.5, 1.0), walking=True)
    with pytest.raises(ValueError, match="after"):
        StandingWatch(after=0.0)
