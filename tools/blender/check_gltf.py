"""Checks that Blender imports a fingerwalk glTF export as the motion it is.

Run headless:

    blender -b --factory-startup --python-exit-code 1 \
        --python tools/blender/check_gltf.py -- FILE.glb EXPECTED.json

EXPECTED.json (written by tests/tests/clients.rs) holds:

    {
      "fps": 30.0,
      "frame_count": 48,
      "clip": "walk_fixture",
      "joints": ["joint_Root", "Hips", ...],        # every joint, skeleton order
      "tolerance_m": 0.001,                         # optional, default 1 mm
      "frames": [                                   # a few frames to compare
        {"frame": 0, "positions": {"Hips": [x, y, z], ...},  # glTF space, metres
         "objects": {"Torso_2": [x, y, z], ...}},  # optional: nodes that are
        ...                                       # no bones (meshes, groups)
      ],
      "meshes": ["Torso_2", ...]                  # optional: mesh objects that
    }                                             # must be imported

It checks: exactly one armature; every joint is a bone of it; one action
made from the clip (Blender names it "<clip>_<object>"); that action's frame
range is [0, frame_count - 1]; and, with that action on the armature, the
evaluated world position of each named joint (`arm.matrix_world @
pose_bone.head`) at each listed frame is within the tolerance of the
expected one; and, where given, every listed mesh is imported as a mesh
object, and the evaluated world position of each listed object (its
origin, `matrix_world.translation`: a mesh or group node parented to a
bone or to another object) is within the tolerance too. Blender is Z up:
blender (x, y, z) = glTF (x, -z, y).

Prints a report and exits 1 on any failure (2 on a usage error).
"""

import json
import math
import sys
import traceback

# Blender 3.4's glTF importer uses numpy.bool, which NumPy 1.24 removed.
import numpy

numpy.bool = bool

import bpy  # noqa: E402


# Joints whose positions the report prints for each frame (all are compared).
SHOWN = ("Hips", "Foot_L", "Foot_R", "Head")


def log(msg=""):
    print(f"check_gltf: {msg}", flush=True)


def gltf_to_blender(p):
    x, y, z = p
    return (x, -z, y)


def set_scene_fps(scene, fps):
    """Sets the scene's frame rate (glTF has none; the importer reads the scene's)."""
    whole = max(1, round(fps))
    scene.render.fps = whole
    scene.render.fps_base = whole / fps
    return scene.render.fps / scene.render.fps_base


def find_clip_action(actions, clip):
    """The one action made from the glTF animation named `clip`."""
    exact = [a for a in actions if a.name == clip]
    if exact:
        return exact
    # Blender 3.4 names an animation's action "<animation>_<object>", and
    # may add ".001"-style suffixes on clashes.
    return [a for a in actions if a.name.startswith(clip + "_") or a.name.startswith(clip + ".")]


