#!/usr/bin/env python3
"""RViz 1.14's main window (librviz's VisualizationFrame, what the ``rviz`` binary shows) on a config,
reporting the state of every display when asked: a helper of rviz_check.py.

Usage: rviz_host.py CONFIG REPORT TRIGGER [LIFETIME]. Loads CONFIG and shows the window on
$DISPLAY; once the file TRIGGER exists, writes REPORT (JSON: the global status, each display's
path, enabled flag, status level and status entries, the window and render panel sizes) and
exits 0. Exits 3 if TRIGGER has not appeared after LIFETIME seconds (default 150). Its rviz log
(stdout, stderr) is what the caller reads for errors.
"""

import json
import os
import sys
import time

from python_qt_binding.QtCore import QTimer
from python_qt_binding.QtWidgets import QApplication, QWidget
from rviz import bindings as rviz


def statuses(prop, path):
    """Path, enabled flag, status level and entries (and a marker display's namespaces) of every
    display under ``prop`` that has a status list."""
    found = []
    children = [prop.childAt(i) for i in range(prop.numChildren())]
    namespaces = [c for c in children if c.getName() == "Namespaces"]
    for child in children:
        name = child.getName()
        if name.startswith("Status:"):
            entries = [{"name": child.childAt(j).getName(), "text": str(child.childAt(j).getValue())}
                       for j in range(child.numChildren())]
            found.append({"display": "/".join(path), "enabled": bool(prop.getValue()),
                          "level": name.split(":", 1)[1].strip(), "entries": entries,
                          "namespaces": [namespaces[0].childAt(j).getName() for j in range(namespaces[0].numChildren())]
                          if namespaces else []})
        else:
            found += statuses(child, [*path, name])
    return found


def report(frame):
    root = frame.getManager().getRootDisplayGroup()
    glob = [root.childAt(i).getName() for i in range(root.numChildren())
            if root.childAt(i).getName().startswith("Global Status")]
    render = [w for w in frame.findChildren(QWidget)
              if w.metaObject().className() == "rviz::RenderPanel" and w.isVisible()]
    return {"global": glob[0].split(":", 1)[1].strip() if glob else "missing",
            "displays": statuses(root, []),
            "window": [frame.width(), frame.height()],
            "render": [render[0].width(), render[0].height()] if render else [0, 0]}


def main():
    config_path, report_path, trigger = sys.argv[1:4]
    lifetime = float(sys.argv[4]) if len(sys.argv) > 4 else 150.0
    app = QApplication(sys.argv[:1])
    frame = rviz.VisualizationFrame()
    frame.setSplashPath("")
    frame.initialize()
    config = rviz.Config()
    rviz.YamlConfigReader().readFile(config, config_path)
    frame.load(config)
    frame.show()
    start = time.monotonic()
    result = {"code": 3}

    def poll():
        if os.path.exists(trigger):
            with open(report_path, "w") as out:
                json.dump(report(frame), out, indent=1)
            result["code"] = 0
            app.quit()
        elif time.monotonic() - start > lifetime:
            app.quit()

    timer = QTimer()
    timer.timeout.connect(poll)
    timer.start(200)
    app.exec_()
    return result["code"]


if __name__ == "__main__":
    sys.exit(main())
