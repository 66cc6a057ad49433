// Vertex stage of every variant. Flat and Gouraud shading light here, once per
// vertex; Phong shading passes the eye-space position and normal on.

// attribute locations: glsl_fixedfunc/shaders.py (ATTRIBUTES)
layout(location = IN_POSITION_LOCATION) in vec3 in_position;
layout(location = IN_NORMAL_LOCATION) in vec3 in_normal;
#ifdef VERTEX_COLOR
// the current color at this vertex (glColorPointer)
layout(location = IN_COLOR_LOCATION) in vec4 in_color;
#define CURRENT_COLOR in_color
#else
#define CURRENT_COLOR u_color
#endif
#ifdef TEXTURE
// glTexCoordPointer, one attribute per set of texture coordinates the units read
#define DECLARE_UV_SET(attribute, where) layout(location = where) in vec2 attribute;
FOR_EACH_UV_SET(DECLARE_UV_SET)
#endif
#ifdef EDGE_FLAGS
// glEdgeFlagPointer (section 2.6.2): which corner of its triangle the vertex is,
// and the edge flags of the triangle's three corners (geometry.VertexArrays)
layout(location = IN_EDGE_CORNER_LOCATION) in vec3 in_edge_corner;
layout(location = IN_EDGE_FLAGS_LOCATION) in vec3 in_edge_flags;
#endif

// Points (DRAW_POINTS: GL_POINTS, or polygons in point mode; section 3.3.1).
uniform float u_point_size;    // gl_PointSize: the sprite's side in pixels
uniform float u_point_square;  // the square's side, a whole number; 0: the sprite alone
uniform vec4 u_viewport;       // glViewport's x, y, width and height

// The pixels of a point that is not a sprite (GL 2.1 section 3.3.1), placed as
// Mesa places them (llvmpipe's lp_setup_point.c): the window position snapped to
// the rasterizer's grid, then a square of u_point_square pixels around the pixel
// that holds it (odd sizes) or around the pixel corner nearest to it (even
// sizes). The centers of its first and last pixel, in window coordinates (x0, y0,
// x1, y1). A sprite one pixel larger (gl_PointSize) covers the square wherever the
// snapping puts it; the fragment stage keeps the square's pixels alone, so that
// which points are clipped stays decided by the vertex, as GL decides it. Where
// u_point_square is 0 (a multisampled framebuffer: Mesa draws a point there as a
// square of its exact size centered on it, which a sprite is) nothing is cut.
vec4 point_square(vec4 clip) {
    if (u_point_square == 0.0) {
        return vec4(-1.0e30, -1.0e30, 1.0e30, 1.0e30);
    }
    vec2 half_size = 0.5 * u_viewport.zw;
    vec2 window = clip.xy / clip.w * half_size + (u_viewport.xy + half_size);
    vec2 snapped = roundEven(window * SUBPIXEL_STEPS) / SUBPIXEL_STEPS;
    float n = u_point_square;
    vec2 first = floor(mod(n, 2.0) == 1.0 ? snapped : snapped + 0.5) - floor(0.5 * n);
    return vec4(first + 0.5, first + (n - 0.5));
}

// User clip planes (OpenGL 2.1 section 2.12): the vertex's distance to enabled
// plane i, from its clip coordinates and the plane carried into clip space
// (blocks.glsl), as Mesa's fixed-function pipeline forms it; the primitive is
// clipped to where it is >= 0.
#define WRITE_CLIP_DISTANCE(i) CLIP_DISTANCE(i) = dot(u_clip_plane[i], gl_Position);

