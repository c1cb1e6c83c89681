"""PLY triangle meshes read with numpy (ASCII and binary, either byte order).

VTK's PLY reader, behind pyvista, crashes the process on a truncated or corrupt file;
this reader checks the header's element counts against the bytes the file holds first,
and every error is a ``ValueError`` naming the file.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

__all__ = ["read_ply"]

_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
    "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}  # fmt: skip
_FORMATS = {"ascii": "", "binary_little_endian": "<", "binary_big_endian": ">"}
_MAX_HEADER = 1 << 16


class _Element:
    """One ``element NAME COUNT`` with its properties: (name, dtype) or (name, count dtype, item dtype)."""

    def __init__(self, name: str, count: int) -> None:
        self.name, self.count = name, count
        self.props: list[tuple[str, str] | tuple[str, str, str]] = []

    @property
    def fixed(self) -> bool:
        return all(len(p) == 2 for p in self.props)

    def record(self, order: str) -> np.dtype:
        return np.dtype([(p[0], order + p[1]) for p in self.props])


def _header(p: Path, raw: bytes) -> tuple[str, list[_Element], int]:
    """(byte order or "" for ASCII, the elements, the offset of the body)."""
    end = re.search(rb"end_header[ \t]*\r?\n", raw[:_MAX_HEADER])
    if not raw.startswith(b"ply") or end is None:
        raise ValueError(f"{p}: not a PLY file (no 'ply' ... 'end_header' header)")
    order, elements = None, []
    for n, line in enumerate(raw[: end.start()].decode("ascii", errors="replace").splitlines()[1:], 2):
        w = line.split()
        if not w or w[0] in ("comment", "obj_info"):
            continue
        try:
            if w[0] == "format":
                order = _FORMATS[w[1]]
            elif w[0] == "element":
                elements.append(_Element(w[1], int(w[2])))
                if elements[-1].count < 0:
                    raise ValueError
            elif w[0] == "property" and w[1] == "list":
                elements[-1].props.append((w[4], _TYPES[w[2]], _TYPES[w[3]]))
            elif w[0] == "property":
                elements[-1].props.append((w[2], _TYPES[w[1]]))
            else:
                raise ValueError
        except (KeyError, IndexError, ValueError):
            raise ValueError(f"{p}: corrupt PLY header, line {n}: {line.strip()!r}") from None
    if order is None:
        raise ValueError(f"{p}: corrupt PLY header (no format line)")
    return order, elements, end.end()


def read_ply(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Vertices (n, 3) float64 and polygons fanned into triangles (m, 3) int64 of a PLY file.

    Raises
    ------
    ValueError
        Not a PLY file, a corrupt header, or a body shorter than the header's element
        counts need (the message names the file, the counts and the sizes).

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "t.ply")
    >>> _ = open(f, "w").write("ply\\nformat ascii 1.0\\nelement vertex 3\\nproperty float x\\nproperty float y\\n"
    ...     "property float z\\nelement face 1\\nproperty list uchar int vertex_indices\\nend_header\\n"
    ...     "0 0 0\\n1 0 0\\n0 1 0\\n3 0 1 2\\n")
    >>> v, f = read_ply(f)
    >>> v.shape, f.tolist()
    ((3, 3), [[0, 1, 2]])
    """
    p = Path(path)
    raw = p.read_bytes()
    order, elements, start = _header(p, raw)
    names = [e.name for e in elements]
    if "vertex" not in names:
        raise ValueError(f"{p}: the PLY header declares no vertex element")
    vertex = elements[names.index("vertex")]
    if not {"x", "y", "z"} <= {q[0] for q in vertex.props if len(q) == 2}:
        raise ValueError(f"{p}: the PLY vertices have no x, y, z properties")
    read = _read_ascii if order == "" else _read_binary
    data = read(p, raw, start, order, elements)
    v = np.column_stack([data["vertex"][a].astype(np.float64) for a in "xyz"]) if vertex.count else np.zeros((0, 3))
    faces = data.get("face", [])
    tris = (
        [[poly[0], poly[k], poly[k + 1]] for poly in faces for k in range(1, len(poly) - 1)] if isinstance(faces, list) else faces
    )
    return v, np.asarray(tris, dtype=np.int64).reshape(-1, 3)


def _face_list(e: _Element) -> int:
    """The index of the face element's list of vertex indices."""
    for k, q in enumerate(e.props):
        if len(q) == 3 and q[0] in ("vertex_indices", "vertex_index"):
            return k
    raise ValueError("the face element has no vertex_indices list property")


