"""The legacy OpenGL calls a scene stands for, as C source, for porters.

``glsl-fixedfunc export --legacy-calls SCENE`` prints the OpenGL 2.1
fixed-function state of the scene (glLight, glLightModel, glMaterial,
glColorMaterial, glShadeModel, glFog, GL_NORMALIZE / GL_RESCALE_NORMAL, the
matrices, user clip planes (glClipPlane, GL_CLIP_PLANEi), facing and culling,
the per-fragment operations, every texture unit (glActiveTexture, the texture
object's images and parameters, glTexEnv with GL_COMBINE, glTexGen, the texture
matrix, glClientActiveTexture and its coordinates), the
client arrays and the draw) in the order an application would issue it, each call commented with the
exported uniform that replaces it. Values are printed as the scene holds them
(shortest round-trip form); the renderer converts them to float32 as glLightfv
and glMaterialfv do.

The vertex data are named, not printed: ``positions``, ``normals``,
``colors``, ``texcoords`` and ``texcoords1`` .. ``texcoords7`` (one float32
array per attribute, the columns of ``object<i>.vertices.f32``), ``indices``
(``object<i>.indices.u32``), ``texels`` (the RGBA8 rows of the image the
comment names, in the order given there: an export's PNG of that unit, level
or face) and ``texture`` (a new name from glGenTextures). :mod:`glsl_fixedfunc.verify.replay`
replays this text on Mesa's fixed-function pipeline.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..model.gl_names import (
    BLEND_EQUATIONS,
    BLEND_FACTORS,
    COLOR_MATERIAL_MODES,
    COMBINE_FUNCS,
    COMBINE_OPERANDS,
    COMBINE_SOURCES,
    COMPARE_FUNCS,
    DRAW_MODES,
    FOG_MODES,
    INTERNAL_FORMATS,
    MAG_FILTERS,
    MIN_FILTERS,
    POLYGON_MODES,
    POLYGON_OFFSET_ENABLES,
    TEXGEN_COORDS,
    TEXGEN_MODES,
    TEXTURE_ENV_MODES,
    TEXTURE_TARGETS,
    TEXTURE_WRAP_MODES,
)
from ..model.scene import Light, Material, Object, Primitive, Scene
from ..model.texturing import MAX_LEVEL, Texture
from ..render.plan import ObjectPlan, ScenePlan
from .escape import c_comment
from .sources import variant_name
from .textures import images as texture_images
from .textures import units


def _num(x: float) -> str:
    x = float(x)
    if x == int(x) and abs(x) < 1e15:
        return f"{int(x)}.0f"
    return f"{x!r}f"


def _vec(v: Sequence[float]) -> str:
    return "{" + ", ".join(_num(c) for c in v) + "}"


def _matrix(m: np.ndarray) -> str:
    """A matrix as glLoadMatrixf / glMultMatrixf take it: 16 floats, column-major."""
    cols = np.asarray(m, dtype=np.float64).T.reshape(-1)
    return "{" + ", ".join(_num(c) for c in cols) + "}"


class _Out:
    def __init__(self) -> None:
        self.lines: list[str] = []

    def call(self, text: str, replaces: str = "") -> None:
        self.lines.append(f"{text:<72} // {replaces}" if replaces else text)

    def blank(self, comment: str = "") -> None:
        self.lines.append("")
        if comment:
            self.lines.append(f"/* {comment} */")


def legacy_calls(plan: ScenePlan) -> str:
    """C source of the scene's fixed-function state and draws."""
    scene = plan.scene
    out = _Out()
    width, height = scene.output.size
    name = c_comment(scene.source) if scene.source else "scene"
    out.lines.append(
        f"/* {name}: the OpenGL 2.1 fixed-function state that the exported "
        "shaders and uniform blocks replace (each call: the uniform that holds it) */"
    )
    out.call(f"glViewport(0, 0, {width}, {height});", "state.viewport")
    out.call(f"glClearColor{tuple(float(c) for c in scene.output.background)};", "state")
    out.call("glEnable(GL_DEPTH_TEST); glDepthFunc(GL_LESS);", "state.depth_test")
    out.call("glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);")
    _camera(out, plan)
    _lights(out, scene)
    _clip_planes(out, scene)
    _light_model(out, scene)
    _fog(out, scene)
    state = FRAGMENT_INITIAL
    for op in plan.objects:
        state = _object(out, scene, op, state)
    return "\n".join(out.lines) + "\n"


