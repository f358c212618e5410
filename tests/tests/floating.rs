//! Buoyancy at the waterline through the whole stack: bodies find their draft and trim.

mod common;

use hydro_scenario::scenario::InputSchedule;
use hydro_scenario::simulation::Simulation;

fn sphere_sim(density_ratio: f64, depth: f64, seconds: f64) -> Simulation {
    // sphere.ron: r = 0.1 m, neutrally buoyant; a lighter sphere has less mass (and inertia)
    let v = common::vehicle("sphere.ron", &[]);
    let mass = v.mass() * density_ratio;
    let inertia = v.spec.rigid_body.inertia[0] * density_ratio;
    let v = common::vehicle(
        "sphere.ron",
        &[
            &format!("rigid_body.mass={mass}"),
            &format!("rigid_body.inertia=[{inertia},{inertia},{inertia}]"),
        ],
    );
    Simulation::new(common::custom(
        v,
        common::at([0.0, 0.0, depth], [0.0; 6]),
        vec![],
        seconds,
        0.01,
    ))
}

#[test]
fn a_neutral_sphere_rests_where_it_is_put() {
    let mut sim = sphere_sim(1.0, 2.0, 60.0);
    while sim.step < 6000 {
        assert!(sim.step().is_none());
    }
    let row = sim.row();
    assert!(
        (row.eta[2] - 2.0).abs() < 1e-6 && row.eta[0].abs() < 1e-6 && row.nu.norm() < 1e-7,
        "η = {}",
        row.eta
    );
}

#[test]
fn a_sphere_of_half_the_water_density_floats_half_out_and_its_heave_decays() {
    let radius = 0.1;
    let mut sim = sphere_sim(0.5, 0.3, 300.0);
    let (mut depths, mut swings) = (vec![], vec![]);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    while sim.step < 30_000 {
        assert!(sim.step().is_none(), "diverged");
        let z = sim.row().eta[2];
        depths.push(z);
        lo = lo.min(z);
        hi = hi.max(z);
        if sim.step.is_multiple_of(3000) {
            swings.push(hi - lo); // peak-to-peak over each 30 s
            (lo, hi) = (f64::INFINITY, f64::NEG_INFINITY);
        }
    }
    println!("peak-to-peak heave per 30 s [m]: {swings:.4?}");
    // it rose to the surface: the first swing spans the climb
    assert!(swings[0] > 0.25);
    // the oscillation decays
    for w in swings.windows(2).skip(1) {
        assert!(w[1] <= w[0] + 1e-9, "heave grows: {swings:?}");
    }
    // quadratic drag decays the amplitude like 1/t: from the 30–60 s window to the 270–300 s
    // one that is a factor 45/285 ≈ 0.16
    assert!(
        swings.last().is_some_and(|s| *s < 0.2 * swings[1]),
        "{swings:?}"
    );
    // and settles with the centre at the surface, to 1 % of the radius
    let last: f64 = depths[depths.len() - 1000..].iter().sum::<f64>() / 1000.0;
    assert!(
        last.abs() < 0.01 * radius,
        "centre {last} m below the surface"
    );
}

/// The free surface anywhere (`Environment::surface` = 2.5 m): the half-density sphere rises to
/// it and bobs exactly as it does to a surface at 0 m, shifted by 2.5 m (to f32's resolution of
/// the position), and settles with its centre there.
#[test]
fn a_surface_below_zero_depth_floats_the_sphere_the_same_way() {
    let mut at_zero = sphere_sim(0.5, 0.3, 60.0);
    let mut moved = sphere_sim(0.5, 2.8, 60.0);
    moved
        .app
        .insert_resource(bevy_hydrodynamics::WaterEnvironment(
            bevy_hydrodynamics::model::Environment {
                surface: 2.5,
                ..Default::default()
            },
        ));
    let mut worst: f64 = 0.0;
    let mut tail = vec![];
    while moved.step < 6000 {
        assert!(at_zero.step().is_none() && moved.step().is_none());
        let (a, b) = (at_zero.row().eta[2], moved.row().eta[2] - 2.5);
        worst = worst.max((a - b).abs());
        if moved.step > 5000 {
            tail.push(b);
        }
    }
    let settled = tail.iter().sum::<f64>() / tail.len() as f64;
    println!(
        "surface at 2.5 m: largest difference from the surface at 0 m {worst:e} m; centre {settled:e} m from the surface over the last 10 s"
    );
    assert!(
        worst < 1e-4,
        "the surface at 2.5 m floats it differently by {worst} m"
    );
    assert!(
        settled.abs() < 0.01 * 0.1,
        "centre {settled} m below the surface"
    );
}

/// Submerged fraction of a level capsule of radius `r` and cylinder length `l` \[m\] with its axis
/// `z` \[m\] below the surface, in closed form: the circle's segment along the cylinder and the
/// spherical cap of the two hemispheres, πh²(3r − h)/3 with h = r + z the submerged height.
fn capsule_fraction(r: f64, l: f64, z: f64) -> f64 {
    let h = (r + z).clamp(0.0, 2.0 * r);
    let segment = r * r * ((r - h) / r).acos() - (r - h) * (2.0 * r * h - h * h).sqrt();
    let cap = std::f64::consts::PI * h * h * (3.0 * r - h) / 3.0;
    let whole = std::f64::consts::PI * r * r * l + 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    (segment * l + cap) / whole
}

