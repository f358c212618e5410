//! `hydro-headless`: run a scenario without a window.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};
use hydro_headless::{coefficients, plot, scenario_tests, validation_report};
use hydro_scenario::{fleet, run, scenario, sweep};

/// Exit code for bad input (unreadable, malformed or physically invalid files).
const EXIT_BAD_INPUT: u8 = 2;
/// Exit code for a simulation that diverged.
const EXIT_DIVERGED: u8 = 3;
/// Exit code for a run stopped by SIGINT or SIGTERM (128 + SIGINT, as shells report it).
const EXIT_INTERRUPTED: u8 = 130;

/// Set by the SIGINT/SIGTERM handler; the run stops before its next step.
static STOP: AtomicBool = AtomicBool::new(false);

#[derive(Parser)]
#[command(
    name = "hydro-headless",
    version,
    about = "Run bevy_hydrodynamics scenarios without a window"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario; writes DIR/telemetry.csv and DIR/summary.json (a fleet: DIR/fleet.json
    /// and DIR/vehicles/NAME/telemetry.csv and summary.json for each vehicle).
    Run {
        /// Scenario file (RON).
        scenario: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Override the scenario's step (s).
        #[arg(long, allow_negative_numbers = true)]
        dt: Option<f64>,
        /// Override the scenario's duration (s).
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Override any scenario field, PATH=VALUE (e.g. `inputs[0].commands.rudder=0.2`); a PATH starting
        /// with `vehicle.` overrides the vehicle file (e.g. `vehicle.buoyancy.force=299`).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// Run a parameter sweep (SWEEP.ron: a base scenario and axes over `--set` paths) on every
    /// core; writes DIR/results.csv and each run's DIR/runs/NNNNNN/result.json. Runs already
    /// done with the same overrides are skipped.
    Sweep {
        /// Sweep file (RON).
        sweep: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
        /// Threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        jobs: usize,
    },
    /// Run every scenario with expectations (`expect: [...]`) among PATHS (files, or folders
    /// searched for scenario files) on every core, print each check (measured, expected,
    /// ok or FAILED) and exit 1 when a check or a run fails (2: a file is malformed).
    Test {
        /// Scenario files or folders.
        #[arg(required = true)]
        paths: Vec<PathBuf>,
        /// Also write a JUnit XML report here (one testsuite per scenario, one testcase per
        /// check).
        #[arg(long, value_name = "FILE.xml")]
        junit: Option<PathBuf>,
        /// Only the scenarios and checks whose `scenario :: check` contains this text.
        #[arg(long)]
        filter: Option<String>,
        /// Threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        jobs: usize,
    },
    /// Write the validation report (docs/validation.md and its figures, docs/validation/*.png)
    /// from the runs of the scenarios in a folder: each seed vehicle's checks (expected, ours,
    /// deviation, pass, source) beside the figures the seeds draw. Exits 1 when a check fails
    /// (the report is written all the same).
    Validate {
        /// The scenarios' folder.
        #[arg(default_value = "assets/scenarios")]
        scenarios: PathBuf,
        /// The report to write (its figures go to the folder of its name beside it).
        #[arg(long, default_value = "docs/validation.md")]
        out: PathBuf,
        /// Where the figures' runs write their telemetry.
        #[arg(long, default_value = "out/validation")]
        runs: PathBuf,
        /// Threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        jobs: usize,
    },
    /// Print the coefficient table of a vehicle file (for a geometry vehicle: derived from its
    /// hull and fins).
    Coefficients {
        /// Vehicle file (RON).
        vehicle: PathBuf,
        /// `text` (a table) or `ron` (a coefficient-model vehicle file on standard output).
        #[arg(long, value_enum, default_value = "text")]
        format: coefficients::Format,
        /// Override any vehicle field, PATH=VALUE.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// Draw a figure (PNG) from one or more telemetry files, one line each, labelled by the
    /// folder each file is in.
    Plot {
        /// `track` (north against east, equal scales) or `depth` (depth and pitch against time).
        figure: plot::Figure,
        /// Telemetry files (`telemetry.csv` written by `run`).
        #[arg(required = true)]
        telemetry: Vec<PathBuf>,
        /// The PNG to write.
        #[arg(long)]
        out: PathBuf,
        /// Title above the figure.
        #[arg(long, default_value = "")]
        title: String,
        /// A scenario whose path (waypoints, circles, goto targets, stations) the track figure
        /// draws under the runs.
        #[arg(long)]
        scenario: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scenario,
            out,
            dt,
            duration,
            mut set,
        } => {
            set.extend(dt.map(|v| format!("dt={v}")));
            set.extend(duration.map(|v| format!("duration={v}")));
            run_scenario(&scenario, &out, &set)
        }
        Command::Sweep { sweep, out, jobs } => run_sweep(&sweep, &out, jobs),
        Command::Test {
            paths,
            junit,
            filter,
            jobs,
        } => run_tests(&paths, junit.as_deref(), filter.as_deref(), jobs),
        Command::Validate {
            scenarios,
            out,
            runs,
            jobs,
        } => validate(&scenarios, &out, &runs, jobs),
        Command::Coefficients {
            vehicle,
            format,
            set,
        } => print_coefficients(&vehicle, format, &set),
        Command::Plot {
            figure,
            telemetry,
            out,
            title,
            scenario,
        } => draw(figure, &telemetry, &out, &title, scenario.as_deref()),
    }
}

fn draw(
    figure: plot::Figure,
    telemetry: &[PathBuf],
    out: &std::path::Path,
    title: &str,
    scenario: Option<&std::path::Path>,
) -> ExitCode {
    let overlay = match scenario.map(|p| scenario::load(p, &[])) {
        None => plot::Overlay::default(),
        Some(Ok(loaded)) => plot::Overlay::of_scenario(&loaded),
        Some(Err(e)) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    match plot::plot(figure, telemetry, out, title, &overlay) {
        Ok(()) => {
            println!("wrote {}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}

/// A progress bar of `len` runs on standard error (hidden when it is no terminal).
fn progress_bar(len: usize, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
        "{{bar:40}} {{pos}}/{{len}} {what}  {{per_sec}}  elapsed {{elapsed}}  left {{eta}}"
    )) {
        bar.set_style(style);
    }
    bar
}

fn run_sweep(path: &std::path::Path, out: &std::path::Path, jobs: usize) -> ExitCode {
    let loaded = match sweep::Sweep::load(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let bar = progress_bar(loaded.runs.len(), "runs");
    let outcome = sweep::run_sweep(&loaded, out, jobs, &|| bar.inc(1));
    bar.finish_and_clear();
    match outcome {
        Ok(o) => {
            println!(
                "runs               {} ({} ok, {} failed or diverged, {} already done)",
                o.runs,
                o.ok,
                o.runs - o.ok,
                o.skipped
            );
            println!("wrote              {}", out.join("results.csv").display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}

/// Exit code for a failed check or run of `test`.
const EXIT_CHECK_FAILED: u8 = 1;

/// The scenarios among `paths` loaded for `test` and `validate` (those `filter` selects);
/// every file's error printed and exit 2 when one fails to load.
fn load_plan(paths: &[PathBuf], filter: Option<&str>) -> Result<scenario_tests::Plan, ExitCode> {
    let files = scenario_tests::collect(paths).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(EXIT_BAD_INPUT)
    })?;
    let plan = scenario_tests::plan(&files, filter);
    for e in &plan.errors {
        eprintln!("error: {e}");
    }
    if !plan.errors.is_empty() {
        return Err(ExitCode::from(EXIT_BAD_INPUT));
    }
    Ok(plan)
}

/// Runs the planned scenarios' checks with a progress bar, SIGINT and SIGTERM stopping them.
fn run_plan(
    plan: Vec<hydro_scenario::check::Prepared>,
    jobs: usize,
    filter: Option<&str>,
) -> Result<Vec<hydro_scenario::check::ScenarioReport>, ExitCode> {
    catch_signals();
    let bar = progress_bar(plan.len(), "scenarios");
    let reports = scenario_tests::run(plan, jobs, filter, &STOP, &|| bar.inc(1));
    bar.finish_and_clear();
    reports.map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(EXIT_BAD_INPUT)
    })
}

fn run_tests(
    paths: &[PathBuf],
    junit: Option<&std::path::Path>,
    filter: Option<&str>,
    jobs: usize,
) -> ExitCode {
    let plan = match load_plan(paths, filter) {
        Ok(plan) => plan,
        Err(code) => return code,
    };
    for p in plan.without.iter().filter(|p| paths.contains(p)) {
        eprintln!("note: {} holds no expectations; skipped", p.display());
    }
    if plan.scenarios.is_empty() {
        eprintln!(
            "error: no scenario with expectations (`expect: [...]`) among the paths given{}",
            filter
                .map(|f| format!(" matches `{f}`"))
                .unwrap_or_default()
        );
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    println!(
        "running {} scenario(s) ({} without expectations skipped)\n",
        plan.scenarios.len(),
        plan.without.len()
    );
    let reports = match run_plan(plan.scenarios, jobs, filter) {
        Ok(r) => r,
        Err(code) => return code,
    };
    println!("{}", hydro_scenario::check::Table(&reports));
    if let Some(path) = junit {
        let written = scenario_tests::junit(&reports).and_then(|xml| {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
            }
            hydro_scenario::atomic::write_bytes_atomically(path, xml.as_bytes())
                .map_err(|e| e.to_string())
        });
        match written {
            Ok(()) => println!("wrote {}", path.display()),
            Err(e) => {
                eprintln!("error: {}: {e}", path.display());
                return ExitCode::from(EXIT_BAD_INPUT);
            }
        }
    }
    if STOP.load(Ordering::Relaxed) {
        return ExitCode::from(EXIT_INTERRUPTED);
    }
    match reports.iter().all(|r| r.passed()) {
        true => ExitCode::SUCCESS,
        false => ExitCode::from(EXIT_CHECK_FAILED),
    }
}

fn validate(
    scenarios: &std::path::Path,
    out: &std::path::Path,
    runs: &std::path::Path,
    jobs: usize,
) -> ExitCode {
    let plan = match load_plan(&[scenarios.to_path_buf()], None) {
        Ok(plan) => plan,
        Err(code) => return code,
    };
    let names: Vec<(String, String)> = plan
        .scenarios
        .iter()
        .map(|p| {
            let vehicle = match &p.loaded {
                fleet::Loaded::One(one) => validation_report::stem(&one.vehicle_path),
                fleet::Loaded::Fleet(f) => f.members.first().map_or_else(String::new, |m| {
                    validation_report::stem(&m.loaded.vehicle_path)
                }),
            };
            (validation_report::stem(&p.path), vehicle)
        })
        .collect();
    let reports = match run_plan(plan.scenarios, jobs, None) {
        Ok(r) => r,
        Err(code) => return code,
    };
    let failed = reports.iter().any(|r| !r.passed());
    let entries: Vec<validation_report::Entry> = names
        .into_iter()
        .zip(reports)
        .map(|((name, vehicle), report)| validation_report::Entry {
            name,
            vehicle,
            report,
        })
        .collect();
    if STOP.load(Ordering::Relaxed) {
        eprintln!("error: interrupted: the report and its figures are left as they were");
        return ExitCode::from(EXIT_INTERRUPTED);
    }
    let figures_name = validation_report::stem(out);
    let figures = out.with_file_name(&figures_name);
    if let Err(e) = validation_report::draw_figures(scenarios, runs, &figures) {
        eprintln!("error: {e}");
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    let md = validation_report::markdown(&entries, &figures_name);
    if let Err(e) = hydro_scenario::atomic::write_bytes_atomically(out, md.as_bytes()) {
        eprintln!("error: {}: {e}", out.display());
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    println!("wrote {} and {}/*.png", out.display(), figures.display());
    if failed {
        eprintln!(
            "error: some checks fail (see the report, or run `hydro-headless test {}`)",
            scenarios.display()
        );
        return ExitCode::from(EXIT_CHECK_FAILED);
    }
    ExitCode::SUCCESS
}

fn print_coefficients(
    path: &std::path::Path,
    format: coefficients::Format,
    overrides: &[String],
) -> ExitCode {
    let vehicle = match bevy_hydrodynamics::files::load_vehicle(path, overrides) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let text = match format {
        coefficients::Format::Text => coefficients::as_text(&vehicle),
        coefficients::Format::Ron => coefficients::as_ron(&vehicle),
    };
    match text {
        Ok(t) => {
            print!("{t}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            ExitCode::from(EXIT_BAD_INPUT)
        }
    }
}

fn run_scenario(path: &std::path::Path, out: &std::path::Path, overrides: &[String]) -> ExitCode {
    let loaded = match fleet::load_any(path, overrides) {
        Ok(fleet::Loaded::One(l)) => *l,
        Ok(fleet::Loaded::Fleet(f)) => return run_fleet(*f, out),
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let columns = hydro_scenario::telemetry::csv_header(&loaded.vehicle)
        .split(',')
        .count();
    let bytes = loaded.scenario.telemetry_bytes(columns);
    if bytes > 1e9 {
        eprintln!(
            "warning: this run writes about {:.1} GB of telemetry ({} steps, a row every {}); raise `record.every` to write less",
            bytes / 1e9,
            loaded.scenario.steps(),
            loaded.scenario.record.every
        );
    }
    catch_signals();
    let outcome = match run::run_to_dir_until(loaded, out, &STOP) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: cannot write output: {e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let s = &outcome.summary;
    println!("vehicle            {}", s.vehicle.escape_debug());
    println!("steps              {} ({} s)", s.steps, s.duration);
    println!("steady u           {:.4} m/s", s.steady_u);
    println!("steady v           {:.4} m/s", s.steady_v);
    println!("steady yaw rate    {:.4} deg/s", s.steady_yaw_rate_deg);
    match s.turning_diameter {
        Some(d) => println!("turning diameter   {d:.3} m"),
        None => println!("turning diameter   - (not turning)"),
    }
    println!("final depth change {:.4} m", s.final_depth_change);
    println!("max depth change   {:.4} m", s.max_depth_excursion);
    println!("max |pitch|        {:.4} deg", s.max_abs_pitch_deg);
    for (channel, steps) in &s.clamped {
        let channel = channel.escape_debug();
        eprintln!("warning: `{channel}` was commanded beyond its range (clamped) in {steps} steps");
    }
    println!("wrote              {}", out.display());
    if let Some(i) = &s.interrupted {
        eprintln!(
            "error: interrupted after step {} (t = {} s); the telemetry and the summary hold the steps run",
            i.step, i.t
        );
        return ExitCode::from(EXIT_INTERRUPTED);
    }
    if let Some(d) = &s.diverged {
        eprintln!(
            "error: vehicle `{}` diverged at step {} (t = {} s): {}; kept the rows recorded so far",
            d.vehicle.escape_debug(),
            d.step,
            d.t,
            d.reason.escape_debug()
        );
        return ExitCode::from(EXIT_DIVERGED);
    }
    ExitCode::SUCCESS
}

/// Sets [`STOP`] on SIGINT and SIGTERM.
fn catch_signals() {
    if let Err(e) = ctrlc::set_handler(|| STOP.store(true, Ordering::Relaxed)) {
        eprintln!("warning: cannot catch SIGINT/SIGTERM ({e}): a killed run leaves no summary");
    }
}

/// Runs a fleet: every vehicle to the end (a diverged one stopped, exit code 3 at the end).
fn run_fleet(loaded: fleet::LoadedFleet, out: &std::path::Path) -> ExitCode {
    catch_signals();
    let outcome = match hydro_scenario::run::run_fleet_to_dir(loaded, out, &STOP) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: cannot write output: {e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let r = &outcome.report;
    println!(
        "vehicles           {} ({} diverged)",
        r.vehicles.len(),
        r.diverged.len()
    );
    println!("steps              {} ({} s)", r.steps, r.duration);
    for s in &outcome.summaries {
        println!(
            "  {:<16} steady speed {:.4} m/s, final depth change {:.4} m",
            s.vehicle, s.steady_speed, s.final_depth_change
        );
    }
    println!("wrote              {}", out.display());
    if let Some(i) = &r.interrupted {
        eprintln!(
            "error: interrupted after step {} (t = {} s); the telemetry and the summaries hold the steps run",
            i.step, i.t
        );
        return ExitCode::from(EXIT_INTERRUPTED);
    }
    for d in &r.diverged {
        eprintln!(
            "error: vehicle `{}` diverged at step {} (t = {} s): {}; it was stopped, the others ran on",
            d.vehicle.escape_debug(),
            d.step,
            d.t,
            d.reason.escape_debug()
        );
    }
    if r.diverged.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_DIVERGED)
    }
}
