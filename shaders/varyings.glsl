// The varyings between the two stages, declared once for both: VARYING_IO is
// "out" in the vertex stage and "in" in the fragment stage (shaders.py).
// Flat shading's colors are flat: the triangle's last vertex provokes.
// Every varying of the shading mode is declared; what a variant does not use
// it neither writes nor reads, and the linker drops it.

#if SHADING == SHADING_FLAT
#define SHADED flat VARYING_IO
#else
#define SHADED smooth VARYING_IO
#endif

#if SHADING == SHADING_PHONG
VARYING_IO vec3 v_eye_position;
VARYING_IO vec3 v_normal;
VARYING_IO float v_normal_length;
#else
SHADED vec4 v_front_primary;
SHADED vec4 v_front_secondary;
SHADED vec4 v_back_primary;
SHADED vec4 v_back_secondary;
#endif

#ifdef VERTEX_COLOR
// the current color of each vertex (glColorPointer), for unlit objects and for
// lighting each fragment
SHADED vec4 v_color;
#endif

VARYING_IO float v_fog_coord;

#ifdef NORMAL_OUTPUT
// output.normal: the eye-space normal of each vertex as the lighting forms it,
// interpolated (flat shading: the provoking vertex's) and renormalized per fragment
SHADED vec3 v_out_normal;
#endif

// a point's square of pixels (vertex.glsl's point_square), where DRAW_POINTS:
// interpolated, not flat, so that each point of a polygon drawn in point mode has
// its own vertex's square (flat shading gives every point the provoking vertex's
// flat varyings)
VARYING_IO vec4 v_point_square;

#ifdef EDGE_FLAGS
// a polygon drawn as lines or points with edge flags: the corner weights
// (interpolated: exactly 0 along the edge opposite a corner) and the flags of its
// three corners
VARYING_IO vec3 v_edge_corner;
flat VARYING_IO vec3 v_edge_flags;
#endif

#ifdef CLIP_DISTANCE_VARYING
// user clip planes where the dialect has no gl_ClipDistance (GLSL ES 3.00): each
// enabled plane's eye-space distance, interpolated and tested per fragment
VARYING_IO float v_clip_distance[MAX_CLIP_PLANES];
#endif

#ifdef TEXTURE
// each texture unit's coordinates (s, t, r, q), interpolated in every shading
// mode (GL_FLAT shades colors only)
#define DECLARE_TEXCOORD(unit, sampler, kind, varying) VARYING_IO vec4 varying;
FOR_EACH_TEXTURE_UNIT(DECLARE_TEXCOORD)
#endif
