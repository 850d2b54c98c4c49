#version 330
// One textured triangle: the rasteriser's perspective-free interpolation of v_uv is the
// per-triangle affine map of the paper's Eq. 2-4, with no holes.
uniform sampler2D u_tex;
in vec2 v_uv;
in float v_alpha;
out vec4 f_color;

void main() {
    vec4 c = texture(u_tex, v_uv);
    f_color = vec4(c.rgb, c.a * v_alpha);
}
