"""Where the package's files are: the data it ships (robot models, ...) and the user's cache directory.

Data files are found through :mod:`importlib.resources`, so they are found wherever the package is
installed: a wheel, an editable install, a Docker image. The top-level ``models/`` folder of the
repository is installed as the package ``dcm_drake.models`` (``package-dir`` in pyproject.toml). The
one exception is a plain source checkout that was never installed, where ``dcm_drake.models`` does
not exist: there ``models/`` is taken from beside the package, and only when the checkout's
``pyproject.toml`` is there too, so an installed package with files left out fails loudly instead.

Nothing is ever written next to the data files. Run-time caches go to :func:`cache_dir`.
"""

from __future__ import annotations

import importlib.resources
import os
from pathlib import Path

MODELS_PACKAGE = "dcm_drake.models"
CACHE_DIR_ENV = "DCM_DRAKE_CACHE_DIR"
_PACKAGE_DIR = Path(__file__).resolve().parent


def data_dir(package: str) -> Path:
    """The folder of a data package shipped with dcm_drake (e.g. ``dcm_drake.models``), as a
    filesystem path (Drake's parser reads files by path)."""
    try:
        root = importlib.resources.files(package)
    except ModuleNotFoundError:
        root = _source_checkout_dir(package)
    if not isinstance(root, Path):  # e.g. a zipped install: Drake cannot parse from inside a zip
        raise RuntimeError(f"{package} is not on the filesystem ({root}); install dcm_drake unzipped")
    return root


def data_file(package: str, name: str) -> Path:
    """A file of a data package shipped with dcm_drake; a clear error naming it if it is missing."""
    root = data_dir(package)
    path = root / name
    if not path.is_file():
        available = sorted(p.name for p in root.iterdir() if p.is_file() and p.suffix != ".py")
        raise FileNotFoundError(f"{name!r} not found in {package} ({root}); available: {available}")
    return path


def model_path(name: str = "humanoid.urdf") -> Path:
    """A robot model file from ``models/`` (installed as ``dcm_drake.models``)."""
    return data_file(MODELS_PACKAGE, name)


def cache_dir() -> Path:
    """The directory for run-time caches (created if missing): ``$DCM_DRAKE_CACHE_DIR`` if set, else
    ``$XDG_CACHE_HOME/dcm_drake``, else ``~/.cache/dcm_drake``. Never site-packages or the current
    directory."""
    override = os.environ.get(CACHE_DIR_ENV)
    if override:
        path = Path(override).expanduser()
        if not path.is_absolute():
            # A relative path would put the cache wherever the program happens to be started.
            raise ValueError(f"{CACHE_DIR_ENV} must be an absolute path, got {override!r}")
    else:
        xdg = os.environ.get("XDG_CACHE_HOME", "")
        # The XDG base directory spec: an empty or relative XDG_CACHE_HOME is ignored.
        base = Path(xdg) if xdg and Path(xdg).is_absolute() else Path.home() / ".cache"
        path = base / "dcm_drake"
    path.mkdir(parents=True, exist_ok=True)
    return path


def _source_checkout_dir(package: str) -> Path:
    """``dcm_drake.models`` in a checkout that was never installed: ``<checkout>/models``."""
    checkout = _PACKAGE_DIR.parent
    if package != MODELS_PACKAGE or not (checkout / "pyproject.toml").is_file():
        raise ModuleNotFoundError(
            f"{package} is missing from the installed dcm_drake ({_PACKAGE_DIR}): the package was built "
            "without its data files; reinstall it (pip install dcm_drake, or pip install . in the repository)"
        )
    return checkout / "models"
