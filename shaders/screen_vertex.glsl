// One triangle over the whole viewport, for the passes that work on a drawn
// image (glsl_fixedfunc/resolve.py, glsl_fixedfunc/postfilter.py): vertices
// 0, 1, 2 at (-1, -1), (3, -1), (-1, 3), no attributes, at the depth u_screen_z
// (normalized device z).

uniform float u_screen_z;

void main() {
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    gl_Position = vec4(p * 2.0 - 1.0, u_screen_z, 1.0);
}
