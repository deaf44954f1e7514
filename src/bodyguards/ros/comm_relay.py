"""comm_relay: the comm-relay filter, the only path for packets between agents (``eq:com``).

It delivers a packet from ``i`` to ``j`` only while ``eq:com`` holds: in simulation
(``mode: sim``) by range and line of sight on the ground-truth map, at the agents' true poses
from tf; on hardware (``mode: hardware``) by the latest link-quality reading against a
threshold. On delivery it moves the packet into the receiver's map frame (known initial
poses, frames related by a rigid transform from tf; the map warped with OpenCV, as
``multirobot_map_merge`` does with known poses), so the receiver merges it cell by cell.
Every delivery and drop is logged (rosout at debug level, ``comm/deliveries``, and a JSON-lines
file) and counted (``comm/counts``, latched running totals); link states and communication
events are published for the screen and the metrics.

It injects the radio's faults (:class:`bodyguards.graph.links.RelayFaults`): a robot named on
``/mission/failed_robots`` has a dead radio, and each delivery attempt is lost with
``~packet_loss`` (default: the mission's ``faults: packet_loss`` in simulation, none on
hardware), seeded by ``~seed``; a lost packet is attempted again every ``~link_period`` while
the link holds, until it gets through or the sender's next packet replaces it.
"""

from __future__ import annotations

import json
import math
import threading
import traceback
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Dict, List, Optional

import rospy
import tf2_ros
from visualization_msgs.msg import MarkerArray

from bodyguards import core
from bodyguards.agent.frames import GridGeometry
from bodyguards.agent.names import OPERATOR, is_agent, robot_name
from bodyguards.agent.packets import Packet, PacketError, transform_packet
from bodyguards.agent.schedule import EVENT_GAP_S
from bodyguards.graph.briefing import resolve_mission
from bodyguards.graph.limits import PacketLimits, RejectCounter
from bodyguards.graph.links import LOST, ContactTracker, Link, MeasuredLinks, RelayFaults, SimulatedLinks
from bodyguards.msg import CommEvent, FailedRobots, InfoPacket, LinkCounts, LinkState
from bodyguards.ros import convert, markers, params, shutdown
from bodyguards.ros.convert import caller
from bodyguards.ros.diagnostics import DiagnosticsReporter, reject_packet, started_time
from bodyguards.ros.mending import mend_subscriptions


@dataclass(frozen=True)
class RelayParams:
    """The node's parameters (docs/ros.md: comm_relay)."""

    mode: str
    agents: List[str]
    receivers: List[str]
    world_frame: str
    frame_pattern: str
    base_pattern: str
    outbox: str
    inbox: str
    mission: str
    worlds_dir: str
    startup_timeout: float
    quality_threshold: float
    link_timeout: float
    link_period: float
    event_gap: float
    log_path: str
    limits: PacketLimits
    diagnostics_period: float
    packet_loss: float
    seed: int


def read_params() -> RelayParams:
    """All of the node's parameters, checked."""
    # The strategies model eq:com with the briefing's range; the relay must not apply another.
    params.refuse("comm_range", "the mission briefing (the mission file's comm_range, or sim_node's ~comm_range)")
    mode = params.get("mode", "sim", str, choices=("sim", "hardware"))
    agents = [str(a) for a in params.get("agents", [], list)]
    for name in agents:
        if not is_agent(name):
            raise params.ParamError(f"~agents: {name!r} is not 'operator' or 'robot_<i>'")
    if not agents and mode == "hardware":
        raise params.ParamError("~agents: the team must be listed on hardware (e.g. [operator, robot_0, robot_1])")
    receivers = [str(a) for a in params.get("receivers", [], list)]
    for name in receivers:
        if agents and name not in agents:
            raise params.ParamError(f"~receivers: {name!r} is not in ~agents")
    return RelayParams(
        mode=mode, agents=agents, receivers=receivers,
        world_frame=params.get("world_frame", "world", str),
        frame_pattern=params.get("frame_pattern", "{name}/map", str),
        base_pattern=params.get("base_pattern", "{name}/base_link", str),
        outbox=params.get("outbox", "/{name}/packets_out", str),
        inbox=params.get("inbox", "/{name}/packets_in", str),
        mission=params.get("mission", "", str),
        worlds_dir=params.get("worlds_dir", "", str),
        startup_timeout=params.get("startup_timeout", 60.0, float, minimum=0.0),
        quality_threshold=params.get("quality_threshold", 0.0, float),
        link_timeout=params.get("link_timeout", 2.0, float, minimum=0.0),
        link_period=params.get("link_period", 0.5, float, minimum=0.01),
        event_gap=params.get("event_gap", EVENT_GAP_S, float, minimum=0.0),
        log_path=params.get("log_path", "", str),
        limits=params.packet_limits(),
        diagnostics_period=params.diagnostics_period(),
        packet_loss=packet_loss_param(params.get("packet_loss", -1.0, float)),
        seed=params.get("seed", 0, int),
    )


