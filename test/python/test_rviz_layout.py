"""The generated RViz layout: one group per robot, the view fitted to the world, the map first.

(The check in a real rviz is test/rostest/rviz_check.test.)
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from bodyguards.ros import rviz_launcher
from bodyguards.viz.rviz_layout import RvizLayout, layout_config, write_config

ROOT = Path(__file__).resolve().parents[2]


def _groups(config: dict) -> dict:
    displays = config["Visualization Manager"]["Displays"]
    return {d["Name"]: d for d in displays if d["Class"] == "rviz/Group"}


def _topics(group: dict) -> set:
    return {d.get("Topic") or d.get("Marker Topic") for d in group["Displays"]}


@pytest.mark.parametrize("robots", [1, 2, 4])
def test_one_group_of_displays_per_robot_of_the_mission(robots):
    groups = _groups(layout_config(RvizLayout(robots=robots, world=(0, 0, 16, 12))))
    assert set(groups) == {"operator", *(f"robot_{i}" for i in range(robots))}
    for i in range(robots):
        topics = _topics(groups[f"robot_{i}"])
        assert {f"/robot_{i}/markers", f"/robot_{i}/plan_path", f"/robot_{i}/merged_map"} <= topics
    assert {"/operator/map", "/operator/safe_path", "/operator/markers"} <= _topics(groups["operator"])


@pytest.mark.parametrize("world", [(0, 0, 16, 12), (0, 0, 50, 50), (-30, 5, 10, 9)])
def test_the_view_is_centred_on_the_world_and_shows_all_of_it(world):
    layout = RvizLayout(robots=2, world=world)
    view = layout_config(layout)["Visualization Manager"]["Views"]["Current"]
    assert view["Class"] == "rviz/TopDownOrtho"
    assert (view["X"], view["Y"]) == pytest.approx(((world[0] + world[2]) / 2, (world[1] + world[3]) / 2), abs=1e-3)
    w, h = layout.render_size
    shown = (w / view["Scale"], h / view["Scale"])  # metres the render panel shows at that scale
    assert shown[0] >= world[2] - world[0] and shown[1] >= world[3] - world[1]
    assert min(shown[0] / (world[2] - world[0]), shown[1] / (world[3] - world[1])) < 1.1  # and not much more


def test_the_map_takes_most_of_the_window():
    layout = RvizLayout(robots=2, world=(0, 0, 16, 12))
    config = layout_config(layout)
    assert [p["Class"] for p in config["Panels"]] == ["rviz/Displays"]  # no Views, Time or Selection panels
    assert layout.render_size[0] > 0.7 * layout.width
    assert config["Window Geometry"]["Hide Right Dock"] is True
    with pytest.raises(ValueError, match="most of the window"):
        RvizLayout(robots=2, world=(0, 0, 16, 12), panel_width=800)
    with pytest.raises(ValueError, match="world"):
        RvizLayout(robots=2, world=(0, 0, 0, 12))


def test_the_launcher_fits_a_mission_or_a_hardware_briefing(tmp_path):
    out = tmp_path / "office.rviz"
    assert rviz_launcher.main(["--mission", "office", "--worlds", str(ROOT / "worlds"), "--robots", "3",
                               "--out", str(out), "--print"]) == 0
    config = yaml.safe_load(out.read_text())
    assert len(_groups(config)) == 4
    view = config["Visualization Manager"]["Views"]["Current"]
    x0, y0, x1, y1 = rviz_launcher.world_rect("office", ROOT / "worlds")
    assert (view["X"], view["Y"]) == pytest.approx(((x0 + x1) / 2, (y0 + y1) / 2), abs=1e-3)
    hardware = tmp_path / "hw.rviz"
    assert rviz_launcher.main(["--briefing", str(ROOT / "config" / "mission.yaml"), "--fit", "0,0",
                               "--out", str(hardware), "--print"]) == 0
    briefing = yaml.safe_load((ROOT / "config" / "mission.yaml").read_text())
    config = yaml.safe_load(hardware.read_text())
    assert len(_groups(config)) == 1 + briefing["robots"]
    view = config["Visualization Manager"]["Views"]["Current"]
    assert (view["X"], view["Y"]) == pytest.approx((briefing["goal"][0] / 2, briefing["goal"][1] / 2), abs=1e-3)
    assert rviz_launcher.main(["--robots", "2", "--print"]) == 2  # nothing to fit the view to


def test_the_shipped_config_is_the_generated_one_for_the_default_mission(tmp_path):
    generated = write_config(RvizLayout(robots=2, world=rviz_launcher.world_rect("tiny_rooms", ROOT / "worlds")),
                             tmp_path / "default.rviz")
    assert (ROOT / "config" / "bodyguards.rviz").read_text() == generated.read_text(), \
        "regenerate: rviz_launcher --mission tiny_rooms --robots 2 --out config/bodyguards.rviz --print"
