"""The point dipole's error against finite magnets

The paper's point dipoles against the prototype's magnets as finite NdFeB cylinders
(Magpylib): the ratio dipole / finite of the normal and lateral force over the gap between the
magnets' faces and their lateral offset (1 is right; the band 0.9 to 1.1 is marked), and the
traction-margin error it causes. Needs the finite extra (pip install "upsidedown[finite]").
"""

import upsidedown as ud
from upsidedown.figures.dipole_error import dipole_error_map, plot_dipole_error_map

data = dipole_error_map(ud.prototype(), points=9, mesh_level=4)  # coarse: a quick build
plot_dipole_error_map(data)
