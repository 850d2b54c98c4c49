"""Regenerate docs/welcome_sheet.png: frames of the default face saying the paper's Fig. 5
sentence, "Welcome to here", each labelled with its time and the phoneme sounding.

    python scripts/make_readme_sheet.py
"""

from __future__ import annotations

import json
import sys
import tempfile
from pathlib import Path

from PIL import Image, ImageDraw

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from snhc_gl import pipeline  # noqa: E402
from snhc_gl.engine import SayOptions  # noqa: E402
from snhc_gl.engine.request import Targets

CROP = (150, 130, 380, 360)  # head and shoulders of the default face
COLS, CELL = 7, 180


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        pipeline.say("Welcome to here", SayOptions(targets=Targets(frames=Path(d) / "f", trace=Path(d) / "t.json")))
        trace = json.loads((Path(d) / "t.json").read_text())
        files = sorted((Path(d) / "f").glob("frame_*.png"))
        rows = (len(files) + COLS - 1) // COLS
        sheet = Image.new("RGB", (COLS * CELL, rows * (CELL + 16)), "white")
        draw = ImageDraw.Draw(sheet)
        for i, f in enumerate(files):
            t = trace["frames"][i]["time"]
            ph = next((p for p in trace["phonemes"] if p["start"] <= t < p["end"]),
                      trace["phonemes"][-1])
            cell = Image.open(f).crop(CROP).resize((CELL, CELL), Image.LANCZOS)
            x, y = (i % COLS) * CELL, (i // COLS) * (CELL + 16)
            sheet.paste(cell, (x, y + 16))
            label = ph.get("part", ph["symbol"]) if ph["symbol"] != "_" else "sil"
            draw.text((x + 4, y + 2), f"{i:2d}  {t:.3f}s  /{label}/  v{ph['viseme']}",
                      fill="black")
    out = ROOT / "docs" / "welcome_sheet.png"
    sheet.save(out, optimize=True)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
