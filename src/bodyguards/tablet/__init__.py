"""The operator's tablet: a live web page over what the operator's runtime knows.

ROS-free: :mod:`~bodyguards.tablet.snapshot` turns the operator's knowledge into messages,
:mod:`~bodyguards.tablet.deltas` sends its map as compressed deltas, :mod:`~bodyguards.tablet.server`
serves the page (vendored in ``static/``) and a websocket, :mod:`~bodyguards.tablet.live` drives
the embedded simulator at a chosen pace while serving.
"""
