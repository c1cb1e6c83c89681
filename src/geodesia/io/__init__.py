"""Reading and writing: images and volumes with their geometry (PNG, TIFF, NIfTI, NRRD,
MetaImage, DICOM series), triangle meshes (OFF, OBJ, PLY, VTP, STL), traced paths as SWC,
CSV and VTP.

Writes are atomic: data go to a temporary file in the destination folder, which is renamed
over the destination only once complete, so a failed run leaves no half-written output.
"""

from .images import Image, read_image, write_image
from .meshes import read_mesh, write_mesh
from .polyline import write_csv, write_vtp
from .swc import read_swc, write_swc

__all__ = ["Image", "read_image", "read_mesh", "read_swc", "write_csv", "write_image", "write_mesh", "write_swc", "write_vtp"]
