//! End-to-end tests of `mog run`, `mog report` and `mog list`: the command line with the test
//! support's fake runner (`mog-fake`, the same `mog::main_with` as `mog`), a real SIGKILL part
//! way then `--resume`, signals, and every bad-input case with its exit code and message.

#[path = "../../runs/tests/sweep_support/mod.rs"]
mod sweep_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use sweep_support::{assert_same, read_table, scratch, SMALL};

fn mog(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mog-fake")).args(args).output().expect("run mog-fake")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn sweep_file(name: &str, text: &str) -> PathBuf {
    let dir = scratch(&format!("file-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn run_args<'a>(sweep: &'a Path, out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["run", sweep.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
    args.extend_from_slice(extra);
    args
}

#[test]
fn run_then_report_then_list() {
    let sweep = sweep_file("ok", SMALL);
    let out = scratch("cli-ok");
    let o = mog(&run_args(&sweep, &out, &["--threads", "2"]));
    assert!(o.status.success(), "stderr: {}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(stdout.contains("trials/s") && stdout.contains("ran 240 trials"), "{stdout}");
    assert!(text(&o.stderr).contains("mog run: 240/240 trials (100%)"), "plain progress lines: {}", text(&o.stderr));
    assert_eq!(read_table(&out, "trials").rows.len(), 240);
    assert!(out.join("summary.parquet").exists() && out.join("sweep.toml").exists() && out.join("manifest.toml").exists());

    let o = mog(&["report", out.to_str().unwrap()]);
    assert!(o.status.success(), "stderr: {}", text(&o.stderr));
    let report = text(&o.stdout);
    assert!(report.contains("| hand | object | scenario | p |") && report.contains("OSR") && report.contains("CGPU_a"), "{report}");
    assert!(report.contains("| robotiq_2f85 | cube_m_s | pile | 2 |"), "{report}");
    assert_eq!(std::fs::read_to_string(out.join("report.md")).unwrap(), report);

    for (what, expect) in [("presets", "quick"), ("objects", "cone_s_r"), ("hands", "barrett_bh8"), ("strategies", "topdown"), ("settings", "friction")] {
        let o = mog(&["list", what]);
        assert!(o.status.success() && text(&o.stdout).contains(expect), "mog list {what}: {}", text(&o.stdout));
    }
    assert_eq!(text(&mog(&["list", "objects"]).stdout).lines().count(), 31);
}

#[test]
fn the_same_sweep_in_shards_through_the_cli_equals_the_whole() {
    let sweep = sweep_file("shards", SMALL);
    let (whole, sharded) = (scratch("cli-whole"), scratch("cli-sharded"));
    assert!(mog(&run_args(&sweep, &whole, &["--threads", "1"])).status.success());
    for k in ["0/3", "2/3", "1/3"] {
        let o = mog(&run_args(&sweep, &sharded, &["--shard", k, "--threads", "2"]));
        assert!(o.status.success(), "shard {k}: {}", text(&o.stderr));
    }
    assert_same(&read_table(&whole, "trials"), &read_table(&sharded, "trials"), "trials, whole and 3 shards");
    assert_same(&read_table(&whole, "rounds"), &read_table(&sharded, "rounds"), "rounds, whole and 3 shards");
    assert!(sharded.join("summary.parquet").exists(), "the last shard in writes the summary");
}

/// Starts a slow fake run in the background: 240 trials at 10 ms on 2 threads, about 1.2 s,
/// in parts of 8 trials; its output goes where `output` says.
fn slow_run(sweep: &Path, out: &Path, output: fn() -> Stdio) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_mog-fake"))
        .args(run_args(sweep, out, &["--threads", "2", "--part-trials", "8"]))
        .env("MOGBENCH_FAKE_SLEEP_MS", "10")
        .stdout(output())
        .stderr(output())
        .spawn()
        .unwrap()
}

/// Starts a slow fake run, kills it with SIGKILL once some parts are finished, resumes it, and
/// compares with an uninterrupted run.
#[test]
fn a_run_killed_with_sigkill_then_resumed_loses_and_repeats_nothing() {
    let sweep = sweep_file("kill", SMALL);
    let (clean, killed) = (scratch("cli-clean"), scratch("cli-killed"));
    assert!(mog(&run_args(&sweep, &clean, &["--threads", "2"])).status.success());

    let mut child = slow_run(&sweep, &killed, Stdio::null);
    let parts = killed.join("trials/shard=0");
    let count_parts =
        || std::fs::read_dir(&parts).map(|d| d.filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with("part-")).count()).unwrap_or(0);
    let deadline = Instant::now() + Duration::from_secs(30);
    while count_parts() < 3 {
        assert!(Instant::now() < deadline, "no parts appeared");
        assert!(child.try_wait().unwrap().is_none(), "the run finished before it could be killed");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
    let partial = read_table(&killed, "trials").rows.len();
    assert!(partial > 0 && partial < 240, "{partial} trials before the kill");
    assert!(!killed.join("summary.parquet").exists());

    let o = mog(&run_args(&sweep, &killed, &["--resume", "--threads", "1"]));
    assert!(o.status.success(), "stderr: {}", text(&o.stderr));
    assert!(text(&o.stdout).contains(&format!("{partial} already done")), "{}", text(&o.stdout));
    let (trials, reference) = (read_table(&killed, "trials"), read_table(&clean, "trials"));
    let ids = trials.column("trial_id");
    let mut unique = ids.clone();
    unique.dedup();
    assert_eq!(unique.len(), ids.len(), "a trial id appears twice");
    assert_same(&trials, &reference, "trials, killed and resumed against clean");
    assert_same(&read_table(&killed, "rounds"), &read_table(&clean, "rounds"), "rounds, killed and resumed against clean");
    let leftovers: Vec<String> =
        std::fs::read_dir(&parts).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).filter(|n| n.ends_with(".tmp")).collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    assert!(killed.join("summary.parquet").exists());
}

/// Signals a slow fake run part way with SIGTERM (what Slurm and Kubernetes send) or SIGINT
/// (Ctrl-C): it stops claiming trials, writes what it finished, exits 128 + the signal and
/// prints the command that resumes it; that command finishes the sweep, equal to a run
/// never interrupted.
#[test]
fn a_run_stopped_by_sigterm_or_sigint_keeps_its_trials_and_says_how_to_resume() {
    let sweep = sweep_file("term", SMALL);
    let clean = scratch("cli-term-clean");
    assert!(mog(&run_args(&sweep, &clean, &["--threads", "2"])).status.success());
    for (signal, name) in [(libc::SIGTERM, "SIGTERM"), (libc::SIGINT, "SIGINT")] {
        let stopped = scratch(&format!("cli-stopped-{name}"));
        let child = slow_run(&sweep, &stopped, Stdio::piped);
        let parts = stopped.join("trials/shard=0");
        let deadline = Instant::now() + Duration::from_secs(30);
        while std::fs::read_dir(&parts).map(|d| d.count()).unwrap_or(0) < 2 {
            assert!(Instant::now() < deadline, "{name}: no parts appeared");
            std::thread::sleep(Duration::from_millis(5));
        }
        // SAFETY: a plain kill(2) of our own child
        assert_eq!(unsafe { libc::kill(child.id() as i32, signal) }, 0);
        let o = child.wait_with_output().unwrap();
        let stderr = text(&o.stderr);
        assert_eq!(o.status.code(), Some(128 + signal), "{name}: {stderr}");
        let line = stderr.lines().find(|l| l.contains(&format!("stopped by {name}"))).unwrap_or_else(|| panic!("{name}: no stop line in {stderr}"));
        let kept = read_table(&stopped, "trials").rows.len();
        assert!(kept > 0 && kept < 240, "{name}: {kept} trials kept");
        assert!(line.contains(&format!("kept {kept} finished trials of this shard's 240")), "{name}: {line}");
        let tmp: Vec<String> =
            std::fs::read_dir(&parts).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).filter(|n| !n.ends_with(".parquet")).collect();
        assert!(tmp.is_empty(), "{name}: unfinished files left after a clean stop: {tmp:?}");
        assert!(!stopped.join("summary.parquet").exists(), "{name}: a stopped run has no summary");

        // the printed command, as printed
        let resume = line.split("to run the rest: ").nth(1).unwrap_or_else(|| panic!("{name}: no resume command in {line}"));
        let words: Vec<&str> = resume.split_whitespace().collect();
        assert_eq!(&words[..2], ["mog", "run"], "{resume}");
        assert!(words.contains(&"--resume"), "{resume}");
        let o = mog(&words[1..]);
        assert!(o.status.success(), "{name}: {resume}: {}", text(&o.stderr));
        assert!(text(&o.stdout).contains(&format!("{kept} already done")), "{}", text(&o.stdout));
        assert_same(&read_table(&stopped, "trials"), &read_table(&clean, "trials"), &format!("trials, {name} then resumed, against clean"));
        assert_same(&read_table(&stopped, "rounds"), &read_table(&clean, "rounds"), &format!("rounds, {name} then resumed, against clean"));
        assert!(stopped.join("summary.parquet").exists());
    }
}

