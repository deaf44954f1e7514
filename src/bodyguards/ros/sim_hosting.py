"""sim_node as one agent's platform on the test bed (``~agents``, ``~control_dir``, ``~start_wall``).

On the field test bed (``bodyguards testbed``, docs/field_link.md) every agent runs on its own
ROS master in its own network namespace, and its simulated platform (motion and sensing from
the world file, as its base and sensors would be) is a sim_node that hosts that agent alone:
only its topics, tf and ``move_base`` are on this master, and the other agents, which this
node never moves, stand unseen at their starts (a robot that does not move senses nothing,
so they cost nothing). The agents hear each other only through their field links over the
radio; what this platform tells the referee over the control channel
(:mod:`bodyguards.field.control`) is its agent's true position each step, and, for the
operator, the mission's end; the referee tells every platform the end.

All platforms of a mission keep one schedule: mission time 0 is the wall-clock instant
``~start_wall`` (the hosts' clocks agree, as robots' do under NTP), and each step is taken
when the wall clock says so, catching up after a delay instead of drifting from the others.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Collection, Optional, Sequence

import rospy

from bodyguards.agent.names import OPERATOR
from bodyguards.field import control
from bodyguards.ros import params


def hosting_of(p, robots: Sequence[str]) -> Hosting:
    """The hosting of a sim_node with parameters ``p`` (``SimNodeParams``) and robots ``robots``.

    Raises:
        ParamError: naming the parameter.
    """
    if p.platform == "stage" and p.agents:
        raise params.ParamError("~agents: the stage platform hosts the whole mission")
    try:
        return Hosting(p.agents, [*robots, OPERATOR], p.control_dir, p.start_wall)
    except ValueError as err:
        raise params.ParamError(f"~{err}") from None


class Hosting:
    """Which agents this sim_node hosts, and its end of the control channel.

    Args:
        agents: the agents hosted here; empty: all (the whole mission on one master).
        everyone: every agent of the mission.
        control_dir: the control channel's directory; "" for none.
        start_wall: wall-clock time [s since the epoch] of mission time 0; 0 for "when the
            node starts".

    Raises:
        ValueError: an agent not of the mission, or the control socket cannot be bound.
    """

    def __init__(self, agents: Sequence[str], everyone: Collection[str], control_dir: str = "",
                 start_wall: float = 0.0):
        unknown = sorted(set(agents) - set(everyone))
        if unknown:
            raise ValueError(f"agents: {', '.join(unknown)} not of this mission ({', '.join(sorted(everyone))})")
        self.everyone = set(everyone)
        self.agents = set(agents) or set(everyone)
        self.start_wall = start_wall
        self.ended: Optional[str] = None  # the status the referee announced
        self.socket: Optional[control.ControlSocket] = None
        if control_dir:
            if len(self.agents) != 1:
                raise ValueError("control_dir: a platform on the control channel hosts exactly one agent (~agents)")
            try:
                self.socket = control.ControlSocket(Path(control_dir), next(iter(self.agents)))
            except control.ControlError as err:
                raise ValueError(f"control_dir: {err}") from None

    def restart(self, world, resume: Sequence[float]) -> None:
        """``~resume`` ``[t, x, y]``: this robot's platform starts again at mission time ``t`` [s]
        where its base had stopped, ``(x, y)`` [m, world] (``[]``: a start at the start).

        Raises:
            ParamError: not ``[]`` or three numbers, not one robot hosted, or not free space.
        """
        if not resume:
            return
        if len(resume) != 3 or len(self.agents) != 1:
            raise params.ParamError(f"~resume: expected [t, x, y] for the one agent hosted, got {list(resume)!r}")
        try:
            world.restart_at(next(iter(self.agents)), resume[0], (resume[1], resume[2]))
        except ValueError as err:
            raise params.ParamError(f"~resume: {err}") from None

    def hosts(self, name: str) -> bool:
        """True when agent ``name``'s platform is this node."""
        return name in self.agents

    @property
    def on_schedule(self) -> bool:
        """Steps follow the shared wall-clock schedule (``~start_wall`` given)."""
        return self.start_wall > 0

    def schedule_start(self) -> float:
        """The monotonic-clock time of mission time 0 (now, without ``~start_wall``)."""
        if not self.on_schedule:
            return time.monotonic()
        return time.monotonic() + (self.start_wall - time.time())

    def report(self, t: float, positions: dict) -> None:
        """Tells the referee where the hosted agents are (``name -> (x, y)`` [m, world]) at ``t``."""
        if self.socket is None:
            return
        for name in self.agents:
            x, y = positions[name]
            self.socket.send(control.REFEREE, control.Report("pose", name, t, (float(x), float(y))))

    def announce_end(self, t: float, status: str) -> None:
        """Tells the referee that the mission ended here (the operator's platform) with ``status``."""
        if self.socket is not None:
            name = next(iter(self.agents))
            self.socket.send(control.REFEREE, control.Report("end", name, t, status=status))

    def poll_end(self) -> Optional[str]:
        """The end the referee has announced (its status), if it has."""
        if self.socket is None or self.ended is not None:
            return self.ended
        reports, refused = self.socket.receive(self.everyone)
        for why in refused:
            rospy.logwarn("sim_node: control channel %s: refused a message: %s", self.socket.path, why)
        for report in reports:
            if report.kind == "end" and report.agent == control.REFEREE:
                self.ended = report.status
        return self.ended

    def close(self) -> None:
        """Closes the control socket."""
        if self.socket is not None:
            self.socket.close()
