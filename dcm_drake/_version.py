"""The package version, in this one place (pyproject.toml reads it; ``dcm_drake.__version__``)."""

__version__ = "0.1.0"
