"""curvefold.io: files for fabrication and inspection, all in mm.

* ``pattern``: crease patterns for the laser cutter (SVG, DXF) and a DXF reader;
* ``handles``: watertight slotted handle solids, thickened surfaces, binary STL;
* ``meshes``: surface meshes of states (OBJ, PLY, VTU) and a reader.
"""
