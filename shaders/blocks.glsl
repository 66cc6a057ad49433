// Uniform blocks, std140. The Python side packs them with the layouts in
// glsl_fixedfunc/std140.py; a test checks both agree with the offsets GL reports.
// MAX_LIGHTS, PRODUCTS, PRODUCT_INDEX and the ids come from glsl_fixedfunc/encoding.py.

// GL_LIGHTi in eye coordinates (OpenGL 2.1 section 2.14.1, table 2.10).
struct LightSource {
    vec4 ambient;         // Acli
    vec4 diffuse;         // Dcli
    vec4 specular;        // Scli
    vec4 position;        // Ppli: eye-space position divided by w; for w = 0 the unit direction
    vec4 half_vector;     // directional light, infinite viewer: normalize(VPpli + (0, 0, 1))
    vec4 spot_direction;  // xyz: unit eye-space Sdli; w: cos(Crli)
    vec4 attenuation;     // k0i, k1i, k2i, Srli (spot exponent)
};

layout(std140) uniform Lights {
    LightSource u_light[MAX_LIGHTS];
};

// glMaterial for one face (OpenGL 2.1 table 2.11), as glColorMaterial leaves it.
struct MaterialParams {
    vec4 emission;   // Ecm
    vec4 ambient;    // Acm
    vec4 diffuse;    // Dcm
    vec4 specular;   // Scm
    float shininess; // Srm
};

layout(std140) uniform Materials {
    MaterialParams u_front;
    MaterialParams u_back;
};

// What each light makes of each face's material: Acli*Acm, Dcli*Dcm, Scli*Scm
// (index: PRODUCT_INDEX(face, light), face FACE_FRONT or FACE_BACK), formed on
// the CPU as GL does.
layout(std140) uniform Products {
    vec4 u_ambient_product[PRODUCTS];
    vec4 u_diffuse_product[PRODUCTS];
    vec4 u_specular_product[PRODUCTS];
};

layout(std140) uniform LightModel {
    vec4 u_scene_ambient;   // Acs, GL_LIGHT_MODEL_AMBIENT
};

layout(std140) uniform FogParams {
    vec4 u_fog_color;
    // x, y: linear fog as f = z * x + y (x = -1 / (end - start), y = end / (end - start));
    // z: density / ln 2 (exp); w: density / sqrt(ln 2) (exp2).
    vec4 u_fog;
};

layout(std140) uniform Transform {
    mat4 u_mvp;            // projection * modelview, formed on the CPU as GL does
    mat4 u_modelview;
    mat4 u_normal_matrix;  // upper-left 3x3: inverse transpose of the modelview's
    vec4 u_color;          // the current color: the color of unlit objects
    float u_normal_scale;  // GL_RESCALE_NORMAL's factor f
    float u_alpha_ref;     // glAlphaFunc's reference, clamped to [0, 1] (section 4.1.4)
};

// User clip planes (OpenGL 2.1 section 2.12) in clip coordinates: each plane's
// (p1 p2 p3 p4) times the inverse of the modelview current when it was given
// (its eye-space equation) times the inverse projection, formed on the CPU as
// Mesa forms it; index i is GL_CLIP_PLANEi. A vertex is kept where
// dot(u_clip_plane[i], gl_Position) >= 0, its eye-space distance.
layout(std140) uniform ClipPlanes {
    vec4 u_clip_plane[MAX_CLIP_PLANES];
};

// Texture units (OpenGL 2.1 sections 2.11.2, 2.11.4, 3.8.8, 3.8.13), index i is
// GL_TEXTUREi: the texture matrix, glTexGen's object planes and eye planes (the
// eye planes carried into eye space by the inverse of the modelview current when
// they were given, formed on the CPU), GL_TEXTURE_ENV_COLOR clamped to [0, 1],
// and lod.x the level-of-detail bias.
struct TextureUnit {
    mat4 matrix;
    vec4 object_plane[TEXTURE_COORDS];  // s, t, r, q
    vec4 eye_plane[TEXTURE_COORDS];
    vec4 env_color;
    vec4 lod;
};

layout(std140) uniform TextureUnits {
    TextureUnit u_unit[MAX_TEXTURE_UNITS];
};

#ifdef UBER
// The uber-shader's switches: what a specialized program compiles in or out.
uniform int u_features;         // FEATURE_* bits
uniform int u_light_mask;       // bit i: light i is enabled and lights this object
uniform int u_normalize;        // NORMALIZE_*
uniform int u_fog_mode;         // FOG_*
uniform int u_color_material;   // CM_BIT_*: the properties that track the per-vertex color
// unit 0's combiner in force (FOR_EACH_TEXTURE_ENV, shader_key.py)
uniform ivec2 u_combine_func;          // COMBINE_* of RGB and alpha
uniform ivec3 u_combine_rgb_source;    // SOURCE_*
uniform ivec3 u_combine_rgb_operand;   // OPERAND_*
uniform ivec3 u_combine_alpha_source;
uniform ivec3 u_combine_alpha_operand;
uniform vec2 u_combine_scale;          // GL_RGB_SCALE, GL_ALPHA_SCALE
uniform int u_alpha_func;       // COMPARE_* (in programs that may discard)
#endif
