//! Many vehicles in one world (`fleet` in a scenario): they collide with each other, each is
//! recorded on its own, bad fleets are load errors, reruns give the same bytes.

mod common;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use hydro_scenario::fleet::{self, Loaded, LoadedFleet};
use hydro_scenario::run::FleetOutcome;
use hydro_scenario::run::run_to_dir;
use hydro_scenario::simulation::Simulation;
use hydro_scenario::telemetry::csv_header;

fn fleet_file() -> PathBuf {
    common::assets().join("scenarios/remus_fleet.ron")
}

fn load(overrides: &[&str]) -> Result<Loaded, String> {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    fleet::load_any(&fleet_file(), &o).map_err(|e| e.to_string())
}

fn load_fleet(overrides: &[&str]) -> LoadedFleet {
    match load(overrides) {
        Ok(Loaded::Fleet(f)) => *f,
        Ok(Loaded::One(_)) => panic!("loaded as one vehicle"),
        Err(e) => panic!("{e}"),
    }
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hydro-fleet-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run(overrides: &[&str], dir: &Path) -> FleetOutcome {
    hydro_scenario::run::run_fleet_to_dir(load_fleet(overrides), dir, &AtomicBool::new(false))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The bytes of the file at `p`.
fn read(p: PathBuf) -> Vec<u8> {
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// (t, north, east, u) of every row of a vehicle's telemetry.
fn track(dir: &Path, name: &str) -> Vec<[f64; 4]> {
    let text = std::fs::read_to_string(dir.join("vehicles").join(name).join("telemetry.csv"))
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    text.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|v| v.parse().expect("a number")).collect();
            [c[0], c[1], c[2], c[7]]
        })
        .collect()
}

/// `red` and `blue` meet nose to nose after about 3 s: the contact stops them (a lone
/// vehicle of the grid still runs at over 1.2 m/s then), they never pass through each other,
/// slide off and end up metres apart.
#[test]
fn the_head_on_pair_collides_and_parts() {
    let dir = temp_dir("collide");
    let outcome = run(&["record.every=1"], &dir);
    assert!(outcome.report.diverged.is_empty(), "{:?}", outcome.report);
    let (red, blue, lone) = (
        track(&dir, "red"),
        track(&dir, "blue"),
        track(&dir, "grid_0_0"),
    );
    assert_eq!(red.len(), 3001);
    let window = |t: f64| (2.5..4.0).contains(&t);
    let slowest = |rows: &[[f64; 4]]| {
        rows.iter()
            .filter(|r| window(r[0]))
            .map(|r| r[3])
            .fold(f64::INFINITY, f64::min)
    };
    assert!(
        slowest(&red) < 0.5 && slowest(&blue) < 0.5,
        "the contact stops them"
    );
    assert!(
        slowest(&lone) > 1.2,
        "a lone vehicle runs on: {}",
        slowest(&lone)
    );
    let distance = |a: &[f64; 4], b: &[f64; 4]| (a[1] - b[1]).hypot(a[2] - b[2]);
    let closest = red
        .iter()
        .zip(&blue)
        .map(|(a, b)| distance(a, b))
        .fold(f64::INFINITY, f64::min);
    // without the contact their paths cross 2 cm apart; the hull is 0.191 m across
    assert!(closest > 0.2, "they passed through each other: {closest} m");
    let last = distance(&red[3000], &blue[3000]);
    assert!(last > 5.0, "they parted: {last} m apart at the end");
}

/// A vehicle far from the others gives the bytes of the same vehicle run alone.
#[test]
fn a_lone_member_records_what_a_one_vehicle_run_does() {
    lone_member_against_one_vehicle("lone", &[]);
}

/// The fleet's `integrator` steps every member: with one evaluation per step, `grid_0_0`
/// records what a one-vehicle run stepped so does, and not what the midpoint rule gives.
#[test]
fn a_fleet_steps_its_members_by_its_integrator() {
    let euler = lone_member_against_one_vehicle("euler", &["integrator=SemiImplicitEuler"]);
    let midpoint = temp_dir("midpoint");
    run(&["fleet.vehicles=[]", "duration=1"], &midpoint);
    let first_second = |t: Vec<u8>| {
        String::from_utf8(t)
            .expect("text")
            .lines()
            .take(11)
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_ne!(
        first_second(read(euler.join("vehicles/grid_0_0/telemetry.csv"))),
        first_second(read(midpoint.join("vehicles/grid_0_0/telemetry.csv"))),
        "the fleet's integrator was not used"
    );
}

/// Runs the fleet with `overrides` into a new folder, `grid_0_0` (a lone vehicle there) and
/// `remus_straight.ron` 20 m deep with the same overrides alone; asserts both telemetry files
/// are the same bytes and returns the fleet's folder.
fn lone_member_against_one_vehicle(name: &str, overrides: &[&str]) -> PathBuf {
    let dir = temp_dir(name);
    run(overrides, &dir);
    let single = temp_dir(&format!("{name}-single"));
    let mut o = vec!["initial.position[2]=20", "duration=30", "record.every=10"];
    o.extend_from_slice(overrides);
    let alone = common::scenario("remus_straight.ron", &o);
    run_to_dir(alone, &single).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        read(single.join("telemetry.csv")) == read(dir.join("vehicles/grid_0_0/telemetry.csv")),
        "grid_0_0's telemetry differs from the one-vehicle run's"
    );
    dir
}

