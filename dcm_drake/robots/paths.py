"""Where a description's files are: ``package://`` URLs, package-map locations, the cache."""

from __future__ import annotations

import importlib.metadata
import importlib.util
import os
from pathlib import Path

#: Environment variable naming the run-time cache directory (converted meshes).
CACHE_ENV = "DCM_DRAKE_CACHE_DIR"


def cache_dir() -> Path:
    """``$DCM_DRAKE_CACHE_DIR``, else ``$XDG_CACHE_HOME/dcm_drake``, else ``~/.cache/dcm_drake``."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "dcm_drake"


def package_location(name: str, description) -> Path:
    """The directory of package ``name`` from the description's ``package_map``."""
    if name not in description.package_map:
        raise ValueError(
            f"robot description {description.name}: package {name!r} is not in its package_map "
            f"(has: {', '.join(description.package_map) or 'none'})"
        )
    location = description.package_map[name]
    if location.startswith("dist:"):
        distribution, _, inner = location[len("dist:"):].partition("/")
        try:
            root = importlib.metadata.distribution(distribution)
        except importlib.metadata.PackageNotFoundError:
            need = description.requires or distribution
            raise FileNotFoundError(
                f"robot {description.name} needs the Python package {distribution!r}, which is not "
                f"installed: pip install '{need}'"
            ) from None
        path = Path(root.locate_file(inner))
    elif location.startswith("module:"):
        module = location[len("module:"):]
        try:
            spec = importlib.util.find_spec(module)
        except ModuleNotFoundError:
            spec = None
        if spec is None or not spec.submodule_search_locations:
            raise FileNotFoundError(
                f"robot description {description.name}: package_map {name!r} names the Python "
                f"package {module!r}, which cannot be imported"
            )
        path = Path(list(spec.submodule_search_locations)[0])
    else:
        path = Path(description.base_dir or ".") / location
    if not path.is_dir():
        raise FileNotFoundError(f"robot description {description.name}: package {name!r} directory not found: {path}")
    return path


def resolve_url(url: str, description) -> Path:
    """A ``package://name/rest`` URL (``package:///name/rest`` too) or a description-relative path."""
    if url.startswith("package://"):
        name, _, rest = url[len("package://"):].lstrip("/").partition("/")
        return package_location(name, description) / rest
    if url.startswith("file://"):
        return Path(url[len("file://"):])
    path = Path(url)
    return path if path.is_absolute() else Path(description.base_dir or ".") / path