/// `mog list objects | head -3`: the closed pipe ends mog quietly, as it does any Unix filter
/// (by SIGPIPE), with no panic and nothing on stderr. The reader is gone before mog writes
/// its first line, so every run meets the closed pipe.
#[test]
fn a_listing_into_a_closed_pipe_ends_quietly() {
    use std::os::fd::FromRawFd;
    use std::os::unix::process::ExitStatusExt;
    for what in ["objects", "settings", "hands", "presets", "strategies"] {
        let mut fds = [0i32; 2];
        // SAFETY: pipe(2) fills both descriptors; the read end is closed at once and the write
        // end is handed to the child, owned by the Stdio
        let stdout = unsafe {
            assert_eq!(libc::pipe(fds.as_mut_ptr()), 0);
            libc::close(fds[0]);
            Stdio::from_raw_fd(fds[1])
        };
        let o = Command::new(env!("CARGO_BIN_EXE_mog")).args(["list", what]).env("RUST_BACKTRACE", "1").stdout(stdout).output().unwrap();
        assert!(o.status.signal() == Some(libc::SIGPIPE) || o.status.success(), "mog list {what} into a closed pipe: {:?}", o.status);
        assert!(o.stderr.is_empty(), "mog list {what} into a closed pipe printed: {}", text(&o.stderr));
    }
}

