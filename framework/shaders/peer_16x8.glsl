// The bench's peer: the widely used minimal sky shader's algorithm (16 x 8 ray march, no
// precomputation), written on this framework's model and units, with its geometry fixed.
// Bench only (framework/bench/peer.py renders it through render.frag); not a method a user picks.
//
//   Iv(lambda) = ESun sum_i beta(lambda) P(mu) rho(P_i) exp(-beta_e (D_view,i + D_sun,i)) ds
//
// with beta = 4 pi K (per unit of D, ds in units of T), P the phase functions normalised over the
// sphere (Rayleigh 3 / (16 pi) (1 + mu^2), Cornette-Shanks for Mie), mu = dot(view, sun).
// The peer's march, as it does it:
// - 16 equal steps over the view segment, one sample at each step's middle;
// - D_view,i is the running sum of rho ds over the steps so far, the current step included
//   (to the step's far end: its first-order error is most of the peer's); with
//   PEER_VIEW_DEPTH_AT_SAMPLE, half the current step (to the sample), the bench's second peer;
// - D_sun,i by 8 equal steps from P_i to the top of the atmosphere towards the sun, midpoints;
// - all sums in float, nothing tabulated.
// Its geometry fixed: render.frag ends the view segment at the ground (and adds the ground's
// light through the segment's transmittance), and a sample whose sun ray meets the planet
// (sun_blocked) gets no sunlight.

const int PEER_VIEW_STEPS = 16;
const int PEER_SUN_STEPS = 8;

// rho(h) = exp(-h / H0) at the point p.
float peer_density(vec3 p) {
    return exp(-altitude(p) / u_scale_height);
}

// D(p -> top of the atmosphere towards the sun) by PEER_SUN_STEPS equal midpoint steps, units of T.
float peer_optical_depth_to_sun(vec3 p, vec3 sun_dir) {
    float step_length = ray_sphere(p, sun_dir, u_atmosphere_radius).y / float(PEER_SUN_STEPS);
    float depth = 0.0;
    for (int j = 0; j < PEER_SUN_STEPS; ++j) {
        depth += peer_density(p + (float(j) + 0.5) * step_length * sun_dir);
    }
    return depth * step_length / atmosphere_thickness();
}

// Rayleigh's phase function normalised over the sphere, 1 / sr.
float peer_phase_rayleigh(float mu) {
    return 3.0 / (16.0 * PI) * (1.0 + mu * mu);
}

// Cornette-Shanks phase function normalised over the sphere, 1 / sr, for the forward
// asymmetry g (the framework's u_mie_g is O'Neil's, of the opposite sign).
float peer_phase_mie(float mu, float g) {
    float gg = g * g;
    return 3.0 / (8.0 * PI) * ((1.0 - gg) * (1.0 + mu * mu))
         / ((2.0 + gg) * pow(1.0 + gg - 2.0 * mu * g, 1.5));
}

// In-scattered radiance along eye + t dir, t_start <= t <= t_end; the segment's transmittance
// exp(-beta_e D_view) in view_transmittance.
vec3 in_scattering_peer(vec3 eye, vec3 dir, float t_start, float t_end, vec3 sun_dir,
                        out vec3 view_transmittance) {
    vec3 beta_rayleigh = 4.0 * PI * rayleigh_coefficient();
    float beta_mie = 4.0 * PI * mie_coefficient();
    vec3 beta_extinction = beta_rayleigh + vec3(beta_mie);
    float step_length = (t_end - t_start) / float(PEER_VIEW_STEPS);
    float ds = step_length / atmosphere_thickness();
    float view_depth = 0.0;
    vec3 sum = vec3(0.0);
    for (int i = 0; i < PEER_VIEW_STEPS; ++i) {
        vec3 p = eye + (t_start + (float(i) + 0.5) * step_length) * dir;
        float depth_step = peer_density(p) * ds;
        view_depth += depth_step;
        if (sun_blocked(p, sun_dir)) {
            continue;
        }
#ifdef PEER_VIEW_DEPTH_AT_SAMPLE
        float depth = view_depth - 0.5 * depth_step + peer_optical_depth_to_sun(p, sun_dir);
#else
        float depth = view_depth + peer_optical_depth_to_sun(p, sun_dir);
#endif
        sum += depth_step * exp(-beta_extinction * depth);
    }
    view_transmittance = exp(-beta_extinction * view_depth);
    float mu = dot(dir, sun_dir);
    vec3 scattering = beta_rayleigh * peer_phase_rayleigh(mu)
                    + beta_mie * peer_phase_mie(mu, -u_mie_g);
    return u_sun_intensity * scattering * sum;
}

#define IN_SCATTERING(eye, dir, t0, t1, view_t) in_scattering_peer(eye, dir, t0, t1, u_sun_dir, view_t)
#define OPTICAL_DEPTH_TO_SUN(p) peer_optical_depth_to_sun(p, u_sun_dir)
