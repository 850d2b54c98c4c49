"""Regenerate assets/mouth_interior.png, the texture of the mouth interior layer.

    python scripts/make_mouth_texture.py

A 256x256 RGBA image in four horizontal bands (snhc_gl/mouth.py maps each band onto a quad):
rows 0-127 the cavity (darkest at the back, lit toward the rim, redder toward the
tongue at the bottom), 128-175 the upper
teeth (biting edge at the bottom), 176-223 the lower teeth (edge at the top, in shadow),
224-255 the tongue tip (rounded top, transparent around it). Teeth are drawn dimmer than
white: inside a mouth they are in shadow, and bright teeth look pasted on.
"""

from pathlib import Path

import numpy as np
from PIL import Image

W = 256
OUT = Path(__file__).resolve().parents[1] / "assets" / "mouth_interior.png"


def cavity(h: int) -> np.ndarray:
    """Depth: the back of the mouth (the middle of the opening, a little above its centre)
    darkest, lit toward the rim where the inner lips and cheeks catch the light, the floor
    (the tongue's body) redder; darker toward the corners, where the cheeks shade it."""
    y = np.linspace(0, 1, h)[:, None]
    x = np.linspace(-1, 1, W)[None, :]
    deep, rim, floor = np.array([10, 3, 5]), np.array([92, 38, 42]), np.array([120, 52, 58])
    r = np.sqrt((x / 0.8) ** 2 + ((y - 0.42) / 0.42) ** 2)
    lit = np.clip((r - 0.25) / 0.75, 0, 1) ** 1.5
    col = deep + (rim - deep) * lit[..., None]
    col = col + (floor - col) * (np.clip((y - 0.55) / 0.45, 0, 1) ** 2)[..., None]
    col = col * (1 - 0.35 * x ** 4)[..., None]
    return np.dstack([col, np.full((h, W), 255)])


def teeth(h: int, widths: list[float], shade: float, edge_at_bottom: bool) -> np.ndarray:
    """A row of teeth across the band; `widths` from the middle outward (one side)."""
    y = (np.arange(h) + 0.5) / h
    if not edge_at_bottom:
        y = y[::-1]
    x = (np.arange(W) + 0.5) / W * 2 - 1  # -1..1
    edges = np.cumsum([0.0] + widths)
    edges = edges / edges[-1]
    band = np.zeros((h, W, 4))
    ax = np.abs(x)
    k = np.clip(np.searchsorted(edges, ax) - 1, 0, len(widths) - 1)
    lo, hi = edges[k], edges[k + 1]
    u = (ax - lo) / (hi - lo)  # 0..1 across each tooth
    # Each tooth's biting edge is rounded at its corners; outer teeth are shorter.
    length = 0.95 - 0.1 * k / len(widths)
    corner = 0.12 * (1 - np.sin(np.pi * u)) ** 2
    inside = y[:, None] < (length - corner)[None, :]
    base = np.array([236, 226, 204]) * shade
    light = (0.85 + 0.15 * np.sin(np.pi * u)) * (1 - 0.3 * ax)  # rounded, darker outward
    gum = np.clip((0.18 - y) / 0.18, 0, 1)[:, None]  # gum colour at the root
    rgb = base[None, None, :] * light[None, :, None]
    rgb = rgb * (1 - gum[..., None]) + np.array([150, 70, 75]) * shade * gum[..., None]
    gap = np.exp(-(np.minimum(u, 1 - u) / 0.05) ** 2)[None, :]  # soft line between teeth
    rgb = rgb * (1 - 0.22 * gap[..., None])
    band[..., :3] = rgb
    band[..., 3] = np.where(inside, 255, 0)
    return band


def tongue(h: int) -> np.ndarray:
    y = (np.arange(h) + 0.5) / h
    x = (np.arange(W) + 0.5) / W * 2 - 1
    top = 0.9 * x ** 2  # parabola: rounded tip
    inside = y[:, None] > top[None, :]
    col = np.array([200, 96, 104]) * (0.8 + 0.2 * (1 - np.abs(x)))[None, :, None]
    col = col * np.ones((h, 1, 1))
    col = col * (1 - 0.25 * y)[:, None, None]
    band = np.zeros((h, W, 4))
    band[..., :3] = col
    band[..., 3] = np.where(inside, 255, 0)
    return band


def main() -> None:
    img = np.concatenate([
        cavity(128),
        teeth(48, [1.0, 0.8, 0.75, 0.7], 0.92, edge_at_bottom=True),
        teeth(48, [0.7, 0.7, 0.65, 0.6], 0.75, edge_at_bottom=False),
        tongue(32),
    ])
    Image.fromarray(np.clip(img, 0, 255).astype(np.uint8), "RGBA").save(OUT, optimize=True)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
