"""Parameters of the BodyGuards robot strategy, with their defaults."""

from __future__ import annotations

from dataclasses import dataclass, field

from bodyguards.strategy.frontier_cost import FrontierWeights


@dataclass(frozen=True)
class RobotParams:
    """Parameters of the robot strategy.

    The zones, clusters and holes of the operator's safe map, which the robot's frontier costs
    model, are the operator's own :class:`~bodyguards.strategy.operator.OperatorParams`.

    Attributes:
        weights: ``w1``, ``w2`` of ``eq:next-frontier``.
        switch_margin: ``eq:update_frontier``: take a new frontier only when its cost is lower
            than the current one's by this much [m].
        peer_radius: frontiers this close to another robot's target [m] ...
        peer_penalty: ... cost this much more [m], so that robots spread.
        meeting_timeout: how long past the planned meeting time a robot waits [s].
        return_period: how often the return optimisation runs [s].
        peer_plan_timeout: a peer's plan heard longer ago than this no longer counts [s].
        ring: plan ring meetings with the two ring neighbours (``subsubsec:ring``). Off by
            default for now: as tuned, waiting for appointments slows missions down.
        ring_horizon: a ring meeting is planned at least this far ahead [s]; the time the
            tailing plan leaves is explored (``eq:update_frontier``).
        ring_contact_slack: two ring neighbours in contact this long or less before their
            appointment [s] hold the meeting there and then: they have just exchanged, so
            they plan the next one instead of still driving to the point (E16). Below
            ``ring_horizon``, so that two robots that stay in contact plan again only every
            ``ring_horizon - ring_contact_slack`` seconds.
        ring_update_frontier: ``eq:update_frontier`` also while a tailing plan still heads for its
            frontier: the best frontier now (``eq:next-frontier``), when farther than
            ``switch_margin`` [m] from the planned one, replaces it if going there still makes the
            appointment. False: only once the planned frontier is passed.
        ring_operator_first: while the robot estimates the operator waiting at its temporary
            goal, it explores and returns as without a ring (a return must still keep or be
            within ``late_allowance`` of the next appointment), and its appointments wait (E13).
        clear_blockers: a frontier whose potential risk zone first cuts the operator's best
            route to the goal costs only the robot's travel (:func:`operator_blocker`).
        free_waiting_only: in exploration, the rules that free the operator (the zone at its
            feet, then ``clear_blockers``) apply only while the robot estimates it waiting at
            its temporary goal; a walking operator is served by ``eq:next-frontier`` alone.
            False: whenever the operator's zone or route calls for them.
        one_courier: of robots in contact, only the lowest-index one on its way to the operator
            brings it their (merged) news; the others explore on (:mod:`~bodyguards.strategy.courier`).
        courier_heard: a peer's return counts only if its plan was heard this recently [s].
        stale_timeout: a robot whose return found nobody explores on; once its news has been
            stale this long [s], it looks for the operator (E14), so that robots that all
            missed a waiting operator do not leave it waiting until the map is explored.
        late_allowance: a return may make the robot this late for its next ring meeting [s]
            (its peer waits ``meeting_timeout`` for it); later returns move the meeting only
            when deciding at a meeting (``eq:return-event``).
    """

    weights: FrontierWeights = field(default_factory=FrontierWeights)
    switch_margin: float = 2.0
    peer_radius: float = 4.0
    peer_penalty: float = 20.0
    meeting_timeout: float = 30.0
    return_period: float = 8.0
    peer_plan_timeout: float = 60.0
    ring: bool = False
    ring_horizon: float = 120.0
    ring_contact_slack: float = 100.0
    ring_update_frontier: bool = True
    ring_operator_first: bool = True
    late_allowance: float = 15.0
    stale_timeout: float = 120.0
    clear_blockers: bool = True
    free_waiting_only: bool = True
    one_courier: bool = True
    courier_heard: float = 3.0

    def __post_init__(self) -> None:
        if not 0 <= self.ring_contact_slack < self.ring_horizon:
            raise ValueError(f"ring_contact_slack: must be >= 0 and below ring_horizon ({self.ring_horizon!r} s), "
                             f"got {self.ring_contact_slack!r}")
        if not self.stale_timeout > 0:
            raise ValueError(f"stale_timeout: must be > 0 [s] (inf: never), got {self.stale_timeout!r}")