def check(glb_path, expected_path):
    failures = []

    def fail(msg):
        failures.append(msg)
        log(f"FAIL: {msg}")

    with open(expected_path, encoding="utf-8") as f:
        expected = json.load(f)
    fps = float(expected["fps"])
    frame_count = int(expected["frame_count"])
    clip = expected["clip"]
    joints = list(expected["joints"])
    tolerance = float(expected.get("tolerance_m", 0.001))
    log(f"Blender {bpy.app.version_string}; file {glb_path}")
    log(f"expected: clip {clip!r}, {frame_count} frames at {fps} fps, {len(joints)} joints")

    # An empty scene, then the frame rate, then the import.
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene_fps = set_scene_fps(scene, fps)
    log(f"scene fps set to {scene.render.fps} / {scene.render.fps_base:.6f} = {scene_fps:.6f}")

    result = bpy.ops.import_scene.gltf(filepath=glb_path)
    if "FINISHED" not in result:
        fail(f"import_scene.gltf returned {result}")
        return failures

    objects = list(scene.objects)
    log("objects: " + ", ".join(f"{o.name} ({o.type})" for o in objects))
    armatures = [o for o in objects if o.type == "ARMATURE"]
    if len(armatures) != 1:
        fail(f"expected exactly one armature, found {len(armatures)}: {[o.name for o in armatures]}")
        if not armatures:
            return failures
    arm = armatures[0]

    bones = [b.name for b in arm.data.bones]
    log(f"armature {arm.name!r}: {len(bones)} bones: {', '.join(bones)}")
    missing = [j for j in joints if j not in bones]
    if missing:
        fail(f"joints that are not bones of {arm.name!r}: {missing}")
    extra = [b for b in bones if b not in joints]
    if extra:
        log(f"note: bones that are not joints of the skeleton: {extra}")

    actions = list(bpy.data.actions)
    log(
        "actions: "
        + ", ".join(f"{a.name} [{a.frame_range[0]:g}, {a.frame_range[1]:g}]" for a in actions)
    )
    if arm.animation_data is not None:
        tracks = [
            f"{t.name}: {[s.action.name if s.action else None for s in t.strips]}"
            for t in arm.animation_data.nla_tracks
        ]
        active = arm.animation_data.action.name if arm.animation_data.action else None
        log(f"armature animation: active action {active!r}; NLA tracks {tracks}")
    matches = find_clip_action(actions, clip)
    if len(matches) != 1:
        fail(f"expected one action for clip {clip!r}, found {[a.name for a in matches]}")
        if not matches:
            return failures
    action = matches[0]
    log(f"clip action: {action.name!r}")

    start, end = action.frame_range
    if abs(start - 0.0) > 1e-3 or abs(end - (frame_count - 1)) > 1e-3:
        fail(
            f"action {action.name!r} spans frames [{start:g}, {end:g}], "
            f"expected [0, {frame_count - 1}]"
        )
    animated = sorted(
        {fc.data_path.split('"')[1] for fc in action.fcurves if fc.data_path.startswith("pose.bones[")}
    )
    log(f"action animates {len(animated)} bones; {len(action.fcurves)} fcurves")

    mesh_objects = {o.name for o in objects if o.type == "MESH"}
    missing_meshes = [m for m in expected.get("meshes", []) if m not in mesh_objects]
    if missing_meshes:
        fail(f"meshes not imported as mesh objects: {missing_meshes}")
    elif expected.get("meshes"):
        log(f"all {len(expected['meshes'])} listed meshes imported")

    # Put the clip's action on the armature, with nothing from NLA on top.
    if arm.animation_data is None:
        arm.animation_data_create()
    for track in arm.animation_data.nla_tracks:
        track.mute = True
    arm.animation_data.action = action

    worst = 0.0
    compared = 0
    worst_object = 0.0
    compared_objects = 0
    for entry in expected["frames"]:
        frame = int(entry["frame"])
        scene.frame_set(frame)
        for name, want_gltf in entry["positions"].items():
            pb = arm.pose.bones.get(name)
            if pb is None:
                fail(f"frame {frame}: no pose bone {name!r}")
                continue
            got = arm.matrix_world @ pb.head
            want = gltf_to_blender(want_gltf)
            err = math.dist(tuple(got), want)
            worst = max(worst, err)
            compared += 1
            if err > tolerance:
                fail(
                    f"frame {frame} joint {name}: Blender world position "
                    f"({got.x:.5f}, {got.y:.5f}, {got.z:.5f}), expected "
                    f"({want[0]:.5f}, {want[1]:.5f}, {want[2]:.5f}) "
                    f"[glTF {tuple(round(v, 5) for v in want_gltf)}]: off by {err * 1000:.3f} mm"
                )
        for name, want_gltf in entry.get("objects", {}).items():
            obj = scene.objects.get(name)
            if obj is None:
                fail(f"frame {frame}: no object {name!r}")
                continue
            got = obj.matrix_world.translation
            want = gltf_to_blender(want_gltf)
            err = math.dist(tuple(got), want)
            worst_object = max(worst_object, err)
            compared_objects += 1
            if err > tolerance:
                fail(
                    f"frame {frame} object {name}: Blender world position "
                    f"({got.x:.5f}, {got.y:.5f}, {got.z:.5f}), expected "
                    f"({want[0]:.5f}, {want[1]:.5f}, {want[2]:.5f}): off by {err * 1000:.3f} mm"
                )
        shown = [n for n in SHOWN if n in entry["positions"]] or list(entry["positions"])[:4]
        log(
            f"frame {frame}: "
            + ", ".join(
                f"{n}=({v[0]:.4f}, {v[1]:.4f}, {v[2]:.4f})"
                for n, v in ((n, entry["positions"][n]) for n in shown)
            )
            + (" ..." if len(entry["positions"]) > len(shown) else "")
            + " (glTF space, as expected)"
        )
    log(
        f"compared {compared} joint positions at {len(expected['frames'])} frames; "
        f"worst error {worst * 1000:.4f} mm (tolerance {tolerance * 1000:g} mm)"
    )
    if compared_objects:
        log(
            f"compared {compared_objects} object positions; "
            f"worst error {worst_object * 1000:.4f} mm (tolerance {tolerance * 1000:g} mm)"
        )
    return failures


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 2:
        log("usage: blender -b --factory-startup --python-exit-code 1 "
            "--python tools/blender/check_gltf.py -- FILE.glb EXPECTED.json")
        sys.exit(2)
    try:
        failures = check(argv[0], argv[1])
    except Exception:
        traceback.print_exc()
        log("FAILED: exception")
        sys.exit(1)
    if failures:
        log(f"FAILED: {len(failures)} problem(s)")
        for f in failures:
            log(f"  - {f}")
        sys.exit(1)
    log("OK")
    sys.exit(0)


main()
