"""The test bed's air: a medium in user space between the hosts' radio interfaces.

Each host's radio interface is a TAP device whose other end is this process: every Ethernet
frame a host sends arrives here, waits its turn behind the host's earlier frames at the host's
sending rate (a radio's capacity), travels ``delay`` seconds, and comes out of the interface of
the host it is addressed to (learnt from the frames' source addresses, as a switch does; to
every other host while unknown, and for broadcasts). A sender's queue holds at most
``queue_s`` seconds of frames; the rest is dropped, as by a radio's full buffer. Who hears whom,
and random loss, is the radio emulator's business (:mod:`bodyguards.field.radio`, on each host).

The kernel's ``netem`` does the same for delay where it is built in; this machine's kernel has
none ("Specified qdisc kind is unknown"), while TAP devices work everywhere ``/dev/net/tun``
does. wmediumd does the same for emulated Wi-Fi (mac80211_hwsim) in user space.
"""

from __future__ import annotations

import errno
import fcntl
import heapq
import os
import select
import struct
import threading
import time
from collections import Counter
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

_TUNSETIFF = 0x400454CA
_IFF_TAP = 0x0002
_IFF_NO_PI = 0x1000
_BROADCAST_BIT = 0x01  # the group bit of a destination MAC's first byte
# A port whose device is gone (its namespace deleted) or going answers with one of these.
_GONE = (errno.EBADF, errno.EIO, errno.EBADFD)


@dataclass
class AirCounts:
    """What the air carried: frames and bytes by sender, frames dropped at a full queue."""

    frames: Counter = field(default_factory=Counter)
    bytes: Counter = field(default_factory=Counter)
    dropped_full: Counter = field(default_factory=Counter)


def open_tap(device: str) -> int:
    """A TAP device called ``device`` (at most 15 characters), open non-blocking: its descriptor.

    The device goes away when the descriptor is closed; moved into another network namespace,
    it stays attached to it.
    """
    fd = os.open("/dev/net/tun", os.O_RDWR | os.O_NONBLOCK)
    try:
        fcntl.ioctl(fd, _TUNSETIFF, struct.pack("16sH", device.encode(), _IFF_TAP | _IFF_NO_PI))
    except OSError:
        os.close(fd)
        raise
    return fd


class Air:
    """The medium between hosts' TAP interfaces (see the module's text).

    Args:
        delay_s: one-way delay of every frame [s], >= 0.
        rate_bps: each host's sending rate [bit/s]; 0 for no cap.
        queue_s: the most a sender's frames may wait for their turn [s], > 0.
    """

    def __init__(self, delay_s: float = 0.0, rate_bps: float = 0.0, queue_s: float = 0.2):
        if delay_s < 0 or rate_bps < 0 or not queue_s > 0:
            raise ValueError("delay_s, rate_bps: must be >= 0; queue_s: > 0")
        self.delay_s, self.rate_bps, self.queue_s = delay_s, rate_bps, queue_s
        self.counts = AirCounts()
        self._ports: Dict[str, int] = {}  # host -> its TAP descriptor
        self._where: Dict[bytes, str] = {}  # source MAC -> the host it came from
        self._busy_until: Dict[str, float] = {}  # host -> when its last queued frame is sent
        self._in_flight: List[Tuple[float, int, str, bytes]] = []  # (arrival, seq, to, frame)
        self._seq = 0
        self._stop = threading.Event()
        self._thread: Optional[threading.Thread] = None

    def attach(self, host: str, device: str) -> None:
        """Opens ``device`` (a TAP interface, to be moved into ``host``'s namespace) as ``host``'s port."""
        self._ports[host] = open_tap(device)

    def start(self) -> None:
        """Carries frames in a thread of its own until :meth:`stop`."""
        self._thread = threading.Thread(target=self._run, name="air", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Stops carrying and closes every port (their devices go away)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        for fd in self._ports.values():
            os.close(fd)
        self._ports.clear()

    # ---- the medium -------------------------------------------------------------------
    def _run(self) -> None:
        by_fd = {fd: host for host, fd in self._ports.items()}
        while not self._stop.is_set():
            now = time.monotonic()
            wait = min(0.05, max(0.0, self._in_flight[0][0] - now)) if self._in_flight else 0.05
            ready, _, _ = select.select(list(by_fd), [], [], wait)
            for fd in ready:
                if not self._read(by_fd[fd], fd):
                    del by_fd[fd]  # its device is gone: nothing more comes from it
            self._deliver(time.monotonic())

    def _read(self, host: str, fd: int) -> bool:
        """Takes every frame waiting at ``host``'s port; False once the port is gone."""
        while True:
            try:
                frame = os.read(fd, 65536)
            except BlockingIOError:
                return True
            except OSError as err:
                if err.errno in _GONE:
                    return False
                raise
            self.send(host, frame, time.monotonic())

    def send(self, host: str, frame: bytes, now: float) -> bool:
        """``host`` sent ``frame`` at ``now`` [s, monotonic]: queues it for its way; False if its queue is full."""
        if len(frame) < 14:
            return False  # not an Ethernet frame
        start = max(now, self._busy_until.get(host, now))
        if start - now > self.queue_s:
            self.counts.dropped_full[host] += 1
            return False
        sent = start + (len(frame) * 8 / self.rate_bps if self.rate_bps > 0 else 0.0)
        self._busy_until[host] = sent
        self._where[frame[6:12]] = host
        self.counts.frames[host] += 1
        self.counts.bytes[host] += len(frame)
        for to in self._receivers(host, frame[0:6]):
            self._seq += 1
            heapq.heappush(self._in_flight, (sent + self.delay_s, self._seq, to, frame))
        return True

    def _receivers(self, host: str, destination: bytes) -> List[str]:
        known = self._where.get(destination)
        if destination[0] & _BROADCAST_BIT or known is None:
            return [h for h in self._ports if h != host]
        return [known] if known != host else []

    def _deliver(self, now: float) -> None:
        while self._in_flight and self._in_flight[0][0] <= now:
            _, _, to, frame = heapq.heappop(self._in_flight)
            fd = self._ports.get(to)
            if fd is None:
                continue
            try:
                os.write(fd, frame)
            except OSError as err:
                if err.errno != errno.EAGAIN and err.errno not in _GONE:  # a full or gone interface drops it
                    raise
