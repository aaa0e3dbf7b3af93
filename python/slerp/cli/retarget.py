"""``slerp retarget``: a motion's clips on a character's skeleton, added to the character's
file (:func:`slerp.retarget.files.retarget_to`, through the ``"retarget"`` operation of
:mod:`slerp.batch`)."""

from __future__ import annotations

from typing import Any

import click

from slerp.batch import Result
from slerp.cli import common


@click.command(context_settings=common.CONTEXT)
@common.file_command("retarget", in_place=False)
@common.guard
def retarget(**params: Any) -> None:
    """Put a motion on a character: retarget MOTION's clips onto the skeleton of --onto
    CHARACTER.glb and write that file, with each clip added as a new animation (--name NAME),
    to OUT.

    Joints are paired by humanoid roles (the fingers too) found from their names and the
    hierarchy together (CMU, Mixamo, Blender .L/.R and Unity humanoid names; --map MAP.json
    overrides roles);
    each mapped bone points where the source bone points at every frame, whatever the two
    rest poses, with its twist; joints with no role keep their rest pose; IK controllers
    (a foot under the root, pole targets) are placed; the hips' path is scaled by the hip
    heights' ratio. The summary lists the mapping, what stayed unmapped, and the direction
    error of every mapped bone (largest, median, where).

    Several motions or folders (--jobs) go onto the same character, one output each.

    \b
    Examples:
      slerp retarget 01_01.bvh -o robot_walk.glb --onto robot.glb --name Walk
      slerp retarget walk.bvh -o out.glb --onto hero.glb --map hero_map.json --json
      slerp retarget mocap/ -o retargeted/ --onto robot.glb --jobs 2
    """
    common.run_command("retarget", params, summary, lines, label="retargeting")


def summary(file: str, r: Result) -> dict[str, Any]:
    """The one-file ``--json`` summary."""
    return {"input": file, "output": [str(p) for p in r.files], **r.details}


def lines(file: str, r: Result) -> list[str]:
    """The one-file text: per clip, the mapping and the quality."""
    out = []
    for c in r.details.get("clips", []):
        m, q = c["mapping"], c["quality"]
        out.append(
            f"clip {common.printable(c['name'])} -> {common.printable(c['added_as'])}: "
            f"{c['frames']} frames, scale {c['scale']:.4g}"
        )
        for role, v in m["roles"].items():
            out.append(
                f"  {role}: {', '.join(map(common.printable, v['source'])) or '-'} -> "
                f"{', '.join(map(common.printable, v['target'])) or '-'}"
            )
        if m["unmapped"]:
            out.append(
                "  unmapped roles: "
                + ", ".join(f"{k} (no {v})" if v != "both" else k for k, v in m["unmapped"].items())
            )
        for side, roles in m["ambiguous"].items():
            for role, cands in roles.items():
                out.append(
                    f"  ambiguous {side} role {role}: " + ", ".join(map(common.printable, cands))
                )
        if m["unmapped_target_joints"]:
            out.append(
                f"  kept at rest: {len(m['unmapped_target_joints'])} joints ("
                + ", ".join(map(common.printable, m["unmapped_target_joints"][:8]))
                + (", ..." if len(m["unmapped_target_joints"]) > 8 else "")
                + ")"
            )
        out.append(
            f"  direction error: max {q['max_deg']:.3g} deg "
            f"({common.printable(q['where']['joint'])} at {q['where']['time']:.4g} s), "
            f"arms and legs {q['limb_max_deg']:.3g} deg"
        )
        for foot, f in q.get("feet", {}).items():
            if not f["contact_frames"]:
                out.append(f"  {common.printable(foot)}: no contact")
                continue
            out.append(
                f"  {common.printable(foot)} in {f['contact_frames']} contact frames: height off "
                f"the floor <= {f['height_max']:.3g} (source x scale "
                f"{f['source_height_max_scaled']:.3g}), slide <= {f['slide_max']:.3g} "
                f"(source x scale {f['source_slide_max_scaled']:.3g})"
            )
        for leg, d in c.get("plant_feet", {}).get("legs", {}).items():
            out.append(
                f"  planted {common.printable(leg)}: legs turned up to "
                f"{d['max_direction_change_deg']:.3g} deg, {d['frames']} frames changed"
            )
    out.append(f"wrote {common.files_text(r.files)}")
    return out
