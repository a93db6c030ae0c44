"""Write scenes/design/sculpted.stl: a disc-topology target surface not built from a formula in the code --
an irregular outline (radius 1 + 0.12 cos(3 theta + 0.5) + 0.07 sin(5 theta)), meshed by the project's mesher at
edge 0.06, lifted by six random smooth bumps (heights -0.12..0.18, widths 0.25..0.45, seed 20) plus
uniform noise of +-0.002 per vertex, written once as a binary STL (every facet with its own points, as
scanners and sculpting tools write it).  Run: ``python tools/make_sculpted_target.py``."""
import os

import meshio
import numpy as np

from morphsim.geometry.domain import Polygon
from morphsim.geometry.mesh import conforming_mesh


def main(path=os.path.join(os.path.dirname(__file__), "..", "scenes", "design", "sculpted.stl")):
    rng = np.random.default_rng(20)
    th = np.linspace(0, 2 * np.pi, 180, endpoint=False)
    r = 1 + 0.12 * np.cos(3 * th + 0.5) + 0.07 * np.sin(5 * th)
    m = conforming_mesh(Polygon(np.stack([r * np.cos(th), r * np.sin(th)], 1).tolist()), 0.06)
    x, y = m.V[:, 0], m.V[:, 1]
    z = np.zeros(len(x))
    for _ in range(6):
        c = rng.uniform(-0.6, 0.6, 2)
        h = rng.uniform(-0.12, 0.18)
        w = rng.uniform(0.25, 0.45)
        z += h * np.exp(-((x - c[0]) ** 2 + (y - c[1]) ** 2) / (2 * w * w))
    z += rng.uniform(-0.002, 0.002, len(z))
    P = np.stack([x, y, z], 1)
    soup = P[m.T].reshape(-1, 3)
    meshio.write(path, meshio.Mesh(soup, [("triangle", np.arange(len(soup)).reshape(-1, 3))]), binary=True)
    print(f"{path}: {len(m.T)} facets, z in [{z.min():.3f}, {z.max():.3f}]")


if __name__ == "__main__":
    main()
