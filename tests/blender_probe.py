"""Blender's own glTF importer as a test oracle: run inside Blender, never by pytest.

    blender -b --factory-startup --python-exit-code 2 --python tests/blender_probe.py -- \
        FILE.glb [--animation NAME] [--times T0,T1,...]

Imports FILE with ``bpy.ops.import_scene.gltf`` (the add-on's defaults, as a user clicking
File > Import > glTF 2.0 gets them: bone heuristic TEMPERANCE, bind pose guessed from the
inverse bind matrices) into an empty scene and prints ONE JSON object on stdout's last line
(then leaves at once, before Blender's own "Blender quit"):

* ``imported``: false, with ``error`` (the importer's message), when the importer refuses the
  file (an unsupported required extension, a bad file) — a result, not a crash of the probe;
* ``fps``: the scene's frame rate (the importer keys glTF second t at frame t * fps);
* ``objects``: name -> {type, parent, parent_bone}; ``armatures``: name -> [bone names];
* ``tracks``: object name -> its NLA tracks (the importer stashes each glTF animation of an
  object as a muted track named after the animation, its action named ``ANIM_OBJECT``);
* ``actions``: every action: name, frame_range, number of fcurves and, per bone (``pose.bones``
  paths) or ``""`` (the object's own channels), per property, the fcurves' array indices;
* with ``--animation``: every object's action set to that animation's track (none where the
  animation does not touch the object), every object and pose bone first put back to its
  imported rest (which the importer overwrites with the first animation's frame 0; the probe
  records it just before the importer makes the actions), the scene evaluated at ``t * fps`` of
  ``--times`` (seconds), and ``positions``: ``bones`` (armature / bone -> per time the world
  head) and ``objects`` (object -> per time the world position), converted from Blender's Z-up
  back to glTF's Y-up: (x, y, z)_blender = (x, -z, y)_gltf, so (x, y, z)_gltf =
  (x_b, z_b, -y_b).

Why heads: Blender 3.4's importer does not keep glTF's joint orientations. It makes edit bones
from the inverse bind matrices and rotates each one so that its +Y tail points at its
children's centroid, snapped to a signed axis permutation (TEMPERANCE), compensating the
rotation in the children's rest and the pose bones' values; key values become relative to
that edit bone (``er^-1 (t - et)``, ``er^-1 r``). Bone local axes, pose-bone rotations and
tails therefore differ from the glTF's; the world position of each joint's origin, the bone's
head, does not, and is the quantity to compare with a glTF forward kinematics.

Debian's blender 3.4.1 runs on the system's Python 3.11 and its numpy 1.24, in which the
alias ``numpy.bool`` (used once by the 3.4 importer, for the polygons' smooth flags) was
removed; it is restored here as ``numpy.bool_`` (the same dtype the alias meant) before the
import.
"""

import json
import os
import sys


def _out(result):
    sys.stdout.write("\n" + json.dumps(result) + "\n")
    sys.stdout.flush()
    os._exit(0)


def _args():
    import argparse

    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="blender_probe.py")
    ap.add_argument("file")
    ap.add_argument("--animation")
    ap.add_argument("--times", default="")
    a = ap.parse_args(argv)
    a.times = [float(t) for t in a.times.split(",") if t.strip()]
    return a


def _gltf(v):
    """Blender's Z-up point back to glTF's Y-up."""
    return [float(v[0]), float(v[2]), float(-v[1])]


def _bone_of(path):
    """'pose.bones["X"].rotation_quaternion' -> ('X', 'rotation_quaternion')."""
    if path.startswith('pose.bones["'):
        name, _, prop = path[len('pose.bones["') :].rpartition('"].')
        return name, prop
    return "", path


