// The vertex stage of every full-screen pass: one triangle that covers the viewport, drawn from
// three vertices and no buffer (the clip-space corner of vertex gl_VertexID), with the texture
// coordinate of each corner for the passes that sample a target.
out vec2 uv;
void main() {
    vec2 corner = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    uv = corner * 0.5 + 0.5;
    gl_Position = vec4(corner, 0.0, 1.0);
}
