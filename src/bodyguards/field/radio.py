"""The test bed's radio: which agents hear each other, from ``eq:com`` on the ground truth, applied
to the network between their hosts (Linux network namespaces) as nftables rules.

Only the emulator and the mission's referee know the true positions; the agents' hosts see
nothing but a network on which some addresses answer and others do not. :func:`blocked_pairs`
decides (range and line of sight on the true map, ``agent/comm.py``'s rule), and
:class:`NftRadio` makes each host drop what arrives from the agents it cannot reach, plus a random
share ``loss`` of what arrives from the others (nftables' ``numgen``; ``tc netem`` does the same
where the kernel has it). Dropped as it arrives, as over a radio, the sender learns nothing: a
drop as it leaves would fail the send at once, and TCP would resend at once, as no radio lets it.
Rules change only when the set of links changes.
"""

from __future__ import annotations

import subprocess
from typing import Callable, Dict, FrozenSet, Iterable, Mapping, Sequence, Set, Tuple

from bodyguards import core
from bodyguards.agent import comm

Pair = FrozenSet[str]
TABLE = "bodyguards_radio"


def blocked_pairs(truth: core.GridMap, positions: Mapping[str, core.Point], comm_range: float) -> Set[Pair]:
    """The pairs of agents ``eq:com`` does not hold for at ``positions`` [m, world]."""
    names = sorted(positions)
    return {frozenset((a, b)) for i, a in enumerate(names) for b in names[i + 1:]
            if not comm.in_contact(truth, positions[a], positions[b], comm_range)}


def ruleset(me: str, addresses: Mapping[str, str], blocked: Iterable[Pair], loss: float) -> str:
    """The nftables script that host ``me`` runs: drop from each blocked peer, lose ``loss`` from the rest."""
    if not 0.0 <= loss < 1.0:
        raise ValueError(f"loss: must be in [0, 1), got {loss}")
    lines = [f"table inet {TABLE} {{", "  chain heard {", "    type filter hook input priority 0; policy accept;"]
    cut = sorted(peer for pair in blocked if me in pair for peer in pair if peer != me)
    for peer in cut:
        lines.append(f"    ip saddr {addresses[peer]} drop")
    percent = round(loss * 100)
    if percent > 0:
        for peer in sorted(set(addresses) - {me} - set(cut)):
            lines.append(f"    ip saddr {addresses[peer]} numgen random mod 100 < {percent} drop")
    lines += ["  }", "}"]
    return "\n".join(lines) + "\n"


def _run_nft(namespace: str, script: str) -> None:
    """Replaces the radio's table in ``namespace`` by ``script`` (one nft transaction)."""
    text = f"table inet {TABLE}\ndelete table inet {TABLE}\n{script}"  # declare first, so delete never fails
    subprocess.run(["ip", "netns", "exec", namespace, "nft", "-f", "-"], input=text, text=True, check=True,
                   capture_output=True)


class NftRadio:
    """Applies ``eq:com`` to hosts in network namespaces.

    Args:
        hosts: agent -> (its network namespace, its address on the radio network).
        truth: the ground-truth map.
        comm_range: ``eq:com``'s range [m].
        loss: share of packets lost on links that hold, in [0, 1).
        apply: runs an nftables script in a namespace (tests may record instead).
    """

    def __init__(self, hosts: Mapping[str, Tuple[str, str]], truth: core.GridMap, comm_range: float,
                 loss: float = 0.0, apply: Callable[[str, str], None] = _run_nft):
        self.hosts = dict(hosts)
        self.addresses = {name: address for name, (_, address) in self.hosts.items()}
        self.truth, self.comm_range, self.loss, self.apply = truth, comm_range, loss, apply
        self.blocked: Set[Pair] = set()
        self.changes = 0
        self._applied = False

    def update(self, positions: Mapping[str, core.Point]) -> bool:
        """The agents are at ``positions``: opens and closes links; True if anything changed."""
        blocked = blocked_pairs(self.truth, {n: positions[n] for n in self.hosts}, self.comm_range)
        if self._applied and blocked == self.blocked:
            return False
        for name, (namespace, _) in self.hosts.items():
            self.apply(namespace, ruleset(name, self.addresses, blocked, self.loss))
        self.blocked, self._applied = blocked, True
        self.changes += 1
        return True

    def links(self) -> Dict[Pair, bool]:
        """Every pair and whether its link holds now."""
        names: Sequence[str] = sorted(self.hosts)
        return {frozenset((a, b)): frozenset((a, b)) not in self.blocked
                for i, a in enumerate(names) for b in names[i + 1:]}
