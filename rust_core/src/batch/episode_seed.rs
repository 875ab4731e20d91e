/// The seed of episode `episode` (0-based) of a world reset with `seed`: `seed` itself for the
/// first episode (so episode 0 of world `i` is exactly `World::reset_indexed(seed, i)`), then a
/// SplitMix64 mix of (seed, episode) for the later ones.
///
/// Mixing instead of `seed + episode` keeps runs with neighbouring seeds from sharing episodes
/// (seed 1's second episode is not seed 2's first).
pub fn episode_seed(seed: u64, episode: u64) -> u64 {
    if episode == 0 {
        return seed;
    }
    splitmix64(seed ^ splitmix64(episode))
}

/// SplitMix64's output function (Steele, Lea & Flood 2014): a bijective 64-bit mixer.
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_episode_is_the_seed_itself() {
        assert_eq!(episode_seed(42, 0), 42);
    }

    #[test]
    fn later_episodes_differ_from_neighbouring_seeds() {
        let seeds: Vec<u64> = (0..4)
            .flat_map(|s| (0..4).map(move |k| episode_seed(s, k)))
            .collect();
        let mut unique = seeds.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), seeds.len());
    }

    #[test]
    fn splitmix_matches_the_reference_sequence() {
        // SplitMix64 seeded with 0 yields 0xE220A8397B1DCDAF first (the reference C code's
        // `next()` adds the constant, then mixes, as `splitmix64(0)` does here).
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
    }
}
