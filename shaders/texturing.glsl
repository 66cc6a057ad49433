// Texturing of the fragment stage (OpenGL 2.1 section 3.8): each texture unit's
// lookup (sections 3.8.7-3.8.11) and its texture environment (section 3.8.13),
// applied in unit order. The classic environment modes reach this file as the
// GL_COMBINE settings that restate them per base internal format (Mesa does the
// same; glsl_fixedfunc/model/texturing.py's derived_combine), so the combiner
// below is the one set of environment equations of every variant.
//
// The variant's units come as X-macros from glsl_fixedfunc/shading/shader_key.py:
//   FOR_EACH_TEXTURE_SAMPLE(X)  X(unit, sampler, varying, projective, clamped, bias)
//   FOR_EACH_TEXTURE_ENV(X)     X(unit, rgb function, rgb sources, rgb operands,
//                                 alpha function, alpha sources, alpha operands, scales)
// with constants the compiler folds (the uber-shader's unit 0 reads uniforms).

// The coordinates a 2D lookup reads: (s, t) divided by q where the unit's
// coordinates are projective, then clamped to [0, 1] for GL_CLAMP under a linear
// filter (so that the filter reads the border at the edge: section 3.8.7).
vec2 lookup_coords(vec4 tc, bool projective, bvec3 clamped) {
    vec2 c = projective ? tc.xy / tc.w : tc.xy;
    return mix(c, clamp(c, 0.0, 1.0), bvec2(clamped.xy));
}

// A 2D unit's texel: textureProj as Mesa's lookup (TXP) where the coordinates
// are projective and nothing is clamped; the level-of-detail bias where the unit
// has one (GL_TEXTURE_LOD_BIAS, section 3.8.8).
// Where GL_CLAMP clamps a coordinate, the level of detail is still that of the
// coordinates as given (section 3.8.8 computes it before wrapping): the lookup
// takes their derivatives explicitly (textureGrad), scaled by 2^bias for the bias,
// since the clamped coordinates' own would be 0 beyond the edge.
vec4 sample_unit(sampler2D s, vec4 tc, bool projective, bvec3 clamped, bool has_bias, float bias) {
    if (!any(clamped.xy)) {
        if (projective) {
            return has_bias ? textureProj(s, tc, bias) : textureProj(s, tc);
        }
        return has_bias ? texture(s, tc.xy, bias) : texture(s, tc.xy);
    }
    vec2 given = projective ? tc.xy / tc.w : tc.xy;
    vec2 c = lookup_coords(tc, projective, clamped);
    float k = has_bias ? exp2(bias) : 1.0;
    return textureGrad(s, c, dFdx(given) * k, dFdy(given) * k);
}

// A cube map's texel (section 3.8.6): (s, t, r) as the direction, divided by q
// where projective as Mesa divides it.
vec4 sample_unit(samplerCube s, vec4 tc, bool projective, bvec3 clamped, bool has_bias, float bias) {
    // (GL_CLAMP wraps the face coordinates, which lie in [0, 1]: the direction is
    // not clamped; GL_CLAMP_TO_BORDER under a linear filter does the rest)
    vec3 c = projective ? tc.xyz / tc.w : tc.xyz;
    return has_bias ? texture(s, c, bias) : texture(s, c);
}

// A combiner argument (tables 3.24-3.27): its source (SOURCE_TEXTURE0 + i: unit
// i's texel, (0, 0, 0, 0) for a unit without a texture, as Mesa gives it;
// SOURCE_CONSTANT, SOURCE_PRIMARY_COLOR, SOURCE_PREVIOUS) and operand.
vec4 combine_source(int source, vec4 texel[MAX_TEXTURE_UNITS], vec4 constant, vec4 primary,
                    vec4 previous) {
    if (source == SOURCE_CONSTANT) {
        return constant;
    } else if (source == SOURCE_PRIMARY_COLOR) {
        return primary;
    } else if (source == SOURCE_PREVIOUS) {
        return previous;
    }
    return texel[source];
}

