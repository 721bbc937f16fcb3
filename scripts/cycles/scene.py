# Builds, in Blender, the scene one mien frame was rendered from (the files `mien render --export`
# writes: FRAME.obj with the refined triangles and FRAME.json with camera, lights, environment and
# materials) and renders it with Cycles on the CPU at a ladder of sample counts, in this process.
#
#   blender -b --factory-startup --python scripts/cycles/scene.py -- \
#       --scene DIR/frame.0015 --out OUTDIR --spp 4,8,16 [--ref-spp 256] [--threads 2] \
#       [--res WxH] [--seed 1] [--save FILE.blend]
#
# Out: OUTDIR/cycles_sppN.exr per rung (and cycles_ref.exr, rendered with another seed so its noise
# is independent of the rungs'), each with its render call's process CPU seconds in NAME.exr.cpu
# (Cycles' own synchronisation and sampling times are in the EXR metadata), OUTDIR/cycles_times.txt
# ("kind spp wall_seconds" per line), OUTDIR/cycles_scene.txt (triangles, threads, Blender
# version); with --save FILE.blend also the built scene, for scripts/cycles/render.py.
#
# Conversions (mien -> Blender): +Y up -> +Z up ((x, y, z) -> (x, -z, y)), mm -> m, GGX alpha ->
# Blender roughness sqrt(alpha), specular weight w at IOR n -> Principled "Specular"
# w * ((n-1)/(n+1))^2 / 0.08, mean free path -> Random Walk "Subsurface Radius" (m), area light
# radiance L -> power L * area * WATTS_PER_RADIANCE_AREA (checked by light_check.py), the studio dome
# -> the same elevation blend built from world shader nodes. Materials use the parts' mean albedo:
# mien's procedural melanin/haemoglobin maps and pore normals are not reproduced (the comparison is
# about noise, not looks).
import json
import math
import os
import sys
import time

import bpy
from mathutils import Matrix, Vector

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mien_blender import WATTS_PER_RADIANCE_AREA  # noqa: E402

MM = 0.001  # scene units are metres


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    a = {"ref_spp": 0, "threads": 2, "res": None, "seed": 1, "spp": [], "save": None}
    it = iter(argv)
    for k in it:
        v = next(it, None)
        if v is None:
            sys.exit("scene.py: %s needs a value" % k)
        if k == "--scene":
            a["scene"] = v
        elif k == "--out":
            a["out"] = v
        elif k == "--spp":
            a["spp"] = [int(s) for s in v.split(",") if s]
        elif k == "--ref-spp":
            a["ref_spp"] = int(v)
        elif k == "--threads":
            a["threads"] = int(v)
        elif k == "--res":
            w, h = v.lower().split("x")
            a["res"] = (int(w), int(h))
        elif k == "--seed":
            a["seed"] = int(v)
        elif k == "--save":
            a["save"] = v
        else:
            sys.exit("scene.py: unknown option " + k)
    if "scene" not in a or "out" not in a:
        sys.exit("scene.py: --scene STEM --out DIR are required")
    return a


def to_blender(p):
    """mien head space (mm, +Y up) -> Blender (m, +Z up)."""
    return Vector((p[0] * MM, -p[2] * MM, p[1] * MM))


def to_blender_dir(d):
    return Vector((d[0], -d[2], d[1]))


def read_obj(path):
    """The mien OBJ: `o` per mesh, v/vn/vt, `usemtl PART`, triangles `f a/a/a b/b/b c/c/c`.
    Returns [(name, positions, normals, uvs, faces[(v, vt, vn) x3], face_parts)]."""
    meshes = []
    cur = None
    part = "skin"
    pos, nrm, uv = [], [], []  # global OBJ index spaces
    with open(path) as f:
        for line_no, line in enumerate(f, 1):
            if not line or line[0] == "#":
                continue
            tag, _, rest = line.partition(" ")
            if tag == "v":
                x, y, z = rest.split()
                pos.append((float(x), float(y), float(z)))
            elif tag == "vn":
                x, y, z = rest.split()
                nrm.append((float(x), float(y), float(z)))
            elif tag == "vt":
                u, v = rest.split()[:2]
                uv.append((float(u), float(v)))
            elif tag == "f":
                corners = []
                for c in rest.split():
                    idx = c.split("/")
                    vi = int(idx[0]) - 1
                    ti = int(idx[1]) - 1 if len(idx) > 1 and idx[1] else -1
                    ni = int(idx[2]) - 1 if len(idx) > 2 and idx[2] else -1
                    corners.append((vi, ti, ni))
                if len(corners) != 3:
                    sys.exit("%s:%d: only triangles are expected" % (path, line_no))
                if cur is None:
                    cur = {"name": "mesh", "faces": [], "parts": []}
                    meshes.append(cur)
                cur["faces"].append(corners)
                cur["parts"].append(part)
            elif tag == "usemtl":
                part = rest.strip()
            elif tag == "o":
                cur = {"name": rest.strip(), "faces": [], "parts": []}
                meshes.append(cur)
    return pos, nrm, uv, [m for m in meshes if m["faces"]]


