"""The draws of a frame (:mod:`.state`) as a scene of this project: objects with
their meshes (PLY: positions, normals, colors and texture coordinates as drawn,
per vertex) and textures (PNG, every level), written as a readable scene.toml.

The camera is the projection in force and a view matrix: the modelview beneath
the pushed matrices at the frame's first draw; each object's ``matrix`` is its
modelview relative to that view (exactly the modelview where they are equal).
Lights and clip planes are given in eye space (``space = "eye"``) with the
values GL computed at the glLight / glClipPlane call, so the scene's eye-space
values are GL's own. Consecutive draws under one state are one object.

What the scene format cannot say is added to the frame's unsupported list;
the scene is still written, with what could be said.
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .state import (
    COMBINE_DEFAULTS,
    MAX_LIGHTS,
    Draw,
    DrawState,
    Frame,
    LightState,
    TextureObject,
    Unsupported,
    material_as_colors,
)

F = np.float32
IDENTITY16 = tuple(float(v) for v in np.eye(4).ravel())


@dataclass
class PortedObject:
    """One object of the ported scene: its keys (as the scene file writes them,
    but ``mesh``), mesh arrays and the calls it came from."""

    keys: dict[str, Any]
    vertices: np.ndarray
    normals: np.ndarray
    colors: np.ndarray | None
    uv: list[np.ndarray] | None  # the texture coordinate sets 0, 1, ... (s, t each)
    faces: np.ndarray | None
    lines: np.ndarray | None
    kind: str
    calls: tuple[int, int]
    draws: int
    material: dict[str, Any] | None = None
    back_material: dict[str, Any] | None = None
    textures: list[dict[str, Any] | None] = field(default_factory=list)


@dataclass
class PortedScene:
    objects: list[PortedObject]
    lights: list[dict[str, Any]]
    clip_planes: list[dict[str, Any]]
    camera: dict[str, Any]
    light_model: dict[str, Any] | None
    fog: dict[str, Any] | None
    output: dict[str, Any]
    textures: dict[tuple[int, int], TextureObject]
    unsupported: list[Unsupported]
    notes: list[str]
    frame: Frame


def f32(v: float) -> float:
    """The float32 value of ``v`` (as a Python float)."""
    return float(F(v))


def _row_major(key: tuple[float, ...]) -> list[list[float]]:
    return [list(key[r * 4 : r * 4 + 4]) for r in range(4)]


def _color_signature(d: Draw) -> Any:
    """The draw's one color where colors matter and it has one ("varying" where
    its vertices differ; None where colors do not matter)."""
    st = d.state
    if st.lighting and st.color_material is None:
        first = d.vertices[0].materials
        return "varying" if any(v.materials != first for v in d.vertices) else None
    first = d.vertices[0].color
    return "varying" if any(v.color != first for v in d.vertices) else first


def group_draws(draws: list[Draw]) -> list[list[Draw]]:
    """Consecutive draws of one state, one kind of primitive and one color (or
    per-vertex colors in both), together."""
    groups: list[list[Draw]] = []
    last = None
    for d in draws:
        sig = (d.state, d.kind, _color_signature(d))
        if groups and sig == last:
            groups[-1].append(d)
        else:
            groups.append([d])
        last = sig
    return groups


def _exact_8bit(a: np.ndarray) -> bool:
    q = np.round(a * 255.0) / 255.0
    return bool((q.astype(F) == a.astype(F)).all())


def port_scene(frame: Frame, view: tuple[float, ...] | None = None) -> PortedScene:
    """The scene of ``frame``'s draws."""
    unsupported = list(frame.unsupported)
    notes: list[str] = []
    draws = frame.draws

    def refuse(draw: Draw, reason: str | Unsupported) -> None:
        u = reason
        if not isinstance(u, Unsupported):
            u = Unsupported(draw.calls[0], f"draw at call {draw.calls[-1]}", reason)
        if u.message() not in {x.message() for x in unsupported}:
            unsupported.append(u)

    projection = draws[0].state.projection if draws else IDENTITY16
    for d in draws:
        if d.state.projection != projection:
            refuse(
                d,
                "a second projection matrix in one frame is not reproduced: a scene has one camera",
            )
            break
    if view is None:
        view = draws[0].view if draws and getattr(draws[0], "view", None) else IDENTITY16
    view64 = np.array(view, np.float64).reshape(4, 4)
    if abs(np.linalg.det(view64)) < 1e-30:
        view = draws[0].state.modelview if draws else IDENTITY16
        view64 = np.array(view, np.float64).reshape(4, 4)
        if abs(np.linalg.det(view64)) < 1e-30:
            view = IDENTITY16
            view64 = np.eye(4)
    inv_view = np.linalg.inv(view64)

    # lights: one scene light per distinct (GL light, state), in GL's light order
    light_slots: list[tuple[int, LightState]] = []
    for d in draws:
        for entry in d.state.lights:
            if entry not in light_slots:
                light_slots.append(entry)
    light_slots.sort(key=lambda e: e[0])
    if len(light_slots) > MAX_LIGHTS:
        refuse(
            draws[0],
            f"{len(light_slots)} distinct light states in one frame are not "
            "reproduced: a scene has at most 8 lights",
        )
        light_slots = light_slots[:MAX_LIGHTS]
    lights = [_light_keys(i, ls, frame) for i, ls in light_slots]

    plane_slots: list[tuple[int, tuple[float, ...]]] = []
    for d in draws:
        for entry in d.state.clip_planes:
            if entry not in plane_slots:
                plane_slots.append(entry)
    plane_slots.sort(key=lambda e: e[0])
    if len(plane_slots) > 6:
        refuse(draws[0], "more than 6 distinct clip planes in one frame are not reproduced")
        plane_slots = plane_slots[:6]
    planes = [{"equation": [f32(v) for v in eq], "space": "eye"} for _, eq in plane_slots]

    lit = [d for d in draws if d.state.lighting]
    light_model = None
    if lit:
        lm = lit[0].state.light_model
        for d in lit:
            if d.state.light_model != lm:
                refuse(d, "a second light model in one frame is not reproduced: a scene has one")
                break
        light_model = dict(lm)
    fog = draws[0].state.fog if draws else None
    for d in draws:
        if d.state.fog != fog:
            refuse(
                d,
                "fog that changes (or is enabled for some draws only) in one frame is "
                "not reproduced: a scene has one fog",
            )
            break

    textures: dict[tuple[int, int], TextureObject] = {}
    objects = []
    for group in group_draws(draws):
        obj = _object(group, light_slots, plane_slots, inv_view, textures, refuse)
        if obj is not None:
            objects.append(obj)

    camera = {"view": _row_major(view), "projection_matrix": _row_major(projection)}
    w, h = frame.size
    output = {"size": [w, h], "background": [f32(v) for v in frame.background]}
    return PortedScene(
        objects,
        lights,
        planes,
        camera,
        light_model,
        dict(fog) if fog is not None else None,
        output,
        textures,
        unsupported,
        notes,
        frame,
    )


