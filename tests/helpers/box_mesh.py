"""The open box the co-simulation tests drop their beds into (``from box_mesh import
box_mesh``): centred on the z axis, floor at z = 0, 8 shared vertices and 10 triangles.
(The library's :func:`hislo.dem.geometry.open_box_mesh` builds a box with separate
vertices per side and parts; the tests' measured figures are for this one.)"""

import numpy as np


def box_mesh(lx, ly, lz):
    """Open box lx x ly [m], floor at z = 0 and four walls up to lz [m] (10 triangles)."""
    x, y = lx / 2, ly / 2
    v = np.array([[-x, -y, 0], [x, -y, 0], [x, y, 0], [-x, y, 0],
                  [-x, -y, lz], [x, -y, lz], [x, y, lz], [-x, y, lz]], float)
    f = [[0, 1, 2], [0, 2, 3]]
    for a, b in ((0, 1), (1, 2), (2, 3), (3, 0)):
        f += [[a, b, b + 4], [a, b + 4, a + 4]]
    return v, np.array(f)