vec3 rgb_operand(vec4 c, int operand) {
    if (operand == OPERAND_ONE_MINUS_SRC_COLOR) {
        return 1.0 - c.rgb;
    } else if (operand == OPERAND_SRC_ALPHA) {
        return vec3(c.a);
    } else if (operand == OPERAND_ONE_MINUS_SRC_ALPHA) {
        return vec3(1.0 - c.a);
    }
    return c.rgb;
}

float alpha_operand(vec4 c, int operand) {
    return operand == OPERAND_ONE_MINUS_SRC_ALPHA ? 1.0 - c.a : c.a;
}

// The combiner functions (table 3.24 for RGB, 3.25 for alpha); the dot products
// as Mesa forms them, dot(2 a0 - 1, 2 a1 - 1).
vec3 combine_rgb(int function, vec3 a0, vec3 a1, vec3 a2) {
    if (function == COMBINE_REPLACE) {
        return a0;
    } else if (function == COMBINE_MODULATE) {
        return a0 * a1;
    } else if (function == COMBINE_ADD) {
        return a0 + a1;
    } else if (function == COMBINE_ADD_SIGNED) {
        return a0 + a1 - 0.5;
    } else if (function == COMBINE_INTERPOLATE) {
        return a0 * a2 + a1 * (1.0 - a2);
    } else if (function == COMBINE_SUBTRACT) {
        return a0 - a1;
    }
    return vec3(dot(a0 * 2.0 - 1.0, a1 * 2.0 - 1.0));  // DOT3_RGB, DOT3_RGBA
}

float combine_alpha(int function, float a0, float a1, float a2) {
    if (function == COMBINE_REPLACE) {
        return a0;
    } else if (function == COMBINE_MODULATE) {
        return a0 * a1;
    } else if (function == COMBINE_ADD) {
        return a0 + a1;
    } else if (function == COMBINE_ADD_SIGNED) {
        return a0 + a1 - 0.5;
    } else if (function == COMBINE_INTERPOLATE) {
        return a0 * a2 + a1 * (1.0 - a2);
    }
    return a0 - a1;  // SUBTRACT
}

// One unit's texture environment: its result, scaled by GL_RGB_SCALE and
// GL_ALPHA_SCALE and clamped to [0, 1]. DOT3_RGBA puts the dot product in alpha
// too, and the alpha function is not used (section 3.8.13).
vec4 texture_env(vec4 texel[MAX_TEXTURE_UNITS], vec4 constant, vec4 primary, vec4 previous,
                 int rgb_function, ivec3 rgb_source, ivec3 rgb_operand_of,
                 int alpha_function, ivec3 alpha_source, ivec3 alpha_operand_of, vec2 scale) {
    vec3 a0 = rgb_operand(combine_source(rgb_source.x, texel, constant, primary, previous),
                          rgb_operand_of.x);
    vec3 a1 = rgb_operand(combine_source(rgb_source.y, texel, constant, primary, previous),
                          rgb_operand_of.y);
    vec3 a2 = rgb_operand(combine_source(rgb_source.z, texel, constant, primary, previous),
                          rgb_operand_of.z);
    vec3 rgb = combine_rgb(rgb_function, a0, a1, a2);
    float alpha;
    if (rgb_function == COMBINE_DOT3_RGBA) {
        alpha = rgb.r;
    } else {
        float b0 = alpha_operand(
            combine_source(alpha_source.x, texel, constant, primary, previous), alpha_operand_of.x);
        float b1 = alpha_operand(
            combine_source(alpha_source.y, texel, constant, primary, previous), alpha_operand_of.y);
        float b2 = alpha_operand(
            combine_source(alpha_source.z, texel, constant, primary, previous), alpha_operand_of.z);
        alpha = combine_alpha(alpha_function, b0, b1, b2);
    }
    return clamp(vec4(rgb * scale.x, alpha * scale.y), 0.0, 1.0);
}