def build_mesh(name, pos, nrm, uv, faces, parts, materials_by_part, collection):
    used = sorted({c[0] for f in faces for c in f})
    remap = {g: i for i, g in enumerate(used)}
    me = bpy.data.meshes.new(name)
    coords = []
    for g in used:
        coords.extend(to_blender(pos[g]))
    nv, nf = len(used), len(faces)
    me.vertices.add(nv)
    me.vertices.foreach_set("co", coords)
    me.loops.add(3 * nf)
    me.loops.foreach_set("vertex_index", [remap[c[0]] for f in faces for c in f])
    me.polygons.add(nf)
    me.polygons.foreach_set("loop_start", list(range(0, 3 * nf, 3)))
    me.polygons.foreach_set("loop_total", [3] * nf)
    me.polygons.foreach_set("use_smooth", [True] * nf)
    part_names = sorted(set(parts))
    for p in part_names:
        me.materials.append(materials_by_part(p))
    slot = {p: i for i, p in enumerate(part_names)}
    me.polygons.foreach_set("material_index", [slot[p] for p in parts])
    if uv and all(c[1] >= 0 for c in faces[0]):
        layer = me.uv_layers.new(name="UVMap")
        flat = []
        for f in faces:
            for c in f:
                flat.extend(uv[c[1]])
        layer.data.foreach_set("uv", flat)
    me.update(calc_edges=True)
    me.validate(clean_customdata=False)
    if nrm and all(c[2] >= 0 for c in faces[0]):
        # The exact shading normals, per corner (custom split normals need auto smooth in 3.x).
        me.use_auto_smooth = True
        me.auto_smooth_angle = math.pi
        me.normals_split_custom_set([tuple(to_blender_dir(nrm[c[2]])) for f in faces for c in f])
    ob = bpy.data.objects.new(name, me)
    collection.objects.link(ob)
    return ob, nf


def principled(name):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    bsdf = nt.nodes.new("ShaderNodeBsdfPrincipled")
    nt.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return mat, bsdf


def make_material(part, desc):
    kind = desc["kind"]
    albedo = [min(max(c, 0.0), 1.0) for c in desc["albedo_rec709"]]
    ior = desc.get("ior", 1.4)
    if kind == "dielectric":
        mat = bpy.data.materials.new(part)
        mat.use_nodes = True
        nt = mat.node_tree
        nt.nodes.clear()
        out = nt.nodes.new("ShaderNodeOutputMaterial")
        glass = nt.nodes.new("ShaderNodeBsdfGlass")
        glass.distribution = "SHARP"
        glass.inputs["Color"].default_value = (1, 1, 1, 1)
        glass.inputs["IOR"].default_value = ior
        nt.links.new(glass.outputs["BSDF"], out.inputs["Surface"])
        return mat
    mat, b = principled(part)
    i = b.inputs
    i["Base Color"].default_value = (*albedo, 1)
    i["Roughness"].default_value = math.sqrt(max(desc.get("roughness", 0.3), 0.0))
    f0 = ((ior - 1) / (ior + 1)) ** 2
    i["Specular"].default_value = desc.get("specular", 0.0) * f0 / 0.08
    i["IOR"].default_value = ior
    if kind == "subsurface":
        b.subsurface_method = "RANDOM_WALK"
        i["Subsurface"].default_value = 1.0  # in 3.x also the radius multiplier
        i["Subsurface Color"].default_value = (*albedo, 1)
        i["Subsurface Radius"].default_value = [max(r, 1e-4) * MM for r in desc["mfp_mm"]]
        if "Subsurface IOR" in i:
            i["Subsurface IOR"].default_value = ior
    return mat


