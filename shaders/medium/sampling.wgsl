// The samples integrators draw from a medium, as src/medium/sampling.rs:
// free-flight optical depths (`exponential`) and the choice between a real and a
// null collision (`real_collision_probability`). Directions are sampled by the
// phase function (medium/phase.wgsl `sample_henyey_greenstein`).
//
// How it works: a free flight through a medium of sampling density sigma_bar has
// optical depth tau = sigma_bar * t distributed as exp(-tau); inverting its CDF
// 1 - exp(-tau) gives tau = -ln(1 - u). At a tentative collision against
// sigma_bar the collision is real with probability mean_c sigma_t(c) / sigma_bar.

// An optical depth with density exp(-tau), from u in [0, 1).
fn exponential(u: f32) -> f32 {
    return -log(1.0 - u);
}

// The probability that a tentative collision against `sigma_bar` is real, where
// the medium's mean extinction over the channels is `mean_sigma_t`; at most 1.
fn real_collision_probability(mean_sigma_t: f32, sigma_bar: f32) -> f32 {
    return min(mean_sigma_t / sigma_bar, 1.0);
}
