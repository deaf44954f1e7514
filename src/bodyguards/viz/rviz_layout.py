"""The RViz layout of a mission: the map first, a narrow Displays panel, the view fitted to the world.

``layout_config`` returns the contents of an ``.rviz`` file (a dict for YAML) for a team of
``robots`` and a world rectangle: fixed frame ``world``, a top-down orthographic view centred
on the world and scaled so that all of it fits the render panel, one display group for the
operator, one per robot of the mission (its markers, plan, merged map) and the communication
links. ``write_config`` writes it. No ROS needed: ``bodyguards.ros.rviz_launcher`` starts rviz
with it, the rviz check loads it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Tuple

import yaml

Rect = Tuple[float, float, float, float]  # x_min, y_min, x_max, y_max [m]


@dataclass(frozen=True)
class RvizLayout:
    """What the layout depends on.

    Attributes:
        robots: team size; one display group per robot.
        world: the world rectangle the view must show (x_min, y_min, x_max, y_max) [m].
        width: window width [px].
        height: window height [px].
        panel_width: width of the Displays panel on the left [px] (rviz 1.14 will not make it
            narrower than its buttons, about 342 px); 0 hides the panel.
        margin: share of the render panel left free round the world on the tighter side.
        fixed_frame: rviz's fixed frame.
        frame_rate: rviz's render rate cap [Hz].
    """

    robots: int
    world: Rect
    width: int = 1400
    height: int = 900
    panel_width: int = 342
    margin: float = 0.04
    fixed_frame: str = "world"
    frame_rate: int = 30

    def __post_init__(self) -> None:
        x0, y0, x1, y1 = self.world
        if self.robots < 0:
            raise ValueError(f"robots: must be >= 0, got {self.robots}")
        if not (all(math.isfinite(v) for v in self.world) and x1 > x0 and y1 > y0):
            raise ValueError(f"world: need finite x_min < x_max and y_min < y_max, got {self.world}")
        if not (0 <= self.panel_width < self.width // 2 and self.height > 100):
            raise ValueError(f"window {self.width}x{self.height} with a {self.panel_width} px panel: the map must "
                             "take most of the window")
        if not 0.0 <= self.margin < 0.5:
            raise ValueError(f"margin: must be in [0, 0.5), got {self.margin}")

    @property
    def render_size(self) -> Tuple[int, int]:
        """Approximate size of the render panel [px]: the window less the panel, menu and status bars."""
        return self.width - self.panel_width - 12, self.height - 90

    def view(self) -> Tuple[float, float, float]:
        """Centre x, y [m] and scale [px/m] of the top-down view that shows all of ``world``."""
        x0, y0, x1, y1 = self.world
        w, h = self.render_size
        scale = (1.0 - 2.0 * self.margin) * min(w / (x1 - x0), h / (y1 - y0))
        return (x0 + x1) / 2.0, (y0 + y1) / 2.0, scale


def _map(name: str, topic: str, enabled: bool, alpha: float, scheme: str = "map") -> Dict[str, Any]:
    return {"Class": "rviz/Map", "Name": name, "Enabled": enabled, "Topic": topic, "Alpha": alpha,
            "Color Scheme": scheme, "Draw Behind": True, "Unreliable": False, "Use Timestamp": False,
            "Value": enabled}


def _path(name: str, topic: str, color: str) -> Dict[str, Any]:
    return {"Class": "rviz/Path", "Name": name, "Enabled": True, "Topic": topic, "Color": color, "Alpha": 1,
            "Line Style": "Lines", "Line Width": 0.03, "Buffer Length": 1, "Pose Style": "None",
            "Offset": {"X": 0, "Y": 0, "Z": 0}, "Unreliable": False, "Value": True}


def _markers(name: str, topic: str, enabled: bool = True) -> Dict[str, Any]:
    return {"Class": "rviz/MarkerArray", "Name": name, "Enabled": enabled, "Marker Topic": topic,
            "Queue Size": 100, "Namespaces": {}, "Value": enabled}


def _group(name: str, displays: List[Dict[str, Any]]) -> Dict[str, Any]:
    return {"Class": "rviz/Group", "Name": name, "Enabled": True, "Value": True, "Displays": displays}


def robot_names(robots: int) -> List[str]:
    """``robot_0`` .. ``robot_<robots-1>``."""
    return [f"robot_{i}" for i in range(robots)]


def displays(robots: int) -> List[Dict[str, Any]]:
    """The display tree: grid and tf (off), the operator's group, one group per robot, the links."""
    operator = _group("operator", [
        _map("map", "/operator/map", True, 0.8),
        _map("potential risk zones", "/operator/potential_risk_zones", True, 0.4, "costmap"),
        _map("safe map", "/operator/safe_map", False, 0.6),
        _path("safe path", "/operator/safe_path", "25; 200; 50"),
        _markers("markers", "/operator/markers"),
    ])
    groups = [_group(name, [
        _markers("markers", f"/{name}/markers"),
        _path("plan", f"/{name}/plan_path", "25; 100; 230"),
        _map("merged map", f"/{name}/merged_map", False, 0.5),
        _markers("grid planner frontiers", f"/{name}/frontier_markers", enabled=False),
    ]) for name in robot_names(robots)]
    return [
        {"Class": "rviz/Grid", "Name": "grid", "Enabled": False, "Cell Size": 1, "Plane Cell Count": 60,
         "Reference Frame": "world", "Value": False},
        {"Class": "rviz/TF", "Name": "tf", "Enabled": False, "Show Arrows": False, "Show Axes": True,
         "Show Names": True, "Marker Scale": 1, "Frame Timeout": 15, "Frames": {"All Enabled": True},
         "Value": False},
        operator, *groups,
        _markers("communication links", "/comm/link_markers"),
    ]


