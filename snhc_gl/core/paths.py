"""Where the package's data files are: in a wheel or editable install the folder `assets/`
is the package `snhc_gl.assets`; in a plain source checkout it is beside `snhc_gl/`."""

from __future__ import annotations

import functools
import os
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


def cache_folder(kind: str) -> Path:
    """Where snhc-gl keeps what it made once and may make again (fitted faces, mattes,
    patched voices): $XDG_CACHE_HOME/snhc-gl/KIND (~/.cache by default)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "snhc-gl" / kind


def shader_source(name: str) -> str:
    return resources.files("snhc_gl.shaders").joinpath(name).read_text(encoding="utf-8")
