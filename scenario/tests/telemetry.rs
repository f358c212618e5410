//! The telemetry's names and values agree: for every shipped one-vehicle scenario, the header
//! has as many columns as a row has values, at the start and after a step (with an autopilot,
//! sensors, an allocation or fins alike).

use std::path::Path;

use hydro_scenario::fleet::{Loaded, load_any};
use hydro_scenario::simulation::Simulation;
use hydro_scenario::telemetry::telemetry_header;

#[test]
fn every_scenarios_header_names_each_value_of_its_rows() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("assets/scenarios")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    files.sort();
    let mut checked = 0;
    for path in files {
        let loaded = match load_any(&path, &[]) {
            Ok(Loaded::One(l)) => *l,
            Ok(Loaded::Fleet(_)) => continue,
            Err(e) => panic!("{}: {e}", path.display()),
        };
        let header = telemetry_header(&loaded);
        let names = header.split(',').count();
        let mut sim = Simulation::new(loaded);
        let first = sim.row().csv_line();
        assert!(sim.step().is_none(), "{}: diverged", path.display());
        let after = sim.row().csv_line();
        for line in [first, after] {
            assert_eq!(
                line.trim_end().split(',').count(),
                names,
                "{}: {header}\n{line}",
                path.display()
            );
        }
        checked += 1;
    }
    assert!(checked >= 40, "only {checked} scenarios");
}