def _camera(out: _Out, plan: ScenePlan) -> None:
    cam = plan.scene.camera
    width, height = plan.scene.output.size
    out.blank("section 2.11: the projection and the viewing transformation")
    out.call("glMatrixMode(GL_PROJECTION);")
    if cam.projection_matrix is None:
        out.call("glLoadIdentity();", "gluPerspective and glOrtho multiply the matrix in force")
    where = "matrices.projection (in Transform.u_mvp)"
    if cam.projection_matrix is not None:
        out.call(f"glLoadMatrixf((GLfloat[]){_matrix(plan.projection)});", where)
    elif cam.projection == "perspective":
        out.call(
            f"gluPerspective({cam.fovy!r}, {width}.0 / {height}.0, {cam.near!r}, {cam.far!r});",
            where,
        )
    else:
        left, right, bottom, top = cam.ortho
        out.call(
            f"glOrtho({left!r}, {right!r}, {bottom!r}, {top!r}, {cam.near!r}, {cam.far!r});",
            where,
        )
    out.call("glMatrixMode(GL_MODELVIEW);")
    if cam.view is not None:
        out.call(f"glLoadMatrixf((GLfloat[]){_matrix(plan.view)});", "matrices.view")
    else:
        out.call("glLoadIdentity();", "gluLookAt multiplies the matrix in force")
        out.call(
            f"gluLookAt({', '.join(repr(float(c)) for c in (*cam.eye, *cam.target, *cam.up))});",
            "matrices.view",
        )


def _lights(out: _Out, scene: Scene) -> None:
    out.blank(
        "section 2.14.1: lights; GL_POSITION and GL_SPOT_DIRECTION are transformed by the "
        "modelview in force (the view for world-space lights, the identity for eye-space ones)"
    )
    for i, light in enumerate(scene.lights):
        _light(out, i, light)


def _light(out: _Out, i: int, light: Light) -> None:
    gl = f"GL_LIGHT{i}"
    u = f"Lights.u_light[{i}]"
    if light.space == "eye":
        out.call("glPushMatrix(); glLoadIdentity();", f"light {i} is fixed to the eye")
    out.call(f"glLightfv({gl}, GL_AMBIENT, (GLfloat[]){_vec(light.ambient)});", f"{u}.ambient")
    out.call(f"glLightfv({gl}, GL_DIFFUSE, (GLfloat[]){_vec(light.diffuse)});", f"{u}.diffuse")
    out.call(f"glLightfv({gl}, GL_SPECULAR, (GLfloat[]){_vec(light.specular)});", f"{u}.specular")
    out.call(
        f"glLightfv({gl}, GL_POSITION, (GLfloat[]){_vec(light.position)});",
        f"{u}.position, .half_vector (eye space)",
    )
    out.call(
        f"glLightfv({gl}, GL_SPOT_DIRECTION, (GLfloat[]){_vec(light.spot_direction)});",
        f"{u}.spot_direction.xyz (eye space)",
    )
    out.call(
        f"glLightf({gl}, GL_SPOT_EXPONENT, {_num(light.spot_exponent)});", f"{u}.attenuation.w"
    )
    out.call(
        f"glLightf({gl}, GL_SPOT_CUTOFF, {_num(light.spot_cutoff)});",
        f"{u}.spot_direction.w = cos(cutoff); spot: in the variant",
    )
    for j, (name, value) in enumerate(
        (
            ("GL_CONSTANT_ATTENUATION", light.constant_attenuation),
            ("GL_LINEAR_ATTENUATION", light.linear_attenuation),
            ("GL_QUADRATIC_ATTENUATION", light.quadratic_attenuation),
        )
    ):
        out.call(f"glLightf({gl}, {name}, {_num(value)});", f"{u}.attenuation.{'xyz'[j]}")
    if light.space == "eye":
        out.call("glPopMatrix();")