/// One sample of the floating REMUS.
struct Sample {
    /// From the closed form at the capsule's mid-length depth (a second method).
    closed_form: f64,
    fraction: f64,
    freeboard: f64,
    pitch: f64,
    roll: f64,
    depth: f64,
}

#[test]
fn a_buoyant_remus_rises_and_floats_level_with_freeboard_for_ten_minutes() {
    let loaded = common::scenario(
        "remus_straight.ron",
        &[
            "initial.position=[0,0,5]",
            "initial.velocity=[0,0,0,0,0,0]",
            "duration=600",
        ],
    );
    let mut loaded = loaded;
    loaded.schedule = InputSchedule::new(
        &[common::commands(
            0.0,
            &[("rudder", 0.0), ("stern_plane", 0.0), ("propeller", 0.0)],
        )],
        &loaded.vehicle,
        loaded.initial_actuators.commands.clone(),
    )
    .expect("valid schedule");
    let vehicle = loaded.vehicle.clone();
    let mut sim = Simulation::new(loaded);
    let mut worst_speed: f64 = 0.0;
    // samples over the 5th and the 10th minute
    let mut windows: [Vec<Sample>; 2] = [vec![], vec![]];
    while sim.step < 60_000 {
        assert!(sim.step().is_none(), "diverged");
        let row = sim.row();
        worst_speed = worst_speed.max(row.nu.fixed_rows::<3>(0).norm());
        if sim.step == 6000 {
            assert!(row.eta[2] < 1.0, "rising: depth {} after 60 s", row.eta[2]);
        }
        let window = match sim.step {
            24_001..=30_000 => 0,
            54_001..=60_000 => 1,
            _ => continue,
        };
        let attitude = bevy_hydrodynamics::model::math::rzyx(row.eta[3], row.eta[4], row.eta[5]);
        let sub = vehicle.slices.submersion(&attitude, row.eta[2], 0.0);
        let freeboard = vehicle.slices.freeboard(&attitude, row.eta[2], 0.0);
        // the capsule's mid-length lies 0.054 m aft of the origin (0.611 m of 1.33 m from the
        // nose): depth z − x sin θ there; level to first order for |θ| < 3°
        let (r, l) = (0.5 * 0.191, 1.33 - 0.191);
        let z_mid = row.eta[2] + 0.054 * row.eta[4].sin();
        windows[window].push(Sample {
            closed_form: capsule_fraction(r, l, z_mid),
            fraction: sub.fraction,
            freeboard,
            pitch: row.eta[4].abs(),
            roll: row.eta[3].abs(),
            depth: row.eta[2],
        });
    }
    let mean = |w: &[Sample], f: fn(&Sample) -> f64| w.iter().map(f).sum::<f64>() / w.len() as f64;
    let largest =
        |w: &[Sample], f: fn(&Sample) -> f64| w.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
    let swing = |w: &[Sample]| largest(w, |s| s.depth) + largest(w, |s| -s.depth);
    let last = &windows[1];
    let (fraction, freeboard) = (mean(last, |s| s.fraction), mean(last, |s| s.freeboard));
    let max_pitch = largest(last, |s| s.pitch);
    let max_roll = largest(last, |s| s.roll);
    let (w, b) = (vehicle.mass() * 9.81, vehicle.spec.buoyancy.force);
    println!(
        "10th minute: mean submerged fraction {fraction:.4} (W/B = {:.4}), mean freeboard {freeboard:.4} m, max |pitch| {:.2}°, max |roll| {:.2}°, heave swing {:.4} m (5th minute {:.4} m), worst speed {worst_speed:.3} m/s",
        w / b,
        max_pitch.to_degrees(),
        max_roll.to_degrees(),
        swing(last),
        swing(&windows[0])
    );
    // floats: on average B·f = W, with part of the hull out of the water
    assert!(
        (fraction - w / b).abs() < 2e-3,
        "mean submerged fraction {fraction}, W/B = {}",
        w / b
    );
    // the same draft measured without the waterline code
    let closed_form = mean(last, |s| s.closed_form);
    println!("closed-form fraction at the mean draft {closed_form:.4}");
    assert!(
        (closed_form - w / b).abs() < 3e-3,
        "closed-form fraction {closed_form}, W/B = {}",
        w / b
    );
    assert!(freeboard > 0.0, "mean freeboard {freeboard} m");
    // level: trimmed within a few degrees (K_prop is off; CG below CB)
    assert!(
        max_pitch < 3f64.to_radians() && max_roll < 3f64.to_radians(),
        "pitch {max_pitch}, roll {max_roll}"
    );
    // bounded: nothing runs away, and the bobbing dies down rather than grows
    assert!(worst_speed < 1.0, "worst speed {worst_speed}");
    assert!(swing(last) <= swing(&windows[0]), "heave swing grew");
}
