# Blender side of bench_bake's optional comparison (issue 5 figures): Cycles' AO bake of LOW (an OBJ
# whose vt are the atlas bench_bake bakes into) with HIGH in the scene as occluder, at the same image
# size, samples and AO distance, on the CPU with a fixed thread count. Prints one line
#   blender_ao_bake seconds=S cpu_seconds=C import_seconds=I width=W height=H samples=N threads=T ...
# where S is the wall time of bpy.ops.object.bake alone (scene sync, BVH, the bake, the margin) and
# C the CPU time of all of Blender's threads during it.
# Usage: blender -b --factory-startup --python blender_ao_bake.py -- LOW HIGH W H SAMPLES DISTANCE THREADS [OUT.png]
import sys
import time

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
low_path, high_path = args[0], args[1]
width, height, samples = int(args[2]), int(args[3]), int(args[4])
distance, threads = float(args[5]), int(args[6])
out_path = args[7] if len(args) > 7 else ""

bpy.ops.wm.read_factory_settings(use_empty=True)
t0 = time.perf_counter()
# Both meshes through the same importer, so they get the same axis conversion.
bpy.ops.wm.obj_import(filepath=high_path)
high = bpy.context.selected_objects[0]
bpy.ops.wm.obj_import(filepath=low_path)
low = bpy.context.selected_objects[0]
import_seconds = time.perf_counter() - t0

scene = bpy.context.scene
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = samples
scene.cycles.use_adaptive_sampling = False
scene.cycles.use_denoising = False
scene.render.threads_mode = "FIXED"
scene.render.threads = threads
world = bpy.data.worlds.new("bench")
scene.world = world
world.light_settings.distance = distance  # the AO distance of Cycles' AO pass and bake

image = bpy.data.images.new("ao", width=width, height=height, alpha=False, float_buffer=False)
material = bpy.data.materials.new("bake")
material.use_nodes = True
node = material.node_tree.nodes.new("ShaderNodeTexImage")
node.image = image
material.node_tree.nodes.active = node
low.data.materials.clear()
low.data.materials.append(material)

bpy.ops.object.select_all(action="DESELECT")
low.select_set(True)
bpy.context.view_layer.objects.active = low
t0, c0 = time.perf_counter(), time.process_time()
bpy.ops.object.bake(type="AO", use_selected_to_active=False)
seconds, cpu_seconds = time.perf_counter() - t0, time.process_time() - c0
if out_path:
    image.filepath_raw = out_path
    image.file_format = "PNG"
    image.save()
print("blender_ao_bake seconds=%.4f cpu_seconds=%.4f import_seconds=%.4f width=%d height=%d samples=%d threads=%d high_faces=%d low_faces=%d"
      % (seconds, cpu_seconds, import_seconds, width, height, samples, threads, len(high.data.polygons), len(low.data.polygons)))
