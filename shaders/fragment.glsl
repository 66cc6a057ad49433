// Fragment stage of every variant: picks the face's color (or lights the
// fragment, for Phong shading), applies the texture, adds the secondary color,
// applies fog, then the alpha test (ALPHA_FUNC, COMPARE_ALWAYS: none).

#ifdef EXTRA_OUTPUTS
layout(location = 0) out vec4 frag_color;
#else
out vec4 frag_color;
#endif
#ifdef INSTANCE_OUTPUT
// output.instance: a second color attachment, an unsigned integer target that
// takes the object's 1-based index (integer buffers are never blended: OpenGL
// 4.5 section 17.3.8)
layout(location = 1) out uint frag_instance;
uniform uint u_instance;
#endif
#ifdef NORMAL_OUTPUT
// output.normal: a float target after the color (and the index) that takes the
// unit normal the fragment was lit with, turned into the space asked for
// (identity: eye space; the inverse of the viewing rotation: world space), alpha
// 1 where a fragment was written; blending is disabled for it (renderer.py)
layout(location = NORMAL_OUTPUT) out vec4 frag_normal;
uniform mat3 u_normal_to_output;
#endif

#ifdef TEXTURE
// one sampler per texture unit with a texture: u_textureI for GL_TEXTUREi
#define DECLARE_SAMPLER(unit, sampler, kind, varying) uniform kind sampler;
FOR_EACH_TEXTURE_UNIT(DECLARE_SAMPLER)
#define SAMPLE_TEXTURE_UNIT(unit, sampler, varying, projective, clamped, has_bias) texel[unit] = sample_unit(sampler, varying, projective, clamped, has_bias, u_unit[unit].lod.x);
#define APPLY_TEXTURE_ENV(unit, rgb_f, rgb_s, rgb_o, alpha_f, alpha_s, alpha_o, scale) previous = texture_env(texel, u_unit[unit].env_color, primary, previous, rgb_f, rgb_s, rgb_o, alpha_f, alpha_s, alpha_o, scale);
#endif

#ifdef VERTEX_COLOR
#define CURRENT_COLOR v_color
#else
#define CURRENT_COLOR u_color
#endif

// Emulated user clip planes (CLIP_EMULATED, where the dialect has no
// gl_ClipDistance): a fragment whose interpolated distance to enabled plane i is
// < 0 is clipped, with no color and no depth (section 2.12).
#define DISCARD_CLIPPED(i) if (CLIP_DISTANCE(i) < 0.0) { discard; }

