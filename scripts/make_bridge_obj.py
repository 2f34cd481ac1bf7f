"""Writes scenarios/terrain/bridge.obj: the mesh of scenarios/bridge.toml, in the y-up
axes of a game engine or Blender export (world (x, y, z) is file (x, z, -y)).

A 200 m square of ground in 20 m quads; a road bridge along +x, 7 m wide: a ramp from
x = 20 up to 4.2 m at x = 45, a deck slab (underside 3.8 m, top 4.2 m) to x = 65, and a
ramp down to x = 90. Faces are quads and triangles, counter-clockwise from outside. The
ground has no material; the ramps and the deck's sides are `Concrete`, the deck's top
`DeckIce` (the scenario maps it to ice).
Run: python3 scripts/make_bridge_obj.py
"""
from pathlib import Path

verts: list[tuple[float, float, float]] = []
faces: list[list[int]] = []
materials: list[str | None] = []
material: str | None = None


def face(corners: list[int]) -> None:
    faces.append(corners)
    materials.append(material)


def v(x: float, y: float, z: float) -> int:
    verts.append((x, y, z))
    return len(verts)  # OBJ indices are 1-based


# Ground: 10 x 10 quads of 20 m from -100 to 100.
n, c = 10, 20.0
grid = [[v(-100 + i * c, -100 + j * c, 0.0) for i in range(n + 1)] for j in range(n + 1)]
for j in range(n):
    for i in range(n):
        face([grid[j][i], grid[j][i + 1], grid[j + 1][i + 1], grid[j + 1][i]])

w, top, under = 3.5, 4.2, 3.8


def wedge(x0: float, x1: float) -> None:
    """A ramp from its low edge at x0 to its high end at x1 (slope, sides, end)."""
    a, b, t = v(x0, -w, 0), v(x1, -w, 0), v(x1, -w, top)
    d, e, u = v(x0, w, 0), v(x1, w, 0), v(x1, w, top)
    quads = [[a, t, u, d], [b, e, u, t]]
    tris = [[a, b, t], [d, u, e]]
    if x1 < x0:  # mirrored: reverse every face
        quads = [f[::-1] for f in quads]
        tris = [f[::-1] for f in tris]
    for f in quads + tris:
        face(f)


material = "Concrete"
wedge(20.0, 45.0)
wedge(90.0, 65.0)
k = [v(45.0 if i & 1 == 0 else 65.0, -w if i & 2 == 0 else w, under if i & 4 == 0 else top) for i in range(8)]
for q in ([0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]):
    material = "DeckIce" if q == [4, 5, 7, 6] else "Concrete"
    face([k[i] for i in q])

out = Path(__file__).resolve().parent.parent / "scenarios" / "terrain" / "bridge.obj"
with out.open("w") as f:
    f.write("# scenarios/bridge.toml's ground, y up (written by scripts/make_bridge_obj.py)\n")
    f.write("o bridge\n")
    for x, y, z in verts:
        f.write(f"v {x:g} {z:g} {-y:g}\n")
    last = None
    for corners, m in zip(faces, materials):
        if m != last:
            f.write(f"usemtl {m}\n")
            last = m
        f.write("f " + " ".join(str(i) for i in corners) + "\n")
print(f"{out}: {len(verts)} vertices, {len(faces)} faces")
