//! The planning model of eq. (2): a discrete-time double integrator on q = [x, y, z, θ].

/// eq. (2): one step of the planner's double integrator,
///
/// ```text
/// q(t + dt)  = q(t) + q'(t) dt + ½ u(t) dt² + ν
/// q'(t + dt) = q'(t) + u(t) dt + ω
/// ```
///
/// with `ν` (`position_noise`) and `ω` (`rate_noise`) the white-noise samples of this step
/// (zero for the noise-free model). Returns the new `(q, q')`; θ is not wrapped here.
pub fn planning_model_step(
    q: &[f64; 4],
    q_rate: &[f64; 4],
    u: &[f64; 4],
    dt: f64,
    position_noise: &[f64; 4],
    rate_noise: &[f64; 4],
) -> ([f64; 4], [f64; 4]) {
    let mut next_q = [0.0; 4];
    let mut next_rate = [0.0; 4];
    for i in 0..4 {
        next_q[i] = q[i] + q_rate[i] * dt + 0.5 * u[i] * dt * dt + position_noise[i];
        next_rate[i] = q_rate[i] + u[i] * dt + rate_noise[i];
    }
    (next_q, next_rate)
}