def _clip_planes(out: _Out, scene: Scene) -> None:
    """glClipPlane for each plane (section 2.12), under the modelview GL transforms
    it by (inverted): the view for world-space planes, the identity for eye-space
    ones. GLdouble, as glClipPlane takes it; nothing for a scene without planes."""
    if not scene.clip_planes:
        return
    out.blank(
        "section 2.12: user clip planes; glClipPlane transforms the equation by the inverse "
        "of the modelview in force (the view for world-space planes, the identity for "
        "eye-space ones)"
    )
    for i, plane in enumerate(scene.clip_planes):
        if plane.space == "eye":
            out.call("glPushMatrix(); glLoadIdentity();", f"clip plane {i} is fixed to the eye")
        values = ", ".join(repr(float(c)) for c in plane.equation)
        out.call(
            f"glClipPlane(GL_CLIP_PLANE{i}, (GLdouble[]){{{values}}});",
            f"ClipPlanes.u_clip_plane[{i}] (times the inverse projection: clip space)",
        )
        if plane.space == "eye":
            out.call("glPopMatrix();")


def _light_model(out: _Out, scene: Scene) -> None:
    m = scene.light_model
    out.blank("section 2.14.1: the light model")
    out.call("glEnable(GL_LIGHTING);", "the variant (unlit objects: no lighting code)")
    out.call(
        f"glLightModelfv(GL_LIGHT_MODEL_AMBIENT, (GLfloat[]){_vec(m.ambient)});",
        "LightModel.u_scene_ambient",
    )
    out.call(
        f"glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, {_bool(m.local_viewer)});",
        "the variant (localviewer)",
    )
    out.call(
        f"glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, {_bool(m.two_side)});", "the variant (twoside)"
    )
    mode = "GL_SEPARATE_SPECULAR_COLOR" if m.separate_specular else "GL_SINGLE_COLOR"
    out.call(
        f"glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, {mode});",
        "the variant (separatespecular)",
    )


def _fog(out: _Out, scene: Scene) -> None:
    fog = scene.fog
    out.blank("section 3.10: fog (fog coordinate |z_eye|)")
    if fog is None:
        out.call("glDisable(GL_FOG);", "the variant (no fog code)")
        return
    out.call("glEnable(GL_FOG);", f"the variant (fog-{fog.mode})")
    out.call(f"glFogi(GL_FOG_MODE, {FOG_MODES[fog.mode]});", f"the variant (fog-{fog.mode})")
    out.call(f"glFogfv(GL_FOG_COLOR, (GLfloat[]){_vec(fog.color)});", "FogParams.u_fog_color")
    out.call(f"glFogf(GL_FOG_DENSITY, {_num(fog.density)});", "FogParams.u_fog.zw")
    out.call(f"glFogf(GL_FOG_START, {_num(fog.start)});", "FogParams.u_fog.xy")
    out.call(f"glFogf(GL_FOG_END, {_num(fog.end)});", "FogParams.u_fog.xy")


def _material(out: _Out, face: str, prefix: str, m: Material) -> None:
    for name, value in (
        ("EMISSION", m.emission),
        ("AMBIENT", m.ambient),
        ("DIFFUSE", m.diffuse),
        ("SPECULAR", m.specular),
    ):
        product = {"AMBIENT": "ambient", "DIFFUSE": "diffuse", "SPECULAR": "specular"}.get(name)
        where = f"Materials.{prefix}.{name.lower()}"
        if product:
            where += f", Products.u_{product}_product[]"
        out.call(f"glMaterialfv({face}, GL_{name}, (GLfloat[]){_vec(value)});", where)
    out.call(
        f"glMaterialf({face}, GL_SHININESS, {_num(m.shininess)});", f"Materials.{prefix}.shininess"
    )