/// A seeded sweep file: valid, or broken in one of many ways (a key missing, misspelled or of
/// the wrong type, a name or value out of range, the TOML itself cut or garbled). Every field
/// is drawn from valid values; then, two times in three, one field is drawn from broken ones.
fn random_sweep(seed: u64) -> String {
    use scenarios::rng::Rng;
    let mut rng = Rng::new(seed);
    // (valid values, broken values) per field
    let fields: [(&str, &[&str], &[&str]); 9] = [
        ("seed", &["1", "7", "18446744073709551615", "0"], &["-3", "\"x\"", "1.5"]),
        ("trials", &["1", "2"], &["0", "-1", "2.5", "\"two\"", "2000000"]),
        ("hands", &["[\"robotiq_2f85\"]", "[\"barrett_bh8\", \"softhand2\"]", "[\"softhand2\"]"], &["[\"robotiq\"]", "[3]", "[]", "\"barrett_bh8\""]),
        ("objects", &["[\"cube_m_s\"]", "[\"sphere_s_s\", \"irreg\"]", "[\"cone_l_r\"]"], &["[\"cube_xl\"]", "[1.5]", "[]"]),
        ("scenarios", &["[\"pile\"]", "[\"surface\"]", "[\"pile\", \"surface\"]"], &["[\"heap\"]", "[]", "\"pile\""]),
        ("kind", &["\"opo\"", "\"apt\"", "\"pta\""], &["\"ptb\"", "2"]),
        ("targets", &["[1]", "[2, 3]"], &["[0]", "[-2]", "[]", "[40]", "\"all\""]),
        (
            "override",
            &[
                "friction = [0.3, 0.7]",
                "counting = \"height\"",
                "n_objects = 4",
                "observation = \"depth\"",
                "round_limit = 2",
                "strategy = \"barrett_paper\"",
                "bin_width = 0.4",
            ],
            &[
                "friction = -1",
                "fricton = 0.5",
                "counting = \"banana\"",
                "n_objects = 0",
                "density = nan",
                "bin_width = 9",
                "paper_spread = 45",
                "restitution = [0.1, \"x\"]",
            ],
        ),
        ("extra", &[""], &["colour = 1", "trails = 3", "calibrate = \"yes\""]),
    ];
    let broken = (rng.below(3) != 0).then(|| rng.below(fields.len() as u64) as usize);
    let mut value = |k: usize| {
        let (_, good, bad) = fields[k];
        let pool = if broken == Some(k) { bad } else { good };
        pool[rng.below(pool.len() as u64) as usize].to_string()
    };
    let (seed_v, trials, hands, objects, scenarios, kind, targets, over, extra) =
        (value(0), value(1), value(2), value(3), value(4), value(5), value(6), value(7), value(8));
    let targets = if kind == "\"pta\"" && broken != Some(6) { String::new() } else { format!("targets = {targets}\n") };
    let mut text = format!(
        "name = \"fuzz{seed}\"\nseed = {seed_v}\ntrials = {trials}\nhands = {hands}\nobjects = {objects}\nscenarios = {scenarios}\n{extra}\n[[protocol]]\nkind = {kind}\n{targets}[overrides]\nn_objects = 3\n{over}\n"
    );
    // two n_objects when the override drawn sets it too: TOML refuses the duplicate key
    if over.starts_with("n_objects") {
        text = text.replacen("n_objects = 3\n", "", 1);
    }
    // now and then the TOML itself is broken: cut short, or a stray character in it
    match rng.below(12) {
        0 => text.truncate(rng.below(text.len() as u64) as usize),
        1 => {
            let at = rng.below(text.len() as u64) as usize;
            let at = (0..=at).rev().find(|&i| text.is_char_boundary(i)).unwrap_or(0);
            text.insert(at, ['"', '[', '=', '\u{e9}', '}'][rng.below(5) as usize]);
        }
        _ => {}
    }
    text
}