def _light_keys(index: int, ls: LightState, frame: Frame) -> dict[str, Any]:
    keys: dict[str, Any] = {
        "space": "eye",
        "position": [f32(v) for v in ls.position],
        "ambient": [f32(v) for v in ls.ambient],
        "diffuse": [f32(v) for v in ls.diffuse],
        "specular": [f32(v) for v in ls.specular],
    }
    if ls.spot_cutoff != 180.0:
        keys["spot_direction"] = [f32(v) for v in ls.spot_direction]
        keys["spot_exponent"] = ls.spot_exponent
        keys["spot_cutoff"] = ls.spot_cutoff
    elif ls.spot_exponent:
        keys["spot_exponent"] = ls.spot_exponent
    if ls.position[3] != 0.0:
        keys["constant_attenuation"] = ls.constant_attenuation
        keys["linear_attenuation"] = ls.linear_attenuation
        keys["quadratic_attenuation"] = ls.quadratic_attenuation
    keys["_comment"] = f"GL_LIGHT{index}"
    return keys


def _material_keys(m: Any) -> dict[str, Any]:
    return {
        "emission": [f32(v) for v in m.emission],
        "ambient": [f32(v) for v in m.ambient],
        "diffuse": [f32(v) for v in m.diffuse],
        "specular": [f32(v) for v in m.specular],
        "shininess": f32(m.shininess),
    }