/// `step_with` changes each member's commands on its own: the grid vehicle given a rudder
/// turns, the others move to the bit as under the plain schedule of `step`.
#[test]
fn step_with_commands_each_member_on_its_own() {
    let (mut plain, mut changed) = (
        Simulation::fleet(load_fleet(&[])),
        Simulation::fleet(load_fleet(&[])),
    );
    let turner = changed
        .members
        .iter()
        .position(|m| m.name == "grid_1_2")
        .expect("grid_1_2 in the fleet");
    let rudder = changed.members[turner]
        .loaded
        .vehicle
        .actuators
        .channel("rudder")
        .expect("REMUS has a rudder");
    for _ in 0..300 {
        plain.step();
        changed.step_each(|i, commands| {
            if i == turner {
                commands[rudder] = 0.2;
            }
        });
    }
    for i in 0..plain.members.len() {
        let (a, b) = (plain.row_of(i), changed.row_of(i));
        if i == turner {
            // a positive rudder turns to port (r < 0): harder than under the schedule's
            // amidships rudder, which already yaws REMUS a little (r ≈ −0.08 rad/s at 3 s)
            let (r_plain, r_turn) = (a.nu[5], b.nu[5]);
            assert!(
                r_turn < r_plain - 0.05,
                "r {r_turn} against {r_plain} rad/s"
            );
            assert!(
                b.eta[5] < a.eta[5],
                "ψ {} against {} rad",
                b.eta[5],
                a.eta[5]
            );
        } else {
            assert_eq!((a.eta, a.nu), (b.eta, b.nu), "{}", plain.members[i].name);
        }
    }
}

/// One folder per vehicle, the one-vehicle run's columns, a summary named after the vehicle;
/// `fleet.json` lists them in the fleet's order (vehicles, then grids).
#[test]
fn each_vehicle_has_its_telemetry_and_summary() {
    let dir = temp_dir("layout");
    let outcome = run(&[], &dir);
    let names: Vec<&str> = outcome
        .report
        .vehicles
        .iter()
        .map(|v| v.name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "red", "blue", "grid_0_0", "grid_0_1", "grid_0_2", "grid_1_0", "grid_1_1", "grid_1_2"
        ]
    );
    let header = csv_header(&common::vehicle("remus100.ron", &[]));
    for v in &outcome.report.vehicles {
        let csv =
            std::fs::read_to_string(dir.join(v.telemetry.as_deref().expect("a telemetry path")))
                .expect("telemetry");
        assert_eq!(csv.lines().next(), Some(header.as_str()), "{}", v.name);
        assert_eq!(csv.lines().count(), 302, "{}: header and 301 rows", v.name);
        let summary =
            std::fs::read_to_string(dir.join(v.summary.as_deref().expect("a summary path")))
                .expect("summary");
        assert!(summary.contains(&format!("\"vehicle\": \"{}\"", v.name)));
        assert_eq!((v.steps, v.diverged), (3000, false));
    }
    let json = std::fs::read_to_string(dir.join("fleet.json")).expect("fleet.json");
    assert!(
        json.contains("\"vehicles/grid_1_2/telemetry.csv\""),
        "{json}"
    );
    // the grid: rows 10 m apart along north, columns 5 m apart along east
    let first = |name: &str| track(&dir, name)[0];
    assert_eq!(first("grid_1_2")[1..3], [10.0, 10.0]);
}

/// Two runs of the fleet write the same bytes, every file.
#[test]
fn two_fleet_runs_give_identical_bytes() {
    let (a, b) = (temp_dir("det-a"), temp_dir("det-b"));
    run(&[], &a);
    run(&[], &b);
    let mut files = vec![PathBuf::from("fleet.json")];
    for name in ["red", "blue", "grid_0_0", "grid_1_2"] {
        for f in ["telemetry.csv", "summary.json"] {
            files.push(Path::new("vehicles").join(name).join(f));
        }
    }
    for f in files {
        let read = |d: &Path| std::fs::read(d.join(&f)).expect("written");
        assert!(read(&a) == read(&b), "{} differs", f.display());
    }
}