FRAGMENT_INITIAL = Object(primitive=Primitive("box"))
"""An object of GL's initial per-fragment state: what the listing starts from."""


def _fragment_ops(out: _Out, i: int, obj: Object, before: Object) -> Object:
    """The calls that change the per-fragment operations (chapter 4) from what the
    previous object left (``before``) to ``obj``'s; nothing where they agree, so
    a scene of GL's defaults prints none. Values as the scene holds them: GL 2.1
    clamps the alpha reference and the blend color to [0, 1] when they are given."""
    where = f"objects[{i}].per_fragment"
    if obj.alpha_test != before.alpha_test:
        verb = "glEnable" if obj.alpha_test else "glDisable"
        out.call(f"{verb}(GL_ALPHA_TEST);", "the variant (alphafunc)")
    if (obj.alpha_func, obj.alpha_ref) != (before.alpha_func, before.alpha_ref):
        out.call(
            f"glAlphaFunc({COMPARE_FUNCS[obj.alpha_func]}, {_num(obj.alpha_ref)});",
            "the variant (alphafunc); the reference: Transform.u_alpha_ref",
        )
    if obj.depth_test != before.depth_test:
        verb = "glEnable" if obj.depth_test else "glDisable"
        out.call(f"{verb}(GL_DEPTH_TEST);", f"{where}.depth_test")
    if obj.depth_func != before.depth_func:
        out.call(f"glDepthFunc({COMPARE_FUNCS[obj.depth_func]});", f"{where}.depth_func")
    if obj.depth_mask != before.depth_mask:
        out.call(f"glDepthMask({_bool(obj.depth_mask)});", f"{where}.depth_mask")
    if obj.blend != before.blend:
        verb = "glEnable" if obj.blend else "glDisable"
        out.call(f"{verb}(GL_BLEND);", f"{where}.blend")
    factors = ("blend_src_rgb", "blend_dst_rgb", "blend_src_alpha", "blend_dst_alpha")
    if any(getattr(obj, k) != getattr(before, k) for k in factors):
        names = ", ".join(BLEND_FACTORS[getattr(obj, k)] for k in factors)
        out.call(f"glBlendFuncSeparate({names});", f"{where}.blend_func")
    equations = (obj.blend_equation_rgb, obj.blend_equation_alpha)
    if equations != (before.blend_equation_rgb, before.blend_equation_alpha):
        names = ", ".join(BLEND_EQUATIONS[e] for e in equations)
        out.call(f"glBlendEquationSeparate({names});", f"{where}.blend_equation")
    if obj.blend_color != before.blend_color:
        out.call(
            f"glBlendColor({', '.join(_num(c) for c in obj.blend_color)});",
            f"{where}.blend_color",
        )
    if obj.color_mask != before.color_mask:
        out.call(
            f"glColorMask({', '.join(_bool(m) for m in obj.color_mask)});",
            f"{where}.color_mask",
        )
    return obj


