// The post filter's one triangle over the whole viewport (output.antialias =
// "post"): vertices 0, 1, 2 at (-1, -1), (3, -1), (-1, 3), no attributes, at
// the depth u_post_z (normalized device z) the pass tests against its mask.

uniform float u_post_z;

void main() {
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    gl_Position = vec4(p * 2.0 - 1.0, u_post_z, 1.0);
}