def _object(
    group: list[Draw],
    light_slots: list,
    plane_slots: list,
    inv_view: np.ndarray,
    textures: dict,
    refuse: Any,
) -> PortedObject | None:
    st: DrawState = group[0].state
    kind = group[0].kind
    verts = []
    elements = []
    for d in group:
        base = len(verts)
        verts.extend(d.vertices)
        elements.extend(tuple(base + i for i in e) for e in d.elements)
    if not elements:
        return None
    # keep only the vertices the elements use, in order of first use
    used: dict[int, int] = {}
    order: list[int] = []
    for e in elements:
        for i in e:
            if i not in used:
                used[i] = len(order)
                order.append(i)
    elements = [tuple(used[i] for i in e) for e in elements]
    vs = [verts[i] for i in order]
    positions = np.array([v.position[:3] for v in vs], F)
    normals = np.array([v.normal for v in vs], F)
    colors = np.array([v.color for v in vs], np.float64)
    keys: dict[str, Any] = {}
    keys["_comment"] = (
        f"calls {group[0].calls[0]}-{group[-1].calls[-1]}: {len(group)} draw"
        f"{'s' if len(group) != 1 else ''}"
    )
    keys["draw"] = kind
    keys["shading"] = "flat" if st.flat else "gouraud"
    keys["normals"] = "mesh"
    keys["lighting"] = st.lighting
    colors_matter = not st.lighting or st.color_material is not None
    emulated = None
    if st.lighting and st.color_material is None:
        emulated = _material_colors(vs, dict(st.light_model)["two_side"])
        change = next((d.material_change for d in group if d.material_change), None)
        if change is not None and emulated is None:
            # each primitive's materials are carried so, the merged object's are not
            refuse(group[0], change)
    if emulated is not None:  # glMaterial changed between vertices: as color material
        mode, values = emulated
        colors = values
        colors_matter = True
        st = replace(st, color_material=mode)
    uniform_color = bool((colors == colors[0]).all())
    out_colors = None
    if uniform_color or not colors_matter:
        keys["color"] = [f32(v) for v in colors[0]]
        keys["vertex_colors"] = "none"
    else:
        if _exact_8bit(colors):
            out_colors = np.clip(np.round(colors * 255.0), 0, 255).astype(np.uint8)
        else:  # as given: the PLY holds them as float red, green, blue, alpha
            out_colors = np.clip(colors, 0.0, 1.0).astype(F)
        keys["vertex_colors"] = "mesh"
    if st.lighting:
        keys["material"] = _material_keys(st.front)
        if st.back != st.front:
            keys["back_material"] = _material_keys(st.back)
        if st.color_material is not None:
            if "@" in st.color_material:
                refuse(
                    group[0],
                    "glColorMaterial on one face only is not reproduced: the "
                    "scene's color_material sets both faces",
                )
                keys["color_material"] = st.color_material.split("@")[0]
            else:
                keys["color_material"] = st.color_material
        keys["normalize"] = st.normalize
        keys["lights"] = [light_slots.index(e) for e in st.lights if e in light_slots]
    if st.clip_planes:
        keys["clip_planes"] = [plane_slots.index(e) for e in st.clip_planes if e in plane_slots]
    keys["front_face"] = st.front_face
    keys["cull"] = st.cull if st.cull != "front_and_back" else "none"
    mv = np.array(st.modelview, np.float64).reshape(4, 4)
    model = inv_view @ mv
    if not np.array_equal(model, np.eye(4)):
        keys["matrix"] = [[float(v) for v in row] for row in model]
    frag = dict(st.fragment)
    if frag["alpha_test"]:
        keys["alpha_test"] = True
        keys["alpha_func"], keys["alpha_ref"] = frag["alpha_func"]
    keys["depth_test"] = frag["depth_test"]
    if frag["depth_func"] != "less":
        keys["depth_func"] = frag["depth_func"]
    if not frag["depth_mask"]:
        keys["depth_mask"] = False
    if frag["blend"]:
        keys["blend"] = True
        (
            keys["blend_src_rgb"],
            keys["blend_dst_rgb"],
            keys["blend_src_alpha"],
            keys["blend_dst_alpha"],
        ) = frag["blend_func"]
        keys["blend_equation_rgb"], keys["blend_equation_alpha"] = frag["blend_eq"]
        keys["blend_color"] = list(frag["blend_color"])
    if frag["color_mask"] != (True, True, True, True):
        keys["color_mask"] = list(frag["color_mask"])
    raster = dict(st.raster)
    if kind == "lines":
        keys["line_width"] = raster["line_width"]
        if raster["line_smooth"]:
            keys["line_smooth"] = True
    if kind == "points":
        keys["point_size"] = raster["point_size"]
    if kind == "triangles":
        front, back = raster["polygon_mode"]
        if front != "fill":
            keys["polygon_mode_front"] = front
        if back != "fill":
            keys["polygon_mode_back"] = back
        factor, units = raster["polygon_offset"]
        enables = raster["offset_enables"]
        if any(enables):
            keys["polygon_offset_factor"] = factor
            keys["polygon_offset_units"] = units
            for name, on in zip(("fill", "line", "point"), enables):
                if on:
                    keys[f"polygon_offset_{name}"] = True
    # textures: each unit that reads coordinates reads a set of the mesh; units
    # whose coordinates are equal share one (as units reading one array do)
    units: list[dict[str, Any] | None] = []
    sets: list[np.ndarray] = []
    for u, unit in enumerate(st.units):
        if unit is None or unit.texture is None or not unit.texture.has_images:
            units.append(None)
            continue
        tc = np.array([v.texcoords[u] for v in vs], np.float64)
        gen = [g[0] if g else "none" for g in unit.texgen] or ["none"] * 4
        if gen[3] == "none" and (tc[:, 3] != 1.0).any():
            refuse(
                group[0],
                f"texture unit {u}: texture coordinates with q other than 1 are not "
                "reproduced: mesh files hold s and t",
            )
        reads_r = unit.texture.target == "cube" or unit.matrix != IDENTITY16
        if gen[2] == "none" and reads_r and (tc[:, 2] != 0.0).any():
            refuse(
                group[0],
                f"texture unit {u}: texture coordinates with r other than 0 are not "
                "reproduced: mesh files hold s and t",
            )
        unit_keys = _texture_keys(unit, u, textures, refuse, group[0])
        if gen[0] == "none" or gen[1] == "none":
            st_ = tc[:, :2]
            k = next((i for i, known in enumerate(sets) if np.array_equal(known, st_)), len(sets))
            if k == len(sets):
                sets.append(st_)
            if k:
                unit_keys["uv_set"] = k
        units.append(unit_keys)
    while units and units[-1] is None:
        units.pop()
    # a textured object with per-vertex colors keeps both: the PLY holds red green
    # blue alpha beside s t, and the mesh loaded from it has both
    uv = [a.astype(F) for a in sets] if sets else None
    faces = np.array(elements, np.int64) if kind == "triangles" else None
    lines = np.array(elements, np.int64) if kind == "lines" else None
    return PortedObject(
        keys,
        positions,
        normals,
        out_colors,
        uv,
        faces,
        lines,
        kind,
        (group[0].calls[0], group[-1].calls[-1]),
        len(group),
        textures=units,
    )


