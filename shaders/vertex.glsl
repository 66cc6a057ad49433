// Vertex stage of every variant. Flat and Gouraud shading light here, once per
// vertex; Phong shading passes the eye-space position and normal on.

in vec3 in_position;
in vec3 in_normal;
#ifdef VERTEX_COLOR
in vec4 in_color;  // the current color at this vertex (glColorPointer)
#define CURRENT_COLOR in_color
#else
#define CURRENT_COLOR u_color
#endif

void main() {
    vec4 p = vec4(in_position, 1.0);
    gl_Position = u_mvp * p;
#if defined(VERTEX_COLOR) && (!defined(LIGHTING) || SHADING == SHADING_PHONG)
    v_color = in_color;
#endif
#if defined(LIGHTING) || FOG != FOG_NONE
    vec4 eye = u_modelview * p;
#endif
#if FOG != FOG_NONE
    v_fog_coord = abs(eye.z);  // Mesa's default fog coordinate, |z_eye|
#endif
#ifdef LIGHTING
    vec3 n = eye_normal(in_normal);
#if SHADING == SHADING_PHONG
    v_eye_position = eye.xyz;
    v_normal = n;
#if NORMALIZE != NORMALIZE_NORMALIZE
    v_normal_length = length(n);
#endif
#else
    vec4 primary = CURRENT_COLOR;
    vec4 secondary = vec4(0.0);
    if (LIGHTING_ON) {
        shade(n, eye.xyz, 0, u_front, CURRENT_COLOR, primary, secondary);
    }
    // Colors are clamped to [0, 1] per vertex (section 2.14.6).
    v_front_primary = clamp(primary, 0.0, 1.0);
#ifdef SEPARATE_SPECULAR
    v_front_secondary = clamp(secondary, 0.0, 1.0);
#endif
#ifdef TWO_SIDE
    if (HAS_TWO_SIDE && LIGHTING_ON) {
        // Back faces: the back material with the normal negated (section 2.14.1).
        shade(-n, eye.xyz, 1, u_back, CURRENT_COLOR, primary, secondary);
    }
    v_back_primary = clamp(primary, 0.0, 1.0);
#ifdef SEPARATE_SPECULAR
    v_back_secondary = clamp(secondary, 0.0, 1.0);
#endif
#endif
#endif
#endif
}
