# SPDX-License-Identifier: MIT
# A .glb vmp wrote, imported by Blender's own glTF importer as a Blender user does (File > Import >
# glTF 2.0), headless: the scene set to the motion's frame rate first, then the armature's bones and
# their parents, the skinned mesh, and the action's keyed frame range must be the motion's.
#   blender -b --factory-startup --python-exit-code 1 --python import_glb.py -- FILE.glb FRAMES FPS
import sys

import bpy
import numpy

# Debian 12's Blender 3.4.1 glTF importer still calls numpy.bool, which its numpy 1.24 removed, so it
# fails on every glTF file, ours or not; the alias it meant is put back for it.
if "bool" not in numpy.__dict__:
    numpy.bool = bool

SMPL_PARENT = {
    "pelvis": None, "left_hip": "pelvis", "right_hip": "pelvis", "spine1": "pelvis", "left_knee": "left_hip",
    "right_knee": "right_hip", "spine2": "spine1", "left_ankle": "left_knee", "right_ankle": "right_knee",
    "spine3": "spine2", "left_foot": "left_ankle", "right_foot": "right_ankle", "neck": "spine3",
    "left_collar": "spine3", "right_collar": "spine3", "head": "neck", "left_shoulder": "left_collar",
    "right_shoulder": "right_collar", "left_elbow": "left_shoulder", "right_elbow": "right_shoulder",
    "left_wrist": "left_elbow", "right_wrist": "right_elbow", "left_hand": "left_wrist", "right_hand": "right_wrist",
}

path, frames, fps = sys.argv[sys.argv.index("--") + 1:][:3]
frames, fps = int(frames), float(fps)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = round(fps)
scene.render.fps_base = round(fps) / fps
bpy.ops.import_scene.gltf(filepath=path)

armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
check(len(armatures) == 1, f"{len(armatures)} armature")
check(len(meshes) == 1, f"{len(meshes)} mesh")
if armatures and meshes:
    bones = armatures[0].data.bones
    parents_right = len(bones) == 24 and all(
        b.name in SMPL_PARENT and (b.parent.name if b.parent else None) == SMPL_PARENT[b.name] for b in bones)
    check(parents_right, f"{len(bones)} bones, each under its SMPL parent")
    mesh = meshes[0]
    check(len(mesh.data.vertices) == 6890, f"a mesh of {len(mesh.data.vertices)} vertices")
    skinned = any(m.type == "ARMATURE" and m.object == armatures[0] for m in mesh.modifiers)
    check(skinned and len(mesh.vertex_groups) >= 24, f"skinned to the armature ({len(mesh.vertex_groups)} vertex groups)")
    anim = armatures[0].animation_data
    action = anim.action if anim else None
    check(action is not None, "the armature has an action")
    if action:
        first, last = action.frame_range
        keyed = last - first + 1
        check(abs(keyed - frames) < 1e-3, f"the action keys frames {first:g}..{last:g}: {keyed:g} frames "
                                          f"(want {frames} at the scene's {scene.render.fps / scene.render.fps_base:g} fps)")
        rotation_curves = [c for c in action.fcurves if c.data_path.endswith("rotation_quaternion")]
        check(len(rotation_curves) == 24 * 4, f"{len(rotation_curves)} rotation curves (24 joints x 4)")
        check(all(len(c.keyframe_points) == frames for c in rotation_curves),
              f"every rotation curve has {frames} keys")
print("FAILED: %d check(s)" % len(failures) if failures else "Blender imports it right")
sys.exit(1 if failures else 0)
