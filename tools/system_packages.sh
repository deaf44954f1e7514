#!/usr/bin/env bash
# Installs the system packages BodyGuards builds on, and only those that are missing.
#   Debian 12: ROS 1 core from Debian's own ros-* / lib* / python3-* packages.
#   Ubuntu 20.04: ROS Noetic from /opt/ros/noetic (ros-noetic-* packages).
# Both: rviz (with its Python bindings), Xvfb and ImageMagick for the RViz check
# (test/rostest/rviz_check.test: rviz under a virtual X server, a screenshot with `import`).
# Debian 12: chromium and chromium-driver for the tablet page's real-browser test
# (test/python/test_tablet_browser.py drives /usr/bin/chromium through /usr/bin/chromedriver).
# Both: iproute2 and nftables for the field link's test hosts (network namespaces, veth, tc; nftables
# drops packets at random where the kernel has no netem: test/python/test_field_netns.py).
set -euo pipefail

COMMON=(cmake make g++ pkg-config python3-dev python3-venv libopencv-dev libeigen3-dev
        pybind11-dev libgtest-dev xvfb imagemagick iproute2 nftables)

if [[ -d /opt/ros/noetic ]]; then
  PACKAGES=("${COMMON[@]}" ros-noetic-ros-base ros-noetic-nav-msgs ros-noetic-geometry-msgs
            ros-noetic-visualization-msgs ros-noetic-nodelet ros-noetic-pluginlib
            ros-noetic-rostest ros-noetic-rosbag ros-noetic-message-generation ros-noetic-message-runtime
            ros-noetic-ompl ros-noetic-actionlib ros-noetic-move-base-msgs ros-noetic-tf2-ros
            ros-noetic-tf2-msgs ros-noetic-diagnostic-msgs python3-catkin-lint ros-noetic-rviz)
else
  PACKAGES=("${COMMON[@]}" catkin ros-base-dev libroscpp-dev python3-rospy rosbash
            libnav-msgs-dev python3-nav-msgs libgeometry-msgs-dev python3-geometry-msgs
            libvisualization-msgs-dev python3-visualization-msgs libstd-msgs-dev
            libnodeletlib-dev pluginlib-dev python3-rostest python3-rosbag ros-message-generation
            ros-message-runtime libompl-dev catkin-lint python3-actionlib python3-move-base-msgs
            python3-tf2-ros python3-tf2-msgs python3-sensor-msgs python3-diagnostic-msgs
            rviz python3-rviz chromium chromium-driver)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "system packages: all ${#PACKAGES[@]} present"
  exit 0
fi

echo "system packages: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "error: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
