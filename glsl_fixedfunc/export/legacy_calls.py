"""The legacy OpenGL calls a scene stands for, as C source, for porters.

``glsl-fixedfunc export --legacy-calls SCENE`` prints the OpenGL 2.1
fixed-function state of the scene (glLight, glLightModel, glMaterial,
glColorMaterial, glShadeModel, glFog, GL_NORMALIZE / GL_RESCALE_NORMAL, the
matrices, user clip planes (glClipPlane, GL_CLIP_PLANEi), facing and culling,
the per-fragment operations, texture unit 0, the
client arrays and the draw) in the order an application would issue it, each call commented with the
exported uniform that replaces it. Values are printed as the scene holds them
(shortest round-trip form); the renderer converts them to float32 as glLightfv
and glMaterialfv do.

The vertex data are named, not printed: ``positions``, ``normals``,
``colors``, ``texcoords`` (one float32 array per attribute, the columns of
``object<i>.vertices.f32``), ``indices`` (``object<i>.indices.u32``),
``texels`` (``object<i>.texture.png``'s RGBA8 rows, bottom row first) and
``texture`` (a name from glGenTextures). :mod:`glsl_fixedfunc.verify.replay`
replays this text on Mesa's fixed-function pipeline.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..model.gl_names import (
    BLEND_EQUATIONS,
    BLEND_FACTORS,
    COLOR_MATERIAL_MODES,
    COMPARE_FUNCS,
    DRAW_MODES,
    FOG_MODES,
    POLYGON_MODES,
    POLYGON_OFFSET_ENABLES,
    TEXTURE_ENV_MODES,
    TEXTURE_FILTERS,
    TEXTURE_WRAP_MODES,
)
from ..model.scene import Light, Material, Object, Primitive, Scene
from ..render.plan import ObjectPlan, ScenePlan
from .escape import c_comment
from .sources import variant_name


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
    if op.texture is not None:
        _texture(out, scene, op)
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
    if op.texture is not None:
        out.call("glDisableClientState(GL_TEXTURE_COORD_ARRAY); glDisable(GL_TEXTURE_2D);")
    return state


def _texture(out: _Out, scene: Scene, op: ObjectPlan) -> None:
    """Texture unit 0 (sections 3.8.1, 3.8.4, 3.8.8, 3.8.13) and the texture
    coordinates as a client array."""
    tex, image, i = op.object.texture, op.texture, op.index
    assert tex is not None and image is not None
    out.call(
        "glActiveTexture(GL_TEXTURE0); glBindTexture(GL_TEXTURE_2D, texture);",
        "u_texture (unit 0); texture: a name from glGenTextures",
    )
    out.call("glPixelStorei(GL_UNPACK_ALIGNMENT, 1);", "texture.unpack_alignment")
    out.call(
        f"glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, {image.width}, {image.height}, 0, GL_RGBA, "
        "GL_UNSIGNED_BYTE, texels);",
        f"object{i}.texture.png, rows bottom first",
    )
    wrap = TEXTURE_WRAP_MODES[tex.wrap]
    for axis in ("S", "T"):
        out.call(
            f"glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_{axis}, {wrap});",
            f"texture.wrap_{axis.lower()}",
        )
    minify, magnify = TEXTURE_FILTERS[tex.filter]
    if tex.filter == "mipmap":
        out.call(
            "glGenerateMipmap(GL_TEXTURE_2D);",
            "OpenGL 3.0; in 2.1: glTexParameteri(GL_GENERATE_MIPMAP, GL_TRUE) before the image",
        )
    out.call(
        f"glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, {minify});", "texture.min_filter"
    )
    out.call(
        f"glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, {magnify});", "texture.mag_filter"
    )
    out.call(
        f"glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, {TEXTURE_ENV_MODES[tex.env]});",
        f"the variant (texture env {tex.env})",
    )
    out.call(
        f"glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, (GLfloat[]){_vec(tex.env_color)});",
        "u_env_color",
    )
    out.call("glEnable(GL_TEXTURE_2D);", "the variant (texture)")
    out.call(
        "glClientActiveTexture(GL_TEXTURE0); glEnableClientState(GL_TEXTURE_COORD_ARRAY); "
        "glTexCoordPointer(2, GL_FLOAT, 0, texcoords);",
        f"in_uv (object{i}.vertices.f32)",
    )


def _bool(v: bool) -> str:
    return "GL_TRUE" if v else "GL_FALSE"
