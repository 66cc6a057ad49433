// Fragment stage of every variant: picks the face's color (or lights the
// fragment, for Phong shading), adds the secondary color, applies fog.

out vec4 frag_color;

#if defined(VERTEX_COLOR) && (!defined(LIGHTING) || SHADING == SHADING_PHONG)
#define CURRENT_COLOR v_color
#else
#define CURRENT_COLOR u_color
#endif

void main() {
    vec4 primary = clamp(CURRENT_COLOR, 0.0, 1.0);
    vec4 secondary = vec4(0.0);
#if defined(LIGHTING) && SHADING == SHADING_PHONG
    if (LIGHTING_ON) {
        // Phong shading: interpolate, renormalize, light the fragment. The
        // interpolated length keeps what GL_NORMALIZE / GL_RESCALE_NORMAL would
        // have left at the vertices, so Phong converges to the same surface.
        vec3 n = v_normal;
        float n2 = dot(n, n);
        n = n2 > 0.0 ? n * inversesqrt(n2) : n;
#if NORMALIZE != NORMALIZE_NORMALIZE
        if (NORMALIZE_MODE != NORMALIZE_NORMALIZE) {
            n *= v_normal_length;
        }
#endif
        if (HAS_TWO_SIDE && !gl_FrontFacing) {
            shade(-n, v_eye_position, 1, u_back, CURRENT_COLOR, primary, secondary);
        } else {
            shade(n, v_eye_position, 0, u_front, CURRENT_COLOR, primary, secondary);
        }
        primary = clamp(primary, 0.0, 1.0);
        secondary = clamp(secondary, 0.0, 1.0);
    }
#elif defined(LIGHTING)
#ifdef TWO_SIDE
    primary = (HAS_TWO_SIDE && !gl_FrontFacing) ? v_back_primary : v_front_primary;
#ifdef SEPARATE_SPECULAR
    secondary = (HAS_TWO_SIDE && !gl_FrontFacing) ? v_back_secondary : v_front_secondary;
#endif
#else
    primary = v_front_primary;
#ifdef SEPARATE_SPECULAR
    secondary = v_front_secondary;
#endif
#endif
#endif

    vec4 color = primary;
    if (HAS_SEPARATE_SPECULAR) {
        color.rgb += secondary.rgb;  // color sum (section 3.9)
    }

#if FOG != FOG_NONE
    // Fog (section 3.10) on the fog coordinate z = |z_eye|; alpha is unchanged.
    if (FOG_MODE != FOG_NONE) {
        float z = v_fog_coord;
        float f;
        if (FOG_MODE == FOG_LINEAR) {
            f = z * u_fog.x + u_fog.y;
        } else if (FOG_MODE == FOG_EXP) {
            f = exp2(-(z * u_fog.z));
        } else {
            float t = z * u_fog.w;
            f = exp2(-(t * t));
        }
        f = clamp(f, 0.0, 1.0);
        color.rgb = mix(u_fog_color.rgb, color.rgb, f);
    }
#endif
    frag_color = clamp(color, 0.0, 1.0);
}
