//! The shipped depth-keeping policy against the autopilot and the zero action: REMUS 100 from
//! 10 m to 15 m in `remus_depth_policy.ron` (the trained policy on the stern planes),
//! `remus_depth_autopilot.ron` (the depth autopilot, seed 001 ch. 4's cascade) and
//! `gym_remus_depth.ron` (the stern planes at 0), each through Bevy + Rapier. Prints, for
//! each, the environment's return (`RemusDepth-v0`'s reward, `hydro_scenario::tasks`, paid
//! every 0.1 s from the state then and the stern-plane command of the period's last step) over
//! the environment's 20 s episode and over the 60 s run, the RMS and largest depth error over
//! 30–60 s, when the depth error stays within 0.25 m, and the largest |pitch|: a Markdown
//! table (docs/policies.md carries it).
//!
//! ```text
//! cargo run --release -p hydro_scenario --features policy --example policy_vs_autopilot
//! ```

use std::path::Path;
use std::process::ExitCode;

use hydro_scenario::scenario;
use hydro_scenario::simulation::Simulation;
use hydro_scenario::tasks::Goal;

/// The depth all three are judged against \[m\].
const TARGET: f64 = 15.0;

/// What one run measured.
struct Figures {
    return_20: f64,
    return_60: f64,
    rms: f64,
    max_error: f64,
    settled: Option<f64>,
    max_pitch: f64,
}

/// Runs `file` and measures it.
fn measure(file: &str) -> Result<Figures, String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/scenarios")
        .join(file);
    let loaded = scenario::load(&path, &[]).map_err(|e| e.to_string())?;
    let stern = (loaded.vehicle.actuators.channel("stern_plane")).ok_or("no stern plane")?;
    let high = [loaded.vehicle.actuators.channels[stern].max];
    let (steps, dt) = (loaded.scenario.steps(), loaded.scenario.dt);
    let mut sim = Simulation::new(loaded);
    let mut episode = Goal::Depth { target: TARGET }.episode(&sim.row().eta);
    let (mut total, mut return_20, mut tail, mut max_error, mut max_pitch) =
        (0.0, 0.0, Vec::new(), 0.0f64, 0.0f64);
    let mut settled: Option<f64> = None;
    for k in 1..=steps {
        if let Some(d) = sim.step() {
            return Err(format!("{file}: diverged: {d:?}"));
        }
        let row = sim.row();
        let (t, e) = (k as f64 * dt, row.eta[2] - TARGET);
        max_pitch = max_pitch.max(row.eta[4].abs());
        settled = match (e.abs() <= 0.25, settled) {
            (true, None) => Some(t),
            (true, s) => s,
            (false, _) => None,
        };
        if t >= 30.0 - 1e-9 {
            tail.push(e);
            max_error = max_error.max(e.abs());
        }
        if k % 10 == 0 {
            let (reward, _) = episode.reward(&row.eta, &[row.commands[stern]], &high);
            total += reward;
            if k == 2000 {
                return_20 = total;
            }
        }
    }
    let rms = (tail.iter().map(|e| e * e).sum::<f64>() / tail.len() as f64).sqrt();
    Ok(Figures {
        return_20,
        return_60: total,
        rms,
        max_error,
        settled,
        max_pitch,
    })
}

fn main() -> ExitCode {
    println!(
        "| REMUS 100, 10 m → 15 m | return, 20 s | return, 60 s | RMS depth error, 30–60 s | largest, 30–60 s | within 0.25 m from | largest pitch |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (name, file) in [
        (
            "trained policy (`remus_depth_policy.ron`)",
            "remus_depth_policy.ron",
        ),
        (
            "autopilot (`remus_depth_autopilot.ron`)",
            "remus_depth_autopilot.ron",
        ),
        ("zero action (`gym_remus_depth.ron`)", "gym_remus_depth.ron"),
    ] {
        match measure(file) {
            Ok(f) => println!(
                "| {name} | {:.1} | {:.1} | {:.3} m | {:.3} m | {} | {:.1}° |",
                f.return_20,
                f.return_60,
                f.rms,
                f.max_error,
                f.settled.map_or("never".into(), |t| format!("{t:.1} s")),
                f.max_pitch.to_degrees()
            ),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        }
    }
    ExitCode::SUCCESS
}