def build_world(env):
    """mien's studio dome: ground below (reached 1/6 of the way down), horizon, zenith above
    blended by elevation^0.6."""
    w = bpy.data.worlds.new("mien_dome")
    w.use_nodes = True
    nt = w.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputWorld")
    bg = nt.nodes.new("ShaderNodeBackground")
    bg.inputs["Strength"].default_value = 1.0
    nt.links.new(bg.outputs["Background"], out.inputs["Surface"])
    tc = nt.nodes.new("ShaderNodeTexCoord")
    norm = nt.nodes.new("ShaderNodeVectorMath")
    norm.operation = "NORMALIZE"
    nt.links.new(tc.outputs["Generated"], norm.inputs[0])
    sep = nt.nodes.new("ShaderNodeSeparateXYZ")
    nt.links.new(norm.outputs["Vector"], sep.inputs[0])
    z = sep.outputs["Z"]

    def math_node(op, a, b=None, clamp=False):
        n = nt.nodes.new("ShaderNodeMath")
        n.operation = op
        n.use_clamp = clamp
        for k, v in enumerate((a, b)):
            if v is None:
                continue
            if isinstance(v, (int, float)):
                n.inputs[k].default_value = v
            else:
                nt.links.new(v, n.inputs[k])
        return n.outputs[0]

    def mix(fac, c1, c2):
        n = nt.nodes.new("ShaderNodeMixRGB")
        n.blend_type = "MIX"
        nt.links.new(fac, n.inputs["Fac"])
        for slot, c in ((1, c1), (2, c2)):
            if isinstance(c, (list, tuple)):
                n.inputs[slot].default_value = (*c, 1)
            else:
                nt.links.new(c, n.inputs[slot])
        return n.outputs[0]

    t_up = math_node("POWER", math_node("MAXIMUM", z, 0.0), 0.6)
    t_down = math_node("MINIMUM", math_node("MULTIPLY", math_node("MAXIMUM", math_node("MULTIPLY", z, -1.0), 0.0), 6.0), 1.0)
    up = mix(t_up, env["horizon_rec709"], env["zenith_rec709"])
    down = mix(t_down, env["horizon_rec709"], env["ground_rec709"])
    below = math_node("LESS_THAN", z, 0.0)
    nt.links.new(mix(below, up, down), bg.inputs["Color"])
    return w


def look_at(obj, position, target, up):
    """Orients a camera or light so its local -Z looks from position at target, +Y towards up."""
    f = (target - position).normalized()
    r = f.cross(up)
    if r.length < 1e-6:
        r = f.orthogonal()
    r.normalize()
    u = r.cross(f)
    m = Matrix((r, u, -f)).transposed().to_4x4()
    m.translation = position
    obj.matrix_world = m


def add_light(sc, i, L):
    ld = bpy.data.lights.new("light%d" % i, "AREA")
    w_mm, h_mm = L["size_mm"]
    if L["shape"] == "disk":
        ld.shape = "DISK"
        ld.size = w_mm * MM
        area = math.pi * (0.5 * w_mm * MM) ** 2
    else:
        ld.shape = "RECTANGLE"
        ld.size, ld.size_y = w_mm * MM, h_mm * MM
        area = w_mm * MM * h_mm * MM
    rad = [max(c, 0.0) for c in L["radiance_rec709"]]
    peak = max(rad) if max(rad) > 0 else 1.0
    ld.color = [c / peak for c in rad]
    ld.energy = peak * area * WATTS_PER_RADIANCE_AREA
    ld.cycles.cast_shadow = True
    ob = bpy.data.objects.new("light%d" % i, ld)
    sc.collection.objects.link(ob)
    # mien's rect: width along cross(up, normal), height along normal x that; Blender's: local X, Y.
    look_at(ob, to_blender(L["position"]), to_blender(L["target"]), to_blender_dir(L["up"]))
    ob.visible_camera = False  # mien's lights are not seen by camera rays either
    return ob


def render_still(sc, spp, seed, path):
    """One Cycles render written to path. Returns the wall seconds of the render call and writes
    the process CPU seconds (all threads) it took to PATH.cpu: on a shared machine CPU time is
    steadier than wall time."""
    sc.cycles.samples = spp
    sc.cycles.seed = seed
    sc.render.filepath = path
    w0, c0 = time.time(), time.process_time()
    bpy.ops.render.render(write_still=True)
    wall, cpu = time.time() - w0, time.process_time() - c0
    with open(path + ".cpu", "w") as f:
        f.write("%.4f\n" % cpu)
    return wall


