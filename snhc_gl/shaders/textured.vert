#version 330
// Photo pixels (x right, y down) -> clip space. Image row 0 lands on the framebuffer's
// bottom row, so glReadPixels returns rows top-down with no flip.
uniform vec4 u_place;    // scale.xy, offset.xy: input pixels -> output pixels
uniform vec2 u_out_size; // output width, height in pixels
in vec2 in_pos;
in vec2 in_uv;
in float in_alpha;       // 1, or 0 at the outer ring when the head is matted into a scene
out vec2 v_uv;
out float v_alpha;

void main() {
    vec2 px = in_pos * u_place.xy + u_place.zw;
    gl_Position = vec4(px / u_out_size * 2.0 - 1.0, 0.0, 1.0);
    v_uv = in_uv;
    v_alpha = in_alpha;
}
