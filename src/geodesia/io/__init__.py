"""Reading and writing (no solver is loaded here; names load on first use): images and volumes with their geometry (PNG, TIFF, NIfTI, NRRD,
MetaImage, DICOM series), triangle meshes (OFF, OBJ, PLY, VTP, STL), traced paths as SWC,
CSV and VTP.

Writes are atomic: data go to a temporary file in the destination folder, which is renamed
over the destination only once complete, so a failed run leaves no half-written output.
"""

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .images import Image, image_suffix, read_image, write_image
    from .meshes import read_mesh, write_mesh
    from .polyline import write_csv, write_vtp
    from .swc import read_swc, write_swc

__getattr__, __dir__, __all__ = attach(
    __name__,
    {
        "Image": "images",
        "image_suffix": "images",
        "read_image": "images",
        "read_mesh": "meshes",
        "read_swc": "swc",
        "write_csv": "polyline",
        "write_image": "images",
        "write_mesh": "meshes",
        "write_swc": "swc",
        "write_vtp": "polyline",
    },
)
