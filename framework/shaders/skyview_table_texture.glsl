// The sky-view table as the framework binds it (framework/skyview.py): J at texture
// coordinates, the texture's linear interpolation between texel centres.
uniform sampler2D u_skyview_table;

vec3 skyview_table_value(vec2 coordinates) {
    return texture(u_skyview_table, coordinates).rgb;
}
