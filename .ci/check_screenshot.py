#!/usr/bin/env python3
"""Checks that a screenshot of a report page shows the report, not a blank or broken page.

    python3 .ci/check_screenshot.py report.png

A rendered report has text (dark pixels), its plots' colours (the first two of the palette in
scenarios/runs/src/report/svg.rs, the first hands' lines and markers) and a mostly white
ground. A blank page, an error page or a page whose SVG failed to draw fails one of these.
Exits 1 naming what is missing.
"""

import sys

from PIL import Image

# the first two colours of svg.rs's PALETTE
PLOT_COLOURS = {"blue": (31, 119, 180), "orange": (255, 127, 14)}


def near(pixel, colour, tolerance=24):
    return all(abs(a - b) <= tolerance for a, b in zip(pixel, colour))


def main(path):
    image = Image.open(path).convert("RGB")
    width, height = image.size
    colours = image.getcolors(width * height)  # (count, colour) for every colour present
    n = width * height
    white = sum(c for c, p in colours if min(p) >= 245)
    dark = sum(c for c, p in colours if max(p) <= 80)
    problems = []
    if width < 800 or height < 800:
        problems.append(f"the screenshot is {width}x{height}")
    if white < 0.5 * n:
        problems.append(f"only {white / n:.1%} of the page is white ground")
    if dark < 0.002 * n:
        problems.append(f"only {dark / n:.2%} of the page is dark (text, axes)")
    for name, colour in PLOT_COLOURS.items():
        count = sum(c for c, p in colours if near(p, colour))
        if count < 200:
            problems.append(f"{count} pixels of the plots' {name}")
    print(f"{path}: {width}x{height}, {white / n:.1%} white, {dark / n:.2%} dark")
    if problems:
        print("the screenshot does not show a report: " + "; ".join(problems), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
