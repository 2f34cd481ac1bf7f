//! `rollcage`: run scenario files headless, write telemetry, plot, list the built-ins.
//!
//! Exit codes: 0 success; 1 the simulation failed during the run, or a replay did not
//! reproduce its recorded final states; 2 bad input (a scenario that does not parse or
//! validate, a replay file that is corrupt, cut or of another version, an output that
//! cannot be written, bad arguments).

mod plot;
mod viewer_export;

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use rollcage_scenario::{builtin, run, Prepared};

#[derive(Parser)]
#[command(
    name = "rollcage",
    version,
    about = "Run rollcage vehicle scenarios headless",
    after_help = "FILE is a scenario file (TOML, docs/scenarios.md) or a built-in's name \
                  (`rollcage list`).\n\
                  Exit codes: 0 success; 1 the simulation failed during the run, or a replay \
                  diverged from its recording; 2 bad input (a scenario or replay file that \
                  does not parse or validate, an output that cannot be written, bad \
                  arguments). docs/cli.md has the rest."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario file (or a built-in by name) and print a summary table.
    Run {
        /// Scenario file, or the name of a built-in scenario (see `rollcage list`).
        file: String,
        /// Write telemetry as CSV to this path.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write plots to this path (.png or .svg).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Write the summary as JSON to this path (`-` for stdout, replacing the table).
        #[arg(long)]
        json: Option<PathBuf>,
        /// Record a replay file (terrain, parameters, initial states, every control,
        /// final state hashes) that `rollcage replay` reproduces bit for bit.
        #[arg(long)]
        record: Option<PathBuf>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Play a replay file recorded with `run --record` and check that every vehicle's
    /// final state is bit-identical to the recorded one.
    Replay {
        /// Replay file.
        file: PathBuf,
        /// Write telemetry as CSV to this path.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write the summary as JSON to this path (`-` for stdout, replacing the table).
        #[arg(long)]
        json: Option<PathBuf>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// List the built-in scenarios.
    List,
    /// Parse and validate a scenario without running it.
    Check {
        /// Scenario file or built-in name.
        file: String,
    },
    /// Write a scenario for the 3D viewer (its terrain, primitives and cars' starts and
    /// parameters) and print the address to open it at.
    View {
        /// Scenario file or built-in name.
        file: String,
        /// Where to write the viewer's JSON (the viewer serves its own folder, so the
        /// default puts it there: `make run` then serves it).
        #[arg(long, default_value = "viewer/dist/scenario.json")]
        out: PathBuf,
        /// The port the viewer is served on (`make run PORT=N`), for the printed address
        /// only: this command serves nothing.
        #[arg(long, default_value_t = 8080)]
        port: u16,
    },
    /// Print the JSON schema of scenario files.
    Schema,
}

/// A failure with its exit code; code 0 with no message is a quiet stop ([`closed_pipe`]).
struct Failure(u8, String);

/// The stop for a closed stdout: `rollcage run demo --json - | head -3` reads what it
/// wants and closes the pipe, which is a normal use, so the command ends quietly with
/// status 0 instead of panicking in `println!`.
fn closed_pipe() -> Failure {
    Failure(0, String::new())
}

/// Writes to stdout as `print!` does, but a failed write is a [`Failure`], never a
/// panic: a closed pipe is [`closed_pipe`], anything else exit status 1.
fn write_stdout(args: std::fmt::Arguments<'_>) -> Result<(), Failure> {
    std::io::stdout().lock().write_fmt(args).map_err(|e| {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            closed_pipe()
        } else {
            Failure(1, format!("writing to stdout: {e}"))
        }
    })
}

/// `print!` through [`write_stdout`]; returns early from the calling function on failure.
macro_rules! out {
    ($($arg:tt)*) => { write_stdout(format_args!($($arg)*))? };
}