/// A vehicle placed inside another is a load error naming the file, the field that placed
/// it and both vehicles.
#[test]
fn overlapping_vehicles_are_a_load_error() {
    let e = load(&["fleet.vehicles[1].initial.position[1]=45.5"]).expect_err("overlap");
    for part in [
        "remus_fleet.ron",
        "fleet.vehicles[1].initial.position",
        "`blue`",
        "`red`",
        "overlap",
    ] {
        assert!(e.contains(part), "`{part}` missing from: {e}");
    }
    let e = load(&["fleet.grids[0].spacing[1]=0.1"]).expect_err("overlap");
    for part in ["fleet.grids[0].spacing", "`grid_0_1`", "`grid_0_0`"] {
        assert!(e.contains(part), "`{part}` missing from: {e}");
    }
}

/// Names are unique and fit for folder names; an empty fleet is an error.
#[test]
fn bad_names_and_empty_fleets_are_load_errors() {
    let e = load(&["fleet.vehicles[1].name=red"]).expect_err("duplicate");
    assert!(
        e.contains("fleet.vehicles[1].name") && e.contains("`red` is already"),
        "{e}"
    );
    let e = load(&["fleet.vehicles[1].name=../x"]).expect_err("a path");
    assert!(e.contains("fleet.vehicles[1].name"), "{e}");
    let e = load(&["fleet.vehicles=[]", "fleet.grids=[]"]).expect_err("empty");
    assert!(e.contains("0 vehicles"), "{e}");
    // the one-vehicle loader refuses a fleet, naming the way to run it
    let e = common::load_error_at(&fleet_file(), &[]);
    assert!(e.contains("fleet") && e.contains("load_any"), "{e}");
}

/// A random spread: the same seed, the same positions, inside the box; a member's error names
/// it.
#[test]
fn a_spread_is_drawn_from_its_seed() {
    let spread = "fleet.spreads=[{\"each\":{\"name\":\"s\"},\"count\":5,\"seed\":7,\"min\":[200.0,0.0,10.0],\"max\":[300.0,100.0,40.0],\"yaw\":[-3.0,3.0]}]";
    let positions = |seed: &str| {
        let f = load_fleet(&[spread, seed]);
        f.members
            .iter()
            .filter(|m| m.name.starts_with("s_"))
            .map(|m| m.loaded.scenario.initial.position)
            .collect::<Vec<_>>()
    };
    let a = positions("fleet.spreads[0].seed=7");
    assert_eq!(a.len(), 5);
    assert_eq!(a, positions("fleet.spreads[0].seed=7"));
    assert_ne!(a, positions("fleet.spreads[0].seed=8"));
    for p in &a {
        assert!((200.0..=300.0).contains(&p[0]) && (0.0..=100.0).contains(&p[1]));
        assert!((10.0..=40.0).contains(&p[2]));
    }
}

/// A vehicle that diverges is stopped and named; the others run to the end.
#[test]
fn a_diverged_vehicle_stops_alone() {
    let dir = temp_dir("diverge");
    // blue starts spinning at 60 rad/s, past the 50 rad/s limit
    let outcome = run(&["fleet.vehicles[1].initial.velocity[3]=60"], &dir);
    let r = &outcome.report;
    assert_eq!(r.diverged.len(), 1, "{r:?}");
    assert_eq!(r.diverged[0].vehicle, "blue");
    let blue = &r.vehicles[1];
    assert!(blue.diverged && blue.steps < 10, "{blue:?}");
    assert!(
        r.vehicles
            .iter()
            .filter(|v| v.name != "blue")
            .all(|v| v.steps == 3000)
    );
    let summary =
        std::fs::read_to_string(dir.join(blue.summary.as_deref().expect("a summary path")))
            .expect("summary");
    assert!(summary.contains("angular speed"), "{summary}");
}

/// A signal before the first step: every vehicle keeps its first row and says where it
/// stopped, and so does `fleet.json`.
#[test]
fn an_interrupted_fleet_says_so_for_every_vehicle() {
    let dir = temp_dir("stop");
    let outcome =
        hydro_scenario::run::run_fleet_to_dir(load_fleet(&[]), &dir, &AtomicBool::new(true))
            .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(outcome.report.steps, 0);
    assert!(outcome.report.interrupted.is_some());
    for (v, s) in outcome.report.vehicles.iter().zip(&outcome.summaries) {
        assert_eq!(s.interrupted.map(|i| i.step), Some(0), "{}", v.name);
        assert_eq!(track(&dir, &v.name).len(), 1, "{}: the first row", v.name);
    }
}

/// Vehicles of a spread drawn on top of each other: the error names the spread's seed.
#[test]
fn an_overlapping_spread_names_its_seed() {
    let spread = "fleet.spreads=[{\"each\":{\"name\":\"s\"},\"count\":40,\"seed\":1,\"min\":[200.0,0.0,10.0],\"max\":[201.0,1.0,11.0]}]";
    let e = load(&[spread]).expect_err("overlap");
    assert!(
        e.contains("fleet.spreads[0].seed") && e.contains("`s_"),
        "{e}"
    );
}
