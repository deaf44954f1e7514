"""Python package setup for catkin (catkin_python_setup)."""

from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(
    **generate_distutils_setup(
        packages=[
            "bodyguards",
            "bodyguards.agent",
            "bodyguards.bench",
            "bodyguards.graph",
            "bodyguards.platform",
            "bodyguards.record",
            "bodyguards.ros",
            "bodyguards.sim",
            "bodyguards.strategy",
            "bodyguards.strategy.baselines",
            "bodyguards.tablet",
            "bodyguards.viz",
            "bodyguards.world",
        ],
        package_dir={"": "src"},
        package_data={"bodyguards.tablet": ["static/*.html", "static/*.js", "static/*.css"]},
    )
)
