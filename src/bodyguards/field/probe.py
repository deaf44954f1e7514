"""Measures a field link from one end: ``python -m bodyguards.field.probe``.

    BODYGUARDS_LINK_KEY=... python -m bodyguards.field.probe --me robot_0 --bind tcp://10.0.0.1:7400 \\
        --peer operator=tcp://10.0.0.2:7400 [--seconds 10] [--heartbeat 0.1] [--window 2] [--report 0.5]

Runs the endpoint for ``--seconds``: heartbeats (by UDP) and, every ``--heartbeat``, a latest-only
message to each peer (by TCP, the path maps and packets take). Every ``--report`` seconds, and at
the end, prints one JSON line per peer: the monotonic time, quality over the last window,
round-trip time [s], how long ago the peer's latest message came (``data_age_s``; null before the
first), frames and bytes received, refusals by reason (the last lines have ``"final": true``).
The key comes from the environment, never from the command line (where ``ps`` shows it).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

from bodyguards.field.link import FieldLink, LinkConfig
from bodyguards.field.quality import QualityConfig

KEY_ENV = "BODYGUARDS_LINK_KEY"


def _peer(text: str):
    name, sep, address = text.partition("=")
    if not sep or not name or not address.startswith("tcp://"):
        raise argparse.ArgumentTypeError(f"--peer: expected NAME=tcp://HOST:PORT, got {text!r}")
    return name, address


def _report(link: FieldLink, me: str, final: bool) -> None:
    for peer in link.peers:
        print(json.dumps({"t": time.monotonic(), "me": me, "peer": peer, "quality": link.link_quality(peer),
                          "rtt_s": link.quality[peer].rtt, "data_age_s": link.data_age(peer),
                          "frames_received": sum(link.counts.frames_received.values()),
                          "bytes_received": sum(link.counts.bytes_received.values()),
                          "rejected": dict(link.counts.rejected), "final": final}), flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--me", required=True)
    parser.add_argument("--bind", required=True)
    parser.add_argument("--peer", type=_peer, action="append", required=True)
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--heartbeat", type=float, default=0.1)
    parser.add_argument("--window", type=float, default=2.0)
    parser.add_argument("--report", type=float, default=0.0, help="[s] between reports (0: only at the end)")
    args = parser.parse_args(argv)
    key = os.environ.get(KEY_ENV, "").encode()
    try:
        config = LinkConfig(quality=QualityConfig(heartbeat_period=args.heartbeat, window=args.window))
        link = FieldLink(args.me, args.bind, dict(args.peer), key, config)
    except ValueError as err:
        print(f"error: {err} (the key comes from ${KEY_ENV})", file=sys.stderr)
        return 1
    try:
        end = time.monotonic() + args.seconds
        next_report = time.monotonic() + args.report if args.report > 0 else end
        next_data = time.monotonic()
        while time.monotonic() < end:
            if time.monotonic() >= next_data:
                next_data += args.heartbeat
                for peer in link.peers:
                    link.send_latest(peer, "probe", b"")
            link.tick()
            link.poll(0.01)
            if time.monotonic() >= next_report:
                next_report += args.report
                _report(link, args.me, final=False)
        _report(link, args.me, final=True)
    finally:
        link.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
