// The lookup-table method (solutions/scattering_lut.glsl, mu uniform in the table) with the
// view segment split at the planet's shadow (shadow_split.glsl).
#include "scattering_lut.glsl"
#define OPTICAL_DEPTH_TO_TOP(p, dir) optical_depth_lut(p, dir)
#include "split_table_sum.glsl"
