// The lookup-table method with the horizon-aware table (optical_depth_horizon_table.glsl)
// and the view segment split at the planet's shadow (shadow_split.glsl).
#include "atmosphere.glsl"
#include "optical_depth_horizon_table.glsl"
#define OPTICAL_DEPTH_TO_TOP(p, dir) optical_depth_horizon(p, dir)
#include "split_table_sum.glsl"
