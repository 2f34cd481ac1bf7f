"""Drive a car over the demo scene from Python and plot its path (needs matplotlib,
which ``make python-setup`` installs into .venv; the plot is drawn with the headless
Agg backend and written as a PNG).

    .venv/bin/python examples/python/drive_and_plot.py [out.png]
"""

import sys

import numpy as np

import rollcage


def main() -> None:
    terrain = rollcage.Terrain.scene("demo")
    car = rollcage.Vehicle(terrain, rollcage.VehicleParams.sedan(), dt=1.0 / 240.0)
    positions: list[np.ndarray] = []
    speeds: list[float] = []
    for k in range(60 * 20):  # 20 s in 1/60 s frames of 4 steps
        t = k / 60.0
        car.set_controls(throttle=0.8 if t < 12 else 0.0, brake=0.6 if t > 15 else 0.0, steer=0.4 * np.sin(0.3 * t))
        car.step(4)
        positions.append(car.position)
        speeds.append(car.speed)
    path = np.array(positions)  # (frames, 3) m, world
    print(f"final position {path[-1].round(2)} m, top speed {max(speeds):.1f} m/s")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: pip install matplotlib to get the plot")
        return
    fig, ax = plt.subplots(figsize=(6, 6))
    sc = ax.scatter(path[:, 0], path[:, 1], c=speeds, s=2, cmap="viridis")
    fig.colorbar(sc, label="speed (m/s)")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("sedan on the demo scene, 20 s")
    out = sys.argv[1] if len(sys.argv) > 1 else "drive_path.png"
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
