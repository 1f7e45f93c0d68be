"""curvefold: design, simulate and fabricate multistable curved-crease origami shells.

Units everywhere: mm, N, MPa (N/mm²), N·mm (mJ) for energy; angles in degrees at the user-facing
surface (CLI, files), radians inside the library.
"""

__version__ = "0.1.0"
