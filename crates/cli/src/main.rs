//! `geosph`: SPH for large deformation of saturated soils under earthquake loading.
//!
//! A thin command-line layer over `geosph-io` (case files, output) and `geosph-sph` (the
//! solver). Exit codes: 0 success, 1 the run failed, 2 bad input, 130 interrupted (a
//! checkpoint was written; `geosph resume` continues).
//!
//! This file holds the argument schema, the errors sorted by exit code and the dispatch; each
//! subcommand is a file of `commands/`.

/// `println!` that never panics: a closed pipe (`geosph check CASE | head`) ends the output
/// quietly instead of aborting the program.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

mod commands;

use clap::{Parser, Subcommand};
use commands::run;
use geosph_io::InputError;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "geosph",
    version,
    about = "SPH for large deformation of saturated soils under earthquake loading"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case (the built-in quickstart case when no file is given).
    Run {
        /// Case file (TOML).
        case: Option<PathBuf>,
        /// Output folder (default: [output] directory, or <case>_out beside the case file).
        #[arg(short, long)]
        output: Option<PathBuf>,
        #[command(flatten)]
        flags: RunFlags,
        /// Run a model beyond the resource limits (5 million particles, 80 % of the
        /// machine's memory).
        #[arg(long)]
        force: bool,
    },
    /// Continue an interrupted or killed run from the newest usable checkpoint in its output
    /// folder; snapshots, probe and results files continue without gaps or duplicates.
    #[command(mut_arg("threads", |a| {
        a.help("Worker threads (default: all cores; results do not depend on it)")
    }))]
    #[command(mut_arg("checkpoint_every", |a| {
        a.help("Checkpoint schedule from here on (as for `run`)")
    }))]
    Resume {
        /// Output folder of the run.
        outdir: PathBuf,
        /// The case file, if it has moved since the run started (it must be the same case).
        #[arg(long)]
        case: Option<PathBuf>,
        #[command(flatten)]
        flags: RunFlags,
    },
    /// Time the standard performance workloads (output off) and print particle-steps per second.
    Bench {
        /// elastic-slope, liquefaction-slope, liquefied-slope (the same with its sand liquefied
        /// first), scaled, or all (default: the three slopes).
        #[arg(long)]
        workload: Option<String>,
        /// Steps to time.
        #[arg(long, default_value_t = 200)]
        steps: u64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Particle-count multiplier of the `scaled` workload (4, 16, 64, ...).
        #[arg(long, default_value_t = 4.0)]
        scale: f64,
        /// Print JSON lines instead of tables.
        #[arg(long)]
        json: bool,
    },
    /// Validate a case and print what a run would cost, without running it.
    Check {
        /// Case file (TOML).
        case: PathBuf,
        /// Check a model beyond the resource limits (5 million particles, 80 % of the
        /// machine's memory) instead of refusing it.
        #[arg(long)]
        force: bool,
    },
    /// Run a laboratory test on one material point (triaxial, simple shear, strain path) and
    /// write its history as CSV; cyclic tests print a one-line JSON summary on stdout.
    Element {
        /// Element-test spec (TOML, see docs/element-tests.md).
        spec: PathBuf,
        /// Output CSV file (default: <spec stem>.csv beside the spec).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Also draw the classic views of the test into this PNG file.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Draw the time-history figures (probes, toe, crest, r_u) of a run's output folder into
    /// OUTDIR/plots (also done at the end of every run).
    Plot {
        /// Output folder of a run (holds probes/ and results.csv).
        outdir: PathBuf,
    },
    /// Write a commented template case file to start from.
    Init {
        /// Name of the new case (writes NAME.toml; default `case`).
        name: Option<String>,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
    /// Inspect a ground-motion record (PEER .AT2, or a one- or two-column text series).
    Motion {
        #[command(subcommand)]
        action: MotionCommand,
    },
}

#[derive(Subcommand)]
enum MotionCommand {
    /// Print dt, points, duration, PGA, PGV, PGD, Arias intensity and D5-95 of a record.
    Info {
        #[command(flatten)]
        input: MotionInput,
    },
    /// Draw acceleration, velocity, displacement and the 5 %-damped response spectrum into a
    /// PNG file.
    Plot {
        #[command(flatten)]
        input: MotionInput,
        /// Output PNG file.
        #[arg(short, long)]
        output: PathBuf,
    },
}

/// The flags that `run` and `resume` share (`resume` words two of their help texts its own way).
#[derive(clap::Args)]
pub(crate) struct RunFlags {
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub(crate) threads: Option<usize>,
    /// Only print errors.
    #[arg(short, long)]
    pub(crate) quiet: bool,
    /// Write a checkpoint every so much simulated time (`0.5s`) or wall-clock time
    /// (`10min`), or `off`; Ctrl-C / SIGTERM always write one.
    #[arg(long, default_value = run::DEFAULT_CHECKPOINT_EVERY)]
    pub(crate) checkpoint_every: String,
}

/// A record file and how to read it.
#[derive(clap::Args)]
pub(crate) struct MotionInput {
    /// Record file: a path, or a name looked for in the folders of GEOSPH_MOTION_PATH.
    pub(crate) file: PathBuf,
    /// Units of the values: g, m/s2 or cm/s2.
    #[arg(long, default_value = "g")]
    pub(crate) units: String,
    /// Time step of a one-column text series, s (two columns give it; AT2 headers give it).
    #[arg(long)]
    pub(crate) dt: Option<f64>,
    /// Integrate without the baseline correction (linear velocity trend).
    #[arg(long)]
    pub(crate) no_baseline: bool,
}

/// Errors sorted by exit code, each with its chain of causes (printed by [`report`]).
pub(crate) enum Failure {
    /// Bad input: exit code 2.
    Input(anyhow::Error),
    /// The run failed: exit code 1.
    Run(anyhow::Error),
    /// Stopped by a signal after writing a checkpoint: exit code 130.
    Interrupted,
}

impl Failure {
    /// Bad input that this program describes itself (no typed error behind it).
    pub(crate) fn input(message: impl Into<String>) -> Self {
        Failure::Input(anyhow::Error::msg(message.into()))
    }
}

impl From<InputError> for Failure {
    fn from(e: InputError) -> Self {
        Failure::Input(e.into())
    }
}

/// An error and its causes as one text, each cause once. The typed errors of the libraries
/// often print their cause inside their own message and also return it as `source()`; a
/// cause whose text is already there is not repeated, any other is appended after `: `.
pub(crate) fn report(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    for cause in std::iter::successors(e.source(), |c| c.source()) {
        let more = cause.to_string();
        if !text.contains(&more) {
            text.push_str(": ");
            text.push_str(&more);
        }
    }
    text
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            case,
            output,
            flags,
            force,
        } => run::run(case.as_deref(), output.as_deref(), &flags, force),
        Command::Resume {
            outdir,
            case,
            flags,
        } => run::resume(&outdir, case.as_deref(), &flags),
        Command::Check { case, force } => commands::check::check(&case, force),
        Command::Bench {
            workload,
            steps,
            threads,
            scale,
            json,
        } => commands::bench::bench(workload.as_deref(), steps, threads, scale, json),
        Command::Init { name, force } => commands::init::init(name.as_deref(), force),
        Command::Plot { outdir } => commands::plot::plot(&outdir),
        Command::Element { spec, output, plot } => {
            commands::element::element(&spec, output.as_deref(), plot.as_deref())
        }
        Command::Motion { action } => match action {
            MotionCommand::Info { input } => commands::motion::info(&input),
            MotionCommand::Plot { input, output } => commands::motion::plot(&input, &output),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("error: {}", report(e.as_ref()));
            ExitCode::from(2)
        }
        Err(Failure::Run(e)) => {
            eprintln!("error: {}", report(e.as_ref()));
            ExitCode::from(1)
        }
        Err(Failure::Interrupted) => ExitCode::from(run::EXIT_INTERRUPTED),
    }
}