/// `println!` through [`write_stdout`]; returns early from the calling function on failure.
macro_rules! outln {
    () => { write_stdout(format_args!("\n"))? };
    ($($arg:tt)*) => { write_stdout(format_args!("{}\n", format_args!($($arg)*)))? };
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure(0, _)) => ExitCode::SUCCESS,
        Err(Failure(code, msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(code)
        }
    }
}

/// Resolves a FILE argument: an existing path, else a built-in scenario's name.
fn resolve(file: &str) -> PathBuf {
    let p = PathBuf::from(file);
    if !p.exists() {
        if let Some(b) = builtin::path(file) {
            return b;
        }
    }
    p
}

fn load(file: &str) -> Result<Prepared, Failure> {
    let path = resolve(file);
    if !path.exists() {
        // A mistyped built-in name reads as a missing file; say both, and the names.
        let names: Vec<&str> = builtin::BUILTIN.iter().map(|(n, _)| *n).collect();
        return Err(Failure(
            2,
            format!(
                "{file}: no such file, and no built-in scenario has that name (built-ins: {}; \
                 `rollcage list` describes them)",
                names.join(", ")
            ),
        ));
    }
    rollcage_scenario::load_file(&path).map_err(|e| Failure(2, e.to_string()))
}

/// The folder `make run` serves (`viewer/dist` of the repository this was built from).
fn served_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../viewer/dist")
}

/// Whether `out` lies in [`served_dir`], where the viewer can fetch it.
fn is_served(out: &Path) -> bool {
    let dir = out.parent().filter(|d| !d.as_os_str().is_empty());
    let dir = dir.map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    match (dir.canonicalize(), served_dir().canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Where `p` is, for comparing paths: canonical when it exists, else its folder's
/// canonical path and its name (a file about to be created).
fn identity(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    let dir = p.parent().filter(|d| !d.as_os_str().is_empty());
    let dir = dir.map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    match (dir.canonicalize(), p.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => p.to_path_buf(),
    }
}

/// Refuses outputs that are the input file or each other: `--out` onto the scenario
/// file would replace it with telemetry, and `--out x --json x` would leave one of the
/// two half-overwritten by the other. `outputs` are (flag, path); `-` (stdout) is skipped.
fn distinct_outputs(input: &Path, outputs: &[(&str, Option<&Path>)]) -> Result<(), Failure> {
    let mut seen: Vec<(&str, PathBuf)> = vec![("the input", identity(input))];
    for (flag, path) in outputs {
        let Some(path) = path.filter(|p| *p != Path::new("-")) else {
            continue;
        };
        let id = identity(path);
        if let Some((other, _)) = seen.iter().find(|(_, s)| *s == id) {
            return Err(Failure(
                2,
                format!(
                    "{flag} {} is {other}{}: give each output a path of its own",
                    path.display(),
                    if *other == "the input" {
                        " file, which it would overwrite"
                    } else {
                        "'s path too"
                    }
                ),
            ));
        }
        seen.push((flag, id));
    }
    Ok(())
}

/// Creates (truncates) an output file now, so an unwritable path fails before the run.
fn open_output(path: &Path, what: &str) -> Result<std::fs::File, Failure> {
    std::fs::File::create(path).map_err(|e| {
        Failure(
            2,
            format!("cannot write the {what} to {}: {e}", path.display()),
        )
    })
}

fn dispatch(cmd: Command) -> Result<(), Failure> {
    match cmd {
        Command::List => {
            outln!("{:<24} description", "name");
            for (name, text) in builtin::BUILTIN {
                let desc = rollcage_scenario::parse_str(text, name)
                    .map(|s| s.description)
                    .unwrap_or_else(|e| format!("(does not parse: {e})"));
                outln!("{name:<24} {desc}");
            }
            let dir = Path::new(builtin::SCENARIO_DIR);
            let dir = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
            outln!("\nfiles in {}", dir.display());
            Ok(())
        }
        Command::Check { file } => {
            let p = load(&file)?;
            warn_stability(&p);
            outln!(
                "{}: ok ({} vehicle(s), {} steps of {} s, a telemetry row every {} step(s))",
                resolve(&file).display(),
                p.vehicles.len(),
                p.steps,
                p.scenario.dt,
                p.record_every
            );
            Ok(())
        }
        Command::View { file, out, port } => {
            let p = load(&file)?;
            distinct_outputs(&resolve(&file), &[("--out", Some(&out))])?;
            let doc = viewer_export::scenario_json(&p)
                .map_err(|e| Failure(1, format!("{}: {e}", resolve(&file).display())))?;
            if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)
                    .map_err(|e| Failure(2, format!("cannot create {}: {e}", dir.display())))?;
            }
            let mut f = open_output(&out, "viewer scenario")?;
            f.write_all(doc.to_string().as_bytes())
                .map_err(|e| Failure(2, format!("cannot write {}: {e}", out.display())))?;
            let name = out
                .file_name()
                .map_or("scenario.json".into(), |n| n.to_string_lossy().into_owned());
            outln!(
                "{}: wrote {} ({} vehicle(s)).",
                p.scenario.name,
                out.display(),
                p.vehicles.len()
            );
            if !is_served(&out) {
                // The page fetches `?scenario=NAME` from the folder it is served from.
                outln!(
                    "The viewer serves only {}: copy the file there (or write it with --out \
                     there) before opening the address below.",
                    served_dir()
                        .canonicalize()
                        .unwrap_or_else(|_| served_dir())
                        .display()
                );
            }
            // The make targets serve on 8080 unless told PORT=N.
            let make_port = if port == 8080 {
                String::new()
            } else {
                format!(" PORT={port}")
            };
            outln!(
                "Serve the viewer (`make run{make_port}`, or `make view SCENARIO={file}{make_port}` \
                 for both steps) and open http://127.0.0.1:{port}/?scenario={name} ; you drive \
                 the first car, the others start parked where the file puts them."
            );
            Ok(())
        }
        Command::Schema => {
            out!("{}", rollcage_scenario::json_schema());
            Ok(())
        }
        Command::Run {
            file,
            out,
            plot,
            json,
            record,
            quiet,
        } => run_cmd(&file, out, plot, json, record, quiet),
        Command::Replay {
            file,
            out,
            json,
            quiet,
        } => replay_cmd(&file, out, json, quiet),
    }
}

