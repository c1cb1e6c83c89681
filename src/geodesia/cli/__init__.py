"""The ``geodesia`` command line: metrics, distance maps, traces and segmentations of
images and volumes on disk, one file or many (dask.distributed), geodesic flattening and
canonical forms of triangle meshes, and the demo::

    geodesia demo [-o DIR]
    geodesia metric IN -o OUT --kind vesselness|intensity|gradient|background|structure-tensor
    geodesia distance IN --seeds z,y,x ... -o OUT [--labels LABELS]
    geodesia trace IN --points z,y,x z,y,x ... -o trace.swc
    geodesia segment IN --seeds seeds.csv -o labels.nii.gz
    geodesia batch 'scans/*.nii.gz' --task trace --points-from seeds/ -o out/
    geodesia flatten MESH -o OUT [--method smacof|mds] [--landmarks N] [--max-iterations N]
    geodesia canonical MESH -o OUT [--method smacof|mds] [--landmarks N] [--max-iterations N]
    geodesia shapes DIR --out scores.csv [--matrix D.npy] [--sources N] [--rerank]

Exit codes: 0 success, 1 processing error (the message names the file and the cause),
2 usage error. ``--debug`` shows tracebacks.
"""

from typing import TYPE_CHECKING

from .._lazy import attach

if TYPE_CHECKING:
    from .entry import main

__getattr__, __dir__, __all__ = attach(__name__, {"main": "entry"})
