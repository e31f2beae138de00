"""Where a description's files are: ``package://`` URLs and package-map locations."""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

from dcm_drake.resources import data_dir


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
        path = data_dir(location[len("module:"):])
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