/// Prints the stability check of every vehicle for the scenario's step to stderr.
fn warn_stability(p: &Prepared) {
    for v in &p.vehicles {
        match rollcage::VehicleModel::new(v.params.clone()) {
            Ok(m) => {
                for w in m.stability_warnings(p.scenario.dt) {
                    eprintln!("warning: vehicle {}: {w}", v.name);
                }
            }
            Err(e) => eprintln!("warning: vehicle {}: {e}", v.name),
        }
    }
}

/// The progress bar of a run or a replay, on stderr: only on a terminal, not with `-q`,
/// and only once the work has taken longer than a second (`ROLLCAGE_PROGRESS_DELAY_S`
/// seconds, for tests), so short runs and CI logs stay clean.
struct Progress {
    bar: indicatif::ProgressBar,
    started: Instant,
    delay_s: f64,
    shown: bool,
    tty: bool,
}

impl Progress {
    fn new(quiet: bool) -> Progress {
        let bar = indicatif::ProgressBar::hidden();
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {percent:>3}% simulated ({eta} left)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        let delay_s = std::env::var("ROLLCAGE_PROGRESS_DELAY_S")
            .ok()
            .and_then(|v| v.parse::<f64>().ok())
            .filter(|d| d.is_finite() && *d >= 0.0)
            .unwrap_or(1.0);
        Progress {
            bar,
            started: Instant::now(),
            delay_s,
            shown: false,
            tty: std::io::stderr().is_terminal() && !quiet,
        }
    }

