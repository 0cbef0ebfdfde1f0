//! A trial's seed, from the sweep seed and the trial's key (its cell and index) through the
//! project's `rng::derive`: the same on every machine, never from the order of running.

use scenarios::rng::{derive, name_key};

/// The seed of trial `trial` of the cell whose key text is `cell_key`
/// (`opo/robotiq_2f85/cube_m_s/pile/2`).
pub fn trial_seed(sweep_seed: u64, cell_key: &str, trial: u32) -> u64 {
    derive(sweep_seed, &[name_key("trial"), name_key(cell_key), trial as u64])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_differ_by_cell_trial_and_sweep_seed() {
        let a = trial_seed(7, "opo/robotiq_2f85/cube_m_s/pile/2", 0);
        assert_ne!(a, trial_seed(7, "opo/robotiq_2f85/cube_m_s/pile/2", 1));
        assert_ne!(a, trial_seed(7, "opo/robotiq_2f85/cube_m_s/pile/3", 0));
        assert_ne!(a, trial_seed(8, "opo/robotiq_2f85/cube_m_s/pile/2", 0));
        assert_eq!(a, trial_seed(7, "opo/robotiq_2f85/cube_m_s/pile/2", 0));
    }
}
