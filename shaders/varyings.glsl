// The varyings between the two stages, declared once for both: VARYING_IO is
// "out" in the vertex stage and "in" in the fragment stage (shaders.py).
// Flat shading's colors are flat: the triangle's last vertex provokes.

#if SHADING == SHADING_FLAT
#define SHADED flat VARYING_IO
#else
#define SHADED smooth VARYING_IO
#endif

#if defined(LIGHTING) && SHADING != SHADING_PHONG
SHADED vec4 v_front_primary;
#ifdef SEPARATE_SPECULAR
SHADED vec4 v_front_secondary;
#endif
#ifdef TWO_SIDE
SHADED vec4 v_back_primary;
#ifdef SEPARATE_SPECULAR
SHADED vec4 v_back_secondary;
#endif
#endif
#endif

#if defined(VERTEX_COLOR) && (!defined(LIGHTING) || SHADING == SHADING_PHONG)
// the current color of each vertex (glColorPointer), for unlit objects and for
// lighting each fragment
SHADED vec4 v_color;
#endif

#if defined(LIGHTING) && SHADING == SHADING_PHONG
VARYING_IO vec3 v_eye_position;
VARYING_IO vec3 v_normal;
#if NORMALIZE != NORMALIZE_NORMALIZE
VARYING_IO float v_normal_length;
#endif
#endif

#if FOG != FOG_NONE
VARYING_IO float v_fog_coord;
#endif
