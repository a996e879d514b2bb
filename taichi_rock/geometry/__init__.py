"""Geometry: specimen shapes, Voronoi tessellation, clean-up, minerals, zoning (NumPy only)."""
from .assembly import Assembly, assemble, build, tessellate
from .grading import graded_stiffness_scale, grain_joint_density, uniform_joint_density
from .shapes import Specimen, cut_notch, disc, plate_with_hole, polygon, rectangle

__all__ = ["Assembly", "Specimen", "assemble", "build", "cut_notch", "disc", "graded_stiffness_scale",
           "grain_joint_density", "plate_with_hole", "polygon", "rectangle", "tessellate", "uniform_joint_density"]
