"""Packets on the field link (bodyguards.field.packet_codec): a document and its cells make the packet again."""

import json

import numpy as np
import pytest

from bodyguards import core
from bodyguards.agent.packets import Packet, PacketError
from bodyguards.agent.strategy_api import OperatorNews, Plan
from bodyguards.field.packet_codec import map_layers, map_version_of, packet_document, packet_of_document


def _packet() -> Packet:
    data = np.full((20, 30), -1, np.int8)
    data[:10] = 0
    data[3, 4] = 100
    cleared = np.zeros((20, 30), bool)
    cleared[:5, :5] = True
    return Packet(sender="robot_0", receiver="", seq=7, stamp=41.5, frame="robot_0/map", position=(1.0, 2.0),
                  grid=core.GridMap(data, 0.2, (-1.0, -2.0)), cleared=cleared,
                  adversaries={"adv_3": core.Adversary((4.0, 5.0), 3.0)},
                  operator_news=OperatorNews(40.0, (0.5, 0.5), Plan(((1.0, 1.0), (2.0, 1.0)), "move", (2.0, 1.0), 7.5)),
                  plan=Plan(((1.5, 2.0),), "explore", (1.5, 2.0)),
                  appointments={"robot_1": ((3.0, 3.0), 90.0)}, acks={"operator": 12})


def test_a_packet_goes_as_json_and_cells_and_comes_back_the_same():
    packet = _packet()
    doc = json.loads(json.dumps(packet_document(packet, 5)))
    assert map_version_of(doc) == 5
    back = packet_of_document(doc, map_layers(packet))
    np.testing.assert_array_equal(back.grid.data, packet.grid.data)
    np.testing.assert_array_equal(back.cleared, packet.cleared)
    assert back.grid.resolution == packet.grid.resolution and back.grid.origin == packet.grid.origin
    for name in ("sender", "seq", "stamp", "frame", "position", "adversaries", "operator_news", "plan",
                 "appointments", "acks"):
        assert getattr(back, name) == getattr(packet, name), name


def test_a_document_without_its_cells_or_with_bad_fields_is_refused():
    packet = _packet()
    doc = json.loads(json.dumps(packet_document(packet, 5)))
    with pytest.raises(PacketError, match="cells of shape"):
        packet_of_document(doc, None)
    with pytest.raises(PacketError, match="cells of shape"):
        packet_of_document(doc, np.zeros((10, 10), np.int8))
    bad = dict(doc, position="here")
    with pytest.raises(PacketError, match="position"):
        packet_of_document(bad, map_layers(packet))
    with pytest.raises(PacketError, match="sender"):
        packet_of_document(dict(doc, sender="__import__('os')"), map_layers(packet))
    with pytest.raises(PacketError):
        packet_of_document(dict(doc, adversaries={"adv_0": [1.0]}), map_layers(packet))
    with pytest.raises(PacketError):
        packet_of_document([], None)


def test_a_packet_without_a_map_needs_no_cells():
    packet = Packet("operator", "", 1, 2.0, "operator/map", (0.0, 0.0))
    doc = packet_document(packet, None)
    assert map_version_of(doc) is None
    assert packet_of_document(json.loads(json.dumps(doc)), None).grid is None
