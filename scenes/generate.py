#!/usr/bin/env python3
"""Writes mdlc's glTF 2.0 test scenes, deterministically (fixed seeds, byte-identical reruns).

Usage:
  python3 scenes/generate.py                      regenerate every committed scene (and check them)
  python3 scenes/generate.py NAME [--out FILE]    one scene: cornell_area, cornell_lights,
                                                  many_lights, default, roulette, opening
  python3 scenes/generate.py many_lights --count N [--seed S] --out FILE
                                                  the many-lights scene with N punctual lights
  python3 scenes/generate.py opening --count N --out FILE
                                                  the opening scene with N lights (same total)
  python3 scenes/generate.py --check FILE...      validate existing glTF files
  python3 scenes/generate.py --verify             check the committed scenes are up to date

Standard library only. Each file is a self-contained .gltf: one buffer embedded as a base64 data
URI. Units are metres, +Y is up, cameras look down their node's -Z, lights shine down -Z (glTF).
After writing, every file is re-read and checked (JSON, buffer/bufferView/accessor consistency,
4-byte alignment, POSITION min/max, index ranges, unit normals, facing, extension declarations).
"""

import argparse
import base64
import json
import math
import os
import random
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

# glTF enums
FLOAT = 5126
UNSIGNED_SHORT = 5123
UNSIGNED_INT = 5125
ARRAY_BUFFER = 34962
ELEMENT_ARRAY_BUFFER = 34963
TRIANGLES = 4

EXT_LIGHTS = "KHR_lights_punctual"
EXT_EMISSIVE_STRENGTH = "KHR_materials_emissive_strength"

# ----------------------------------------------------------------------------------------------
# Small vector helpers (tuples of floats).


def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def mul(a, s):
    return (a[0] * s, a[1] * s, a[2] * s)


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def length(a):
    return math.sqrt(dot(a, a))


def normalize(a):
    n = length(a)
    return (a[0] / n, a[1] / n, a[2] / n)


