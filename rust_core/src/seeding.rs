//! The one generator of an episode, keyed by (seed, env index): the world's, the batch's and
//! scenario validation's draws all come from it, so it sits below them all.
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The one generator of an episode: ChaCha8 keyed by `seed` (expanded to 256 bits by
/// `SeedableRng::seed_from_u64`, i.e. PCG32 as rand documents) on the stream `env_index`.
///
/// Distinct env indices of one batch get independent streams of the same key, so a batch of
/// worlds seeded `(seed, 0), (seed, 1), …` reproduces each world exactly whatever the batch size
/// or thread count, and `World::reset(seed)` is `(seed, 0)`.
pub fn episode_rng(seed: u64, env_index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(env_index);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    fn first_draws(seed: u64, index: u64) -> [u64; 4] {
        let mut rng = episode_rng(seed, index);
        [(); 4].map(|_| rng.random())
    }

    #[test]
    fn same_pair_same_stream_other_index_or_seed_other_stream() {
        assert_eq!(first_draws(5, 1), first_draws(5, 1));
        assert_ne!(first_draws(5, 1), first_draws(5, 2));
        assert_ne!(first_draws(5, 1), first_draws(6, 1));
    }
}