#[cfg(test)]
mod tests {
    use super::report;
    use std::fmt;

    /// An error that, like the `thiserror` errors of the libraries, prints its cause and also
    /// returns it as its source.
    #[derive(Debug)]
    struct Wrapping(std::io::Error);

    impl fmt::Display for Wrapping {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "checkpoint.gsck: {}", self.0)
        }
    }

    impl std::error::Error for Wrapping {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            Some(&self.0)
        }
    }

    #[test]
    fn a_cause_already_in_the_message_is_not_repeated() {
        let e = Wrapping(std::io::Error::other("No space left on device"));
        assert_eq!(report(&e), "checkpoint.gsck: No space left on device");
        let e = anyhow::Error::new(e).context("cannot write a checkpoint");
        assert_eq!(
            report(e.as_ref()),
            "cannot write a checkpoint: checkpoint.gsck: No space left on device"
        );
    }

    #[test]
    fn a_cause_not_in_the_message_is_kept() {
        let e = anyhow::Error::new(std::io::Error::other("permission denied"))
            .context("cannot write out/summary.json");
        assert_eq!(
            report(e.as_ref()),
            "cannot write out/summary.json: permission denied"
        );
        let flat = anyhow::anyhow!("no usable checkpoint in out/checkpoints");
        assert_eq!(
            report(flat.as_ref()),
            "no usable checkpoint in out/checkpoints"
        );
    }
}