def _short(p: Path, e: _Element, need: int, held: int) -> ValueError:
    return ValueError(f"{p}: truncated PLY: element {e.name!r} ({e.count} items) needs {need} more bytes, "
                      f"the file holds {max(held, 0)} after the elements before it")  # fmt: skip


def _read_binary(p: Path, raw: bytes, pos: int, order: str, elements: list[_Element]) -> dict:
    """Each element's data: a record array for fixed-size elements; for faces, an (m, 3)
    array when every polygon is a triangle, else a list of index lists."""
    out: dict = {}
    for e in elements:
        if e.fixed:
            rec = e.record(order)
            need = e.count * rec.itemsize
            if pos + need > len(raw):
                raise _short(p, e, need, len(raw) - pos)
            out[e.name] = np.frombuffer(raw, rec, e.count, pos)
            pos += need
        elif e.name == "face" and len(e.props) == 1 and _triangles(raw, pos, order, e) is not None:
            out["face"], pos = _triangles(raw, pos, order, e)
        else:
            polys, pos = _binary_items(p, raw, pos, order, e)
            if e.name == "face":
                out["face"] = polys
    return out


def _triangles(raw: bytes, pos: int, order: str, e: _Element) -> tuple[np.ndarray, int] | None:
    """Faces whose only property is the index list, when all are triangles: one read."""
    _, cnt, item = e.props[0]
    tri = np.dtype([("n", order + cnt), ("i", order + item, (3,))])
    if pos + e.count * tri.itemsize > len(raw):
        return None
    rec = np.frombuffer(raw, tri, e.count, pos)
    return (rec["i"].astype(np.int64), pos + e.count * tri.itemsize) if np.all(rec["n"] == 3) else None


def _binary_items(p: Path, raw: bytes, pos: int, order: str, e: _Element) -> tuple[list[list[int]], int]:
    """Item by item: the vertex index lists of a face element (empty for other elements)
    and the offset after the element."""
    which = _face_list(e) if e.name == "face" else -1
    polys = []
    for _ in range(e.count):
        for j, q in enumerate(e.props):
            size = np.dtype(q[1]).itemsize
            if pos + size > len(raw):
                raise _short(p, e, size, len(raw) - pos)
            if len(q) == 2:
                pos += size
                continue
            n = int(np.frombuffer(raw, order + q[1], 1, pos)[0])
            pos += size
            step = n * np.dtype(q[2]).itemsize
            if n < 0 or pos + step > len(raw):
                raise _short(p, e, step, len(raw) - pos)
            if j == which:
                polys.append(np.frombuffer(raw, order + q[2], n, pos).astype(np.int64).tolist())
            pos += step
    return polys, pos


def _ascii_faces(rows: list[str], e: _Element) -> list[list[int]]:
    """The vertex index lists of ASCII face lines (scalar properties one token, lists a count
    then the items)."""
    which = _face_list(e)
    polys = []
    for r in rows:
        w, k = r.split(), 0
        for j, q in enumerate(e.props):
            if len(q) == 2:
                k += 1
                continue
            n = int(w[k])
            if n < 0 or k + 1 + n > len(w):
                raise ValueError(f"line {r.strip()!r} is shorter than its count {n}")
            if j == which:
                polys.append([int(x) for x in w[k + 1 : k + 1 + n]])
            k += 1 + n
    return polys


def _read_ascii(p: Path, raw: bytes, pos: int, order: str, elements: list[_Element]) -> dict:
    """One line per item; the line counts are checked against the header first."""
    lines = [ln for ln in raw[pos:].decode("ascii", errors="replace").splitlines() if ln.strip()]
    total = sum(e.count for e in elements)
    if len(lines) < total:
        counts = ", ".join(f"{e.count} {e.name}" for e in elements)
        raise ValueError(f"{p}: truncated PLY: the header declares {counts} ({total} lines), the file holds {len(lines)}")
    out: dict = {}
    k = 0
    for e in elements:
        rows = lines[k : k + e.count]
        k += e.count
        try:
            if e.fixed:
                arr = np.array([r.split() for r in rows], dtype=np.float64).reshape(e.count, len(e.props))
                out[e.name] = {q[0]: arr[:, j] for j, q in enumerate(e.props)}
            elif e.name == "face":
                out["face"] = _ascii_faces(rows, e)
        except ValueError as exc:
            raise ValueError(f"{p}: corrupt PLY element {e.name!r} ({exc})") from None
    return out
