"""The built-in rows of the format table, in the order the formats are listed: the glTF,
BVH, per-track and clip-table families (:func:`slerp.io.formats.register` adds others)."""

from __future__ import annotations

from slerp.io.formats import Format, bvh, clip_tables, gltf, tracks

__all__ = ["ROWS"]

ROWS: tuple[Format, ...] = (*gltf.ROWS, *bvh.ROWS, *tracks.ROWS, *clip_tables.ROWS)
