"""field_link: an agent's radio link to the other agents, each on its own ROS master (docs/ros.md).

It takes the agent's packets (``packets_out`` on this agent's master), sends each peer the map
as what that peer lacks (acked deltas) and the rest as a latest-only document, and publishes
what the peers send on ``packets_in``, moved into this agent's map frame, while the link to the
sender is good enough (``eq:com`` on hardware: quality at or above ``~quality_threshold``). It
measures each link itself (heartbeats: ``link_quality``, ``bodyguards/LinkState``) and reports
bytes and refusals on ``/diagnostics``. The mission's key comes from ``$BODYGUARDS_LINK_KEY`` or
the briefing's ``/mission/link_key``; frames without it are refused and counted.

Frames: each agent's ``~world_pose`` (its map frame in the world, the start pose it was placed
at) travels with its packets, so a receiver moves them with no tf from another master.
"""

from __future__ import annotations

import json
import math
import os
import threading
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Optional

import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from bodyguards.agent.frames import Pose2D
from bodyguards.agent.names import is_agent
from bodyguards.agent.packets import PacketError, transform_packet
from bodyguards.field.link import FieldLink, LinkConfig
from bodyguards.field.packet_codec import map_layers, map_version_of, packet_document, packet_of_document
from bodyguards.field.quality import QualityConfig
from bodyguards.msg import InfoPacket, LinkState
from bodyguards.ros import convert, params, shutdown
from bodyguards.ros.mending import mend_subscriptions

KEY_ENV = "BODYGUARDS_LINK_KEY"


@dataclass(frozen=True)
class FieldLinkParams:
    """The node's parameters (docs/ros.md: field_link)."""

    name: str
    bind: str
    peers: Dict[str, str]
    world_pose: Pose2D
    map_frame: str
    quality_threshold: float
    tick: float
    link: LinkConfig
    counts_out: str = ""


def _peers(value) -> Dict[str, str]:
    if not isinstance(value, dict) or not all(is_agent(k) and isinstance(v, str) and v.startswith("tcp://")
                                              for k, v in value.items()):
        raise params.ParamError(f"~peers: expected {{agent: tcp://HOST:PORT, ...}}, got {value!r}")
    return dict(value)


def _bind(given: str, name: str, addresses: Dict[str, str]) -> str:
    """``~bind``, or every interface at the port of this agent's own entry in ``~peers``."""
    if given:
        return given
    own = addresses.get(name)
    if own is None:
        raise params.ParamError(f"~bind: not set, and ~peers has no entry for {name!r} to take the port from")
    return f"tcp://0.0.0.0:{own.rsplit(':', 1)[-1]}"


def read_params() -> FieldLinkParams:
    """All of the node's parameters, checked."""
    name = params.get("name", rospy.get_namespace().strip("/"), str)
    if not is_agent(name):
        raise params.ParamError(f"~name: expected 'operator' or 'robot_<i>', got {name!r}")
    pose = params.initial_pose(rospy.get_param("~world_pose", []))
    quality = params.read_config(QualityConfig, ("heartbeat_period", "window"))
    link = params.read_config(LinkConfig, ("ack_timeout", "retries", "dead_after"), quality=quality)
    addresses = _peers(rospy.get_param("~peers", {}))
    return FieldLinkParams(
        name=name, bind=_bind(params.get("bind", "", str), name, addresses),
        peers={k: v for k, v in addresses.items() if k != name},  # one file for the whole team
        world_pose=Pose2D(*pose) if pose else Pose2D(), map_frame=params.get("map_frame", f"{name}/map", str),
        quality_threshold=params.get("quality_threshold", 0.5, float, minimum=0.0),
        tick=params.get("tick", 0.05, float, minimum=0.001),
        link=link, counts_out=params.get("counts_out", "", str))


def _key() -> bytes:
    key = os.environ.get(KEY_ENV) or str(rospy.get_param("/mission/link_key", ""))
    if not key:
        raise params.ParamError(f"no key: set ${KEY_ENV} or /mission/link_key (the mission's shared key)")
    return key.encode()


