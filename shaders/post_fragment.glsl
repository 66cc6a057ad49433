// The screen-space anti-aliasing filter of output.antialias = "post", run after
// the scene is drawn, single-sampled. It is no part of fixed-function OpenGL:
// it stands in for multisampling where multisampling is too slow
// (docs/bench/limits.md gives its cost and its error against 4x MSAA).
//
// Which pixels: those on a geometric edge, a silhouette or an occlusion
// boundary, found in the depth buffer. Window depth is an affine function of
// x and y across any one plane (section 3.5.1), so across a pixel inside one
// surface its second difference is zero, up to the depth buffer's rounding and
// where two triangles of a surface meet at a crease; at an edge it jumps. A
// pixel is an edge where, along x or along y, the second difference exceeds
// POST_EDGE_SLOPE times the larger first difference plus POST_EDGE_MIN.
//
// What is done there: the color is averaged with POST_TAPS bilinear samples
// either side along the edge (1, 2, ... pixels away along the tangent, which
// is perpendicular to the depth gradient), so a staircase becomes a ramp that
// approximates the edge's coverage. Every other pixel keeps its color exactly,
// and the depth buffer is left as drawn.
//
// Two passes (glsl_fixedfunc/postfilter.py), because the rasterizer skips the
// fragment program only for blocks of pixels that fail the depth test:
// POST_PASS_MARK runs over every pixel and keeps (writes the mask's depth at)
// the edge pixels only; POST_PASS_BLEND runs where the mask was written.

uniform sampler2D u_post_depth;  // the drawn depth buffer, no comparison, GL_NEAREST

#ifdef GL_ARB_texture_gather
#define POST_GATHER 1
#endif

// The depth at p and its four neighbours (clamped to the image).
void depth_cross(ivec2 p, out float d, out float north, out float south, out float east,
                 out float west) {
    ivec2 last = textureSize(u_post_depth, 0) - 1;
#ifdef POST_GATHER
    // two 2x2 footprints: the corner above-right of p, and below-left of it
    vec2 size = vec2(last + 1);
    vec4 a = textureGather(u_post_depth, vec2(p + 1) / size);  // (p.x, p.y + 1), NE, E, p
    vec4 b = textureGather(u_post_depth, vec2(p) / size);      // W, p, S, SW
    d = a.w;
    north = a.x;
    east = a.z;
    west = b.x;
    south = b.z;
#else
    d = texelFetch(u_post_depth, p, 0).r;
    north = texelFetch(u_post_depth, min(p + ivec2(0, 1), last), 0).r;
    south = texelFetch(u_post_depth, max(p - ivec2(0, 1), ivec2(0)), 0).r;
    east = texelFetch(u_post_depth, min(p + ivec2(1, 0), last), 0).r;
    west = texelFetch(u_post_depth, max(p - ivec2(1, 0), ivec2(0)), 0).r;
#endif
}

#if POST_PASS == POST_PASS_MARK

void main() {
    float d, north, south, east, west;
    depth_cross(ivec2(gl_FragCoord.xy), d, north, south, east, west);
    float slope = max(abs(east - west), abs(north - south));
    float bend = max(abs(north + south - 2.0 * d), abs(east + west - 2.0 * d));
    if (!(bend > POST_EDGE_SLOPE * slope + POST_EDGE_MIN)) {
        discard;
    }
}

#else

uniform sampler2D u_post_color;  // the drawn image: GL_LINEAR, clamped to the edge
out vec4 frag_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    float d, north, south, east, west;
    depth_cross(p, d, north, south, east, west);
    vec2 gradient = vec2(east - west, north - south);
    float g2 = dot(gradient, gradient);
    vec2 tangent = g2 > 0.0 ? vec2(-gradient.y, gradient.x) * inversesqrt(g2) : vec2(0.0);
    vec2 texel = 1.0 / vec2(textureSize(u_post_color, 0));
    vec2 center = (vec2(p) + 0.5) * texel;
    vec4 sum = texelFetch(u_post_color, p, 0);
    for (int k = 1; k <= POST_TAPS; ++k) {
        vec2 step = tangent * (float(k) * texel);
        sum += texture(u_post_color, center + step) + texture(u_post_color, center - step);
    }
    frag_color = sum * (1.0 / float(2 * POST_TAPS + 1));
}

#endif