/// Random sweep files never panic: each one runs (fake runner) and completes, or stops with
/// one error line, exit code 2 and nothing written. The real runner's checks see the same
/// files without panicking, and agree on which ones are bad.
#[test]
fn random_sweep_files_run_or_stop_with_one_error_line_and_never_panic() {
    use runs::sweep::{Sweep, TrialRunner};
    use runs::ProtocolRunner;
    let (mut ran, mut refused) = (0, 0);
    for seed in 0..150u64 {
        let file_text = random_sweep(seed);
        let sweep = sweep_file(&format!("random{seed}"), &file_text);
        let out = scratch(&format!("cli-random-{seed}"));
        let o = mog(&run_args(&sweep, &out, &["--threads", "2"]));
        let stderr = text(&o.stderr);
        assert!(!stderr.contains("panicked"), "seed {seed}: a panic:\n{file_text}\n{stderr}");
        let checked = std::panic::catch_unwind(|| Sweep::from_toml("random.toml", &file_text).and_then(|s| ProtocolRunner::new().validate(&s).map(|_| ())));
        let checked = checked.unwrap_or_else(|_| panic!("seed {seed}: the real runner's checks panicked on:\n{file_text}"));
        match o.status.code() {
            Some(0) => {
                assert!(out.join("summary.parquet").exists(), "seed {seed}: ran but wrote no summary");
                assert!(checked.is_ok(), "seed {seed}: the fake runner ran what the real one refuses: {:?}\n{file_text}", checked.err());
                ran += 1;
            }
            Some(2) => {
                assert_eq!(stderr.lines().filter(|l| l.starts_with("error")).count(), 1, "seed {seed}: one error line:\n{stderr}");
                assert!(!out.exists(), "seed {seed}: a refused sweep wrote {}", out.display());
                refused += 1;
            }
            other => panic!("seed {seed}: exit {other:?}:\n{file_text}\n{stderr}"),
        }
        let _ = std::fs::remove_dir_all(&out);
    }
    println!("{ran} ran, {refused} refused");
    assert!(ran >= 5 && refused >= 50, "the generator makes both kinds: {ran} ran, {refused} refused");
}

