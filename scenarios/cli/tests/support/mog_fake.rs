//! Test support: `mog-fake`, the `mog` command line with a trial runner that simulates nothing
//! (`FakeRunner`: plausible records from each trial's seed, in microseconds), so the command
//! line's end-to-end tests and CI's table checks exercise scheduling, shards, resume, signals
//! and the tables fast. `MOGBENCH_FAKE_SLEEP_MS=N` makes each trial take N ms of wall time (the
//! kill and signal tests). Its numbers mean nothing, and its report says so.

#[path = "../../../runs/tests/sweep_support/fake.rs"]
#[allow(dead_code)]
mod fake;

fn main() -> std::process::ExitCode {
    let sleep_ms: u64 = std::env::var("MOGBENCH_FAKE_SLEEP_MS").ok().and_then(|s| s.parse().ok()).unwrap_or(0);
    mog::main_with(|| fake::FakeRunner::new("fake", std::time::Duration::from_millis(sleep_ms)))
}