def _raster(out: _Out, i: int, obj: Object, before: Object) -> None:
    """The calls that change the rasterization state (sections 3.3-3.5) from what
    the previous object left (``before``) to ``obj``'s: glLineWidth, GL_LINE_SMOOTH,
    glPointSize, glPolygonMode per face, glPolygonOffset and its enables; nothing
    where they agree, so a scene of GL's defaults prints none."""
    where = f"objects[{i}].raster"
    if obj.line_width != before.line_width:
        out.call(f"glLineWidth({_num(obj.line_width)});", f"{where}.line_width")
    if obj.line_smooth != before.line_smooth:
        verb = "glEnable" if obj.line_smooth else "glDisable"
        out.call(f"{verb}(GL_LINE_SMOOTH);", f"{where}.line_smooth")
    if obj.point_size != before.point_size:
        out.call(
            f"glPointSize({_num(obj.point_size)});",
            f"{where}.passes[].uniforms: u_point_size, u_point_square",
        )
    modes = (obj.polygon_mode_front, obj.polygon_mode_back)
    if modes != (before.polygon_mode_front, before.polygon_mode_back):
        if modes[0] == modes[1]:
            out.call(
                f"glPolygonMode(GL_FRONT_AND_BACK, {POLYGON_MODES[modes[0]]});",
                f"{where}.passes[].polygon_mode",
            )
        else:
            for face, mode in zip(("GL_FRONT", "GL_BACK"), modes):
                out.call(
                    f"glPolygonMode({face}, {POLYGON_MODES[mode]});",
                    f"{where}.passes[].polygon_mode: one pass per face",
                )
    offset = (obj.polygon_offset_factor, obj.polygon_offset_units)
    if offset != (before.polygon_offset_factor, before.polygon_offset_units):
        out.call(
            f"glPolygonOffset({_num(offset[0])}, {_num(offset[1])});",
            f"{where}.polygon_offset",
        )
    for mode, cap in POLYGON_OFFSET_ENABLES.items():
        on = getattr(obj, f"polygon_offset_{mode}")
        if on != getattr(before, f"polygon_offset_{mode}"):
            verb = "glEnable" if on else "glDisable"
            out.call(f"{verb}({cap});", f"{where}.passes[].polygon_offset")


def _object(out: _Out, scene: Scene, op: ObjectPlan, state: Object) -> Object:
    i, obj, variant, index_count = op.index, op.object, variant_name(op.key), op.mesh.indices.size
    shading = obj.shading_mode(scene.shading)
    out.blank(f"objects[{i}]: variant {variant}")
    if shading == "phong":
        out.call(
            "glShadeModel(GL_SMOOTH);",
            "Phong shading has no fixed-function equivalent: per-fragment lighting",
        )
    else:
        model = "GL_FLAT" if shading == "flat" else "GL_SMOOTH"
        out.call(f"glShadeModel({model});", f"the variant ({shading})")
    chosen = set(scene.object_lights(obj)) if obj.lighting else set()
    for k in range(len(scene.lights)):
        verb = "glEnable" if k in chosen else "glDisable"
        out.call(f"{verb}(GL_LIGHT{k});", "the variant (which lights are compiled in)")
    clipped = set(scene.object_clip_planes(obj))
    for k in range(len(scene.clip_planes)):
        verb = "glEnable" if k in clipped else "glDisable"
        out.call(
            f"{verb}(GL_CLIP_PLANE{k});",
            f"the variant (clipplanes), GL_CLIP_DISTANCE{k}: objects[{i}].clip_planes",
        )
    out.call(f"{'glEnable' if obj.lighting else 'glDisable'}(GL_LIGHTING);", "the variant")
    out.call("glDisable(GL_COLOR_MATERIAL);")
    if obj.back_material is None:
        _material(out, "GL_FRONT_AND_BACK", "u_front and u_back", obj.material)
    else:
        _material(out, "GL_FRONT", "u_front", obj.material)
        _material(out, "GL_BACK", "u_back", obj.back_material)
    if obj.lighting and obj.color_material != "none":
        out.call(
            f"glColorMaterial(GL_FRONT_AND_BACK, {COLOR_MATERIAL_MODES[obj.color_material]});",
            "folded into Materials and Products on the CPU",
        )
        out.call("glEnable(GL_COLOR_MATERIAL);", "folded into Materials and Products")
    if op.mesh.colors is not None:
        out.call(
            "glEnableClientState(GL_COLOR_ARRAY); glColorPointer(4, GL_FLOAT, 0, colors);",
            "in_color (the current color per vertex)",
        )
    else:
        out.call(f"glColor4f{tuple(float(c) for c in obj.color)};", "Transform.u_color")
    out.call(
        f"{'glEnable' if obj.normalize == 'normalize' else 'glDisable'}(GL_NORMALIZE);",
        "the variant (normalize)",
    )
    out.call(
        f"{'glEnable' if obj.normalize == 'rescale' else 'glDisable'}(GL_RESCALE_NORMAL);",
        "the variant (normalize-rescale); factor: Transform.u_normal_scale",
    )
    out.call(f"glFrontFace({'GL_CCW' if obj.front_face == 'ccw' else 'GL_CW'});", "front_face")
    if obj.cull == "none":
        out.call("glDisable(GL_CULL_FACE);", "cull")
    else:
        face = "GL_BACK" if obj.cull == "back" else "GL_FRONT"
        out.call(f"glEnable(GL_CULL_FACE); glCullFace({face});", "cull")
    _raster(out, i, obj, state)
    state = _fragment_ops(out, i, obj, state)
    _textures(out, op)
    out.call(
        "glEnableClientState(GL_VERTEX_ARRAY); glVertexPointer(3, GL_FLOAT, 0, positions);",
        f"in_position (object{i}.vertices.f32)",
    )
    if op.mesh.current_normal:
        x, y, z = (_num(c) for c in obj.normal)
        out.call(
            f"glNormal3f({x}, {y}, {z});",
            f"in_normal (object{i}.vertices.f32: the mesh has no normals, each vertex this one)",
        )
    else:
        out.call(
            "glEnableClientState(GL_NORMAL_ARRAY); glNormalPointer(GL_FLOAT, 0, normals);",
            f"in_normal (object{i}.vertices.f32)",
        )
    if op.mesh.vertex_edge_flags is not None:
        out.call(
            "glEnableClientState(GL_EDGE_FLAG_ARRAY); glEdgeFlagPointer(0, edgeflags);",
            "in_edge_corner, in_edge_flags: each vertex's own flag (GLboolean)",
        )
    out.call("glPushMatrix();")
    out.call(
        f"glMultMatrixf((GLfloat[]){_matrix(op.model)});",
        "Transform.u_modelview, u_mvp, u_normal_matrix",
    )
    out.call(
        f"glDrawElements({DRAW_MODES[op.mesh.mode]}, {index_count}, GL_UNSIGNED_INT, indices);",
        f"mesh: object{i}.vertices.f32 / object{i}.indices.u32",
    )
    out.call("glPopMatrix();")
    out.call("glDisableClientState(GL_VERTEX_ARRAY); glDisableClientState(GL_NORMAL_ARRAY);")
    if op.mesh.colors is not None:
        out.call("glDisableClientState(GL_COLOR_ARRAY);")
    if op.mesh.vertex_edge_flags is not None:
        out.call("glDisableClientState(GL_EDGE_FLAG_ARRAY);")
    _untextured(out, op)
    return state


