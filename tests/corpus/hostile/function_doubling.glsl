// Forty helpers, each calling the one before twice: the compiler inlines every call, 2^40 copies.
float doubled_0(float x) { return x; }
float doubled_1(float x) { return doubled_0(x) + doubled_0(0.5 * x); }
float doubled_2(float x) { return doubled_1(x) + doubled_1(0.5 * x); }
float doubled_3(float x) { return doubled_2(x) + doubled_2(0.5 * x); }
float doubled_4(float x) { return doubled_3(x) + doubled_3(0.5 * x); }
float doubled_5(float x) { return doubled_4(x) + doubled_4(0.5 * x); }
float doubled_6(float x) { return doubled_5(x) + doubled_5(0.5 * x); }
float doubled_7(float x) { return doubled_6(x) + doubled_6(0.5 * x); }
float doubled_8(float x) { return doubled_7(x) + doubled_7(0.5 * x); }
float doubled_9(float x) { return doubled_8(x) + doubled_8(0.5 * x); }
float doubled_10(float x) { return doubled_9(x) + doubled_9(0.5 * x); }
float doubled_11(float x) { return doubled_10(x) + doubled_10(0.5 * x); }
float doubled_12(float x) { return doubled_11(x) + doubled_11(0.5 * x); }
float doubled_13(float x) { return doubled_12(x) + doubled_12(0.5 * x); }
float doubled_14(float x) { return doubled_13(x) + doubled_13(0.5 * x); }
float doubled_15(float x) { return doubled_14(x) + doubled_14(0.5 * x); }
float doubled_16(float x) { return doubled_15(x) + doubled_15(0.5 * x); }
float doubled_17(float x) { return doubled_16(x) + doubled_16(0.5 * x); }
float doubled_18(float x) { return doubled_17(x) + doubled_17(0.5 * x); }
float doubled_19(float x) { return doubled_18(x) + doubled_18(0.5 * x); }
float doubled_20(float x) { return doubled_19(x) + doubled_19(0.5 * x); }
float doubled_21(float x) { return doubled_20(x) + doubled_20(0.5 * x); }
float doubled_22(float x) { return doubled_21(x) + doubled_21(0.5 * x); }
float doubled_23(float x) { return doubled_22(x) + doubled_22(0.5 * x); }
float doubled_24(float x) { return doubled_23(x) + doubled_23(0.5 * x); }
float doubled_25(float x) { return doubled_24(x) + doubled_24(0.5 * x); }
float doubled_26(float x) { return doubled_25(x) + doubled_25(0.5 * x); }
float doubled_27(float x) { return doubled_26(x) + doubled_26(0.5 * x); }
float doubled_28(float x) { return doubled_27(x) + doubled_27(0.5 * x); }
float doubled_29(float x) { return doubled_28(x) + doubled_28(0.5 * x); }
float doubled_30(float x) { return doubled_29(x) + doubled_29(0.5 * x); }
float doubled_31(float x) { return doubled_30(x) + doubled_30(0.5 * x); }
float doubled_32(float x) { return doubled_31(x) + doubled_31(0.5 * x); }
float doubled_33(float x) { return doubled_32(x) + doubled_32(0.5 * x); }
float doubled_34(float x) { return doubled_33(x) + doubled_33(0.5 * x); }
float doubled_35(float x) { return doubled_34(x) + doubled_34(0.5 * x); }
float doubled_36(float x) { return doubled_35(x) + doubled_35(0.5 * x); }
float doubled_37(float x) { return doubled_36(x) + doubled_36(0.5 * x); }
float doubled_38(float x) { return doubled_37(x) + doubled_37(0.5 * x); }
float doubled_39(float x) { return doubled_38(x) + doubled_38(0.5 * x); }
float doubled_40(float x) { return doubled_39(x) + doubled_39(0.5 * x); }

vec3 camera_ray(vec2 pixel, vec2 resolution, vec3 forward, vec3 up, float fov_y) {
    vec2 ndc = 2.0 * pixel / resolution - 1.0;
    float tan_half_fov = tan(radians(fov_y) * 0.5);
    float aspect = resolution.x / resolution.y + 0.0 * doubled_40(pixel.x);
    vec3 right = normalize(cross(forward, up));
    vec3 true_up = cross(right, forward);
    return normalize(forward + ndc.x * aspect * tan_half_fov * right + ndc.y * tan_half_fov * true_up);
}
