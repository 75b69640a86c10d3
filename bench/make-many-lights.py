#!/usr/bin/env python3
"""Writes bench/monastery-64-lights.rayme.json: 64 range-limited point lights on an 8x8 grid
over the monastery's floor plan (bounds from `rayme info`), 12 units up, each reaching 28 units,
so every point is lit by a few lights and most lights are culled before any shadow ray."""
import json, pathlib
lo, hi = (-69.7, -61.5), (54.8, 59.5)
lights = []
for i in range(8):
    for j in range(8):
        x = lo[0] + (i + 0.5) * (hi[0] - lo[0]) / 8
        z = lo[1] + (j + 0.5) * (hi[1] - lo[1]) / 8
        lights.append({"type": "point", "name": f"lamp-{i}-{j}", "position": [round(x, 2), 12.0, round(z, 2)],
                       "color": [0.5, 0.45, 0.35], "attenuation": [1.0, 0.0, 0.004], "range": 28.0})
out = pathlib.Path(__file__).resolve().parent.parent / "bench" / "monastery-64-lights.rayme.json"
out.write_text(json.dumps({"ambient": [0.1, 0.1, 0.12], "lights": lights}, indent=1) + "\n")
print(out)
