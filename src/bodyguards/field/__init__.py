"""The field link without ROS: what carries packets between agents that each run their own ROS
master, over a real radio (docs/field_link.md).

``wire`` seals and opens frames (an HMAC per frame with the mission's key, a size bound before
anything is parsed, JSON headers: nothing remote ever runs code); ``quality`` measures a link
from its heartbeats; ``deltas`` sends a map as what the receiver does not have yet; ``link`` is
one agent's ZeroMQ endpoint that ties them together.
"""
