"""Peers' sessions on the field link (bodyguards.field.sessions): restarts are new sessions,
an old session's frames played back are not."""

from bodyguards.field.sessions import NEW, REPLAY, SAME, Sessions


def test_a_restart_is_a_new_session_and_an_old_sessions_frame_played_back_is_a_replay():
    s = Sessions(silence=5.0)
    assert s.admit("robot_0", 1, 100.0, 0.0) == NEW and s.current("robot_0") == 1
    assert s.admit("robot_0", 1, 100.5, 0.5) == SAME
    assert s.admit("robot_0", 1, 100.2, 0.6) == SAME  # late by UDP: same session, still itself
    assert s.admit("robot_0", 2, 101.0, 1.0) == NEW  # its link restarted: its clock ran on
    assert s.admit("robot_0", 1, 100.5, 1.5) == REPLAY  # the old session's frame, played back
    assert s.current("robot_0") == 2  # ... changed nothing
    assert s.admit("robot_0", 2, 101.5, 2.0) == SAME


def test_a_rebooted_peer_whose_clock_starts_again_is_new_after_a_silence():
    s = Sessions(silence=5.0)
    s.admit("operator", 7, 5000.0, 0.0)
    assert s.admit("operator", 8, 3.0, 2.0) == REPLAY  # an earlier clock while it was still heard
    assert s.admit("operator", 8, 9.0, 8.0) == NEW  # silent for longer than 5 s: it rebooted
    assert s.admit("operator", 8, 9.5, 8.5) == SAME