void main() {
    if (DRAW_POINTS) {
        // a point: the pixels of its square alone (vertex.glsl, point_square). The
        // square's pixel centers and gl_FragCoord's are both on half pixels; the
        // quarter pixel of slack absorbs the rounding of the varying's interpolation.
        if (any(lessThan(gl_FragCoord.xy, v_point_square.xy - 0.25))
            || any(greaterThan(gl_FragCoord.xy, v_point_square.zw + 0.25))) {
            discard;
        }
    }
#ifdef EDGE_FLAGS
    {
        // Edge flags (section 3.5.4). Drawn as lines, a fragment lies on the edge
        // whose opposite corner weighs exactly 0 (edge i runs from corner i to
        // corner i + 1, opposite corner i + 2); drawn as points, it is the point of
        // the corner that weighs anything. It is kept where that edge's (that
        // corner's) flag is on.
        vec3 on = DRAW_POINTS ? vec3(notEqual(v_edge_corner, vec3(0.0)))
                              : vec3(equal(v_edge_corner.zxy, vec3(0.0)));
        if (dot(on, v_edge_flags) == 0.0) {
            discard;
        }
    }
#endif
    if (CLIP_EMULATED) {
        FOR_EACH_CLIP_PLANE(DISCARD_CLIPPED)
    }
    vec4 primary = clamp(CURRENT_COLOR, 0.0, 1.0);
    vec4 secondary = vec4(0.0);
    if (LIGHTING_ON) {
        bool back = HAS_TWO_SIDE && !gl_FrontFacing;
#if SHADING == SHADING_PHONG
        // Phong shading: interpolate, renormalize, light the fragment. The
        // interpolated length keeps what GL_NORMALIZE / GL_RESCALE_NORMAL would
        // have left at the vertices, so Phong converges to the same surface.
        vec3 n = v_normal;
        float n2 = dot(n, n);
        n = n2 > 0.0 ? n * inversesqrt(n2) : n;
        if (NORMALIZE_MODE != NORMALIZE_NORMALIZE) {
            n *= v_normal_length;
        }
        if (back) {
            shade(-n, v_eye_position, FACE_BACK, u_back, CURRENT_COLOR, primary, secondary);
        } else {
            shade(n, v_eye_position, FACE_FRONT, u_front, CURRENT_COLOR, primary, secondary);
        }
        primary = clamp(primary, 0.0, 1.0);
        secondary = clamp(secondary, 0.0, 1.0);
#else
        primary = back ? v_back_primary : v_front_primary;
        secondary = back ? v_back_secondary : v_front_secondary;
#endif
    }

    vec4 color = primary;
#ifdef TEXTURE
    {
        // Texturing (section 3.8): every unit's texel first (a combiner may read
        // another unit's: ARB_texture_env_crossbar), then each unit's environment in
        // unit order on the previous unit's result, the first on the primary color.
        vec4 texel[MAX_TEXTURE_UNITS];
        for (int i = 0; i < MAX_TEXTURE_UNITS; ++i) {
            texel[i] = vec4(0.0);
        }
        FOR_EACH_TEXTURE_SAMPLE(SAMPLE_TEXTURE_UNIT)
        vec4 previous = primary;
        FOR_EACH_TEXTURE_ENV(APPLY_TEXTURE_ENV)
        color = previous;
    }
#endif
    if (HAS_SEPARATE_SPECULAR) {
        color.rgb += secondary.rgb;  // color sum (section 3.9)
    }

    if (FOG_MODE != FOG_NONE) {
        // Fog (section 3.10) on the fog coordinate z = |z_eye|; alpha is unchanged.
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
    color = clamp(color, 0.0, 1.0);
    if (ALPHA_FUNC != COMPARE_ALWAYS) {
        // Alpha test (section 4.1.4) on the final alpha: the fragment's alpha and the
        // reference are converted to the color buffer's 8 bits and compared as
        // integers, rounded to nearest with ties to even as Mesa converts them.
        float a = roundEven(color.a * 255.0);
        float r = roundEven(u_alpha_ref * 255.0);
        bool pass = ALPHA_FUNC == COMPARE_ALWAYS;  // the uber-shader may switch it off
        if (ALPHA_FUNC == COMPARE_LESS) {
            pass = a < r;
        } else if (ALPHA_FUNC == COMPARE_EQUAL) {
            pass = a == r;
        } else if (ALPHA_FUNC == COMPARE_LEQUAL) {
            pass = a <= r;
        } else if (ALPHA_FUNC == COMPARE_GREATER) {
            pass = a > r;
        } else if (ALPHA_FUNC == COMPARE_NOTEQUAL) {
            pass = a != r;
        } else if (ALPHA_FUNC == COMPARE_GEQUAL) {
            pass = a >= r;
        }
        if (!pass) {
            discard;  // no color, no depth
        }
    }
    frag_color = color;
#ifdef INSTANCE_OUTPUT
    frag_instance = u_instance;
#endif
#ifdef NORMAL_OUTPUT
    {
        // Phong: v_out_normal is v_normal (the same values, interpolated alike),
        // renormalized as lit; Gouraud: the interpolated vertex normal renormalized;
        // flat: the provoking vertex's. A back face lit two-sided used -n.
        vec3 n = v_out_normal;
        float n2 = dot(n, n);
        n = n2 > 0.0 ? n * inversesqrt(n2) : n;
        if (LIGHTING_ON && HAS_TWO_SIDE && !gl_FrontFacing) {
            n = -n;
        }
        n = u_normal_to_output * n;
        n2 = dot(n, n);
        frag_normal = vec4(n2 > 0.0 ? n * inversesqrt(n2) : n, 1.0);
    }
#endif
}
