"""The methods a mission can run, by name: the simulator, the benchmarks and the ROS nodes choose from here."""

from __future__ import annotations

from typing import Callable, Dict

from bodyguards.strategy.baselines.methods import BASELINES
from bodyguards.strategy.bodyguards import BodyGuardsStrategy
from bodyguards.strategy.reference import ReferenceStrategy
from bodyguards.strategy.robot_params import RobotParams

METHODS: Dict[str, Callable[[], object]] = {
    "bodyguards": BodyGuardsStrategy,
    # Ring meetings on (subsubsec:ring): implemented, not yet tuned to pay off.
    "bodyguards-ring": lambda: BodyGuardsStrategy(robot=RobotParams(ring=True)),
    "reference": ReferenceStrategy,
    **BASELINES,  # Table I: tare, poi, fsmp, etc, ttc, nprz
}
