"""curvefold.viz: off-screen pictures (``states``: shell states in 3D, the flat pattern)."""