def layout_config(layout: RvizLayout) -> Dict[str, Any]:
    """The contents of the ``.rviz`` file for ``layout``."""
    x, y, scale = layout.view()
    expanded = ["/operator1", *[f"/{name}1" for name in robot_names(layout.robots)]]
    return {
        "Panels": [
            {"Class": "rviz/Displays", "Name": "Displays", "Help Height": 0, "Splitter Ratio": 0.7,
             "Property Tree Widget": {"Expanded": expanded, "Splitter Ratio": 0.7},
             "Tree Height": layout.height - 160},
        ],
        "Preferences": {"PromptSaveOnExit": False},
        "Toolbars": {"toolButtonStyle": 2},
        "Visualization Manager": {
            "Class": "", "Name": "root", "Enabled": True, "Value": True,
            "Displays": displays(layout.robots),
            "Global Options": {"Background Color": "48; 48; 48", "Default Light": True,
                               "Fixed Frame": layout.fixed_frame, "Frame Rate": layout.frame_rate},
            "Tools": [{"Class": "rviz/Interact", "Hide Inactive Objects": True}, {"Class": "rviz/MoveCamera"},
                      {"Class": "rviz/Select"}, {"Class": "rviz/Measure"}],
            "Views": {"Current": {"Class": "rviz/TopDownOrtho", "Name": "Current View", "Angle": 0,
                                  "Scale": round(scale, 3), "X": round(x, 3), "Y": round(y, 3),
                                  "Near Clip Distance": 0.01, "Target Frame": "<Fixed Frame>",
                                  "Value": "TopDownOrtho (rviz)", "Invert Z Axis": False},
                      "Saved": None},
        },
        "Window Geometry": {
            "Displays": {"collapsed": layout.panel_width == 0},
            "Hide Left Dock": layout.panel_width == 0, "Hide Right Dock": True,
            "Width": layout.width, "Height": layout.height, "X": 0, "Y": 0,
        },
    }


def write_config(layout: RvizLayout, path: Path) -> Path:
    """Writes ``layout``'s ``.rviz`` file to ``path``; returns ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header = (f"# Generated by bodyguards.viz.rviz_layout: {layout.robots} robot(s), world "
              f"{layout.world[0]:g},{layout.world[1]:g} .. {layout.world[2]:g},{layout.world[3]:g} m.\n")
    path.write_text(header + yaml.safe_dump(layout_config(layout), sort_keys=False))
    return path
