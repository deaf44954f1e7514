"""A :class:`~bodyguards.agent.packets.Packet` on the field link: its map as cells (sent as deltas)
and everything else as a small JSON document.

The cells go as one int8 array of two layers, the grid's values over its cleared mask, so that
one acknowledged delta carries both. The document names the map version it goes with; the
receiver joins the two only when the versions match. Decoding checks every field's type and
then the packet's own domain (:meth:`Packet.validate`); a remote document never runs code.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np

from bodyguards import core
from bodyguards.agent.packets import Packet, PacketError
from bodyguards.agent.strategy_api import OperatorNews, Plan


def map_layers(packet: Packet) -> Optional[np.ndarray]:
    """The packet's cells and cleared mask as one int8 array of shape (2 * rows, cols); None without a map."""
    if packet.grid is None:
        return None
    return np.concatenate([packet.grid.data.astype(np.int8), packet.cleared.astype(np.int8)])


def _point(value: Any, name: str) -> core.Point:
    if not (isinstance(value, list) and len(value) == 2 and all(isinstance(v, (int, float)) for v in value)):
        raise PacketError(f"{name}: expected [x, y], got {value!r}", reason="size")
    return (float(value[0]), float(value[1]))


def _plan_doc(plan: Plan) -> Dict[str, Any]:
    return {"waypoints": [list(p) for p in plan.waypoints], "mode": plan.mode,
            "target": list(plan.target) if plan.target is not None else None, "estimate": plan.estimate}


def _plan(doc: Any, name: str) -> Plan:
    if not isinstance(doc, dict) or not isinstance(doc.get("mode"), str) or not isinstance(doc.get("waypoints"), list):
        raise PacketError(f"{name}: expected a plan, got {doc!r:.80}")
    target = doc.get("target")
    estimate = doc.get("estimate")
    if estimate is not None and not isinstance(estimate, (int, float)):
        raise PacketError(f"{name}.estimate: expected a number, got {estimate!r}")
    return Plan(tuple(_point(p, f"{name}.waypoints") for p in doc["waypoints"]), doc["mode"],
                _point(target, f"{name}.target") if target is not None else None,
                float(estimate) if estimate is not None else None)


def packet_document(packet: Packet, map_version: Optional[int]) -> Dict[str, Any]:
    """Everything of ``packet`` but its cells, as JSON values; ``map_version`` names the cells it goes with."""
    grid = packet.grid
    news = packet.operator_news
    return {
        "sender": packet.sender, "receiver": packet.receiver, "seq": packet.seq, "stamp": packet.stamp,
        "frame": packet.frame, "position": list(packet.position),
        "map": None if grid is None else {"version": map_version, "shape": list(grid.shape),
                                          "resolution": grid.resolution, "origin": list(grid.origin),
                                          "occupied_threshold": grid.occupied_threshold},
        "adversaries": {name: [*a.position, a.risk_range] for name, a in packet.adversaries.items()},
        "operator_news": None if news is None else {"time": news.time, "position": list(news.position),
                                                    "plan": _plan_doc(news.plan)},
        "plan": _plan_doc(packet.plan),
        "appointments": {peer: [*point, when] for peer, (point, when) in packet.appointments.items()},
        "acks": dict(packet.acks),
    }


def map_version_of(doc: Dict[str, Any]) -> Optional[int]:
    """The map version a document goes with (None: a packet without a map)."""
    info = doc.get("map")
    return info.get("version") if isinstance(info, dict) else None


def packet_of_document(doc: Any, layers: Optional[np.ndarray]) -> Packet:
    """The packet of a document and, when it has a map, the cells of its ``map_version``.

    Raises:
        PacketError: a field of the wrong type or out of its domain, or cells of another shape.
    """
    if not isinstance(doc, dict):
        raise PacketError("document: expected an object")
    try:
        grid = cleared = None
        info = doc["map"]
        if info is not None:
            rows, cols = (int(v) for v in info["shape"])
            if layers is None or layers.shape != (2 * rows, cols):
                raise PacketError(f"map: cells of shape {None if layers is None else layers.shape}, "
                                  f"expected {(2 * rows, cols)}", reason="size")
            origin = _point(info["origin"], "map.origin")
            grid = core.GridMap(layers[:rows].copy(), float(info["resolution"]), origin,
                                int(info["occupied_threshold"]))
            cleared = layers[rows:] != 0
        news = doc["operator_news"]
        adversaries = {str(name): core.Adversary(_point(v[:2], f"adversaries[{name}]"), float(v[2]))
                       for name, v in dict(doc["adversaries"]).items()}
        appointments: Dict[str, Tuple[core.Point, float]] = {
            str(peer): (_point(v[:2], f"appointments[{peer}]"), float(v[2]))
            for peer, v in dict(doc["appointments"]).items()}
        acks = {str(agent): seq for agent, seq in dict(doc["acks"]).items()}
        packet = Packet(
            sender=str(doc["sender"]), receiver=str(doc["receiver"]), seq=int(doc["seq"]), stamp=float(doc["stamp"]),
            frame=str(doc["frame"]), position=_point(doc["position"], "position"), grid=grid, cleared=cleared,
            adversaries=adversaries,
            operator_news=None if news is None else OperatorNews(float(news["time"]),
                                                                 _point(news["position"], "operator_news.position"),
                                                                 _plan(news["plan"], "operator_news.plan")),
            plan=_plan(doc["plan"], "plan"), appointments=appointments, acks=acks)
    except PacketError:
        raise
    except (KeyError, TypeError, ValueError, IndexError) as err:
        raise PacketError(f"document: {type(err).__name__}: {err}") from None
    packet.validate()
    return packet