def f32(x):
    """Rounds to the nearest float32 (so JSON min/max equal the stored binary values)."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def num(x, digits=6):
    """A JSON-friendly rounded number (stable text across runs)."""
    v = round(float(x), digits)
    return 0.0 if v == 0 else v


def quat_axis_angle(axis, angle):
    """glTF quaternion [x, y, z, w] for a rotation of angle radians about a unit axis."""
    s = math.sin(0.5 * angle)
    return [num(axis[0] * s, 9), num(axis[1] * s, 9), num(axis[2] * s, 9), num(math.cos(0.5 * angle), 9)]


def quat_from_matrix(m):
    """Quaternion [x, y, z, w] of a rotation matrix given as rows m[r][c]."""
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        w, x = 0.25 * s, (m[2][1] - m[1][2]) / s
        y, z = (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2])
        w, x = (m[2][1] - m[1][2]) / s, 0.25 * s
        y, z = (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s
    elif m[1][1] > m[2][2]:
        s = 2.0 * math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2])
        w, x = (m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s
        y, z = 0.25 * s, (m[1][2] + m[2][1]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1])
        w, x = (m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s
        y, z = (m[1][2] + m[2][1]) / s, 0.25 * s
    n = math.sqrt(x * x + y * y + z * z + w * w)
    return [num(x / n, 9), num(y / n, 9), num(z / n, 9), num(w / n, 9)]


def quat_look(forward, up=(0.0, 1.0, 0.0)):
    """Rotation taking the node's -Z to `forward` with +Y as close to `up` as possible (cameras
    and spot lights both point down their local -Z in glTF)."""
    f = normalize(forward)
    if abs(dot(f, normalize(up))) > 0.999:
        up = (1.0, 0.0, 0.0)
    right = normalize(cross(f, up))
    true_up = cross(right, f)
    back = mul(f, -1.0)
    # Columns are the images of local X, Y, Z.
    m = [[right[0], true_up[0], back[0]], [right[1], true_up[1], back[1]], [right[2], true_up[2], back[2]]]
    return quat_from_matrix(m)


def rotate_by_quat(q, v):
    x, y, z, w = q
    u = (x, y, z)
    t = mul(cross(u, v), 2.0)
    return add(add(v, mul(t, w)), cross(u, t))


# ----------------------------------------------------------------------------------------------
# Geometry.


class Mesh:
    """Triangle soup for one primitive: positions, normals, indices."""

    def __init__(self):
        self.positions = []
        self.normals = []
        self.indices = []

    def vertex(self, p, n):
        self.positions.append(p)
        self.normals.append(normalize(n))
        return len(self.positions) - 1

    def quad(self, a, b, c, d, normal=None):
        """Quad a-b-c-d, counter-clockwise seen from its front side (the side normal points to)."""
        n = normalize(cross(sub(b, a), sub(c, a)))
        if normal is not None:
            assert dot(n, normal) > 0.999, "quad winding does not match the intended normal"
        i = [self.vertex(p, n) for p in (a, b, c, d)]
        self.indices += [i[0], i[1], i[2], i[0], i[2], i[3]]

    def box(self, lo, hi):
        """Axis-aligned box with outward faces, flat normals (24 vertices, 12 triangles)."""
        x0, y0, z0 = lo
        x1, y1, z1 = hi
        self.quad((x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1), (1, 0, 0))
        self.quad((x0, y0, z1), (x0, y1, z1), (x0, y1, z0), (x0, y0, z0), (-1, 0, 0))
        self.quad((x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0), (0, 1, 0))
        self.quad((x0, y0, z1), (x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (0, -1, 0))
        self.quad((x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1), (0, 0, 1))
        self.quad((x1, y0, z0), (x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (0, 0, -1))

    def sphere(self, center, radius, segments=32, rings=16):
        """UV sphere with smooth outward normals; pole rows are triangles, not degenerate quads."""
        base = len(self.positions)
        for r in range(rings + 1):
            theta = math.pi * r / rings
            for s in range(segments + 1):
                phi = 2.0 * math.pi * s / segments
                n = (math.sin(theta) * math.cos(phi), math.cos(theta), -math.sin(theta) * math.sin(phi))
                if r == 0:
                    n = (0.0, 1.0, 0.0)
                elif r == rings:
                    n = (0.0, -1.0, 0.0)
                self.vertex(add(center, mul(n, radius)), n)
        row = segments + 1
        for r in range(rings):
            for s in range(segments):
                a = base + r * row + s
                b = a + row
                # Counter-clockwise seen from outside: a (upper), b (lower), b+1, a+1.
                if r != 0:
                    self.indices += [a, b, a + 1]
                if r != rings - 1:
                    self.indices += [a + 1, b, b + 1]


# ----------------------------------------------------------------------------------------------
# glTF document builder.


class Gltf:
    def __init__(self, generator_note):
        self.doc = {
            "asset": {"version": "2.0", "generator": "mdlc scenes/generate.py (" + generator_note + ")"},
            "extensionsUsed": [],
            "scene": 0,
            "scenes": [{"name": "Scene", "nodes": []}],
            "nodes": [],
            "meshes": [],
            "materials": [],
            "cameras": [],
            "accessors": [],
            "bufferViews": [],
            "buffers": [],
        }
        self.blob = bytearray()
        self.lights = []

    def use_extension(self, name):
        if name not in self.doc["extensionsUsed"]:
            self.doc["extensionsUsed"].append(name)

    def material(self, name, base, metallic=0.0, roughness=1.0, emissive=None, emissive_strength=None):
        m = {
            "name": name,
            "pbrMetallicRoughness": {
                "baseColorFactor": [num(base[0]), num(base[1]), num(base[2]), 1.0],
                "metallicFactor": num(metallic),
                "roughnessFactor": num(roughness),
            },
        }
        if emissive is not None:
            m["emissiveFactor"] = [num(e) for e in emissive]
            if emissive_strength is not None:
                self.use_extension(EXT_EMISSIVE_STRENGTH)
                m["extensions"] = {EXT_EMISSIVE_STRENGTH: {"emissiveStrength": num(emissive_strength)}}
        self.doc["materials"].append(m)
        return len(self.doc["materials"]) - 1

    def _view(self, data, target):
        while len(self.blob) % 4:
            self.blob.append(0)
        offset = len(self.blob)
        self.blob += data
        view = {"buffer": 0, "byteOffset": offset, "byteLength": len(data)}
        if target is not None:  # animation data has no target
            view["target"] = target
        self.doc["bufferViews"].append(view)
        return len(self.doc["bufferViews"]) - 1

    def rotation_animation(self, name, node, times, quats):
        """A LINEAR rotation animation of `node`: quats are (x, y, z, w) keys at `times`."""
        t = [f32(x) for x in times]
        tin = self._view(struct.pack("<%df" % len(t), *t), None)
        self.doc["accessors"].append({"bufferView": tin, "componentType": FLOAT, "count": len(t),
                                      "type": "SCALAR", "min": [min(t)], "max": [max(t)]})
        acc_in = len(self.doc["accessors"]) - 1
        flat = [f32(c) for q in quats for c in q]
        tout = self._view(struct.pack("<%df" % len(flat), *flat), None)
        self.doc["accessors"].append({"bufferView": tout, "componentType": FLOAT,
                                      "count": len(quats), "type": "VEC4"})
        acc_out = len(self.doc["accessors"]) - 1
        self.doc.setdefault("animations", []).append({
            "name": name,
            "samplers": [{"input": acc_in, "output": acc_out, "interpolation": "LINEAR"}],
            "channels": [{"sampler": 0, "target": {"node": node, "path": "rotation"}}]})

    def _vec3_accessor(self, values, with_bounds):
        flat = [f32(c) for v in values for c in v]
        view = self._view(struct.pack("<%df" % len(flat), *flat), ARRAY_BUFFER)
        acc = {"bufferView": view, "componentType": FLOAT, "count": len(values), "type": "VEC3"}
        if with_bounds:
            acc["min"] = [min(flat[k::3]) for k in range(3)]
            acc["max"] = [max(flat[k::3]) for k in range(3)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def _index_accessor(self, indices, vertex_count):
        if vertex_count <= 65535:
            data, ctype = struct.pack("<%dH" % len(indices), *indices), UNSIGNED_SHORT
        else:
            data, ctype = struct.pack("<%dI" % len(indices), *indices), UNSIGNED_INT
        view = self._view(data, ELEMENT_ARRAY_BUFFER)
        self.doc["accessors"].append(
            {"bufferView": view, "componentType": ctype, "count": len(indices), "type": "SCALAR"}
        )
        return len(self.doc["accessors"]) - 1

    def mesh(self, name, primitives):
        """primitives: list of (Mesh, material index)."""
        prims = []
        for geom, mat in primitives:
            pos = self._vec3_accessor(geom.positions, True)
            nrm = self._vec3_accessor(geom.normals, False)
            idx = self._index_accessor(geom.indices, len(geom.positions))
            prims.append({"attributes": {"POSITION": pos, "NORMAL": nrm}, "indices": idx,
                          "material": mat, "mode": TRIANGLES})
        self.doc["meshes"].append({"name": name, "primitives": prims})
        return len(self.doc["meshes"]) - 1

    def node(self, name, translation=None, rotation=None, root=True, **refs):
        n = {"name": name}
        if translation is not None:
            n["translation"] = [num(t) for t in translation]
        if rotation is not None:
            n["rotation"] = rotation
        for key, value in refs.items():
            if key == "light":
                n["extensions"] = {EXT_LIGHTS: {"light": value}}
            else:
                n[key] = value
        self.doc["nodes"].append(n)
        index = len(self.doc["nodes"]) - 1
        if root:
            self.doc["scenes"][0]["nodes"].append(index)
        return index

    def camera(self, name, position, target, yfov_deg, znear=0.05):
        self.doc["cameras"].append(
            {"name": name, "type": "perspective",
             "perspective": {"yfov": num(math.radians(yfov_deg)), "znear": znear}}
        )
        cam = len(self.doc["cameras"]) - 1
        forward = sub(target, position)
        rot = None if abs(forward[0]) + abs(forward[1]) < 1e-12 and forward[2] < 0 else quat_look(forward)
        if rot is not None:
            assert length(sub(rotate_by_quat(rot, (0.0, 0.0, -1.0)), normalize(forward))) < 1e-6
            assert rotate_by_quat(rot, (0.0, 1.0, 0.0))[1] > 0, "camera would be upside down"
        return self.node(name, translation=position, rotation=rot, camera=cam)

    def point_light(self, name, position, color, intensity, root=True):
        self.use_extension(EXT_LIGHTS)
        self.lights.append({"name": name, "type": "point", "color": [num(c) for c in color],
                            "intensity": num(intensity)})
        return self.node(name, translation=position, root=root, light=len(self.lights) - 1)

    def spot_light(self, name, position, direction, color, intensity, inner, outer):
        assert 0.0 <= inner < outer <= math.pi / 2
        self.use_extension(EXT_LIGHTS)
        self.lights.append({"name": name, "type": "spot", "color": [num(c) for c in color],
                            "intensity": num(intensity),
                            "spot": {"innerConeAngle": num(inner), "outerConeAngle": num(outer)}})
        rot = quat_look(direction)
        axis = rotate_by_quat(rot, (0.0, 0.0, -1.0))
        assert length(sub(axis, normalize(direction))) < 1e-6, "spot rotation does not aim -Z"
        return self.node(name, translation=position, rotation=rot, light=len(self.lights) - 1)

    def finish(self):
        doc = self.doc
        while len(self.blob) % 4:
            self.blob.append(0)
        doc["buffers"] = [{"byteLength": len(self.blob),
                           "uri": "data:application/octet-stream;base64,"
                                  + base64.b64encode(bytes(self.blob)).decode("ascii")}]
        if self.lights:
            doc["extensions"] = {EXT_LIGHTS: {"lights": self.lights}}
        for key in ("extensionsUsed", "cameras", "materials", "meshes"):
            if not doc[key]:
                del doc[key]
        return doc


def to_json(value, indent=0, width=160):
    """Compact, diff-friendly JSON: a value goes on one line when that line is short enough
    (each node, light, accessor... gets one line); otherwise its members go one per line."""
    flat = json.dumps(value, separators=(", ", ": "), ensure_ascii=False)
    if not isinstance(value, (dict, list)) or not value or len(flat) + indent <= width:
        return flat
    if isinstance(value, list) and not any(isinstance(v, (dict, list)) for v in value):
        return flat  # a list of numbers (e.g. a scene's root nodes) stays on one line
    pad = " " * (indent + 1)
    if isinstance(value, dict):
        items = [pad + json.dumps(k) + ": " + to_json(v, indent + 1, width) for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + " " * indent + "}"
    items = [pad + to_json(v, indent + 1, width) for v in value]
    return "[\n" + ",\n".join(items) + "\n" + " " * indent + "]"


def write(doc, path):
    text = to_json(doc) + "\n"
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)


# ----------------------------------------------------------------------------------------------
# Scenes.

# Cornell box reflectances (linear), after the measured box's commonly used RGB values.
WHITE = (0.725, 0.71, 0.68)
RED = (0.63, 0.065, 0.05)
GREEN = (0.14, 0.45, 0.091)

BOX_HALF = 1.0  # the box spans x, z in [-1, 1] and y in [0, 2]; the open side faces +Z
CORNELL_CAMERA = dict(position=(0.0, 1.0, 3.9), target=(0.0, 1.0, 0.0), yfov_deg=39.3)


def cornell_walls(g, light_hole=False):
    """Floor, ceiling, back, left (red) and right (green) walls of the 2x2x2 box, facing inward."""
    h = BOX_HALF
    white = g.material("white", WHITE)
    red = g.material("red", RED)
    green = g.material("green", GREEN)
    floor, ceiling, back, left, right = Mesh(), Mesh(), Mesh(), Mesh(), Mesh()
    floor.quad((-h, 0, h), (h, 0, h), (h, 0, -h), (-h, 0, -h), (0, 1, 0))
    ceiling.quad((-h, 2, -h), (h, 2, -h), (h, 2, h), (-h, 2, h), (0, -1, 0))
    back.quad((-h, 0, -h), (h, 0, -h), (h, 2, -h), (-h, 2, -h), (0, 0, 1))
    left.quad((-h, 0, h), (-h, 0, -h), (-h, 2, -h), (-h, 2, h), (1, 0, 0))
    right.quad((h, 0, -h), (h, 0, h), (h, 2, h), (h, 2, -h), (-1, 0, 0))
    walls = g.mesh("cornell_walls", [(floor, white), (ceiling, white), (back, white),
                                      (left, red), (right, green)])
    g.node("cornell_walls", mesh=walls)
    return white


def cornell_boxes(g, white):
    """The classic short (rotated -17 deg) and tall (rotated +17 deg) blocks, via node TRS."""
    short, tall = Mesh(), Mesh()
    short.box((-0.3, 0.0, -0.3), (0.3, 0.6, 0.3))
    tall.box((-0.3, 0.0, -0.3), (0.3, 1.2, 0.3))
    ms = g.mesh("short_block", [(short, white)])
    mt = g.mesh("tall_block", [(tall, white)])
    g.node("short_block", translation=(0.33, 0.0, 0.33), rotation=quat_axis_angle((0, 1, 0), math.radians(-17)),
           mesh=ms)
    g.node("tall_block", translation=(-0.34, 0.0, -0.3), rotation=quat_axis_angle((0, 1, 0), math.radians(17)),
           mesh=mt)


def ceiling_light(g, strength):
    """Emissive quad just below the ceiling, facing down: 0.47 x 0.38 m (the classic proportions)."""
    mat = g.material("ceiling_light", (0.0, 0.0, 0.0), 0.0, 1.0, emissive=(1.0, 1.0, 1.0),
                     emissive_strength=strength)
    q = Mesh()
    y, hx, hz = 1.98, 0.235, 0.19
    q.quad((-hx, y, -hz), (hx, y, -hz), (hx, y, hz), (-hx, y, hz), (0, -1, 0))
    g.node("ceiling_light", mesh=g.mesh("ceiling_light", [(q, mat)]))


def scene_cornell_area():
    g = Gltf("cornell_area")
    white = cornell_walls(g)
    cornell_boxes(g, white)
    ceiling_light(g, strength=17.0)
    g.camera("camera", **CORNELL_CAMERA)
    return g.finish()


def scene_cornell_lights():
    g = Gltf("cornell_lights")
    white = cornell_walls(g)
    cornell_boxes(g, white)
    # A warm point light under the ceiling: white floor radiance below it ~ 0.725/pi * 3 / 1.5^2
    # ~ 0.3 (the ceiling right above it, 0.5 m away, is a bright spot, as with a real bulb).
    g.point_light("ceiling_point", (0.0, 1.5, 0.1), (1.0, 0.9, 0.75), 3.0)
    # Two spots from the upper front corners: one on the tall block, one on the short block/floor.
    spots = [
        ("spot_left", (-0.8, 1.85, 0.8), (-0.34, 0.9, -0.3), (0.8, 0.9, 1.0), 5.0, 0.22, 0.38),
        ("spot_right", (0.8, 1.85, 0.8), (0.4, 0.0, 0.2), (1.0, 0.85, 0.6), 4.0, 0.3, 0.5),
    ]
    for name, pos, target, color, intensity, inner, outer in spots:
        g.spot_light(name, pos, sub(target, pos), color, intensity, inner, outer)
    g.camera("camera", **CORNELL_CAMERA)
    return g.finish()


def scene_default():
    g = Gltf("default")
    cornell_walls(g)
    ceiling_light(g, strength=17.0)
    metal = g.material("brushed_gold", (1.0, 0.78, 0.34), metallic=1.0, roughness=0.3)
    diffuse = g.material("blue_plastic", (0.15, 0.3, 0.7), metallic=0.0, roughness=0.6)
    ms, ds = Mesh(), Mesh()
    ms.sphere((-0.42, 0.42, -0.3), 0.42)
    ds.sphere((0.45, 0.32, 0.35), 0.32)
    g.node("metal_sphere", mesh=g.mesh("metal_sphere", [(ms, metal)]))
    g.node("diffuse_sphere", mesh=g.mesh("diffuse_sphere", [(ds, diffuse)]))
    # A dim white fill light in front of the opening (so faces towards the camera get direct
    # light), and a few small coloured point lights low in the box (radiance ~0.1-0.3 nearby).
    for name, pos, color, intensity in [
        ("fill_front", (0.3, 1.5, 1.8), (1.0, 0.95, 0.9), 1.2),
        ("glow_orange", (-0.75, 0.25, 0.55), (1.0, 0.45, 0.1), 0.25),
        ("glow_cyan", (0.8, 0.9, -0.6), (0.2, 0.8, 1.0), 0.25),
        ("glow_magenta", (0.05, 0.12, -0.75), (1.0, 0.2, 0.7), 0.15),
    ]:
        g.point_light(name, pos, color, intensity)
    g.camera("camera", **CORNELL_CAMERA)
    return g.finish()


def hsv(h, s, v):
    i = int(h * 6.0) % 6
    f = h * 6.0 - math.floor(h * 6.0)
    p, q, t = v * (1 - s), v * (1 - s * f), v * (1 - s * (1 - f))
    return [(v, t, p), (q, v, p), (p, v, t), (p, q, v), (t, p, v), (v, p, q)][i]


def scene_many_lights(count=2000, seed=20240601, emitters=False, layout="floating"):
    """Objects on a large floor under `count` punctual lights. Intensities scale with 2000/count
    so the overall exposure is about the same for any count. With emitters=True, each light is
    instead a small emissive panel facing down (0.25 m square), so `mdlc render --area-samples N`
    turns the scene into N oriented light points (the lightcuts benchmark uses this).

    layout "floating" (the default): 60 % of the lights on a jittered grid at random heights of
    2-4.5 m, 40 % in a dozen dense clusters ("chandeliers"). Panels then shadow each other at
    random (a stress case for the representatives' visibility). layout "ceiling": every light on
    the jittered grid at one height (4 m), like the light panels of a hall's ceiling."""
    rng = random.Random(seed)
    g = Gltf("many_lights count=%d seed=%d" % (count, seed))

    floor_mat = g.material("floor", (0.5, 0.5, 0.5), 0.0, 0.8)
    wall_mat = g.material("back_wall", (0.6, 0.55, 0.5), 0.0, 1.0)
    mats = {
        "gold": g.material("gold", (1.0, 0.78, 0.34), 1.0, 0.25),
        "copper": g.material("copper", (0.95, 0.64, 0.54), 1.0, 0.4),
        "steel": g.material("steel", (0.56, 0.57, 0.58), 1.0, 0.5),
        "chrome": g.material("chrome", (0.9, 0.9, 0.9), 1.0, 0.2),
        "white_plastic": g.material("white_plastic", (0.8, 0.8, 0.8), 0.0, 0.35),
        "red_clay": g.material("red_clay", (0.6, 0.12, 0.08), 0.0, 1.0),
        "green_paint": g.material("green_paint", (0.15, 0.45, 0.15), 0.0, 0.6),
        "blue_rubber": g.material("blue_rubber", (0.1, 0.15, 0.5), 0.0, 0.9),
    }

    s = 15.0
    floor = Mesh()
    floor.quad((-s, 0, s), (s, 0, s), (s, 0, -s), (-s, 0, -s), (0, 1, 0))
    wall = Mesh()
    wall.quad((-s, 0, -8), (s, 0, -8), (s, 5, -8), (-s, 5, -8), (0, 0, 1))
    g.node("floor", mesh=g.mesh("floor", [(floor, floor_mat), (wall, wall_mat)]))

    spheres = [((-3.0, 1.0, -1.0), 1.0, "gold"), ((0.2, 0.7, 1.2), 0.7, "chrome"),
               ((3.2, 0.8, -2.0), 0.8, "copper"), ((-1.2, 0.45, 2.6), 0.45, "white_plastic"),
               ((1.9, 0.5, 2.8), 0.5, "blue_rubber"), ((-5.2, 0.6, 1.6), 0.6, "steel")]
    for i, (c, r, m) in enumerate(spheres):
        geom = Mesh()
        geom.sphere(c, r)
        g.node("sphere_%d_%s" % (i, m), mesh=g.mesh("sphere_%d" % i, [(geom, mats[m])]))
    boxes = [((0.0, 0.0, -3.5), (1.2, 2.4, 1.2), 20, "red_clay"),
             ((-4.5, 0.0, -3.0), (1.6, 1.0, 1.6), -30, "steel"),
             ((5.0, 0.0, 0.8), (1.0, 1.6, 1.0), 45, "green_paint"),
             ((2.4, 0.0, -5.5), (2.0, 0.6, 1.0), 10, "white_plastic"),
             ((-2.2, 0.0, -5.8), (1.0, 3.2, 1.0), 0, "copper")]
    for i, (pos, size, yaw, m) in enumerate(boxes):
        geom = Mesh()
        geom.box((-size[0] / 2, 0.0, -size[2] / 2), (size[0] / 2, size[1], size[2] / 2))
        g.node("box_%d_%s" % (i, m), translation=pos,
               rotation=quat_axis_angle((0, 1, 0), math.radians(yaw)),
               mesh=g.mesh("box_%d" % i, [(geom, mats[m])]))

    # Keep lights out of the objects (bounding spheres of the boxes, spheres + 0.15 m).
    blockers = [(c, r + 0.15) for c, r, _ in spheres]
    for pos, size, _, _ in boxes:
        half = (size[0] / 2, size[1] / 2, size[2] / 2)
        blockers.append(((pos[0], size[1] / 2, pos[2]), length(half) + 0.15))

    def free(p):
        return all(length(sub(p, c)) > r for c, r in blockers)

    # Light colours: mostly warm/cool whites, some saturated.
    def colour():
        u = rng.random()
        if u < 0.45:
            return hsv(0.08 + 0.04 * rng.random(), 0.15 + 0.35 * rng.random(), 1.0)   # warm white
        if u < 0.7:
            return hsv(0.55 + 0.08 * rng.random(), 0.1 + 0.3 * rng.random(), 1.0)    # cool white
        return hsv(rng.random(), 0.6 + 0.4 * rng.random(), 1.0)                       # saturated

    scale = 2000.0 / count
    # 60 %: a jittered grid over the scene at 2-4.5 m; 40 %: a dozen clusters ("chandeliers").
    n_grid = count if layout == "ceiling" else (count * 3) // 5
    n_clustered = count - n_grid
    side = max(1, int(math.ceil(math.sqrt(n_grid))))
    extent = 11.0
    placed = 0
    positions = []
    for k in range(side * side):
        if placed == n_grid:
            break
        ix, iz = k % side, k // side
        while True:
            x = -extent + 2 * extent * (ix + 0.2 + 0.6 * rng.random()) / side
            z = -7.5 + (extent + 7.5) * (iz + 0.2 + 0.6 * rng.random()) / side
            y = 2.0 + 2.5 * rng.random()
            if layout == "ceiling":
                y = 4.0
            if free((x, y, z)):
                break
        positions.append(((x, y, z), "grid"))
        placed += 1
    clusters = []
    for c in range(12):
        clusters.append(((-9.0 + 18.0 * rng.random(), 2.6 + 1.4 * rng.random(), -7.0 + 14.0 * rng.random()),
                         0.3 + 0.9 * rng.random()))
    for k in range(n_clustered):
        (cx, cy, cz), radius = clusters[k % len(clusters)]
        while True:  # uniform in a flattened ball, outside the objects
            d = (2 * rng.random() - 1, 2 * rng.random() - 1, 2 * rng.random() - 1)
            p = (cx + radius * d[0], cy + 0.5 * radius * d[1], cz + radius * d[2])
            if dot(d, d) <= 1.0 and free(p):
                break
        positions.append((p, "cluster"))

    if emitters:
        # 16 emissive materials (colour x strength) shared by the panels, one primitive each.
        panel_mats = []
        for m in range(16):
            col = colour()
            panel_mats.append((g.material("panel_%02d" % m, (0.0, 0.0, 0.0), 0.0, 1.0, emissive=col,
                                          emissive_strength=8.0 * math.exp(math.log(8.0) * rng.random())),
                               Mesh()))
        h = 0.125
        for k, (pos, kind) in enumerate(positions):
            x, y, z = pos
            mesh = panel_mats[k % 16][1]
            # Counter-clockwise seen from below: facing -Y.
            mesh.quad((x - h, y, z - h), (x + h, y, z - h), (x + h, y, z + h), (x - h, y, z + h), (0, -1, 0))
        g.node("panels", mesh=g.mesh("panels", [(m, mat) for mat, m in panel_mats]))
        g.camera("camera", position=(0.0, 4.5, 13.0), target=(0.0, 0.8, -1.0), yfov_deg=45.0)
        return g.finish()

    for k, (pos, kind) in enumerate(positions):
        col = colour()
        # Log-uniform intensity over a factor 8: most lights are dim, a few dominate locally.
        base = 0.04 * math.exp(math.log(8.0) * rng.random())
        if rng.random() < 0.3:
            # A small spot pointing down with up to ~35 degrees of tilt.
            tilt = math.radians(35.0) * math.sqrt(rng.random())
            az = 2 * math.pi * rng.random()
            direction = (math.sin(tilt) * math.cos(az), -math.cos(tilt), math.sin(tilt) * math.sin(az))
            outer = 0.3 + 0.35 * rng.random()
            inner = outer * (0.4 + 0.4 * rng.random())
            g.spot_light("spot_%04d_%s" % (k, kind), pos, direction, col, 3.0 * base * scale, inner, outer)
        else:
            g.point_light("point_%04d_%s" % (k, kind), pos, col, base * scale)

    g.camera("camera", position=(0.0, 4.5, 13.0), target=(0.0, 0.8, -1.0), yfov_deg=45.0)
    return g.finish()


def scene_roulette(count=2000, seed=20061, wheel_lights=0):
    """The MDLC paper's Roulette idea: a roulette wheel spinning at one turn per second
    (animation "spin", LINEAR keys every 90 degrees) on a table under `count` small static
    lights in rings and clusters above it. Render it with --shutter for motion blur.
    wheel_lights: that many more point lights, children of the wheel's node (so they spin
    with it: moving lights), in two rings 0.3 m above the wedges."""
    rng = random.Random(seed)
    g = Gltf("roulette count=%d seed=%d" % (count, seed))
    table = g.material("felt", (0.05, 0.3, 0.12), 0.0, 0.9)
    red = g.material("red", (0.7, 0.05, 0.04), 0.0, 0.4)
    black = g.material("black", (0.03, 0.03, 0.03), 0.0, 0.4)
    green = g.material("green", (0.05, 0.5, 0.1), 0.0, 0.4)
    wood = g.material("wood", (0.45, 0.25, 0.1), 0.0, 0.6)
    brass = g.material("brass", (0.95, 0.75, 0.35), 1.0, 0.25)
    s = 4.0
    felt = Mesh()
    felt.quad((-s, 0, s), (s, 0, s), (s, 0, -s), (-s, 0, -s), (0, 1, 0))
    g.node("table", mesh=g.mesh("table", [(felt, table)]))
    # The wheel: 37 wedges (one green), a wooden rim, a brass spindle; its node spins about +Y.
    wedges = {red: Mesh(), black: Mesh(), green: Mesh()}
    n, r0, r1, h = 37, 0.35, 1.3, 0.12
    for k in range(n):
        a0, a1 = 2 * math.pi * k / n, 2 * math.pi * (k + 1) / n
        mat = green if k == 0 else (red if k % 2 else black)
        p = [(r0 * math.cos(a0), h, r0 * math.sin(a0)), (r1 * math.cos(a0), h, r1 * math.sin(a0)),
             (r1 * math.cos(a1), h, r1 * math.sin(a1)), (r0 * math.cos(a1), h, r0 * math.sin(a1))]
        wedges[mat].quad(p[0], p[3], p[2], p[1], (0, 1, 0))
    rim = Mesh()
    for k in range(n):
        a0, a1 = 2 * math.pi * k / n, 2 * math.pi * (k + 1) / n
        c0, s0, c1, s1 = math.cos(a0), math.sin(a0), math.cos(a1), math.sin(a1)
        rim.quad((r1 * c0, h, r1 * s0), (r1 * c1, h, r1 * s1), (1.5 * c1, 0.2, 1.5 * s1), (1.5 * c0, 0.2, 1.5 * s0))
        rim.quad((1.5 * c0, 0.2, 1.5 * s0), (1.5 * c1, 0.2, 1.5 * s1), (1.5 * c1, 0.0, 1.5 * s1), (1.5 * c0, 0.0, 1.5 * s0))
    spindle = Mesh()
    spindle.sphere((0.0, h + 0.15, 0.0), 0.18, segments=24, rings=12)
    prims = [(wedges[red], red), (wedges[black], black), (wedges[green], green), (rim, wood), (spindle, brass)]
    wheel = g.node("wheel", mesh=g.mesh("wheel", prims))
    keys = [0.0, 0.25, 0.5, 0.75, 1.0]
    quats = []
    for t in keys:
        q = quat_axis_angle((0.0, 1.0, 0.0), -2 * math.pi * t)
        quats.append(q)
    g.rotation_animation("spin", wheel, keys, quats)
    if wheel_lights > 0:
        wrng = random.Random(seed + 1)
        children = []
        for k in range(wheel_lights):
            a = 2 * math.pi * (k + 0.5 * (k % 2)) / wheel_lights
            ring = 0.6 if k % 2 else 1.1
            p = (ring * math.cos(a), h + 0.3 + 0.05 * wrng.random(), ring * math.sin(a))
            col = hsv(0.1 + 0.08 * wrng.random(), 0.5, 1.0)
            children.append(g.point_light("wheel_bulb_%04d" % k, p, col, 12.0 / wheel_lights,
                                          root=False))
        g.doc["nodes"][wheel]["children"] = children
    scale = 2000.0 / count
    for k in range(count):
        if k % 3 == 0:  # clusters over the table
            c = (rng.uniform(-3, 3), rng.uniform(2.0, 3.0), rng.uniform(-3, 3))
            p = (c[0] + rng.gauss(0, 0.3), c[1] + rng.gauss(0, 0.1), c[2] + rng.gauss(0, 0.3))
        else:  # two rings of bulbs above the wheel
            ring = 1.0 if k % 2 else 2.2
            a = rng.uniform(0, 2 * math.pi)
            p = (ring * math.cos(a), rng.uniform(1.6, 2.4), ring * math.sin(a))
        col = hsv(0.08 + 0.06 * rng.random(), 0.2 + 0.4 * rng.random(), 1.0)
        g.point_light("bulb_%04d" % k, p, col, 0.01 * math.exp(math.log(6.0) * rng.random()) * scale)
    g.camera("camera", position=(0.0, 3.6, 3.2), target=(0.0, 0.0, 0.0), yfov_deg=40.0)
    return g.finish()


def scene_opening(count=2000, seed=20261222):
    """A floor under a roof with one 0.8 m square opening, `count` point lights just above the
    opening (a 2 x 1 x 2 m box, 0.2-1.2 m above the roof), the camera under the roof looking down
    at the floor: lit through the opening around its centre, in the roof's shadow further out,
    while the light clusters' bounds (which ignore visibility) stay large everywhere. The scene of
    tests/black_level_test.cpp as a file (its 4,000 lights halved, each twice as strong), for the
    error-contract benchmark's dark and lit pixels."""
    rng = random.Random(seed)
    g = Gltf("opening")
    floor_m = g.material("floor", (0.7, 0.7, 0.7), roughness=0.6)
    roof_m = g.material("roof", (0.5, 0.5, 0.5), roughness=0.9)
    fl, roof = Mesh(), Mesh()
    half, hole, h = 12.0, 0.4, 1.5
    fl.quad((-half, 0, half), (half, 0, half), (half, 0, -half), (-half, 0, -half), (0, 1, 0))
    # The roof faces down (the camera and the floor are below it): four strips around the hole.
    for x0, x1, z0, z1 in [(-half, -hole, -half, half), (hole, half, -half, half),
                           (-hole, hole, -half, -hole), (-hole, hole, hole, half)]:
        roof.quad((x0, h, z0), (x1, h, z0), (x1, h, z1), (x0, h, z1), (0, -1, 0))
    g.node("floor", mesh=g.mesh("floor", [(fl, floor_m)]))
    g.node("roof", mesh=g.mesh("roof", [(roof, roof_m)]))
    scale = 4000.0 / count
    for i in range(count):
        pos = (2 * rng.random() - 1, h + 0.2 + rng.random(), 2 * rng.random() - 1)
        g.point_light("light_%04d" % i, pos, (1.0, 1.0, 1.0), scale * (0.002 + 0.006 * rng.random()))
    g.camera("camera", position=(0.0, 1.2, 2.5), target=(0.0, 0.0, 0.0), yfov_deg=40.0)
    return g.finish()


SCENES = {
    "roulette": scene_roulette,
    "opening": scene_opening,
    "cornell_area": scene_cornell_area,
    "cornell_lights": scene_cornell_lights,
    "many_lights": scene_many_lights,
    "default": scene_default,
}

# ----------------------------------------------------------------------------------------------
# Validation: re-read a written file and check it against the glTF 2.0 rules this project relies on.

COMPONENT_SIZE = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
COMPONENT_FMT = {5120: "b", 5121: "B", 5122: "h", 5123: "H", 5125: "I", 5126: "f"}
TYPE_COUNT = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


class CheckError(Exception):
    pass


def check(cond, msg):
    if not cond:
        raise CheckError(msg)


def read_accessor(doc, buffers, index):
    acc = doc["accessors"][index]
    view = doc["bufferViews"][acc["bufferView"]]
    csize = COMPONENT_SIZE[acc["componentType"]]
    ncomp = TYPE_COUNT[acc["type"]]
    offset = acc.get("byteOffset", 0)
    stride = view.get("byteStride", csize * ncomp)
    check(offset % csize == 0, "accessor %d byteOffset not aligned" % index)
    check((view.get("byteOffset", 0) + offset) % csize == 0, "accessor %d not aligned in buffer" % index)
    need = offset + stride * (acc["count"] - 1) + csize * ncomp
    check(need <= view["byteLength"], "accessor %d overruns its bufferView" % index)
    data = buffers[view["buffer"]]
    start = view.get("byteOffset", 0) + offset
    fmt = "<" + COMPONENT_FMT[acc["componentType"]] * ncomp
    out = []
    for i in range(acc["count"]):
        v = struct.unpack_from(fmt, data, start + i * stride)
        out.append(v if ncomp > 1 else v[0])
    return acc, out


def validate(path):
    """Checks one .gltf file; returns a short summary string or raises CheckError."""
    with open(path, "r", encoding="utf-8") as f:
        doc = json.load(f)
    check(doc["asset"]["version"] == "2.0", "asset.version must be 2.0")
    buffers = []
    for i, b in enumerate(doc.get("buffers", [])):
        uri = b["uri"]
        prefix = "data:application/octet-stream;base64,"
        check(uri.startswith(prefix), "buffer %d is not an embedded data URI" % i)
        data = base64.b64decode(uri[len(prefix):], validate=True)
        check(len(data) == b["byteLength"], "buffer %d byteLength %d != data %d" % (i, b["byteLength"], len(data)))
        buffers.append(data)
    for i, v in enumerate(doc.get("bufferViews", [])):
        check(0 <= v["buffer"] < len(buffers), "bufferView %d: bad buffer" % i)
        check(v.get("byteOffset", 0) % 4 == 0, "bufferView %d: byteOffset not a multiple of 4" % i)
        check(v.get("byteOffset", 0) + v["byteLength"] <= len(buffers[v["buffer"]]),
              "bufferView %d overruns its buffer" % i)
    used = set(doc.get("extensionsUsed", []))
    nodes = doc.get("nodes", [])
    materials = doc.get("materials", [])
    lights = doc.get("extensions", {}).get(EXT_LIGHTS, {}).get("lights", [])
    if lights:
        check(EXT_LIGHTS in used, EXT_LIGHTS + " used but not declared in extensionsUsed")
    for i, m in enumerate(materials):
        for ext in m.get("extensions", {}):
            check(ext in used, "material %d uses undeclared extension %s" % (i, ext))
        pbr = m.get("pbrMetallicRoughness", {})
        check(all(0 <= c <= 1 for c in pbr.get("baseColorFactor", [1, 1, 1, 1])), "material %d color" % i)
        check(0 <= pbr.get("metallicFactor", 1) <= 1 and 0 <= pbr.get("roughnessFactor", 1) <= 1,
              "material %d metallic/roughness out of [0,1]" % i)
        check(all(0 <= c <= 1 for c in m.get("emissiveFactor", [0, 0, 0])), "material %d emissiveFactor" % i)
    for i, l in enumerate(lights):
        check(l["type"] in ("point", "spot", "directional"), "light %d type" % i)
        check(l.get("intensity", 1) >= 0 and all(0 <= c <= 1 for c in l.get("color", [1, 1, 1])),
              "light %d colour/intensity" % i)
        if l["type"] == "spot":
            inner = l["spot"].get("innerConeAngle", 0)
            outer = l["spot"].get("outerConeAngle", math.pi / 4)
            check(0 <= inner < outer <= math.pi / 2, "light %d cone angles" % i)
    triangles = 0
    for mi, mesh in enumerate(doc.get("meshes", [])):
        for pi, prim in enumerate(mesh["primitives"]):
            where = "meshes[%d].primitives[%d]" % (mi, pi)
            check(prim.get("mode", 4) == TRIANGLES, where + ": not triangles")
            check(0 <= prim.get("material", 0) < max(1, len(materials)), where + ": bad material")
            acc, pos = read_accessor(doc, buffers, prim["attributes"]["POSITION"])
            check(acc["componentType"] == FLOAT and acc["type"] == "VEC3", where + ": POSITION type")
            check("min" in acc and "max" in acc, where + ": POSITION needs min/max")
            for k in range(3):
                check(acc["min"][k] == min(p[k] for p in pos), where + ": POSITION min mismatch")
                check(acc["max"][k] == max(p[k] for p in pos), where + ": POSITION max mismatch")
            nacc, nrm = read_accessor(doc, buffers, prim["attributes"]["NORMAL"])
            check(nacc["count"] == acc["count"], where + ": NORMAL count")
            for n in nrm:
                check(abs(math.sqrt(dot(n, n)) - 1.0) < 1e-5, where + ": normal not unit length")
            iacc, idx = read_accessor(doc, buffers, prim["indices"])
            check(iacc["componentType"] in (UNSIGNED_SHORT, UNSIGNED_INT), where + ": index type")
            check(iacc["count"] % 3 == 0, where + ": index count not a multiple of 3")
            check(all(0 <= i < acc["count"] for i in idx), where + ": index out of range")
            for t in range(0, len(idx), 3):
                a, b, c = pos[idx[t]], pos[idx[t + 1]], pos[idx[t + 2]]
                gn = cross(sub(b, a), sub(c, a))
                check(length(gn) > 0, where + ": degenerate triangle %d" % (t // 3))
                avg = add(add(nrm[idx[t]], nrm[idx[t + 1]]), nrm[idx[t + 2]])
                check(dot(gn, avg) > 0, where + ": triangle %d winding disagrees with normals" % (t // 3))
            triangles += len(idx) // 3
    for i, n in enumerate(nodes):
        check(("matrix" in n) + any(k in n for k in ("translation", "rotation", "scale")) <= 1,
              "node %d has both matrix and TRS" % i)
        if "rotation" in n:
            q = n["rotation"]
            check(abs(math.sqrt(sum(c * c for c in q)) - 1.0) < 1e-6, "node %d rotation not unit" % i)
        if "mesh" in n:
            check(0 <= n["mesh"] < len(doc["meshes"]), "node %d mesh" % i)
        if "camera" in n:
            check(0 <= n["camera"] < len(doc["cameras"]), "node %d camera" % i)
        if EXT_LIGHTS in n.get("extensions", {}):
            check(0 <= n["extensions"][EXT_LIGHTS]["light"] < len(lights), "node %d light" % i)
        for c in n.get("children", []):
            check(0 <= c < len(nodes), "node %d child" % i)
    scene = doc["scenes"][doc.get("scene", 0)]
    check(all(0 <= r < len(nodes) for r in scene["nodes"]), "scene root index")
    cams = [c for c in doc.get("cameras", []) if c["type"] == "perspective"]
    check(cams and all(0 < c["perspective"]["yfov"] < math.pi and c["perspective"]["znear"] > 0 for c in cams),
          "needs a valid perspective camera")
    return "%d nodes, %d triangles, %d lights, %d materials, %d bytes of buffer" % (
        len(nodes), triangles, len(lights), len(materials), sum(len(b) for b in buffers))


# ----------------------------------------------------------------------------------------------
# Exposure report: unoccluded direct radiance at a few points on a white Lambertian (albedo 1)
# surface, so a human can see at a glance whether intensities are sensible.


def exposure_report(doc, probes):
    lights = doc.get("extensions", {}).get(EXT_LIGHTS, {}).get("lights", [])
    out = []
    for p, n in probes:
        e = [0.0, 0.0, 0.0]
        for node in doc["nodes"]:
            ref = node.get("extensions", {}).get(EXT_LIGHTS)
            if ref is None:
                continue
            light = lights[ref["light"]]
            pos = tuple(node.get("translation", (0, 0, 0)))
            d = sub(pos, p)
            dist2 = dot(d, d)
            w = normalize(d)
            cos = dot(n, w)
            if cos <= 0:
                continue
            att = 1.0
            if light["type"] == "spot":
                axis = rotate_by_quat(node["rotation"], (0.0, 0.0, -1.0))
                cd = dot(axis, mul(w, -1.0))
                inner, outer = math.cos(light["spot"]["innerConeAngle"]), math.cos(light["spot"]["outerConeAngle"])
                t = min(1.0, max(0.0, (cd - outer) / (inner - outer)))
                att = t * t
            for k in range(3):
                e[k] += light["color"][k] * light["intensity"] * att * cos / dist2
        out.append("L(%s)=%.3f" % (",".join("%.1f" % c for c in p), (0.2126 * e[0] + 0.7152 * e[1] + 0.0722 * e[2]) / math.pi))
    return " ".join(out)


PROBES = {
    "cornell_lights": [((0, 0, 0), (0, 1, 0)), ((0, 1, -1), (0, 0, 1)), ((-0.34, 1.2, -0.3), (0, 1, 0))],
    "default": [((0, 0, 0), (0, 1, 0)), ((-1, 0.5, 0.3), (1, 0, 0))],
    "many_lights": [((0, 0, 0), (0, 1, 0)), ((5, 0, 5), (0, 1, 0)), ((0, 2, -8), (0, 0, 1))],
}


def generate(name, out, **kwargs):
    doc = SCENES[name](**kwargs)
    write(doc, out)
    summary = validate(out)
    line = "%s: %s" % (os.path.relpath(out), summary)
    if name in PROBES:
        line += "; white-surface direct radiance " + exposure_report(doc, PROBES[name])
    print(line)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene", nargs="?", choices=sorted(SCENES), help="scene to write (default: all)")
    ap.add_argument("--out", help="output file (default: scenes/<scene>.gltf)")
    ap.add_argument("--count", type=int, default=2000, help="many_lights: number of lights")
    ap.add_argument("--emitters", action="store_true",
                    help="many_lights: small emissive panels instead of punctual lights")
    ap.add_argument("--seed", type=int, default=20240601, help="many_lights: random seed")
    ap.add_argument("--wheel-lights", type=int, default=0,
                    help="roulette: point lights on the spinning wheel (moving lights)")
    ap.add_argument("--layout", choices=["floating", "ceiling"], default="floating",
                    help="many_lights: lights at random heights and in clusters, or on one ceiling")
    ap.add_argument("--check", nargs="+", metavar="FILE", help="only validate these glTF files")
    ap.add_argument("--verify", action="store_true",
                    help="regenerate every scene in a temporary folder and compare it byte for byte "
                         "with the committed file (exit 1 on a difference)")
    args = ap.parse_args(argv)

    if args.verify:
        import tempfile
        ok = True
        with tempfile.TemporaryDirectory() as tmp:
            for name in SCENES:
                fresh = os.path.join(tmp, name + ".gltf")
                write(SCENES[name](), fresh)
                committed = os.path.join(HERE, name + ".gltf")
                same = os.path.exists(committed) and open(fresh, "rb").read() == open(committed, "rb").read()
                if same:
                    validate(committed)
                print("%s: %s" % (name, "up to date" if same else "DIFFERS from generate.py output"))
                ok = ok and same
        return 0 if ok else 1

    if args.check:
        ok = True
        for path in args.check:
            try:
                print("%s: OK (%s)" % (path, validate(path)))
            except (CheckError, KeyError, ValueError, struct.error) as e:
                print("%s: INVALID: %s" % (path, e))
                ok = False
        return 0 if ok else 1
    if args.scene is None:
        if args.out or args.count != 2000 or args.seed != 20240601 or args.layout != "floating" or args.wheel_lights:
            ap.error("--out/--count/--seed/--layout/--wheel-lights need a scene name")
        for name in SCENES:
            generate(name, os.path.join(HERE, name + ".gltf"))
        return 0
    if args.count < 1:
        ap.error("--count must be at least 1")
    if args.scene not in ("many_lights", "roulette", "opening") and (args.count != 2000 or args.seed != 20240601):
        ap.error("--count/--seed apply to many_lights, roulette and opening only")
    if args.scene == "opening" and args.seed != 20240601:
        ap.error("--seed applies to many_lights and roulette only")
    if args.wheel_lights < 0 or (args.wheel_lights and args.scene != "roulette"):
        ap.error("--wheel-lights takes a count of at least 0, for roulette only")
    out = args.out or os.path.join(HERE, args.scene + ".gltf")
    if args.scene != "many_lights" and args.layout != "floating":
        ap.error("--layout applies to many_lights only")
    kwargs = ({"count": args.count, "seed": args.seed, "emitters": args.emitters, "layout": args.layout}
              if args.scene == "many_lights" else
              ({"count": args.count, "wheel_lights": args.wheel_lights} if args.scene == "roulette" else
               ({"count": args.count} if args.scene == "opening" else {})))
    generate(args.scene, out, **kwargs)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except CheckError as e:
        print("generate.py: validation failed: %s" % e, file=sys.stderr)
        sys.exit(1)
