// The sky-view table as the framework binds it (framework/skyview.py): J at texture
// coordinates, the texture's linear interpolation between texel centres.
uniform sampler2D u_skyview_table;

// The fourth channel of what skyview_table_value() read last: the optical depth from the
// camera to where the texel's ray ends (skyview_build.frag), the pixel's transmittance
// without reading again (skyview_scattering.glsl).
float skyview_depth_read = 0.0;

vec3 skyview_table_value(vec2 coordinates) {
    vec4 texel = texture(u_skyview_table, coordinates);
    skyview_depth_read = texel.a;
    return texel.rgb;
}