/// Runs `mog run` on a bad sweep: exit code 2, one error line containing `expect`, nothing written.
fn refused(name: &str, sweep_text: &str, extra: &[&str], expect: &str) {
    let sweep = sweep_file(name, sweep_text);
    let out = scratch(&format!("cli-bad-{name}"));
    let o = mog(&run_args(&sweep, &out, extra));
    let stderr = text(&o.stderr);
    let expect = expect.replace("{file}", &sweep.display().to_string());
    let expect = expect.as_str();
    assert_eq!(o.status.code(), Some(2), "{name}: stderr {stderr}");
    assert!(stderr.contains(expect), "{name}: expected '{expect}' in: {stderr}");
    assert_eq!(stderr.lines().filter(|l| l.starts_with("error")).count(), 1, "{name}: one error line: {stderr}");
    assert!(!out.exists(), "{name}: the output directory was created");
}

#[test]
fn bad_input_gives_one_clear_error_exit_2_and_writes_nothing() {
    let hands = r#"hands = ["robotiq_2f85", "barrett_bh8"]"#;
    refused(
        "hand",
        &SMALL.replace(hands, r#"hands = ["robotiq_2f85", "barret_bh8"]"#),
        &[],
        "{file}:5:26: hands[1]: unknown hand 'barret_bh8'; did you mean 'barrett_bh8'?",
    );
    refused("object", &SMALL.replace(r#""sphere_m_s""#, r#""sphere_m""#), &[], "objects[1]: unknown object 'sphere_m'; did you mean 'sphere_m_s'?");
    refused("protocol", &SMALL.replace(r#"kind = "apt""#, r#"kind = "apr""#), &[], "protocol[1].kind: unknown protocol 'apr'; did you mean 'apt'?");
    refused("scenario", &SMALL.replace(r#""surface""#, r#""surfac""#), &[], "unknown scenario 'surfac'; did you mean 'surface'?");
    refused("setting", &SMALL.replace("friction =", "fricton ="), &[], "overrides: unknown setting 'fricton'; did you mean 'friction'?");
    refused("toml", &SMALL.replace("trials = 3", "trials = = 3"), &[], "{file}:4:10:");
    refused("key", &SMALL.replace("trials = 3", "trials = 3\ntrails = 3"), &[], "{file}:5:1: unknown field `trails`");
    refused("zero", &SMALL.replace("trials = 3", "trials = 0"), &[], "{file}:4:10: trials: trials = 0: a cell needs between 1 and 1000000 trials");
    refused(
        "p",
        &SMALL.replace("targets = [2]", "targets = [2, 7]"),
        &[],
        "protocol[0].targets[1]: opo target 7 is more than the 6 objects of the cube_m_s pile scene",
    );
    refused("shard", SMALL, &["--shard", "2/2"], "K must be less than N");
    refused("threads", SMALL, &["--threads", "0"], "--threads");

    // presets and files that are not there
    let out = scratch("cli-bad-preset");
    let o = mog(&["run", "--preset", "quik", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("unknown preset 'quik'; did you mean 'quick'?"), "{}", text(&o.stderr));
    assert!(!out.exists());
    let o = mog(&["run", "/nonexistent/sweep.toml", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("cannot read sweep file '/nonexistent/sweep.toml'"));
    assert!(!out.exists());

    // a report of something that is not a results directory
    let o = mog(&["report", "/nonexistent/results"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("is not a mogbench results directory"), "{}", text(&o.stderr));
}

#[test]
fn an_existing_output_directory_is_refused_with_exit_2() {
    let sweep = sweep_file("twice", SMALL);
    let out = scratch("cli-twice");
    assert!(mog(&run_args(&sweep, &out, &[])).status.success());
    let o = mog(&run_args(&sweep, &out, &[]));
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("already has results") && text(&o.stderr).contains("--resume"), "{}", text(&o.stderr));
    let other = sweep_file("other", &SMALL.replace("seed = 11", "seed = 5"));
    let o = mog(&run_args(&other, &out, &[]));
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("holds results of another sweep"), "{}", text(&o.stderr));
    let o = mog(&run_args(&other, &out, &["--force"]));
    assert!(o.status.success(), "{}", text(&o.stderr));
}
