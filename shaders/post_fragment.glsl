// The screen-space anti-aliasing filter of output.antialias = "post", run once
// per pixel after the scene is drawn, single-sampled. It is no part of
// fixed-function OpenGL: it stands in for multisampling where multisampling is
// too slow (docs/bench/limits.md gives its cost and its error against 4x MSAA).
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

uniform sampler2D u_post_color;  // the drawn image: GL_LINEAR, clamped to the edge
uniform sampler2D u_post_depth;  // its depth buffer, no comparison, GL_NEAREST
out vec4 frag_color;

float depth_at(ivec2 p, ivec2 last) {
    return texelFetch(u_post_depth, clamp(p, ivec2(0), last), 0).r;
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 last = textureSize(u_post_depth, 0) - 1;
    vec4 color = texelFetch(u_post_color, p, 0);
    float d = depth_at(p, last);
    float north = depth_at(p + ivec2(0, 1), last);
    float south = depth_at(p - ivec2(0, 1), last);
    float east = depth_at(p + ivec2(1, 0), last);
    float west = depth_at(p - ivec2(1, 0), last);

    vec2 gradient = vec2(east - west, north - south);
    float slope = max(abs(gradient.x), abs(gradient.y));
    float bend = max(abs(north + south - 2.0 * d), abs(east + west - 2.0 * d));
    bool edge = bend > POST_EDGE_SLOPE * slope + POST_EDGE_MIN;

    vec2 texel = 1.0 / vec2(last + 1);
    float g2 = dot(gradient, gradient);
    vec2 tangent = g2 > 0.0 ? vec2(-gradient.y, gradient.x) * inversesqrt(g2) : vec2(0.0);
    vec2 center = (vec2(p) + 0.5) * texel;
    vec4 sum = color;
    for (int k = 1; k <= POST_TAPS; ++k) {
        vec2 step = tangent * (float(k) * texel);
        sum += texture(u_post_color, center + step) + texture(u_post_color, center - step);
    }
    frag_color = edge ? sum * (1.0 / float(2 * POST_TAPS + 1)) : color;
}
