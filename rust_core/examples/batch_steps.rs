//! A fixed number of batch steps of the reference world (`benches/batch.rs`'s set-up: 4 UAVs,
//! 10 targets, 20 fixed and 4 moving obstacles, auto-reset `same_step`, small seeded
//! accelerations), for measures that do not depend on the machine's load: run it under
//! `valgrind --tool=cachegrind` at two step counts and divide the difference of the counts by
//! the difference of the world steps. It prints the sum of the last observations, which two
//! engines with the same results print alike.
//!
//!     cargo build --release -p rust_core --example batch_steps
//!     valgrind --tool=cachegrind --cache-sim=yes --branch-sim=yes \
//!         target/release/examples/batch_steps kinematic 1 1 1000
//!
//! Arguments: `kinematic` or `full`, worlds, threads (0: every core), steps. The steps are run
//! after a warm-up of a tenth of them.
use std::process::ExitCode;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rust_core::batch::{AutoresetMode, BatchOutputs, BatchWorld};
use rust_core::flight::DynamicsMode;

#[path = "../benches/support/reference.rs"]
mod reference;
use reference::{reference_scenario, small_accelerations};

const USAGE: &str = "usage: batch_steps kinematic|full WORLDS THREADS STEPS";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dynamics = match args.first().map(String::as_str) {
        Some("kinematic") => DynamicsMode::Kinematic,
        Some("full") => DynamicsMode::Full,
        _ => return usage(),
    };
    let numbers: Option<Vec<usize>> = args[1..].iter().map(|a| a.parse().ok()).collect();
    let Some(&[worlds, threads, steps]) = numbers.as_deref() else {
        return usage();
    };
    match run(dynamics, worlds, threads, steps) {
        Ok(sum) => {
            println!(
                "steps {steps} (+ {} warm-up), observation sum {sum}",
                steps / 10
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("batch_steps: {e}");
            ExitCode::from(2)
        }
    }
}

fn usage() -> ExitCode {
    eprintln!("{USAGE}");
    ExitCode::from(2)
}

fn run(dynamics: DynamicsMode, n: usize, threads: usize, steps: usize) -> rust_core::Result<f64> {
    let scenario = reference_scenario(dynamics)?;
    let mut batch = BatchWorld::new(scenario, n, 1, AutoresetMode::SameStep, threads)?;
    let r = batch.num_agents();
    let actions = small_accelerations(&mut ChaCha8Rng::seed_from_u64(2), n * r);
    let mut outputs = BatchOutputs::for_batch(&batch);
    for _ in 0..steps / 10 + steps {
        batch.step(&actions, outputs.buffers())?;
    }
    Ok(outputs.observations.iter().map(|&x| f64::from(x)).sum())
}