def main():
    a = parse_args()
    stem = a["scene"]
    desc = json.load(open(stem + ".json"))
    os.makedirs(a["out"], exist_ok=True)
    sc = bpy.context.scene
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)

    mats = {}

    def material_for(part):
        key = "skin" if part in ("brow", "lash") else part  # skin under brows/lashes is skin in mien
        if key not in mats:
            d = desc["materials"].get(key)
            if d is None:
                sys.exit("scene.py: no material for part '%s' in %s.json" % (part, stem))
            mats[key] = make_material(key, d)
        return mats[key]

    t0 = time.time()
    pos, nrm, uv, meshes = read_obj(stem + ".obj")
    triangles = 0
    for m in meshes:
        ob, nf = build_mesh(m["name"], pos, nrm, uv, m["faces"], m["parts"], material_for, sc.collection)
        if set(m["parts"]) == {"cornea"}:
            # mien: only the camera's specular chain sees the cornea; shadow rays and rays after a
            # diffuse or glossy bounce pass through it (no cornea caustics, render/integrator.h).
            ob.visible_diffuse = ob.visible_glossy = ob.visible_shadow = False
        triangles += nf
    print("scene.py: %d meshes, %d triangles read in %.1f s" % (len(meshes), triangles, time.time() - t0))

    cam = desc["camera"]
    cd = bpy.data.cameras.new("camera")
    cd.lens = cam["focal_mm"]
    cd.sensor_fit = "HORIZONTAL"
    cd.sensor_width = cam["sensor_width_mm"]
    cd.clip_start = 0.01
    cd.clip_end = 100.0
    if cam.get("fstop", 0) and cam["fstop"] > 0:
        cd.dof.use_dof = True
        cd.dof.aperture_fstop = cam["fstop"]
        cd.dof.focus_distance = cam["focus_distance_mm"] * MM
    co = bpy.data.objects.new("camera", cd)
    sc.collection.objects.link(co)
    look_at(co, to_blender(cam["position"]), to_blender(cam["target"]), to_blender_dir(cam["up"]))
    sc.camera = co
    for i, L in enumerate(desc.get("lights", [])):
        add_light(sc, i, L)
    env = desc["environment"]
    if env.get("latlong_exr"):
        print("scene.py: warning: the lat-long environment map is not reproduced; using the dome colours")
    sc.world = build_world(env)

    st = desc["settings"]
    r = sc.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y = a["res"] if a["res"] else (st["width"], st["height"])
    r.resolution_percentage = 100
    r.threads_mode = "FIXED"
    r.threads = a["threads"]
    r.use_compositing = False
    r.use_sequencer = False
    r.use_persistent_data = False  # rebuild per render, as mien does
    r.film_transparent = False
    r.image_settings.file_format = "OPEN_EXR"
    r.image_settings.color_depth = "32"
    r.image_settings.exr_codec = "ZIP"
    sc.view_settings.view_transform = "Standard"
    sc.view_settings.look = "None"
    sc.view_settings.exposure = 0.0
    sc.view_settings.gamma = 1.0
    c = sc.cycles
    c.device = "CPU"
    c.use_denoising = False
    c.use_adaptive_sampling = False
    c.filter_type = "BLACKMAN_HARRIS"
    c.filter_width = 3.0  # mien: Blackman-Harris, 3 px total width
    n = st["max_bounces"]
    c.max_bounces = n
    c.diffuse_bounces = c.glossy_bounces = c.transmission_bounces = c.transparent_max_bounces = n
    c.volume_bounces = 0
    c.sample_clamp_direct = 0.0  # mien clamps nothing
    c.sample_clamp_indirect = 0.0
    c.blur_glossy = 0.0
    c.caustics_reflective = c.caustics_refractive = True
    with open(os.path.join(a["out"], "cycles_scene.txt"), "w") as f:
        f.write("triangles %d\nthreads %d\nblender %s\nresolution %dx%d\n" % (
            triangles, r.threads, bpy.app.version_string, r.resolution_x, r.resolution_y))

    if a["save"]:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(a["save"]), compress=False)
        print("scene.py: saved " + a["save"])

    def render(spp, seed, name):
        return render_still(sc, spp, seed, os.path.join(a["out"], name + ".exr"))

    times = []
    if a["ref_spp"] > 0:
        wall = render(a["ref_spp"], a["seed"] + 1000, "cycles_ref")
        times.append(("ref", a["ref_spp"], wall))
        print("scene.py: reference %d spp in %.1f s" % (a["ref_spp"], wall))
    for spp in a["spp"]:
        wall = render(spp, a["seed"], "cycles_spp%d" % spp)
        times.append(("rung", spp, wall))
        print("scene.py: %d spp in %.2f s" % (spp, wall))
    with open(os.path.join(a["out"], "cycles_times.txt"), "w") as f:
        for kind, spp, wall in times:
            f.write("%s %d %.4f\n" % (kind, spp, wall))


if __name__ == "__main__":
    main()
