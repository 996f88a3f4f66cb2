// One triangle that covers the viewport, drawn from three vertices and no buffer: the clip-space
// corner of vertex gl_VertexID. Included by the vertex stage of every full-screen pass.
vec2 fullscreen_corner() {
    return vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
}
