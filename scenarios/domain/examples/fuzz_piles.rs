//! Steps many random piles (`scenarios::fuzz_piles`: every shape, 5-80 mm, masses 1 g to 1 kg,
//! friction 0-1.5, restitution 0-1, thrown in at up to 5 m/s) for 2 s each and prints how they
//! ended. The counts are the same for any thread count.
//!
//!     cargo run --release -p scenarios --example fuzz_piles -- [PILES] [FIRST_SEED]
//!
//! PILES defaults to 10,000 and FIRST_SEED to 0.

use rayon::prelude::*;
use scenarios::fuzz_piles::{run, FuzzCounts};

fn main() {
    let mut args = std::env::args().skip(1);
    let piles: u64 = args.next().map(|s| s.parse().expect("PILES: a whole number")).unwrap_or(10_000);
    let first: u64 = args.next().map(|s| s.parse().expect("FIRST_SEED: a whole number")).unwrap_or(0);
    let started = std::time::Instant::now();
    let outcomes: Vec<_> = (first..first + piles).into_par_iter().map_init(engine::Workspace::new, |ws, seed| (seed, run(seed, 2.0, ws))).collect();
    let mut counts = FuzzCounts::default();
    for (seed, outcome) in outcomes {
        counts.add(seed, outcome);
    }
    println!(
        "{piles} piles (seeds {first}..{}), 2 s each, in {:.1} s: {} ran, {} diverged, {} not finite without a divergence, {} panicked",
        first + piles,
        started.elapsed().as_secs_f64(),
        counts.ran,
        counts.diverged,
        counts.not_finite,
        counts.panicked
    );
    for (seed, outcome) in &counts.failures {
        println!("  seed {seed}: {outcome:?}");
    }
}