    /// `done` of `total` steps (over all vehicles).
    fn update(&mut self, done: u64, total: u64) {
        self.bar.set_length(total);
        self.bar.set_position(done);
        if self.tty && !self.shown && self.started.elapsed().as_secs_f64() >= self.delay_s {
            self.bar
                .set_draw_target(indicatif::ProgressDrawTarget::stderr());
            self.shown = true;
        }
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

fn replay_cmd(
    file: &Path,
    out: Option<PathBuf>,
    json: Option<PathBuf>,
    quiet: bool,
) -> Result<(), Failure> {
    let bytes = std::fs::read(file)
        .map_err(|e| Failure(2, format!("cannot read {}: {e}", file.display())))?;
    distinct_outputs(
        file,
        &[("--out", out.as_deref()), ("--json", json.as_deref())],
    )?;
    let replay = rollcage_scenario::replay::Replay::from_bytes(&bytes)
        .map_err(|e| Failure(2, format!("{}: {e}", file.display())))?;
    let mut csv = out
        .as_deref()
        .map(|p| open_output(p, "telemetry"))
        .transpose()?;
    let json_to_stdout = json.as_deref() == Some(Path::new("-"));
    let mut json_file = match &json {
        Some(p) if !json_to_stdout => Some(open_output(p, "summary")?),
        _ => None,
    };
    for v in &replay.vehicles {
        if let Ok(m) = rollcage::VehicleModel::new(v.params.clone()) {
            for w in m.stability_warnings(replay.dt) {
                eprintln!("warning: vehicle {}: {w}", v.name);
            }
        }
    }
    let started = Instant::now();
    let mut progress = Progress::new(quiet);
    let played = rollcage_scenario::replay::play(&replay, &mut |d, t| progress.update(d, t))
        .map_err(|e| Failure(1, e.to_string()))?;
    progress.finish();
    if let (Some(f), Some(p)) = (csv.as_mut(), &out) {
        let mut w = std::io::BufWriter::new(f);
        run::write_csv(&played.result, &mut w)
            .and_then(|_| w.flush())
            .map_err(|e| Failure(1, format!("writing {}: {e}", p.display())))?;
    }
    let summaries: Vec<_> = played.result.vehicles.iter().map(|v| &v.summary).collect();
    let json_text = serde_json::to_string_pretty(&summaries).unwrap_or_default();
    if let Some(f) = json_file.as_mut() {
        writeln!(f, "{json_text}").map_err(|e| Failure(1, format!("writing summary: {e}")))?;
    }
    if json_to_stdout {
        outln!("{json_text}");
    } else {
        outln!(
            "replay of {} — {} vehicle(s), {} steps of {} s, in {:.2} s wall",
            replay.scenario,
            replay.vehicles.len(),
            replay.steps,
            replay.dt,
            started.elapsed().as_secs_f64()
        );
    }
    let bad = played.mismatches();
    if !bad.is_empty() {
        let lines: Vec<String> = bad
            .iter()
            .map(|m| {
                format!(
                    "vehicle {}: final state hash {:#018x}, recorded {:#018x}",
                    m.name, m.replayed, m.recorded
                )
            })
            .collect();
        return Err(Failure(
            1,
            format!(
                "the replay diverged from the recording (this build computes different \
                 bits, or the log was edited):\n  {}",
                lines.join("\n  ")
            ),
        ));
    }
    if !json_to_stdout {
        outln!("every final state is bit-identical to the recording");
    }
    Ok(())
}

fn run_cmd(
    file: &str,
    out: Option<PathBuf>,
    plot_path: Option<PathBuf>,
    json: Option<PathBuf>,
    record: Option<PathBuf>,
    quiet: bool,
) -> Result<(), Failure> {
    let prepared = load(file)?;
    warn_stability(&prepared);
    if record.is_some() {
        prepared
            .check_replay_size()
            .map_err(|e| Failure(2, format!("{}: {e}", resolve(file).display())))?;
    }
    distinct_outputs(
        &resolve(file),
        &[
            ("--out", out.as_deref()),
            ("--plot", plot_path.as_deref()),
            ("--json", json.as_deref()),
            ("--record", record.as_deref()),
        ],
    )?;
    // Every output is opened before the run starts.
    if let Some(p) = &plot_path {
        let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
        if !ext.eq_ignore_ascii_case("png") && !ext.eq_ignore_ascii_case("svg") {
            return Err(Failure(
                2,
                format!("{}: the plot's extension must be .png or .svg", p.display()),
            ));
        }
    }
    let mut csv = out
        .as_deref()
        .map(|p| open_output(p, "telemetry"))
        .transpose()?;
    let _plot_file = plot_path
        .as_deref()
        .map(|p| open_output(p, "plot"))
        .transpose()?;
    let json_to_stdout = json.as_deref() == Some(Path::new("-"));
    let mut json_file = match &json {
        Some(p) if !json_to_stdout => Some(open_output(p, "summary")?),
        _ => None,
    };
    let mut record_file = record
        .as_deref()
        .map(|p| open_output(p, "replay"))
        .transpose()?;

    let started = Instant::now();
    let mut progress = Progress::new(quiet);
    let mut on_progress = |done, total| progress.update(done, total);
    let result = if record_file.is_some() {
        let (result, replay) = run::run_recorded(&prepared, &mut on_progress)
            .map_err(|e| Failure(1, e.to_string()))?;
        if let (Some(f), Some(p)) = (record_file.as_mut(), &record) {
            f.write_all(&replay.to_bytes())
                .and_then(|_| f.flush())
                .map_err(|e| Failure(1, format!("writing {}: {e}", p.display())))?;
        }
        result
    } else {
        run::run(&prepared, &mut on_progress).map_err(|e| Failure(1, e.to_string()))?
    };
    progress.finish();

    if let (Some(f), Some(p)) = (csv.as_mut(), &out) {
        let mut w = std::io::BufWriter::new(f);
        run::write_csv(&result, &mut w)
            .and_then(|_| w.flush())
            .map_err(|e| Failure(1, format!("writing {}: {e}", p.display())))?;
    }
    if let Some(p) = &plot_path {
        plot::plot(p, &prepared, &result).map_err(|e| Failure(1, format!("plot: {e}")))?;
    }
    let summaries: Vec<_> = result.vehicles.iter().map(|v| &v.summary).collect();
    let json_text = serde_json::to_string_pretty(&summaries).unwrap_or_default();
    if let Some(f) = json_file.as_mut() {
        writeln!(f, "{json_text}").map_err(|e| Failure(1, format!("writing summary: {e}")))?;
    }
    if json_to_stdout {
        outln!("{json_text}");
    } else {
        print_table(&prepared, &result, started.elapsed().as_secs_f64())?;
    }
    Ok(())
}

fn print_table(p: &Prepared, r: &run::RunResult, wall: f64) -> Result<(), Failure> {
    outln!(
        "{} — {:.1} s simulated in {:.2} s wall",
        p.scenario.name,
        p.steps as f64 * p.scenario.dt,
        wall
    );
    outln!(
        "{:<14} {:>10} {:>11} {:>9} {:>9} {:>10} {:>7} {:>12}",
        "vehicle",
        "distance",
        "max speed",
        "max roll",
        "max tilt",
        "airborne",
        "rolled",
        "stopping"
    );
    for v in &r.vehicles {
        let s = &v.summary;
        let stop = match (s.brake_speed_mps, s.stopping_distance_m) {
            (Some(_), Some(d)) => format!("{d:.2} m"),
            (Some(_), None) => "no stop".to_string(),
            _ => "-".to_string(),
        };
        outln!(
            "{:<14} {:>8.1} m {:>6.1} km/h {:>5.1} deg {:>5.1} deg {:>8.2} s {:>7} {:>12}",
            s.name,
            s.distance_m,
            s.max_speed_mps * 3.6,
            s.max_roll_deg,
            s.max_tilt_deg,
            s.airborne_s,
            if s.rolled_over { "yes" } else { "no" },
            stop
        );
    }
    Ok(())
}
