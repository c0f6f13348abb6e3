"""The scene's geometry as arrays: in, an evaluated depsgraph (modifiers applied,
instances expanded); out, world-space vertex positions and triangles with one object per
Blender object instance and one material per material used, ready for
``linework.Model.from_arrays``.

Everything is read through ``foreach_get`` into numpy arrays: no Python loop runs per
vertex or per triangle.
"""

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

# Object types that evaluate to a mesh (curves with bevels, text, metaballs, surfaces).
DRAWABLE_TYPES = {"MESH", "CURVE", "SURFACE", "FONT", "META"}


@dataclass
class SceneArrays:
    """Triangles of a scene in world space, ready for ``Model.from_arrays``."""

    positions: np.ndarray
    triangles: np.ndarray
    object_ids: np.ndarray
    object_names: List[str]
    material_ids: np.ndarray
    material_names: List[str]
    material_colors: List[Optional[Tuple[float, float, float]]]

    def center(self) -> Tuple[float, float, float]:
        """The middle of the bounding box (the origin for an empty scene)."""
        if len(self.positions) == 0:
            return (0.0, 0.0, 0.0)
        lo, hi = self.positions.min(axis=0), self.positions.max(axis=0)
        return tuple(float(c) for c in (lo + hi) * 0.5)

    def same_as(self, other: "SceneArrays") -> bool:
        """Whether both hold the same triangles, objects and materials."""
        return (
            self.object_names == other.object_names
            and self.material_names == other.material_names
            and self.material_colors == other.material_colors
            and all(
                np.array_equal(getattr(self, name), getattr(other, name))
                for name in ("positions", "triangles", "object_ids", "material_ids")
            )
        )

    def model_arguments(self) -> Dict[str, object]:
        """Keyword arguments of ``Model.from_arrays``."""
        return {
            "positions": self.positions,
            "triangles": self.triangles,
            "object_ids": self.object_ids,
            "object_names": self.object_names,
            "material_ids": self.material_ids,
            "material_names": self.material_names,
            "material_colors": self.material_colors,
        }

    def write_obj(self, path: str) -> None:
        """Writes the triangles as an OBJ with one ``o`` per object, every coordinate as
        the shortest text that reads back as the same double: the file that
        ``linework draw`` reads as this scene's model."""
        with open(path, "w") as out:
            for x, y, z in self.positions.tolist():
                out.write(f"v {x!r} {y!r} {z!r}\n")
            order = np.argsort(self.object_ids, kind="stable")
            current = -1
            for t in order.tolist():
                obj = int(self.object_ids[t])
                if obj != current:
                    out.write(f"o {self.object_names[obj]}\n")
                    current = obj
                a, b, c = (int(i) + 1 for i in self.triangles[t])
                out.write(f"f {a} {b} {c}\n")


@dataclass
class _Collector:
    """The arrays of the objects gathered so far."""

    positions: List[np.ndarray] = field(default_factory=list)
    triangles: List[np.ndarray] = field(default_factory=list)
    object_ids: List[np.ndarray] = field(default_factory=list)
    material_ids: List[np.ndarray] = field(default_factory=list)
    object_names: List[str] = field(default_factory=list)
    materials: Dict[str, int] = field(default_factory=dict)
    material_colors: List[Optional[Tuple[float, float, float]]] = field(default_factory=list)
    vertex_count: int = 0
    taken: set = field(default_factory=set)
    next_suffix: Dict[str, int] = field(default_factory=dict)

    def material_index(self, material) -> int:
        if material is None:
            return -1
        key = material.name_full  # a library's material may share a local one's name
        if key not in self.materials:
            self.materials[key] = len(self.materials)
            self.material_colors.append(material_color(material))
        return self.materials[key]

    def add_name(self, name: str) -> None:
        """Adds ``name`` as the next object's, made unique with ``.2``, ``.3``, …"""
        unique = name
        while unique in self.taken:
            k = self.next_suffix.get(name, 2)
            self.next_suffix[name] = k + 1
            unique = f"{name}.{k}"
        self.taken.add(unique)
        self.object_names.append(unique)


