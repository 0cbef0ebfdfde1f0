//! Records the git revision the binary was built from as `MOGBENCH_GIT_REV` (empty when the
//! source is not a git checkout or git is missing; the build never fails for it). A value set
//! in the environment by a packager wins.

use std::path::Path;
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=MOGBENCH_GIT_REV");
    if let Ok(rev) = std::env::var("MOGBENCH_GIT_REV") {
        println!("cargo:rustc-env=MOGBENCH_GIT_REV={rev}");
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let git = root.join(".git");
    // rebuild when the checked-out commit moves (only files that exist: a missing one would
    // make cargo rerun this script on every build)
    if let Ok(head) = std::fs::read_to_string(git.join("HEAD")) {
        println!("cargo:rerun-if-changed={}", git.join("HEAD").display());
        let mut watch = vec![git.join("packed-refs")];
        if let Some(r) = head.strip_prefix("ref: ") {
            watch.push(git.join(r.trim()));
        }
        for w in watch.iter().filter(|w| w.exists()) {
            println!("cargo:rerun-if-changed={}", w.display());
        }
    }
    let rev = Command::new("git")
        .arg("-C")
        .arg(&root)
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    println!("cargo:rustc-env=MOGBENCH_GIT_REV={rev}");
}
