#version 330 core
// The demo window's display pass: HDR radiance to the 8-bit levels of the screen, with the
// heads-up display blended on top.
//
// The same mappings as framework/image.py, so a screenshot of the window (HUD off) equals
// `atmos render` of the same view (to one level, float32 here against float64 there), for the
// exposed radiance x = exposure * max(I, 0):
//   0 oneil   1 - exp(-x) per channel, sent to the screen as it is (O'Neil's demo)
//   1 hue     m = max(x.r, x.g, x.b), c = x (1 - exp(-m)) / m (the brightest channel on O'Neil's
//             curve, the hue kept), then c + (1 - c) max(0, 1 - W / m) with the white point
//             W = WHITE_POINT (a define: image.WHITE_POINT), sent to the screen as it is (the
//             default)
//   2 filmic  ACES fit x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), then sRGB
//   3 srgb    1 - exp(-x), then sRGB (12.92 v for v <= 0.0031308, else 1.055 v^(1/2.4) - 0.055)
// The program is compiled for one view (the define MODE) and one tone map (TONE_MAP 0 oneil,
// 1 hue, 2 filmic, 3 srgb, the order of image.TONE_MAPS): llvmpipe runs every branch of a
// pixel block, and a texture fetch of the
// screen's size costs milliseconds, so a view reads only the textures it shows.
// MODE 0 shows u_left; 1 splits the screen at column u_split (left: u_left, right: u_right,
// with a one-pixel divider on column u_split); 2 shows the heat map of the relative difference
// |left - right| / max(|right|, 1e-3) (framework/metrics.py), the largest of the three
// channels, on a logarithmic colour scale: black 1e-4 or less, blue 1e-3, green 1e-2,
// yellow 1e-1, red 1 or more; NaN or Inf in the left image shows white.
// The radiance textures are the screen's size. At full resolution (u_scale 1) texel (x, y) is
// the pixel (x, y); while the view moves the images are rendered u_scale times smaller into the
// textures' lower-left corner, and pixel (x, y) shows texel (x, y) / scale.
// MODE 3 is the heads-up display pass: u_hud, an RGBA image the screen's size (row 0 at the
// bottom), drawn with blending (source alpha, one minus source alpha) over the picture, and
// only over the rectangles where the HUD has something (a scissor box each), so the rest of
// the screen costs nothing.

uniform sampler2D u_left;       // HDR radiance of the left (or only) image
uniform sampler2D u_right;      // HDR radiance of the right image, the difference's reference
uniform sampler2D u_hud;        // the heads-up display, 8-bit RGBA
uniform int u_split;            // first pixel column of the right half
uniform float u_exposure;       // x = exposure * I
uniform float u_texels_per_pixel;   // 1 / scale, the rendered texels per pixel along an axis

layout(location = 0) out vec4 color_out;

const float RADIANCE_FLOOR = 1e-3;       // metrics.RADIANCE_FLOOR
const float HEAT_LOG10_MIN = -4.0;       // black at a relative difference of 1e-4
const float HEAT_LOG10_MAX = 0.0;        // red at 1 (100 %)

// O'Neil's HDR mapping, in [0, 1), linear light.
vec3 exponential(vec3 x) {
    return 1.0 - exp(-x);
}

// The hue-keeping mapping, in [0, 1): the brightest channel m follows O'Neil's curve, the
// others keep their ratio to it; the fraction of m beyond WHITE_POINT blends towards white.
vec3 hue_preserving(vec3 x) {
    float m = max(x.r, max(x.g, x.b));
    float brightest = max(m, 1e-30);
    vec3 colour = x * ((1.0 - exp(-brightest)) / brightest);
    float white = max(0.0, 1.0 - WHITE_POINT / brightest);
    return colour + (1.0 - colour) * white;
}

// Narkowicz's fit of the ACES filmic curve, linear light in [0, 1].
vec3 filmic(vec3 x) {
    return clamp(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

// The sRGB transfer function (IEC 61966-2-1); mix() with a bvec selects, so pow's value at 0
// is never used.
vec3 srgb_encode(vec3 linear) {
    linear = clamp(linear, 0.0, 1.0);
    vec3 low = 12.92 * linear;
    vec3 high = 1.055 * pow(linear, vec3(1.0 / 2.4)) - 0.055;
    return mix(low, high, greaterThan(linear, vec3(0.0031308)));
}

// The value sent to the screen for a radiance, by the chosen mapping.
vec3 display_value(vec3 radiance) {
    vec3 x = u_exposure * max(radiance, vec3(0.0));
#if TONE_MAP == 1
    return hue_preserving(x);
#elif TONE_MAP == 2
    return srgb_encode(filmic(x));
#elif TONE_MAP == 3
    return srgb_encode(exponential(x));
#else
    return exponential(x);
#endif
}

// Largest per-channel |a - b| / max(|b|, floor); a non-finite `a` counts as huge.
float relative_difference(vec3 a, vec3 b) {
    if (any(isnan(a)) || any(isinf(a))) {
        return 1e30;
    }
    vec3 error = abs(a - b) / max(abs(b), vec3(RADIANCE_FLOOR));
    return max(error.r, max(error.g, error.b));
}

// The heat map's colour (sRGB-encoded display values) for a relative difference.
vec3 heat_color(float difference) {
    if (difference >= 1e29) {
        return vec3(1.0);
    }
    float t = clamp((log(max(difference, 1e-30)) / log(10.0) - HEAT_LOG10_MIN)
                    / (HEAT_LOG10_MAX - HEAT_LOG10_MIN), 0.0, 1.0) * 4.0;
    const vec3 stops[5] = vec3[5](vec3(0.0), vec3(0.1, 0.2, 1.0), vec3(0.0, 0.8, 0.2),
                                  vec3(1.0, 0.9, 0.0), vec3(1.0, 0.0, 0.0));
    int i = min(int(t), 3);
    return mix(stops[i], stops[i + 1], t - float(i));
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
#if MODE == 3
    color_out = texelFetch(u_hud, pixel, 0);
#else
    // The float product is exact for the powers of two u_scale takes; an integer division
    // would run one pixel at a time on llvmpipe.
    ivec2 texel = ivec2((vec2(pixel) + 0.5) * u_texels_per_pixel);
#if MODE == 2
    vec3 color = heat_color(relative_difference(texelFetch(u_left, texel, 0).rgb,
                                                texelFetch(u_right, texel, 0).rgb));
#elif MODE == 1
    vec3 color = pixel.x == u_split ? vec3(0.5)
               : display_value(pixel.x > u_split ? texelFetch(u_right, texel, 0).rgb
                                                 : texelFetch(u_left, texel, 0).rgb);
#else
    vec3 color = display_value(texelFetch(u_left, texel, 0).rgb);
#endif
    color_out = vec4(color, 1.0);
#endif
}