def _textures(out: _Out, op: ObjectPlan) -> None:
    """Every texture unit of the object (sections 2.11.2, 2.11.4, 3.8, 3.8.13), as
    the legacy oracle sets them (verify/legacy.py): per unit glActiveTexture, the
    texture object (glTexImage2D per explicit level or cube face with the base
    format's sized internal format, glGenerateMipmap before the level limits,
    the wraps with GL_CLAMP and GL_CLAMP_TO_BORDER, border color, filters, LOD
    limits and bias), the environment (GL_COMBINE with its functions, sources,
    operands and scales), glTexGen with its planes (eye planes under the
    modelview in force: the view, or the identity for eye-space planes), the
    texture matrix, then the coordinate set it reads as a client array."""
    i = op.index
    for unit, tex, texels in units(op):
        gl_unit = f"GL_TEXTURE{unit}"
        target = TEXTURE_TARGETS[texels.target]
        block = f"TextureUnits.u_unit[{unit}]"
        out.call(
            f"glActiveTexture({gl_unit}); glBindTexture({target}, texture);",
            f"u_texture{unit} (unit {unit}); texture: a new name from glGenTextures",
        )
        out.call("glPixelStorei(GL_UNPACK_ALIGNMENT, 1);", "textures[].unpack_alignment")
        internal = INTERNAL_FORMATS[texels.base_format]
        for image in texture_images(op):
            if image["unit"] != unit:
                continue
            h, w = image["upload"].shape[:2]
            face = f"GL_{image['target']}" if texels.target == "cube" else target
            rows = "rows bottom first" if image["flip"] else "rows as the file stores them"
            out.call(
                f"glTexImage2D({face}, {image['level']}, {internal}, {w}, {h}, 0, GL_RGBA, "
                "GL_UNSIGNED_BYTE, texels);",
                f"{image['file']}, {rows}",
            )
        if tex.mipmapped and not texels.explicit_levels:
            out.call(
                f"glGenerateMipmap({target});",
                "OpenGL 3.0 (GL_GENERATE_MIPMAP in 2.1); before the base and maximum levels",
            )
        wraps = tex.wraps if texels.target == "cube" or tex.wrap_r else tex.wraps[:2]
        for axis, mode in zip("STR", wraps):
            out.call(
                f"glTexParameteri({target}, GL_TEXTURE_WRAP_{axis}, {TEXTURE_WRAP_MODES[mode]});",
                f"textures[].parameters.TEXTURE_WRAP_{axis}",
            )
        if tex.border_color != (0.0, 0.0, 0.0, 0.0):
            out.call(
                f"glTexParameterfv({target}, GL_TEXTURE_BORDER_COLOR, "
                f"(GLfloat[]){_vec(tex.border_color)});",
                "textures[].parameters (OpenGL ES: the border uniforms)",
            )
        minify, magnify = tex.filters
        out.call(
            f"glTexParameteri({target}, GL_TEXTURE_MIN_FILTER, {MIN_FILTERS[minify]});",
            "textures[].parameters.TEXTURE_MIN_FILTER",
        )
        out.call(
            f"glTexParameteri({target}, GL_TEXTURE_MAG_FILTER, {MAG_FILTERS[magnify]});",
            "textures[].parameters.TEXTURE_MAG_FILTER",
        )
        for pname, value, default, f in (
            ("GL_TEXTURE_MIN_LOD", tex.min_lod, -1000.0, True),
            ("GL_TEXTURE_MAX_LOD", tex.max_lod, 1000.0, True),
            ("GL_TEXTURE_BASE_LEVEL", tex.base_level, 0, False),
            ("GL_TEXTURE_MAX_LEVEL", tex.max_level, MAX_LEVEL, False),
        ):
            if value != default:
                call = f"glTexParameterf({target}, {pname}, {_num(value)});" if f else (
                    f"glTexParameteri({target}, {pname}, {value});"
                )  # fmt: skip
                out.call(call, f"textures[].parameters.{pname[3:]}")
        if tex.lod_bias != 0.0:
            out.call(
                f"glTexParameterf({target}, GL_TEXTURE_LOD_BIAS, {_num(tex.lod_bias)});",
                f"{block}.lod.x (the lookup's bias)",
            )
        _texture_env(out, tex, block)
        _texgen(out, tex, block)
        if tex.has_matrix:
            out.call("glMatrixMode(GL_TEXTURE);")
            out.call(
                f"glLoadMatrixf((GLfloat[]){_matrix(np.asarray(tex.matrix))});", f"{block}.matrix"
            )
            out.call("glMatrixMode(GL_MODELVIEW);")
        out.call(f"glEnable({target});", "the variant (its texture units)")
        if tex.reads_coordinates:
            name = "texcoords" if tex.uv_set == 0 else f"texcoords{tex.uv_set}"
            attribute = "in_uv" if tex.uv_set == 0 else f"in_uv{tex.uv_set}"
            out.call(
                f"glClientActiveTexture({gl_unit}); glEnableClientState(GL_TEXTURE_COORD_ARRAY); "
                f"glTexCoordPointer(2, GL_FLOAT, 0, {name});",
                f"{attribute} (object{i}.vertices.f32)",
            )
    if len(units(op)) > 1 or any(u for u, _, _ in units(op)):
        out.call("glActiveTexture(GL_TEXTURE0); glClientActiveTexture(GL_TEXTURE0);")


