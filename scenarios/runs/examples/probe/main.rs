//! Developer probes, one command with subcommands and flags:
//!
//! ```text
//! cargo run --release -p runs --example probe -- trial HAND OBJECT SCENARIO PROTOCOL TARGET TRIALS [--set k=v,..] [--seeds test|FIRST:SWEEP]
//! cargo run --release -p runs --example probe -- grasp HAND OBJECT DZ YAW_OFFSET SPREAD TRIALS [--p N] [--scenario pile] [--n N] [--show] ...
//! cargo run --release -p runs --example probe -- softhand [--mode fk|plan|grasp] [--obj NAME] [--n N] [--trials N] [--z M] ...
//! cargo run --release -p runs --example probe -- picks [--n N] [--trials N] [--sweeps 7,8,9]
//! ```
//!
//! Each subcommand's flags are listed at the top of its file: `trial.rs` (whole trials, their
//! records), `grasp.rs` (single-object grasps with a hand-set TCP height, yaw and spread),
//! `softhand.rs` (the SoftHand-2's fingertip paths and hand-placed grasps), `picks.rs` (the
//! SoftHand-2's single picks by `ClusterDrag`). `--set` takes settings by the sweep file's
//! names in every subcommand that runs trials.

mod flags;
mod grasp;
mod picks;
mod softhand;
mod trial;

use flags::Flags;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(command) = args.first().cloned() else {
        eprintln!("usage: probe trial|grasp|softhand|picks [ARGS] [--FLAG VALUE ...] (see examples/probe/main.rs)");
        std::process::exit(2);
    };
    let (mut positional, flags) = Flags::parse(&args[1..]);
    // the subcommands read their arguments from index 1, as a program reads argv
    positional.insert(0, command.clone());
    match command.as_str() {
        "trial" => trial::run(&positional, &flags),
        "grasp" => grasp::run(&positional, &flags),
        "softhand" => softhand::run(&positional, &flags),
        "picks" => picks::run(&positional, &flags),
        other => {
            eprintln!("probe: unknown subcommand '{other}'; one of trial, grasp, softhand, picks");
            std::process::exit(2);
        }
    }
}
