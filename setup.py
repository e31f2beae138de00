"""The package list, which pyproject.toml cannot express: the packages found under dcm_drake/ (data-only
folders such as dcm_drake/robots/ included, when present), plus the top-level models/ folder mapped to
dcm_drake.models (see [tool.setuptools] package-dir). Everything else is in pyproject.toml."""

from setuptools import find_namespace_packages, setup

setup(packages=find_namespace_packages(include=["dcm_drake", "dcm_drake.*"], exclude=["*.__pycache__"]) + ["dcm_drake.models"])
