// A sky-view table of known values, for the grader's probes of the lookup (bonus assignment C):
// J(u, v) smooth in each half of the table and different on the two sides of the horizon
// (v = 0.5), as framework/grading/bonus_probes/skyview.py computes it in float64.
vec3 skyview_table_value(vec2 coordinates) {
    float u = coordinates.x;
    float v = coordinates.y;
    float ground = v < 0.5 ? 1.0 : 0.0;
    return vec3(1.0 + 2.0 * u + 6.0 * v, 3.0 - 2.0 * v + u * v, 1.0 + 4.0 * ground + 3.0 * u * u);
}