def _record_rest_before_animations():
    """The imported rest pose, recorded by wrapping the importer's ``create_animations`` (its
    nodes and bones are made, no action yet): after the import the objects and pose bones
    already hold the first animation's values at frame 0, not the glTF nodes' rest TRS, and a
    bone that another animation leaves alone must be at rest. Returns the dict it fills:
    object name or (armature, bone) -> (location, rotation_quaternion, scale)."""
    import bpy
    from io_scene_gltf2.blender.imp import gltf2_blender_scene as imp_scene

    rest = {}
    create = imp_scene.BlenderScene.create_animations

    def create_animations(gltf):
        for o in bpy.data.objects:
            rest[o.name] = (o.location.copy(), o.rotation_quaternion.copy(), o.scale.copy())
            if o.type == "ARMATURE":
                for pb in o.pose.bones:
                    v = (pb.location.copy(), pb.rotation_quaternion.copy(), pb.scale.copy())
                    rest[(o.name, pb.name)] = v
        create(gltf)

    imp_scene.BlenderScene.create_animations = staticmethod(create_animations)
    return rest


def main():
    args = _args()
    try:
        import numpy
    except ImportError:
        _out({"imported": False, "tool_missing": "numpy is not installed for Blender's Python "
              "(Debian: apt-get install python3-numpy)"})  # fmt: skip
    if not hasattr(numpy, "bool"):
        numpy.bool = numpy.bool_
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    rest = _record_rest_before_animations()
    try:
        bpy.ops.import_scene.gltf(filepath=args.file)
    except RuntimeError as e:  # the operator's ERROR report (e.g. an unsupported extension)
        _out({"imported": False, "error": str(e)})
    scene = bpy.context.scene
    fps = scene.render.fps / scene.render.fps_base
    result = {"imported": True, "blender": bpy.app.version_string, "fps": fps}
    result["objects"] = {
        o.name: {
            "type": o.type,
            "parent": o.parent.name if o.parent else None,
            "parent_bone": o.parent_bone or None,
        }
        for o in bpy.data.objects
    }
    result["armatures"] = {
        o.name: [b.name for b in o.data.bones] for o in bpy.data.objects if o.type == "ARMATURE"
    }
    result["tracks"] = {
        o.name: [t.name for t in o.animation_data.nla_tracks]
        for o in bpy.data.objects
        if o.animation_data
    }
    actions = []
    for a in bpy.data.actions:
        per = {}
        for fc in a.fcurves:
            bone, prop = _bone_of(fc.data_path)
            per.setdefault(bone, {}).setdefault(prop, []).append(fc.array_index)
        actions.append(
            {
                "name": a.name,
                "frame_range": [float(a.frame_range[0]), float(a.frame_range[1])],
                "fcurves": len(a.fcurves),
                "channels": {b: {p: sorted(i) for p, i in d.items()} for b, d in per.items()},
            }
        )
    result["actions"] = actions
    if args.animation is None:
        _out(result)

    # the animation's actions on their objects (what the importer's own animation switch does:
    # the track of that name, or no action)
    found = False
    for o in bpy.data.objects:
        if not o.animation_data:
            continue
        act = None
        for t in o.animation_data.nla_tracks:
            t.mute = True
            if t.name == args.animation and t.strips:
                act = t.strips[0].action
        o.animation_data.action = act
        found = found or act is not None
    if not found:
        result["positions"] = None
        result["error"] = f"no object has a track named {args.animation!r}"
        _out(result)
    bones = {o: {b: [] for b in names} for o, names in result["armatures"].items()}
    objects = {o.name: [] for o in bpy.data.objects}
    for t in args.times:
        for o in bpy.data.objects:  # rest first: keys only override what they animate
            o.location, o.rotation_quaternion, o.scale = rest[o.name]
            if o.type == "ARMATURE":
                for pb in o.pose.bones:
                    pb.location, pb.rotation_quaternion, pb.scale = rest[(o.name, pb.name)]
        f = t * fps
        whole = int(f // 1)
        scene.frame_set(whole, subframe=f - whole)
        dg = bpy.context.evaluated_depsgraph_get()
        for o in bpy.data.objects:
            e = o.evaluated_get(dg)
            objects[o.name].append(_gltf(e.matrix_world.translation))
            if o.type == "ARMATURE":
                for pb in e.pose.bones:
                    bones[o.name][pb.name].append(_gltf(e.matrix_world @ pb.head))
    result["positions"] = {"times": args.times, "frames": [t * fps for t in args.times],
                           "bones": bones, "objects": objects}  # fmt: skip
    _out(result)


if __name__ == "__main__":  # (Blender runs it as __main__; pytest only imports it)
    main()
