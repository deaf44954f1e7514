# comm_relay: the comm-relay filter (README: comm_relay).
link_period: 0.5        # [s] link states, events and link markers are published this often
# event_gap: agent/schedule.py EVENT_GAP_S (10 s) unless set here
quality_threshold: 0.0  # hardware: a link holds while its quality reading is above this (eq:com's c)
link_timeout: 2.0       # [s] hardware: readings older than this do not count
startup_timeout: 60.0   # [s wall] sim: waiting for the mission briefing
world_frame: world
frame_pattern: "{name}/map"
base_pattern: "{name}/base_link"
outbox: "/{name}/packets_out"
inbox: "/{name}/packets_in"
