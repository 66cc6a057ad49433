// The lighting equations of OpenGL 2.1, section 2.14.1, in eye coordinates.
// Used unchanged by every shading mode: the vertex stage calls shade() per
// vertex for flat and Gouraud shading, the fragment stage per fragment for
// Phong shading.
//
// The variant is chosen by macros that glsl_fixedfunc/shading/shader_key.py emits:
//   FOR_EACH_LIGHT(X)      X(index, positional, spot, attenuated, specular) per light
//   HAS_LOCAL_VIEWER       GL_LIGHT_MODEL_LOCAL_VIEWER
//   HAS_SEPARATE_SPECULAR  GL_SEPARATE_SPECULAR_COLOR
//   NORMALIZE_MODE         NORMALIZE_NONE, _NORMALIZE or _RESCALE
//   CM_EMISSION, CM_AMBIENT, CM_DIFFUSE, CM_SPECULAR
//                          the material property tracks the current color per
//                          vertex (glColorMaterial with a color array); false with
//                          one color per object, whose materials in force and
//                          light-material products come from the CPU
// In a specialized program each is a constant (true, false, a number) and the
// compiler folds away what the scene does not use; in the uber-shader they
// read uniforms (blocks.glsl) and every feature is a runtime branch.
//
// The rule for every shader file: a feature of the equations (a light's shape,
// the light model, the normalize mode, color material, fog, the texture
// environment) is tested with a plain `if` on such a constant, never with the
// preprocessor. The preprocessor decides only what a stage declares and reads:
// the attributes, varyings and samplers a variant has (TEXTURE, VERTEX_COLOR,
// CLIP_DISTANCE_VARYING: clip distances as a varying where the dialect has no
// gl_ClipDistance; EDGE_FLAGS: the edge flags of polygons drawn as outlines),
// the uber-shader's switch uniforms (UBER), and which stage
// lights (SHADING: the vertex stage for flat and Gouraud, the fragment stage for
// Phong). This file has no preprocessor conditional at all (tests/test_style.py
// checks both).

// (n . h)^Srm, where Srm = 0 gives 1 (GL's 0^0 = 1; GLSL's pow(0, 0) is undefined).
float specular_power(float n_dot_h, float shininess) {
    return shininess == 0.0 ? 1.0 : pow(max(n_dot_h, 0.0), shininess);
}

// One light's term of equation 2.2: att * spot * (ambient + diffuse + specular).
// n: the normal as the normalize mode leaves it, V: eye-space position,
// eye_dir: the unit vector from V to the eye (local viewer). The flags
// positional, spot, attenuated and has_specular fold away what a light does
// not need.
// p: the index of this light and face in the Products block; color: the current
// color, which forms the products of the tracked properties here (CM_*).
void add_light(LightSource L, int p, const bool positional, const bool spot,
               const bool attenuated, const bool has_specular, vec3 n, vec3 V, vec3 eye_dir,
               float shininess, vec4 color, inout vec3 primary, inout vec3 secondary) {
    vec3 VP;            // unit vector from the vertex to the light
    float d = 0.0;      // distance from the vertex to the light
    if (positional) {
        vec3 to_light = L.position.xyz - V;
        float d2 = dot(to_light, to_light);
        float inv_d = d2 > 0.0 ? inversesqrt(d2) : 0.0;  // a light at the vertex: VP = 0
        VP = to_light * inv_d;
        d = d2 * inv_d;
    } else {
        VP = L.position.xyz;
    }

    float att = 1.0;
    if (spot) {
        // Spotlight (section 2.14.1): (-VP . s)^Srli inside the cone, 0 outside.
        // The cone excludes its boundary, as Mesa does: inside means cos > cos(Crli).
        float c = dot(-VP, L.spot_direction.xyz);
        att = c > L.spot_direction.w ? pow(abs(c), L.attenuation.w) : 0.0;
    }
    if (positional && attenuated) {
        // (a zero distance with k0 = 0 would divide by zero: the factor saturates instead)
        float k = L.attenuation.x + L.attenuation.y * d + L.attenuation.z * (d * d);
        att *= 1.0 / max(k, 1e-30);
    }

    if (att <= 0.0) {
        return;  // outside a spot's cone the light adds nothing
    }
    float n_dot_vp = dot(n, VP);
    float diffuse = max(n_dot_vp, 0.0);
    float specular = 0.0;
    if (has_specular && n_dot_vp > 0.0) {  // f_i = 0 where the light is behind the surface
        vec3 h;
        if (HAS_LOCAL_VIEWER) {
            h = normalize(VP + eye_dir);
        } else {
            h = positional ? normalize(VP + vec3(0.0, 0.0, 1.0)) : L.half_vector.xyz;
        }
        specular = specular_power(dot(n, h), shininess);
    }

    vec3 ambient_product = CM_AMBIENT ? L.ambient.rgb * color.rgb : u_ambient_product[p].rgb;
    vec3 diffuse_product = CM_DIFFUSE ? L.diffuse.rgb * color.rgb : u_diffuse_product[p].rgb;
    primary += att * ambient_product;
    primary += (att * diffuse) * diffuse_product;
    if (has_specular) {
        vec3 specular_product =
            CM_SPECULAR ? L.specular.rgb * color.rgb : u_specular_product[p].rgb;
        vec3 s = (att * specular) * specular_product;
        if (HAS_SEPARATE_SPECULAR) {
            secondary += s;
        } else {
            primary += s;
        }
    }
}

// (one line: GLSL 3.30 has no line continuation)
#define ADD_LIGHT(i, positional, spot, attenuated, has_specular) add_light(u_light[i], PRODUCT_INDEX(face, i), positional, spot, attenuated, has_specular, n, V, eye_dir, m.shininess, color, primary, secondary);

// Equation 2.2 for one face (FACE_FRONT or FACE_BACK, with material m): the primary
// color (emission, ambient, diffuse and, without GL_SEPARATE_SPECULAR_COLOR,
// specular) and the secondary color (specular, with it). Alpha is the
// material's diffuse alpha. Not clamped. color: the current color, standing in
// for the properties that track it per vertex (CM_*).
void shade(vec3 n, vec3 V, int face, MaterialParams m, vec4 color, out vec4 primary_out,
           out vec4 secondary_out) {
    vec3 emission = CM_EMISSION ? color.rgb : m.emission.rgb;
    vec3 ambient = CM_AMBIENT ? color.rgb : m.ambient.rgb;
    vec3 primary = emission + ambient * u_scene_ambient.rgb;
    vec3 secondary = vec3(0.0);
    vec3 eye_dir = vec3(0.0, 0.0, 1.0);
    if (HAS_LOCAL_VIEWER) {
        float v2 = dot(V, V);
        eye_dir = v2 > 0.0 ? -V * inversesqrt(v2) : vec3(0.0, 0.0, 1.0);
    }
    FOR_EACH_LIGHT(ADD_LIGHT)
    primary_out = vec4(primary, CM_DIFFUSE ? color.a : m.diffuse.a);
    secondary_out = vec4(secondary, 0.0);
}

// The normal in eye coordinates, as GL_NORMALIZE / GL_RESCALE_NORMAL leave it
// (section 2.11.3).
vec3 eye_normal(vec3 normal) {
    vec3 n = mat3(u_normal_matrix) * normal;
    if (NORMALIZE_MODE == NORMALIZE_NORMALIZE) {
        float n2 = dot(n, n);
        n = n2 > 0.0 ? n * inversesqrt(n2) : n;
    } else if (NORMALIZE_MODE == NORMALIZE_RESCALE) {
        n = n * u_normal_scale;
    }
    return n;
}
