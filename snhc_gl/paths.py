"""Where the package's data files are, in editable and wheel installs alike."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def asset_path(name: str) -> Path:
    """Path of a file in ``assets/`` (installed as the package ``snhc_gl.assets``)."""
    path = Path(str(resources.files("snhc_gl.assets").joinpath(name)))
    if not path.exists():
        raise FileNotFoundError(f"snhc-gl asset {name!r} is missing from {path.parent}; "
                                "reinstall the package")
    return path


def shader_source(name: str) -> str:
    return resources.files("snhc_gl.shaders").joinpath(name).read_text(encoding="utf-8")
