//! The `mog` binary: the command line (`mog::main_with`) with the benchmark's protocol runners.

fn main() -> std::process::ExitCode {
    mog::main_with(runs::ProtocolRunner::new)
}
