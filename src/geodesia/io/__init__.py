"""Reading and writing: traced paths as SWC, CSV and VTP.

Writes are atomic: data go to a temporary file in the destination folder, which is renamed
over the destination only once complete, so a failed run leaves no half-written output.
"""

from .polyline import write_csv, write_vtp
from .swc import read_swc, write_swc

__all__ = ["read_swc", "write_csv", "write_swc", "write_vtp"]
