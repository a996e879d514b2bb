"""Geometry: specimen shapes, Voronoi tessellation, clean-up, minerals, zoning (NumPy only)."""
from .assembly import Assembly, assemble, build, graded_stiffness_scale, tessellate
from .shapes import Specimen, cut_notch, disc, plate_with_hole, polygon, rectangle

__all__ = ["Assembly", "Specimen", "assemble", "build", "cut_notch", "disc", "graded_stiffness_scale",
           "plate_with_hole", "polygon", "rectangle", "tessellate"]
