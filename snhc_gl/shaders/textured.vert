#version 330
// Photo pixels (x right, y down) -> clip space. Image row 0 lands on the framebuffer's
// bottom row, so glReadPixels returns rows top-down with no flip.
uniform vec4 u_place;    // scale.xy, offset.xy: photo pixels -> output pixels
uniform vec2 u_out_size; // output width, height in pixels
in vec2 in_pos;
in vec2 in_uv;
out vec2 v_uv;

void main() {
    vec2 px = in_pos * u_place.xy + u_place.zw;
    gl_Position = vec4(px / u_out_size * 2.0 - 1.0, 0.0, 1.0);
    v_uv = in_uv;
}
