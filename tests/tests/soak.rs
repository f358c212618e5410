//! Soak: every shipped vehicle under random (seeded) inputs stays finite and bounded with flat
//! memory, and every neutral one left at rest stays where it is (< 1 mm an hour).
//!
//! `cargo test` runs a minute of each; the hour the README promises is
//! `cargo test -p hydro_tests --test soak -- --ignored`.

mod common;

use bevy_hydrodynamics::model::sensors::SplitMix64;
use hydro_scenario::scenario::InputStep;
use hydro_scenario::simulation::Simulation;

/// A simulated minute (in `cargo test`) and an hour (`--ignored`) \[s\].
const MINUTE: f64 = 60.0;
const HOUR: f64 = 3600.0;
const DT: f64 = 0.01;

fn shipped_vehicles() -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(common::assets().join("vehicles"))
        .expect("vehicles")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    files
}

/// Resident memory of this process [bytes] (Linux), 0 where unknown.
fn rss() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: u64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.parse().ok())
        .unwrap_or(0);
    pages * 4096
}

/// Random commands every 10 s for `duration`, each uniform over 1.2 × its channel's range
/// (so some are clamped), from `seed`.
fn random_inputs(
    vehicle: &bevy_hydrodynamics::model::VehicleModel,
    duration: f64,
    seed: u64,
) -> Vec<InputStep> {
    let mut rng = SplitMix64::new(seed);
    let mut steps = Vec::new();
    let mut t = 0.0;
    while t < duration {
        let commands = vehicle
            .actuators
            .channels
            .iter()
            .map(|c| {
                let (mid, half) = (0.5 * (c.max + c.min), 0.6 * (c.max - c.min));
                (c.name.clone(), mid + half * (2.0 * rng.uniform() - 1.0))
            })
            .collect();
        steps.push(InputStep {
            t,
            commands,
            allocation: None,
        });
        t += 10.0;
    }
    steps
}

/// Runs every shipped vehicle for `duration` under random inputs: no divergence, every state
/// finite, the position within the speed limit's reach, memory flat after the first tenth.
fn soak(duration: f64) {
    for file in shipped_vehicles() {
        let vehicle = common::vehicle(&file, &[]);
        let inputs = random_inputs(&vehicle, duration, 11);
        let start = [0.0, 0.0, 50.0];
        let loaded = common::custom(vehicle, common::at(start, [0.0; 6]), inputs, duration, DT);
        let steps = loaded.scenario.steps();
        let mut sim = Simulation::new(loaded);
        let mut warm = 0;
        while sim.step < steps {
            if let Some(d) = sim.step() {
                panic!("{file}: diverged: {d:?}");
            }
            let row = sim.row();
            assert!(
                row.eta.iter().chain(row.nu.iter()).all(|x| x.is_finite()),
                "{file} at t = {}: {row:?}",
                row.t
            );
            let moved = (row.eta.fixed_rows::<3>(0) - nalgebra::Vector3::from(start)).norm();
            assert!(
                moved <= 50.0 * row.t + 1e-9,
                "{file}: {moved} m at t = {}",
                row.t
            );
            if sim.step == steps / 10 {
                warm = rss();
            }
        }
        let grown = rss().saturating_sub(warm);
        assert!(
            grown < 8 << 20,
            "{file}: memory grew by {grown} bytes after the first tenth"
        );
    }
}

/// Every neutral shipped vehicle, left at rest at 50 m in the water its file is given for
/// (ρ_ref) for `duration`, moves less than 1 mm an hour, and never faster.
fn neutral_at_rest(duration: f64) {
    let mut neutral = 0;
    for file in shipped_vehicles() {
        let vehicle = common::vehicle(&file, &[]);
        if !vehicle.spec.buoyancy.neutral {
            continue;
        }
        neutral += 1;
        let start = [0.0, 0.0, 50.0];
        // neutral in the water its file is given for (the CyberSeal's is fresh)
        let density = vehicle.spec.resolved_reference_density().expect("valid");
        let mut loaded = common::custom(vehicle, common::at(start, [0.0; 6]), vec![], duration, DT);
        loaded.scenario.environment.density = density;
        let steps = loaded.scenario.steps();
        let mut sim = Simulation::new(loaded);
        // Rapier's f32 pose loses motions slower than an ulp a step, so the speed is checked
        // too: never faster than 1 mm an hour
        let mut fastest: f64 = 0.0;
        while sim.step < steps {
            assert!(sim.step().is_none(), "{file} diverged");
            fastest = fastest.max(sim.row().nu.fixed_rows::<3>(0).norm());
        }
        assert!(
            fastest < 1e-3 / HOUR,
            "{file}: moved at {fastest} m/s at rest"
        );
        let row = sim.row();
        let drift = (row.eta.fixed_rows::<3>(0) - nalgebra::Vector3::from(start)).norm();
        let allowed = 1e-3 * duration / HOUR;
        eprintln!("{file}: drifted {drift:e} m in {duration} s at rest");
        assert!(
            drift < allowed,
            "{file}: drifted {drift} m in {duration} s (< {allowed} m)"
        );
    }
    assert_eq!(neutral, 6, "the neutral vehicles shipped");
}

#[test]
fn a_minute_of_every_vehicle_stays_finite_and_bounded() {
    soak(MINUTE);
    neutral_at_rest(MINUTE);
}

#[test]
#[ignore = "an hour of every vehicle: cargo test -p hydro_tests --test soak -- --ignored"]
fn an_hour_of_every_vehicle_stays_finite_and_bounded() {
    soak(HOUR);
    neutral_at_rest(HOUR);
}
