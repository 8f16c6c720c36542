// The sky-view table as the framework binds it (framework/skyview.py): J at texture
// coordinates, the texture's linear interpolation between texel centres.
uniform sampler2D u_skyview_table;

vec3 skyview_table_value(vec2 coordinates) {
    return texture(u_skyview_table, coordinates).rgb;
}

// J (rgb) and the optical depth D from the camera to where the ray ends (a), in one read.
vec4 skyview_table_read(vec2 coordinates) {
    return texture(u_skyview_table, coordinates);
}
