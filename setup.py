"""Package list for setuptools: bench/ plus the top-level assets/ shipped as ``bench._assets``."""

from setuptools import find_packages, setup

setup(
    packages=[*find_packages(include=["bench", "bench.*"]), "bench._assets"],
    package_dir={"bench._assets": "assets"},
)
