"""The wheel carries every subpackage of the source tree (a missing one breaks only the
installed program, which is what `make test` tests)."""

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_source_package_is_listed_in_pyproject():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
                 ["packages"])
    source = {".".join(p.parent.relative_to(ROOT).parts)
              for p in (ROOT / "snhc_gl").rglob("__init__.py")}
    assert source <= listed, sorted(source - listed)