def _texture_env(out: _Out, tex: Texture, block: str) -> None:
    """The active unit's glTexEnv (section 3.8.13): the mode and color, and with
    GL_COMBINE its functions, sources, operands and scales."""
    out.call(
        f"glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, {TEXTURE_ENV_MODES[tex.env]});",
        "the variant (its combiner)",
    )
    out.call(
        f"glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, (GLfloat[]){_vec(tex.env_color)});",
        f"{block}.env_color",
    )
    if tex.env != "combine":
        return
    for half in ("RGB", "ALPHA"):
        function = getattr(tex, f"combine_{half.lower()}")
        out.call(
            f"glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_{half}, {COMBINE_FUNCS[function]});",
            "the variant",
        )
        for k in range(3):
            source = getattr(tex, f"source{k}_{half.lower()}")
            operand = getattr(tex, f"operand{k}_{half.lower()}")
            out.call(
                f"glTexEnvi(GL_TEXTURE_ENV, GL_SRC{k}_{half}, {COMBINE_SOURCES[source]}); "
                f"glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND{k}_{half}, {COMBINE_OPERANDS[operand]});",
                "the variant",
            )
    out.call(f"glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, {_num(tex.rgb_scale)});", "the variant")
    out.call(f"glTexEnvf(GL_TEXTURE_ENV, GL_ALPHA_SCALE, {_num(tex.alpha_scale)});", "the variant")