def packet_loss_param(value: float) -> float:
    """``~packet_loss``: a probability, or negative for the mission's."""
    if value > 1.0:
        raise params.ParamError(f"~packet_loss: must be in [0, 1] (or negative: the mission's), got {value:g}")
    return value


class CommRelay:
    """The node."""

    def __init__(self, p: RelayParams):
        self.buffer = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        self.listener = tf2_ros.TransformListener(self.buffer)
        self.lock = threading.Lock()
        self.geometry: Dict[str, GridGeometry] = {}
        self.frames: Dict[str, str] = {}
        self.counts = {"delivered": 0, "dropped": 0, "lost": 0, "malformed": 0}
        self.rejects = RejectCounter()
        self.simulated: Optional[SimulatedLinks] = None
        self.measured: Optional[MeasuredLinks] = None
        packet_loss = max(0.0, p.packet_loss)
        if p.mode == "sim":
            from bodyguards.world.errors import WorldError
            from bodyguards.world.mission import load_mission  # ground truth: simulation only

            try:
                loaded = load_mission(resolve_mission(p.mission, Path(p.worlds_dir)))
            except (FileNotFoundError, WorldError) as err:
                raise params.ParamError(f"~mission: {err}") from None
            truth = loaded.truth
            if p.packet_loss < 0:
                packet_loss = loaded.faults.packet_loss
            # The team and range as the sim node announced them (it may override the file's).
            mission = params.wait_for_briefing(p.startup_timeout)
            self.simulated = SimulatedLinks(truth, mission.comm_range)
            if not p.agents:
                p = replace(p, agents=[OPERATOR, *(robot_name(i) for i in range(mission.robots))])
        if not p.receivers:
            p = replace(p, receivers=list(p.agents))
        self.p = p
        if p.mode == "hardware":
            self.measured = MeasuredLinks(p.quality_threshold, p.link_timeout)
            rospy.Subscriber("link_quality", LinkState, self.on_quality, queue_size=32)
        self.contacts = ContactTracker(p.event_gap)
        self.faults: RelayFaults[Packet] = RelayFaults(packet_loss, p.seed)
        rospy.Subscriber("/mission/failed_robots", FailedRobots, self.on_failed, queue_size=4)
        self.log = None
        if p.log_path:
            Path(p.log_path).parent.mkdir(parents=True, exist_ok=True)
            self.log = open(p.log_path, "w")  # noqa: SIM115 - closed on shutdown
        self.pub_links = rospy.Publisher("comm/links", LinkState, queue_size=32)
        self.pub_deliveries = rospy.Publisher("comm/deliveries", LinkState, queue_size=64)
        self.pub_counts = rospy.Publisher("comm/counts", LinkCounts, queue_size=16, latch=True)
        self._count(rospy.get_time())  # the zeros, latched
        self.pub_events = rospy.Publisher("comm/events", CommEvent, queue_size=16)
        self.pub_markers = rospy.Publisher("comm/link_markers", MarkerArray, queue_size=1, latch=True)
        self.inboxes = {name: rospy.Publisher(p.inbox.format(name=name), InfoPacket, queue_size=8)
                        for name in p.receivers}
        for name in p.agents:
            topic = p.outbox.format(name=name)
            rospy.Subscriber(topic, InfoPacket, self.on_packet, callback_args=(name, topic), queue_size=16)
        self.diagnostics = DiagnosticsReporter(self.rejects, "comm_relay", p.diagnostics_period)
        self.timer = shutdown.timer(p.link_period, self.tick)
        rospy.loginfo("comm_relay: %s mode, agents %s, delivering to %s%s%s", p.mode, ", ".join(p.agents),
                      ", ".join(p.receivers),
                      f", comm range {self.simulated.comm_range:g} m" if self.simulated else
                      f", quality threshold {p.quality_threshold:g}",
                      f", packet loss {packet_loss:g} (seed {p.seed})" if packet_loss > 0 else "")

    # ---- links --------------------------------------------------------------------------
    def frame_of(self, name: str) -> str:
        """The agent's map frame (from its packets, else from ``~frame_pattern``)."""
        return self.frames.get(name, self.p.frame_pattern.format(name=name))

    def position(self, name: str) -> Optional[core.Point]:
        """The agent's position [m] in the world frame, from tf; None if unknown."""
        pose = params.lookup(self.buffer, self.p.world_frame, self.p.base_pattern.format(name=name))
        return None if pose is None else (pose.x, pose.y)

    def link(self, a: str, b: str, t: float) -> Link:
        """Whether ``eq:com`` holds between ``a`` and ``b`` now."""
        pa, pb = self.position(a), self.position(b)
        if self.simulated is not None:
            return self.faults.silenced(self.simulated.link(a, b, pa, pb))
        distance = math.dist(pa, pb) if pa is not None and pb is not None else math.nan
        return self.faults.silenced(self.measured.link(a, b, t, distance))

    def on_failed(self, msg: FailedRobots) -> None:
        """The robots that have failed: their radios are dead from now on."""
        if len(msg.times) != len(msg.robots) or not all(is_agent(r) for r in msg.robots):
            rospy.logwarn("/mission/failed_robots: malformed message from %s (%d robots, %d times); ignored",
                          caller(msg), len(msg.robots), len(msg.times))
            return
        with self.lock:
            new = set(msg.robots) - set(self.faults.failed)
            self.faults.set_failed(dict(zip(msg.robots, msg.times)))
        if new:
            rospy.loginfo("comm_relay: %s failed: nothing more from or to %s", ", ".join(sorted(new)),
                          "it" if len(new) == 1 else "them")

    def on_quality(self, msg: LinkState) -> None:
        """A link-quality reading from a radio (hardware mode)."""
        if not (is_agent(msg.a) and is_agent(msg.b)) or not math.isfinite(msg.quality):
            rospy.logwarn("%s: malformed reading from %s (a %r, b %r, quality %r); ignored",
                          rospy.resolve_name("link_quality"), caller(msg), msg.a, msg.b, msg.quality)
            return
        stamp = msg.header.stamp.to_sec() or rospy.get_time()
        with self.lock:
            self.measured.record(msg.a, msg.b, msg.quality, stamp)

    # ---- packets ------------------------------------------------------------------------
    def on_packet(self, msg: InfoPacket, args) -> None:
        """A packet an agent sent: delivered to each receiver in contact, dropped for the others."""
        name, topic = args
        now = started_time()  # a stamp is not judged against a clock still at 0
        self.rejects.receive()
        try:
            if msg.sender != name:
                raise PacketError(f"sender {msg.sender!r} on {name}'s outbox")
            packet = convert.packet_of(msg, self.p.limits, now)
        except PacketError as err:
            self._count(now, malformed=1)
            reject_packet(msg, topic, err, self.rejects)
            return
        try:
            self._route(packet, now)
        except Exception:  # one bad delivery must not stop the relay
            rospy.logerr("comm_relay: error routing %s's packet %d:\n%s", name, packet.seq, traceback.format_exc())

    def _route(self, packet: Packet, t: float) -> None:
        with self.lock:
            self.frames[packet.sender] = packet.frame
            if packet.grid is not None:
                self.geometry[packet.sender] = GridGeometry.of(packet.grid)
        for receiver in self.p.receivers:
            if receiver == packet.sender or (packet.receiver and packet.receiver != receiver):
                continue
            with self.lock:
                self.faults.forget(packet.sender, receiver)  # this newer packet replaces a lost one
            self._deliver(packet, receiver, t)

    def _deliver(self, packet: Packet, receiver: str, t: float) -> None:
        """One attempt to deliver ``packet`` to ``receiver``, recorded."""
        with self.lock:
            link = self.link(packet.sender, receiver, t)
            target = self.geometry.get(receiver)
        reason = link.reason
        if link.connected:
            frame = self.frame_of(receiver)
            pose = params.lookup(self.buffer, frame, packet.frame)
            if pose is None:
                reason = f"no transform from {packet.frame} to {frame}"
            else:
                with self.lock:
                    reason = self.faults.attempt(packet.sender, receiver, packet)
                if not reason:
                    moved = transform_packet(packet, pose, frame, target)
                    self.inboxes[receiver].publish(convert.packet_msg(moved))
        self._record(packet, receiver, link, reason, t)

    def _retry(self, t: float) -> None:
        """Lost packets again, while their links hold."""
        with self.lock:
            pending = self.faults.retries()
        for sender, receiver, packet in pending:
            with self.lock:
                up = self.link(sender, receiver, t).connected
                if not up:
                    self.faults.forget(sender, receiver)
            if up:
                self._deliver(packet, receiver, t)

    def _record(self, packet: Packet, receiver: str, link: Link, reason: str, t: float) -> None:
        delivered = link.connected and not reason
        self._count(t, delivered=int(delivered), dropped=int(not delivered), lost=int(reason.startswith(LOST)))
        rospy.logdebug("comm_relay: %s packet %d %s -> %s%s", "delivered" if delivered else "dropped", packet.seq,
                       packet.sender, receiver, "" if delivered else f" ({reason})")
        self.pub_deliveries.publish(self._link_msg(packet.sender, receiver, delivered, link, t, reason))
        if self.log is None:
            return  # no delivery log asked for (or closed at shutdown)
        record = {"t": round(t, 3), "seq": packet.seq, "sender": packet.sender, "receiver": receiver,
                  "delivered": delivered, "reason": reason,
                  "distance_m": None if math.isnan(link.distance) else round(link.distance, 3),
                  "line_of_sight": link.line_of_sight,
                  "quality": None if math.isnan(link.quality) else link.quality}
        with self.lock:  # a packet's callback may still run while shutdown closes the log
            if self.log is not None:
                self.log.write(json.dumps(record) + "\n")
                self.log.flush()

    def _count(self, t: float, **more: int) -> None:
        """Adds to the running totals and publishes them (``comm/counts``)."""
        with self.lock:  # published under the lock: the latched message is always the latest total
            for key, n in more.items():
                self.counts[key] += n
            msg = LinkCounts(**self.counts)
            msg.header.stamp = convert.stamp_of(t)
            msg.header.frame_id = self.p.world_frame
            self.pub_counts.publish(msg)

    def _link_msg(self, a: str, b: str, connected: bool, link: Link, t: float, reason: Optional[str] = None
                  ) -> LinkState:
        msg = LinkState(a=a, b=b, connected=connected, distance=link.distance, line_of_sight=link.line_of_sight,
                        quality=link.quality, reason=link.reason if reason is None else reason)
        msg.header.stamp = convert.stamp_of(t)
        msg.header.frame_id = self.p.world_frame
        return msg

    # ---- link states, events, markers ---------------------------------------------------------
    def tick(self, event=None) -> None:
        """Retries lost packets; evaluates every pair: link states, communication events, link markers."""
        t = rospy.get_time()
        try:
            self._retry(t)
        except Exception:  # one bad retry must not stop the link states
            rospy.logerr("comm_relay: error retrying lost packets:\n%s", traceback.format_exc())
        segments = []
        names = self.p.agents
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                with self.lock:
                    link = self.link(a, b, t)
                self.pub_links.publish(self._link_msg(a, b, link.connected, link, t))
                pa, pb = self.position(a), self.position(b)
                if pa is not None and pb is not None:
                    segments.append((pa, pb, link.connected))
                started = self.contacts.update(link, t)
                if started is not None:
                    msg = CommEvent(kind=started.kind, agents=list(started.agents))
                    msg.header.stamp = convert.stamp_of(t)
                    msg.header.frame_id = self.p.world_frame
                    if pa is not None:
                        msg.position = convert.point_msg(pa)
                    self.pub_events.publish(msg)
        self.pub_markers.publish(markers.link_markers(segments, self.p.world_frame, t))

    def close(self) -> None:
        """Closes the log and reports the counts."""
        rospy.loginfo("comm_relay: %(delivered)d delivered, %(dropped)d dropped (%(lost)d lost), "
                      "%(malformed)d malformed",
                      self.counts)
        with self.lock:
            if self.log is not None:
                self.log.close()
                self.log = None


def main() -> int:
    """Entry point of ``scripts/comm_relay``."""
    rospy.init_node("comm_relay")
    mend_subscriptions()  # every subscription, tf's and /clock too, stays connected
    try:
        relay = CommRelay(read_params())
    except params.ParamError as err:
        rospy.logfatal("comm_relay: %s", err)
        return 1
    rospy.on_shutdown(relay.close)
    rospy.spin()
    return 0
