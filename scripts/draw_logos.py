"""Draws the project's logo textures (drake_models/textures/logo_<name>.png).

The cups of the scenarios carry these logos and perception tells them apart with SIFT, so each
logo is drawn to be rich in corners and strokes (SIFT keypoints), asymmetric (a homography can be
fitted unambiguously) and unlike the others (few cross-matches). A fixed seed per logo makes the
files reproducible: `python scripts/draw_logos.py` rewrites identical PNGs.
"""
from __future__ import annotations

import argparse
import logging
import math
from pathlib import Path
from typing import Callable

import cv2
import numpy as np

SIZE = 512
INK = {
    "orbit": [(150, 40, 10), (20, 20, 20), (0, 120, 220)],
    "stripes": [(30, 30, 30), (40, 140, 0), (130, 0, 140)],
    "chevron": [(20, 20, 160), (20, 20, 20), (140, 100, 0)],
}
TEXTURES = Path(__file__).resolve().parents[1] / "drake_models" / "textures"


def _scatter(canvas: np.ndarray, rng: np.random.Generator, colours: list[tuple[int, int, int]], count: int) -> None:
    """Small random polygons and ticks: local, non-repeating structure that SIFT keypoints lock on to."""
    for _ in range(count):
        cx, cy = rng.integers(20, SIZE - 20, size=2)
        n = int(rng.integers(3, 6))
        angles = np.sort(rng.uniform(0, 2 * math.pi, n))
        radii = rng.uniform(5, 16, n)
        pts = np.stack([cx + radii * np.cos(angles), cy + radii * np.sin(angles)], axis=1).astype(np.int32)
        colour = colours[int(rng.integers(len(colours)))]
        if rng.random() < 0.5:
            cv2.fillPoly(canvas, [pts], colour, cv2.LINE_AA)
        else:
            cv2.polylines(canvas, [pts], True, colour, 2, cv2.LINE_AA)


def _orbit(canvas: np.ndarray, rng: np.random.Generator) -> None:
    blue, black, orange = INK["orbit"]
    centre = (230, 250)
    cv2.circle(canvas, centre, 70, blue, -1, cv2.LINE_AA)
    cv2.circle(canvas, (205, 225), 22, (255, 255, 255), -1, cv2.LINE_AA)
    for i, (axes, angle) in enumerate([((190, 70), 20), ((170, 55), -35), ((120, 200), 75)]):
        cv2.ellipse(canvas, centre, axes, angle, 0, 330 - 40 * i, black, 5, cv2.LINE_AA)
        t = math.radians(angle + 300 - 40 * i)
        moon = (int(centre[0] + axes[0] * math.cos(t) * 0.98), int(centre[1] + axes[1] * math.sin(t) * 0.98))
        cv2.circle(canvas, moon, 16 - 3 * i, orange, -1, cv2.LINE_AA)
    cv2.putText(canvas, "ORBIT", (300, 480), cv2.FONT_HERSHEY_TRIPLEX, 2.0, black, 4, cv2.LINE_AA)
    cv2.putText(canvas, "LAB 73", (20, 60), cv2.FONT_HERSHEY_SCRIPT_COMPLEX, 1.6, blue, 3, cv2.LINE_AA)
    _scatter(canvas, rng, [black, orange, blue], 45)


def _stripes(canvas: np.ndarray, rng: np.random.Generator) -> None:
    black, green, purple = INK["stripes"]
    x = -SIZE
    widths = rng.integers(8, 34, size=40)
    for i, w in enumerate(widths):
        colour = (black, green, purple)[i % 3]
        pts = np.array([[x, 300], [x + w, 300], [x + w + 300, 0], [x + 300, 0]], np.int32)
        cv2.fillPoly(canvas, [pts], colour, cv2.LINE_AA)
        x += int(w) + int(rng.integers(10, 30))
    cv2.rectangle(canvas, (0, 300), (SIZE, SIZE), (255, 255, 255), -1)
    for i in range(6):
        y0 = 320 + 30 * i
        cv2.rectangle(canvas, (30 + 25 * i, y0), (30 + 25 * i + 120 - 15 * i, y0 + 18), black, -1)
    cv2.putText(canvas, "STRIPES", (240, 400), cv2.FONT_HERSHEY_DUPLEX, 1.5, purple, 3, cv2.LINE_AA)
    cv2.putText(canvas, "#4", (380, 490), cv2.FONT_HERSHEY_PLAIN, 4.0, green, 5, cv2.LINE_AA)
    _scatter(canvas, rng, [black, green, purple], 30)


def _chevron(canvas: np.ndarray, rng: np.random.Generator) -> None:
    red, black, teal = INK["chevron"]
    for i in range(5):
        y = 60 + 55 * i
        thickness = 26 - 4 * i
        pts = np.array([[40 + 12 * i, y + 90], [256, y - 10 * i], [470 - 30 * i, y + 90]], np.int32)
        cv2.polylines(canvas, [pts], False, (red, black, teal)[i % 3], thickness, cv2.LINE_AA)
    star = np.array([[80 + 40 * math.cos(a) * (1 if k % 2 else 0.45), 420 + 40 * math.sin(a) * (1 if k % 2 else 0.45)]
                     for k, a in enumerate(np.linspace(0, 2 * math.pi, 11)[:-1])], np.int32)
    cv2.fillPoly(canvas, [star], red, cv2.LINE_AA)
    cv2.putText(canvas, "CHEVRON", (150, 440), cv2.FONT_HERSHEY_COMPLEX_SMALL, 2.4, black, 3, cv2.LINE_AA)
    cv2.putText(canvas, "v2.1", (330, 495), cv2.FONT_HERSHEY_SIMPLEX, 1.2, teal, 3, cv2.LINE_AA)
    _scatter(canvas, rng, [red, black, teal], 40)


LOGOS: dict[str, tuple[int, Callable[[np.ndarray, np.random.Generator], None]]] = {
    "orbit": (11, _orbit),
    "stripes": (23, _stripes),
    "chevron": (37, _chevron),
}


def draw_logo(name: str) -> np.ndarray:
    """The BGR image of logo `name`, drawn deterministically."""
    seed, painter = LOGOS[name]
    canvas = np.full((SIZE, SIZE, 3), 255, np.uint8)
    painter(canvas, np.random.default_rng(seed))
    cv2.rectangle(canvas, (3, 3), (SIZE - 4, SIZE - 4), (40, 40, 40), 6)
    return canvas


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=TEXTURES, help="directory for logo_<name>.png")
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    args.out.mkdir(parents=True, exist_ok=True)
    for name in LOGOS:
        path = args.out / f"logo_{name}.png"
        cv2.imwrite(str(path), draw_logo(name))
        logging.info("wrote %s", path)


if __name__ == "__main__":
    main()