class FieldLinkNode:
    """The node: the agent's ``packets_out`` to its peers, theirs to its ``packets_in``."""

    def __init__(self, p: FieldLinkParams):
        self.p = p
        try:
            self.link = FieldLink(p.name, p.bind, p.peers, _key(), p.link)
        except ValueError as err:
            raise params.ParamError(f"field_link: {err}") from None
        self.lock = threading.Lock()
        self._map_version = 0
        self._last_layers = None
        self._maps: Dict[str, tuple] = {}  # peer -> (version, layers)
        self._docs: Dict[str, dict] = {}  # peer -> its latest document waiting for its map
        self._rejected_logged = 0  # refusals already logged
        self.pub_packets = rospy.Publisher("packets_in", InfoPacket, queue_size=8)
        self.pub_quality = rospy.Publisher("link_quality", LinkState, queue_size=16)
        self.pub_diagnostics = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=4)
        rospy.Subscriber("packets_out", InfoPacket, self.on_packet, queue_size=4)
        self.timer = shutdown.timer(1.0, self.report)
        rospy.on_shutdown(self.link.close)
        rospy.loginfo("field_link: %s at %s, peers %s", p.name, self.link.address,
                      ", ".join(f"{k} {v}" for k, v in sorted(p.peers.items())))

    def on_packet(self, msg: InfoPacket) -> None:
        """The agent's own packet: its map to each peer as a delta, the rest as the latest document."""
        try:
            packet = convert.packet_of(msg)
        except PacketError as err:
            rospy.logwarn("packets_out: malformed packet of this agent (%s); not sent", err)
            return
        layers = map_layers(packet)
        with self.lock:
            if layers is not None and (self._last_layers is None or self._last_layers.shape != layers.shape
                                       or (self._last_layers != layers).any()):
                self._map_version += 1
                self._last_layers = layers
            version = self._map_version if layers is not None else None
            doc = packet_document(packet, version)
            doc["world_pose"] = [self.p.world_pose.x, self.p.world_pose.y, self.p.world_pose.yaw]
            body = json.dumps(doc, allow_nan=False).encode()
            for peer in self.link.peers:
                if layers is not None:
                    self.link.send_map(peer, layers, version)
                self.link.send_latest(peer, "packet", body)

    def spin(self) -> None:
        """The link's loop: heartbeats, retries, and what arrives (its own thread)."""
        while not shutdown.shutting_down():
            try:
                with self.lock:
                    self.link.tick()
                for received in self.link.poll(self.p.tick):
                    with self.lock:
                        self._take(received)
            except Exception:  # the link must keep running
                if shutdown.shutting_down():
                    return  # the link was closed under the loop (rospy's shutdown hook)
                rospy.logerr("field_link: error in the link loop:\n%s", traceback.format_exc())

    def _take(self, received) -> None:
        sender = received.sender
        if received.kind == "map":
            self._maps[sender] = (received.version, received.map)
        elif received.topic == "packet":
            try:
                self._docs[sender] = json.loads(received.body)
            except ValueError:
                return
        doc = self._docs.get(sender)
        if doc is None:
            return
        want = map_version_of(doc)
        version, layers = self._maps.get(sender, (None, None))
        if want is not None and want != version:
            return  # its map is still on the way
        del self._docs[sender]
        if self.link.link_quality(sender) < self.p.quality_threshold:
            return  # eq:com does not hold
        try:
            packet = packet_of_document(doc, layers if want is not None else None)
            pose = doc.get("world_pose")
            sender_pose = Pose2D(*(float(v) for v in pose)) if isinstance(pose, list) and len(pose) == 3 \
                else Pose2D()
            moved = transform_packet(packet, self.p.world_pose.inverse().compose(sender_pose), self.p.map_frame)
        except (PacketError, TypeError, ValueError) as err:
            rospy.logwarn_throttle(5.0, "field_link: malformed packet from %s: %s; dropped", sender, err)
            return
        self.pub_packets.publish(convert.packet_msg(moved))

    def report(self, event=None) -> None:
        """``link_quality`` for every peer and the counts on ``/diagnostics``."""
        now = rospy.Time.now()
        with self.lock:
            qualities = {peer: (self.link.link_quality(peer), self.link.quality[peer].rtt, self.link.data_age(peer))
                         for peer in self.link.peers}
            counts = self.link.counts
            values = [("bytes sent", str(sum(counts.bytes_sent.values()))),
                      ("bytes received", str(sum(counts.bytes_received.values()))),
                      ("maps given up", str(counts.maps_given_up)),
                      *((f"rejected {reason}", str(n)) for reason, n in sorted(counts.rejected.items())),
                      *((f"quality {peer}", f"{q:.2f}") for peer, (q, _, _) in sorted(qualities.items()))]
            rejected = sum(counts.rejected.values())
            last_refusal = counts.last_refusal
        if rejected > self._rejected_logged:
            rospy.logwarn("field_link: %d frame(s) refused since the last report; the latest: %s",
                          rejected - self._rejected_logged, last_refusal)
            self._rejected_logged = rejected
        for peer, (quality, rtt, data_age) in qualities.items():
            msg = LinkState(a=self.p.name, b=peer, connected=quality >= self.p.quality_threshold, distance=math.nan,
                            quality=quality, reason=_why_not(quality, rtt, data_age, self.p))
            msg.header.stamp = now
            self.pub_quality.publish(msg)
        status = DiagnosticStatus(level=DiagnosticStatus.WARN if rejected else DiagnosticStatus.OK,
                                  name=f"{rospy.get_name().lstrip('/')}: link", hardware_id=self.p.name,
                                  message=f"{rejected} frame(s) refused" if rejected else "ok")
        status.values = [KeyValue(key=k, value=v) for k, v in values]
        diagnostics = DiagnosticArray(status=[status])
        diagnostics.header.stamp = now
        self.pub_diagnostics.publish(diagnostics)
        if self.p.counts_out:
            self._write_counts()

    def _write_counts(self) -> None:
        """The link's counts so far as JSON at ``~counts_out`` (replaced whole: a reader never sees half)."""
        with self.lock:
            counts = self.link.counts.as_dict()
            counts["rtt_s"] = {peer: self.link.quality[peer].rtt for peer in self.link.peers}
        path = Path(self.p.counts_out)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            part = path.with_suffix(path.suffix + ".part")
            part.write_text(json.dumps(counts, sort_keys=True) + "\n")
            part.replace(path)
        except OSError as err:
            rospy.logwarn_throttle(60.0, "field_link: ~counts_out %s: %s", path, err)


def _why_not(quality: float, rtt: float, data_age: Optional[float], p: FieldLinkParams) -> str:
    """Why ``eq:com`` does not hold on a link ("" when it does)."""
    if quality >= p.quality_threshold:
        return ""
    why = f"quality {quality:.2f} below {p.quality_threshold:g} (rtt {rtt:.3f} s)"
    if data_age is not None and data_age <= p.link.quality.window:
        # Its data comes by TCP, its heartbeats by UDP at the same port: one is blocked.
        why += f"; its data came {data_age:.1f} s ago by TCP: is UDP blocked at its port?"
    return why


def main() -> int:
    """Entry point of ``scripts/field_link``."""
    rospy.init_node("field_link")
    mend_subscriptions()
    try:
        node = FieldLinkNode(read_params())
    except params.ParamError as err:
        rospy.logfatal("field_link: %s", err)
        return 1
    node.spin()
    return 0
