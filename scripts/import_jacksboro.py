#!/usr/bin/env python3
"""Convert matplotlib's sample DEM of the Jacksboro Fault into scenarios/terrain/jacksboro.npy.

Source: matplotlib ships `jacksboro_fault_dem.npz` in `matplotlib/mpl-data/sample_data/`
(int16 elevations in metres on a 3 arc-second grid, 403 x 344 samples, longitude
-84.414..-84.078, latitude 36.446..36.733; a USGS National Elevation Dataset extract,
public domain as a work of the US government; matplotlib's own licence covers its
packaging). The grid is not square in metres (3" is about 74.4 m east-west and 92.6 m
north-south at 36.6 N), and rollcage heightfields have square cells, so this script
resamples it bilinearly onto a square grid of CELL metres, first row north, and writes
float32 heights in metres above sea level.

Usage (needs numpy and matplotlib, e.g. in a venv under the repo, not needed by `make test`):
    python3 -m venv .venv && .venv/bin/pip install matplotlib numpy
    .venv/bin/python scripts/import_jacksboro.py
"""
import math
import pathlib

import numpy as np
from matplotlib import cbook

CELL = 80.0  # metres between output samples
OUT = pathlib.Path(__file__).resolve().parent.parent / "scenarios" / "terrain" / "jacksboro.npy"


def main():
    dem = cbook.get_sample_data("jacksboro_fault_dem.npz")  # an open NpzFile
    with dem:
        elev = dem["elevation"].astype(np.float64)
        lat_north = float(dem["ymin"])  # the file's "ymin" is its first (northern) row
        lat_south = float(dem["ymax"])
        d_deg = float(dem["dx"])
    rows, cols = elev.shape
    lat_mid = 0.5 * (lat_north + lat_south)
    m_per_deg = 111_200.0  # as matplotlib's hill-shading example converts degrees
    dx = d_deg * m_per_deg * math.cos(math.radians(lat_mid))
    dy = d_deg * m_per_deg
    width, height = (cols - 1) * dx, (rows - 1) * dy
    nx, ny = int(width // CELL) + 1, int(height // CELL) + 1
    # Output sample (r, c) sits at east = c * CELL, south-of-north-edge = r * CELL.
    u = np.arange(nx) * CELL / dx
    v = np.arange(ny) * CELL / dy
    c0 = np.clip(np.floor(u).astype(int), 0, cols - 2)
    r0 = np.clip(np.floor(v).astype(int), 0, rows - 2)
    fu = (u - c0)[None, :]
    fv = (v - r0)[:, None]
    a = elev[np.ix_(r0, c0)]
    b = elev[np.ix_(r0, c0 + 1)]
    c = elev[np.ix_(r0 + 1, c0)]
    d = elev[np.ix_(r0 + 1, c0 + 1)]
    out = (a * (1 - fu) * (1 - fv) + b * fu * (1 - fv) + c * (1 - fu) * fv + d * fu * fv)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    np.save(OUT, out.astype("<f4"))
    gy, gx = np.gradient(out, CELL)
    slope = np.degrees(np.arctan(np.hypot(gx, gy)))
    print(f"source {cols} x {rows} at {dx:.1f} m x {dy:.1f} m; wrote {nx} x {ny} at {CELL} m "
          f"to {OUT} ({OUT.stat().st_size} bytes); heights {out.min():.0f}..{out.max():.0f} m; "
          f"slope median {np.median(slope):.1f} deg, 90th pct {np.percentile(slope, 90):.1f} deg")


if __name__ == "__main__":
    main()