// A texture unit's coordinates (OpenGL 2.1 section 2.11.4): (s, t) as given
// with r = 0 and q = 1 (GL's current texture coordinate), each coordinate whose
// texgen mode is not TEXGEN_NONE generated instead, then the unit's texture
// matrix (section 2.11.2). `position` is the vertex in object coordinates, `eye`
// in eye coordinates, `n` the eye-space normal as the normalize mode leaves it
// (as for lighting, and as Mesa generates with it).
vec4 texture_coords(int unit, vec2 uv, ivec4 gen, bool has_matrix, vec4 position, vec4 eye,
                    vec3 n) {
    vec4 tc = vec4(uv, 0.0, 1.0);
    // sphere and reflection mapping: r = u - 2 n (n . u), u the unit vector to the vertex
    vec3 u = normalize(eye.xyz);
    vec3 r = u - 2.0 * n * dot(n, u);
    float m = 2.0 * sqrt(r.x * r.x + r.y * r.y + (r.z + 1.0) * (r.z + 1.0));
    for (int c = 0; c < TEXTURE_COORDS; ++c) {
        if (gen[c] == TEXGEN_OBJECT_LINEAR) {
            tc[c] = dot(u_unit[unit].object_plane[c], position);
        } else if (gen[c] == TEXGEN_EYE_LINEAR) {
            tc[c] = dot(u_unit[unit].eye_plane[c], eye);
        } else if (gen[c] == TEXGEN_SPHERE_MAP) {
            tc[c] = r[c] / m + 0.5;  // s and t alone
        } else if (gen[c] == TEXGEN_NORMAL_MAP) {
            tc[c] = n[c];
        } else if (gen[c] == TEXGEN_REFLECTION_MAP) {
            tc[c] = r[c];
        }
    }
    return has_matrix ? u_unit[unit].matrix * tc : tc;
}

#define WRITE_TEXCOORD(unit, varying, uv, gen_s, gen_t, gen_r, gen_q, has_matrix) varying = texture_coords(unit, uv, ivec4(gen_s, gen_t, gen_r, gen_q), has_matrix, p, eye, eye_normal(in_normal));

void main() {
    vec4 p = vec4(in_position, 1.0);
    gl_Position = u_mvp * p;
    if (DRAW_POINTS) {
        gl_PointSize = u_point_size;
        v_point_square = point_square(gl_Position);
    }
#ifdef EDGE_FLAGS
    v_edge_corner = in_edge_corner;
    v_edge_flags = in_edge_flags;
#endif
#ifdef VERTEX_COLOR
    v_color = in_color;  // read where the object is unlit or lit per fragment
#endif
#ifdef NORMAL_OUTPUT
    v_out_normal = eye_normal(in_normal);  // lit or not
#endif
    vec4 eye = u_modelview * p;
#ifdef TEXTURE
    FOR_EACH_TEXCOORD(WRITE_TEXCOORD)
#endif
    FOR_EACH_CLIP_PLANE(WRITE_CLIP_DISTANCE)
    if (FOG_MODE != FOG_NONE) {
        v_fog_coord = abs(eye.z);  // Mesa's default fog coordinate, |z_eye|
    }
    if (LIGHTING_ON) {
        vec3 n = eye_normal(in_normal);
#if SHADING == SHADING_PHONG
        v_eye_position = eye.xyz;
        v_normal = n;
        if (NORMALIZE_MODE != NORMALIZE_NORMALIZE) {
            v_normal_length = length(n);
        }
#else
        vec4 primary;
        vec4 secondary;
        shade(n, eye.xyz, FACE_FRONT, u_front, CURRENT_COLOR, primary, secondary);
        // Colors are clamped to [0, 1] per vertex (section 2.14.6).
        v_front_primary = clamp(primary, 0.0, 1.0);
        v_front_secondary = clamp(secondary, 0.0, 1.0);
        if (HAS_TWO_SIDE) {
            // Back faces: the back material with the normal negated (section 2.14.1).
            shade(-n, eye.xyz, FACE_BACK, u_back, CURRENT_COLOR, primary, secondary);
            v_back_primary = clamp(primary, 0.0, 1.0);
            v_back_secondary = clamp(secondary, 0.0, 1.0);
        }
#endif
    }
}