def _material_colors(vs: list, two_side: bool) -> tuple[str, np.ndarray] | None:
    """Where the vertices' materials differ in one color-material mode's colors
    alone, on the faces lighting uses: (mode, the per-vertex colors)."""
    found = material_as_colors([v.materials for v in vs], two_side)
    if found is None:
        return None
    mode, colors = found
    return mode, np.array(colors, np.float64)


def _texture_keys(unit: Any, index: int, textures: dict, refuse: Any, draw: Draw) -> dict[str, Any]:
    tex: TextureObject = unit.texture
    key = (tex.name, tex.version)
    textures[key] = tex
    p = dict(tex.params)
    env = dict(unit.env)
    min_filter = p.get("min_filter", "nearest_mipmap_linear")
    mag_filter = p.get("mag_filter", "linear")
    generated = p.get("generate_mipmap") or p.get("generated") is True
    if "mipmap" in min_filter and p.get("generated") == "stale" and not p.get("generate_mipmap"):
        refuse(
            draw,
            f"texture {tex.name}: mip levels glGenerateMipmap made from an image "
            "replaced since are not reproduced (the scene regenerates them)",
        )
    if tex.target == "cube":
        faces = tex.face_map()
        base = next(iter(faces.values()))[2]
        keys: dict[str, Any] = {"_texture": key, "_cube": True, "format": base}
        missing = [k for k in range(6) if (k, 0) not in faces]
        sizes = {faces[(k, 0)][:2] for k in range(6) if (k, 0) in faces}
        if missing or len(sizes) != 1 or any(w != h for w, h in sizes):
            refuse(
                draw,
                f"cube map {tex.name} without six square faces of one size (GL draws "
                "an incomplete cube map as none) is not reproduced",
            )
        if "mipmap" in min_filter and not generated:
            refuse(
                draw,
                f"cube map {tex.name}: mip levels uploaded by hand are not reproduced "
                "(a scene's cube map generates its levels: glGenerateMipmap)",
            )
        keys["_levels"] = []
        return _unit_keys(keys, unit, index, p, env, min_filter, mag_filter, refuse, draw)
    levels = tex.level_map()
    w0, h0, base, _ = levels[0] if 0 in levels else next(iter(levels.values()))
    keys = {"_texture": key, "format": base}
    chain = []
    if "mipmap" in min_filter and not generated:
        w, h, level = w0, h0, 1
        max_level = p.get("max_level", 1000)
        while (w > 1 or h > 1) and level <= max_level:
            w, h = max(1, w // 2), max(1, h // 2)
            if level not in levels or levels[level][:2] != (w, h):
                refuse(
                    draw,
                    f"texture {tex.name} samples mipmaps but level {level} ({w}x{h}) "
                    "was not uploaded: GL draws an incomplete texture as none",
                )
                break
            chain.append(level)
            level += 1
    keys["_levels"] = chain
    return _unit_keys(keys, unit, index, p, env, min_filter, mag_filter, refuse, draw)


def _unit_keys(
    keys: dict[str, Any],
    unit: Any,
    index: int,
    p: dict[str, Any],
    env: dict[str, Any],
    min_filter: str,
    mag_filter: str,
    refuse: Any,
    draw: Draw,
) -> dict[str, Any]:
    """The keys of a unit after its images: sampling, environment, texgen, matrix;
    checked as the scene loader checks them (what it refuses, refused here)."""
    from ..errors import SceneError
    from ..model.texturing import Texture

    keys["min_filter"] = min_filter
    keys["mag_filter"] = mag_filter
    coords = ("s", "t", "r") if keys.get("_cube") else ("s", "t")
    for coord in coords:
        keys[f"wrap_{coord}"] = p.get(f"wrap_{coord}", "repeat")
    if "border_color" in p:
        keys["border_color"] = list(p["border_color"])
    for name, default in (
        ("min_lod", -1000.0),
        ("max_lod", 1000.0),
        ("base_level", 0),
        ("max_level", 1000),
    ):
        if p.get(name, default) != default:
            keys[name] = p[name]
    bias = f32(p.get("lod_bias", 0.0)) + f32(env.get("lod_bias", 0.0))
    if bias:
        keys["lod_bias"] = bias
    keys["env"] = env.get("mode", "modulate")
    if env.get("color", (0.0, 0.0, 0.0, 0.0)) != (0.0, 0.0, 0.0, 0.0):
        keys["env_color"] = list(env["color"])
    if keys["env"] == "combine":
        for name, default in COMBINE_DEFAULTS.items():
            if env.get(name, default) != default:
                keys[name] = env[name]
    for c, (mode, obj, eye) in zip(("s", "t", "r", "q"), unit.texgen):
        if mode == "none":
            continue
        keys[f"texgen_{c}"] = mode
        if mode == "object_linear":
            keys[f"object_plane_{c}"] = [f32(v) for v in obj]
        elif mode == "eye_linear":
            keys[f"eye_plane_{c}"] = [f32(v) for v in eye]
            keys["eye_plane_space"] = "eye"
    if unit.matrix != IDENTITY16:
        keys["matrix"] = _row_major(unit.matrix)
    given = {k: v for k, v in keys.items() if not k.startswith("_")}
    given["matrix"] = _row_major(unit.matrix)
    try:
        if keys.get("_cube"):
            Texture(cube=tuple(f"face{k}.png" for k in range(6)), **given)
        else:
            Texture(image="level0.png", **given)
    except (SceneError, TypeError) as e:
        refuse(draw, f"texture unit {index}: {e}")
    return keys


# ---------------------------------------------------------------- files


def ply_bytes(obj: PortedObject) -> bytes:
    """A binary little-endian PLY of the object's vertices (x y z, nx ny nz, and
    red green blue alpha or s t where it has them, with s1 t1, s2 t2, ... for
    further texture coordinate sets), faces or edges."""
    n = len(obj.vertices)
    props = ["x", "y", "z", "nx", "ny", "nz"]
    header = [
        "ply",
        "format binary_little_endian 1.0",
        "comment glsl-fixedfunc port",
        f"element vertex {n}",
    ]
    header += [f"property float {p}" for p in props]
    cols = [obj.vertices.astype("<f4"), obj.normals.astype("<f4")]
    dtype = [(p, "<f4") for p in props]
    if obj.colors is not None:
        kind, code = ("uchar", "u1") if obj.colors.dtype == np.uint8 else ("float", "<f4")
        header += [f"property {kind} {c}" for c in ("red", "green", "blue", "alpha")]
        dtype += [(c, code) for c in ("red", "green", "blue", "alpha")]
    uv_names = []
    for k in range(len(obj.uv or ())):
        s_name, t_name = ("s", "t") if k == 0 else (f"s{k}", f"t{k}")
        uv_names.append((s_name, t_name))
        header += [f"property float {s_name}", f"property float {t_name}"]
        dtype += [(s_name, "<f4"), (t_name, "<f4")]
    if obj.faces is not None:
        header += [f"element face {len(obj.faces)}", "property list uchar int vertex_indices"]
    if obj.lines is not None:
        header += [f"element edge {len(obj.lines)}", "property int vertex1", "property int vertex2"]
    header.append("end_header")
    rec = np.zeros(n, dtype=dtype)
    for i, p in enumerate(props):
        rec[p] = (cols[0] if i < 3 else cols[1])[:, i % 3]
    if obj.colors is not None:
        for i, c in enumerate(("red", "green", "blue", "alpha")):
            rec[c] = obj.colors[:, i]
    for (s_name, t_name), a in zip(uv_names, obj.uv or ()):
        rec[s_name] = a[:, 0]
        rec[t_name] = a[:, 1]
    out = io.BytesIO()
    out.write(("\n".join(header) + "\n").encode("ascii"))
    out.write(rec.tobytes())
    if obj.faces is not None:
        f = np.zeros(len(obj.faces), dtype=[("n", "u1"), ("i", "<i4", (3,))])
        f["n"] = 3
        f["i"] = obj.faces
        out.write(f.tobytes())
    if obj.lines is not None:
        out.write(np.asarray(obj.lines, "<i4").tobytes())
    return out.getvalue()


def level_png(tex: TextureObject, level: int, face: int | None = None) -> bytes:
    """One level of a texture object as PNG, top row first (t = 1 at the top), in
    the channels its base format keeps; a cube map's face as cube-map images
    are stored, the face's row t = 0 (GL's first row) at the top."""
    from PIL import Image as PILImage

    if face is None:
        w, h, base, data = tex.level_map()[level]
        rgba = np.frombuffer(data, np.uint8).reshape(h, w, 4)[::-1]
    else:
        w, h, base, data = tex.face_map()[(face, level)]
        rgba = np.frombuffer(data, np.uint8).reshape(h, w, 4)
    if base == "rgb":
        img = PILImage.fromarray(np.ascontiguousarray(rgba[..., :3]), "RGB")
    elif base in ("luminance", "intensity"):
        img = PILImage.fromarray(np.ascontiguousarray(rgba[..., 0]), "L")
    elif base == "luminance_alpha":
        img = PILImage.fromarray(np.ascontiguousarray(rgba[..., [0, 3]]), "LA")
    else:
        img = PILImage.fromarray(np.ascontiguousarray(rgba), "RGBA")
    buf = io.BytesIO()
    img.save(buf, format="PNG")
    return buf.getvalue()


def texture_files(ported: PortedScene) -> dict[tuple[int, int, int], str]:
    """(texture, version, level) -> the file name under textures/."""
    names = {}
    for (name, version), tex in sorted(ported.textures.items()):
        suffix = f"_v{version}" if sum(1 for k in ported.textures if k[0] == name) > 1 else ""
        if tex.target == "cube":
            for face, level in tex.face_map():
                if level == 0:
                    names[(name, version, -1 - face)] = f"cube{name}{suffix}_{CUBE_NAMES[face]}.png"
            continue
        for level in tex.level_map():
            names[(name, version, level)] = f"texture{name}{suffix}_level{level}.png"
    return names


CUBE_NAMES = ("px", "nx", "py", "ny", "pz", "nz")
"""The file name of each cube face (GL_TEXTURE_CUBE_MAP_POSITIVE_X, ...); in
texture_files a face is level -1 - face."""


def files(ported: PortedScene) -> dict[str, bytes]:
    """Every file of the port, by path relative to its folder: scene.toml,
    meshes/*.ply, textures/*.png."""
    out: dict[str, bytes] = {}
    tex_names = texture_files(ported)
    used_levels = set()
    for obj in ported.objects:
        for unit in obj.textures:
            if unit is not None:
                n, v = unit["_texture"]
                if unit.get("_cube"):
                    used_levels.update((n, v, -1 - k) for k in range(6))
                    continue
                used_levels.add((n, v, 0))
                used_levels.update((n, v, lv) for lv in unit["_levels"])
    for (n, v, lv), fname in tex_names.items():
        if (n, v, lv) in used_levels:
            tex = ported.textures[(n, v)]
            if lv < 0:
                out[f"textures/{fname}"] = level_png(tex, 0, face=-1 - lv)
            else:
                out[f"textures/{fname}"] = level_png(tex, lv)
    for i, obj in enumerate(ported.objects):
        out[f"meshes/object{i:03d}.ply"] = ply_bytes(obj)
    out["scene.toml"] = scene_toml(ported, tex_names).encode("utf-8")
    return out


# ---------------------------------------------------------------- TOML


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return _float_text(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML for {type(v).__name__}")


def _float_text(v: float) -> str:
    """The shortest text that reads back as ``v``: float32 values (all GL gave) as
    their shortest float32 text, others (object matrices) in full."""
    if np.isfinite(v) and float(F(v)) == v:
        text = str(F(v))
    else:
        text = repr(float(v))
    if "e" in text or "E" in text:
        mant, exp = text.lower().split("e")
        if "." not in mant:
            mant += ".0"
        text = f"{mant}e{int(exp)}"
    elif "." not in text and "inf" not in text and "nan" not in text:
        text += ".0"
    if float(text) != v and float(F(float(text))) != float(F(v)):
        text = repr(float(v))
    return text


def _table(lines: list[str], keys: dict[str, Any]) -> None:
    for k, v in keys.items():
        if k.startswith("_") or v is None:
            continue
        if k == "matrix" or k == "view" or k == "projection_matrix":
            lines.append(f"{k} = [")
            for row in v:
                lines.append(f"  {_toml_value(row)},")
            lines.append("]")
        elif isinstance(v, dict):
            inner = ", ".join(f"{a} = {_toml_value(b)}" for a, b in v.items())
            lines.append(f"{k} = {{ {inner} }}")
        else:
            lines.append(f"{k} = {_toml_value(v)}")


def scene_toml(ported: PortedScene, tex_names: dict[tuple[int, int, int], str]) -> str:
    fr = ported.frame
    lines = [
        "# Ported by glsl-fixedfunc port from an apitrace trace: the frame of calls "
        f"{fr.first_call}-{fr.swap_call}.",
        "# Matrices are row-major; lights and clip planes are in eye space, as GL",
        "# computed them at the glLight / glClipPlane call.",
        "format = 1",
        "",
        "[output]",
    ]
    _table(lines, ported.output)
    lines += ["", "[camera]  # the modelview beneath the pushed matrices, and the projection"]
    _table(lines, ported.camera)
    if ported.light_model is not None:
        lines += ["", "[light_model]"]
        _table(lines, ported.light_model)
    if ported.fog is not None:
        lines += ["", "[fog]"]
        _table(lines, ported.fog)
    for light in ported.lights:
        lines += ["", f"[[lights]]  # {light['_comment']}"]
        _table(lines, light)
    for plane in ported.clip_planes:
        lines += ["", "[[clip_planes]]"]
        _table(lines, plane)
    materials: dict[str, dict[str, Any]] = {}

    def material_name(m: dict[str, Any]) -> str:
        for name, known in materials.items():
            if known == m:
                return name
        name = f"m{len(materials)}"
        materials[name] = m
        return name

    object_lines: list[str] = []
    for i, obj in enumerate(ported.objects):
        keys = dict(obj.keys)
        object_lines += ["", f"[[objects]]  # {keys['_comment']}"]
        object_lines.append(f'mesh = "meshes/object{i:03d}.ply"')
        for k in ("material", "back_material"):
            if k in keys:
                keys[k] = material_name(keys[k])
        _table(object_lines, keys)
        for unit in obj.textures:
            object_lines += ["", "[[objects.textures]]"]
            if unit is None:
                object_lines.append('# a unit without a texture: write textures = [..., "none"]')
                continue
            (
                n,
                v,
            ) = unit["_texture"]
            if unit.get("_cube"):
                tkeys: dict[str, Any] = {
                    "cube": [
                        f"textures/{tex_names.get((n, v, -1 - k), 'missing.png')}" for k in range(6)
                    ]  # fmt: skip
                }
            else:
                tkeys = {"image": f"textures/{tex_names[(n, v, 0)]}"}
            if unit["_levels"]:
                tkeys["levels"] = [f"textures/{tex_names[(n, v, lv)]}" for lv in unit["_levels"]]
            tkeys.update(unit)
            _table(object_lines, tkeys)
    for name, m in materials.items():
        lines += ["", f"[materials.{name}]"]
        _table(lines, m)
    lines += object_lines
    if ported.unsupported:
        lines += ["", "# Not reproduced (see report.json):"]
        lines += [f"#   {u.message()}" for u in ported.unsupported]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------- in memory


def to_scene(ported: PortedScene, folder: str | os.PathLike[str]) -> Any:
    """The same scene in memory: scene.toml's tables parsed, each mesh given as
    :class:`~glsl_fixedfunc.Mesh` arrays instead of its PLY file (texture images
    are the files under ``folder``), for the round-trip check."""
    import tomllib
    from dataclasses import replace

    from ..model.loader import parse_scene
    from ..model.mesh import Mesh

    data = tomllib.loads(scene_toml(ported, texture_files(ported)))
    tables = data.get("objects", [])
    for t in tables:  # a stand-in path the loader accepts; replaced below
        t["mesh"] = str(Path(folder) / t["mesh"])
    scene = parse_scene(data, base_dir=os.fspath(folder))
    objects = []
    for obj, o in zip(ported.objects, scene.objects):
        if obj.colors is not None and obj.colors.dtype != np.uint8:
            objects.append(o)  # float colors: a Mesh holds 8-bit ones, the PLY file floats
            continue
        mesh = Mesh(
            obj.vertices.astype(np.float64),
            faces=obj.faces,
            normals=obj.normals.astype(np.float64),
            colors=obj.colors,
            uv=_uv_arg(obj.uv),
            lines=obj.lines if obj.lines is not None else None,
        )
        objects.append(replace(o, mesh=mesh))
    return replace(scene, objects=tuple(objects))


def _uv_arg(sets: list[np.ndarray] | None) -> Any:
    """Mesh(uv=...) for the texture coordinate sets: one array, or a list of them."""
    if not sets:
        return None
    if len(sets) == 1:
        return sets[0].astype(np.float64)
    return [a.astype(np.float64) for a in sets]