def _texgen(out: _Out, tex: Texture, block: str) -> None:
    """glTexGen of the active unit (section 2.11.4) for each generated coordinate:
    its mode, its plane (an eye plane under the modelview in force: the view for
    world-space planes, the identity for eye-space ones) and its enable."""
    generated = [
        (c, mode, k) for k, (c, mode) in enumerate(zip("strq", tex.texgens)) if mode != "none"
    ]
    eye = tex.eye_plane_space == "eye" and any(m == "eye_linear" for _, m, _ in generated)
    if eye:
        out.call("glPushMatrix(); glLoadIdentity();", "the eye planes are fixed to the eye")
    for c, mode, k in generated:
        coord = TEXGEN_COORDS[c]
        out.call(f"glTexGeni({coord}, GL_TEXTURE_GEN_MODE, {TEXGEN_MODES[mode]});", "the variant")
        if mode in ("object_linear", "eye_linear"):
            kind = "OBJECT" if mode == "object_linear" else "EYE"
            plane = (tex.object_planes if kind == "OBJECT" else tex.eye_planes)[k]
            out.call(
                f"glTexGenfv({coord}, GL_{kind}_PLANE, (GLfloat[]){_vec(plane)});",
                f"{block}.{kind.lower()}_plane[{k}]" + (" (eye space)" if kind == "EYE" else ""),
            )
        out.call(f"glEnable(GL_TEXTURE_GEN_{c.upper()});", "the variant")
    if eye:
        out.call("glPopMatrix();")


def _untextured(out: _Out, op: ObjectPlan) -> None:
    """After the draw: every unit the object used as GL starts it (no target
    enabled, no texgen, the identity texture matrix, no coordinate array)."""
    found = units(op)
    for unit, tex, texels in found:
        calls = [f"glActiveTexture(GL_TEXTURE{unit});"] if len(found) > 1 or unit else []
        calls.append(f"glDisable({TEXTURE_TARGETS[texels.target]});")
        calls += [
            f"glDisable(GL_TEXTURE_GEN_{c.upper()});"
            for c, mode in zip("strq", tex.texgens)
            if mode != "none"
        ]
        if tex.has_matrix:
            calls.append("glMatrixMode(GL_TEXTURE); glLoadIdentity(); glMatrixMode(GL_MODELVIEW);")
        if tex.reads_coordinates:
            calls.append(
                f"glClientActiveTexture(GL_TEXTURE{unit}); "
                "glDisableClientState(GL_TEXTURE_COORD_ARRAY);"
            )
        out.call(" ".join(calls))
    if len(found) > 1 or any(u for u, _, _ in found):
        out.call("glActiveTexture(GL_TEXTURE0); glClientActiveTexture(GL_TEXTURE0);")


def _bool(v: bool) -> str:
    return "GL_TRUE" if v else "GL_FALSE"