def material_color(material) -> Tuple[float, float, float]:
    """A material's colour (linear RGB): its Principled BSDF's base colour where that is a
    plain value, else its viewport display colour."""
    if material.use_nodes and material.node_tree is not None:
        for node in material.node_tree.nodes:
            if node.type == "BSDF_PRINCIPLED":
                base = node.inputs["Base Color"]
                if not base.is_linked:
                    return tuple(float(c) for c in base.default_value[:3])
    return tuple(float(c) for c in material.diffuse_color[:3])


def _mesh_arrays(mesh, matrix) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World positions, triangles (local indices) and material slots of an evaluated mesh."""
    mesh.calc_loop_triangles()
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    local = co.reshape(-1, 3).astype(np.float64)
    m = np.array([[float(matrix[r][c]) for c in range(4)] for r in range(4)])
    world = local @ m[:3, :3].T + m[:3, 3]
    tris = np.empty(len(mesh.loop_triangles) * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", tris)
    slots = np.empty(len(mesh.loop_triangles), dtype=np.int32)
    mesh.loop_triangles.foreach_get("material_index", slots)
    return world, tris.reshape(-1, 3).astype(np.int64), slots


def _instance_name(instance) -> str:
    obj = instance.object
    if instance.is_instance and instance.parent is not None:
        return f"{instance.parent.name}/{obj.name}"
    return obj.name


def _drawn(instance, selected_only: bool) -> bool:
    """Whether an object instance is drawn: a mesh-like object that the render shows
    (not hidden from it, not an emitter whose particles alone show), and with
    ``selected_only`` one selected (or instanced by a selected object)."""
    obj = instance.object
    if obj.type not in DRAWABLE_TYPES or not instance.show_self:
        return False
    source = instance.parent if instance.is_instance and instance.parent else obj
    if obj.original.hide_render or source.original.hide_render:
        return False
    return not selected_only or source.original.select_get()


def gather(depsgraph, selected_only: bool = False) -> SceneArrays:
    """Every drawn object instance of the evaluated scene (modifiers as the viewport
    evaluates them), in world space, one linework object each. ``selected_only`` keeps
    the selected objects (and what they instance)."""
    acc = _Collector()
    for instance in depsgraph.object_instances:
        if not _drawn(instance, selected_only):
            continue
        obj = instance.object
        mesh = obj.to_mesh()
        try:
            if mesh is None or len(mesh.polygons) == 0:
                continue
            world, tris, slots = _mesh_arrays(mesh, instance.matrix_world)
            slot_materials = [slot.material for slot in obj.material_slots]
            lookup = np.array(
                [acc.material_index(m) for m in slot_materials] or [-1], dtype=np.int64
            )
            slots = np.clip(slots, 0, len(lookup) - 1)
        finally:
            obj.to_mesh_clear()
        object_id = len(acc.object_names)
        acc.add_name(_instance_name(instance))
        acc.positions.append(world)
        acc.triangles.append(tris + acc.vertex_count)
        acc.object_ids.append(np.full(len(tris), object_id, dtype=np.int64))
        acc.material_ids.append(lookup[slots])
        acc.vertex_count += len(world)
    return _finish(acc)


def _finish(acc: _Collector) -> SceneArrays:
    def joined(parts, shape, dtype):
        return np.concatenate(parts) if parts else np.zeros(shape, dtype=dtype)

    return SceneArrays(
        positions=joined(acc.positions, (0, 3), np.float64),
        triangles=joined(acc.triangles, (0, 3), np.int64),
        object_ids=joined(acc.object_ids, (0,), np.int64),
        object_names=acc.object_names,
        material_ids=joined(acc.material_ids, (0,), np.int64),
        material_names=list(acc.materials),
        material_colors=acc.material_colors,
    )
