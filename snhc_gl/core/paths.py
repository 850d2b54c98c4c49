"""Where the package's data files are: in a wheel or editable install the folder `assets/`
is the package `snhc_gl.assets`; in a plain source checkout it is beside `snhc_gl/`."""

from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path


@functools.cache
def _assets_dir() -> Path:
    try:
        return Path(str(resources.files("snhc_gl.assets")))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parents[2] / "assets"


def asset_path(name: str) -> Path:
    """Path of a file in ``assets/``."""
    path = _assets_dir() / name
    if not path.exists():
        raise FileNotFoundError(f"snhc-gl asset {name!r} is missing from {path.parent}; "
                                "reinstall the package")
    return path


def shader_source(name: str) -> str:
    return resources.files("snhc_gl.shaders").joinpath(name).read_text(encoding="utf-8")
