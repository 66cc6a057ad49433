// Resolving a multisampled frame (glsl_fixedfunc/resolve.py), one pass for color
// and depth: each pixel's color is the mean of its RESOLVE_SAMPLES samples,
// summed in sample order and scaled by 1 / RESOLVE_SAMPLES, and its depth is
// sample 0's, which is what glBlitFramebuffer gives on llvmpipe (bit for bit:
// tests/test_resolve.py), in one pass instead of a blit each.
// RESOLVE_SAMPLES is the number of samples the texture really has, which an
// implementation may make larger than the number asked for: resolve.py learns
// it once from RESOLVE_PROBE, which writes textureSamples() as a color.
// RESOLVE_INSTANCE resolves the integer target of output.instance: each pixel
// takes sample 0's index, as its depth is sample 0's (an index is never
// averaged); RESOLVE_NORMAL the float target of output.normal, sample 0's
// normal likewise (a mean of two surfaces' normals is neither's).

#ifdef RESOLVE_PROBE

uniform sampler2DMS u_resolve_color;
out vec4 frag_color;

void main() {
    frag_color = vec4(float(textureSamples(u_resolve_color)) / 255.0);
}

#elif defined(RESOLVE_INSTANCE)

uniform usampler2DMS u_resolve_instance;
out uint frag_instance;

void main() {
    frag_instance = texelFetch(u_resolve_instance, ivec2(gl_FragCoord.xy), 0).r;
}

#elif defined(RESOLVE_NORMAL)

uniform sampler2DMS u_resolve_normal;
out vec4 frag_normal;

void main() {
    frag_normal = texelFetch(u_resolve_normal, ivec2(gl_FragCoord.xy), 0);
}

#else

uniform sampler2DMS u_resolve_color;
uniform sampler2DMS u_resolve_depth;
out vec4 frag_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 sum = texelFetch(u_resolve_color, p, 0);
    for (int i = 1; i < RESOLVE_SAMPLES; ++i) {
        sum += texelFetch(u_resolve_color, p, i);
    }
    frag_color = sum * (1.0 / float(RESOLVE_SAMPLES));
    gl_FragDepth = texelFetch(u_resolve_depth, p, 0).r;
}

#endif
