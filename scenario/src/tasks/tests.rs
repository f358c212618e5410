use super::*;
use bevy_hydrodynamics::model::sensors::NoiseSpec;
use bevy_hydrodynamics::plugins::DepthSensor;
use nalgebra::{UnitQuaternion, Vector3};

/// A state at `(x, y, z)` with Euler angles `(φ, θ, ψ)` and velocity `nu`.
fn state(p: [f64; 3], angles: [f64; 3], nu: [f64; 6]) -> VehicleState {
    let q = UnitQuaternion::from_euler_angles(angles[0], angles[1], angles[2]);
    VehicleState::new(Vector3::from(p), q, Vector6::from(nu))
}

#[test]
fn the_depth_task_observes_the_sensor_and_rewards_the_truth() {
    let mut ep = Episode::Depth { target: 14.0 };
    let s = state(
        [0.0, 0.0, 12.0],
        [0.0, 0.1, 0.0],
        [1.4, 0.0, 0.05, 0.0, -0.02, 0.0],
    );
    let mut obs = [0.0f32; 5];
    // no sensor: the true depth
    ep.observe(&s.eta(), &s.nu, None, &mut obs);
    let theta = s.eta()[4];
    let expected = [-2.0, 10.0 * theta, -0.2, 0.5, 1.4 - 1.5].map(|v: f64| v as f32);
    assert_eq!(obs, expected);
    // a sensor's reading in its place
    let mut depth = DepthSensor::new(NoiseSpec::default(), 0);
    depth.reading = Some(12.5);
    let sensors = SensorSet {
        depth: Some(depth),
        ..SensorSet::default()
    };
    ep.observe(&s.eta(), &s.nu, depth_reading(Some(&sensors)), &mut obs);
    assert_eq!(obs[0], -1.5);
    // the reward reads the truth: −(e² + 2θ²)/10 − 0.01 (c/h)²
    let (r, ended) = ep.reward(&s.eta(), &[0.25], &[0.5]);
    assert_eq!(r, -(4.0 + 2.0 * theta * theta) / 10.0 - 0.01 * 0.25);
    assert!(!ended);
    let deep = state([0.0, 0.0, 29.5], [0.0; 3], [0.0; 6]);
    assert!(
        ep.reward(&deep.eta(), &[0.0], &[0.5]).1,
        "15.5 m off ends it"
    );
    // clipped to ±10
    let far = state([0.0, 0.0, 100.0], [0.0; 3], [0.0; 6]);
    ep.observe(&far.eta(), &far.nu, None, &mut obs);
    assert_eq!(obs[0], OBSERVATION_BOUND);
}

#[test]
fn a_waypoint_reached_pays_ten_and_turns_to_the_next() {
    let mut ep = Episode::Waypoints {
        points: [[10.0, 0.0], [10.0, 20.0], [40.0, 20.0]],
        index: 0,
        distance: 12.0,
    };
    // 4 m short of the first, heading north: reached
    let s = state([6.0, 0.0, 10.0], [0.0; 3], [1.5, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let (r, ended) = ep.reward(&s.eta(), &[0.0], &[0.5]);
    assert_eq!(r, 12.0 - 4.0 + 10.0);
    assert!(!ended);
    let Episode::Waypoints {
        index, distance, ..
    } = ep
    else {
        panic!("a waypoint episode")
    };
    assert_eq!(index, 1);
    // the distance now to the second, (4, 20) away
    assert_eq!(distance, 4.0f64.hypot(20.0));
    let mut obs = [0.0f32; 6];
    ep.observe(&s.eta(), &s.nu, None, &mut obs);
    let bearing = 20.0f64.atan2(4.0);
    let expected = [
        distance / 50.0,
        bearing.sin(),
        bearing.cos(),
        0.0,
        0.0,
        2.0 / 3.0,
    ];
    assert_eq!(obs, expected.map(|v| v as f32));
}

#[test]
fn the_station_is_seen_in_body_axes() {
    let mut ep = Episode::Station {
        station: [0.0, 0.0, 20.0, 0.0],
    };
    // 3 m north of the station heading east: the station is 3 m to port (−starboard)
    let s = state([3.0, 0.0, 20.0], [0.0, 0.0, PI / 2.0], [0.0; 6]);
    let mut obs = [0.0f32; 8];
    ep.observe(&s.eta(), &s.nu, None, &mut obs);
    assert!(
        obs[0].abs() < 1e-6 && (obs[1] - 3.0).abs() < 1e-6,
        "{obs:?}"
    );
    assert!((obs[3] + (PI / 2.0) as f32).abs() < 1e-6);
    let (r, ended) = ep.reward(&s.eta(), &[10.0, 0.0, 0.0, 0.0], &[50.0; 4]);
    assert!(
        (r - (-(9.0 + PI * PI / 4.0) - 0.001 * 0.04)).abs() < 1e-12,
        "{r}"
    );
    assert!(!ended);
    let far = state([8.0, 7.0, 20.0], [0.0; 3], [0.0; 6]);
    assert!(ep.reward(&far.eta(), &[0.0; 4], &[50.0; 4]).1);
}

#[test]
fn an_episode_draw_is_its_seeds_and_within_its_ranges() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/vehicles/remus100.ron");
    let spec: VehicleSpec = bevy_hydrodynamics::files::load_vehicle(&path, &[])
        .expect("the shipped REMUS")
        .spec;
    let r = TaskKind::RemusDepth.randomisation();
    let draw = |seed| {
        r.draw(&mut SplitMix64::new(seed), &spec, 9.81)
            .expect("a draw")
    };
    assert_eq!(draw(3), draw(3));
    assert_ne!(draw(3), draw(4));
    for seed in 0..200 {
        let d = draw(seed);
        let value = |i: usize| -> f64 {
            let (_, v) = d.vehicle[i].split_once('=').expect("path=value");
            v.parse().expect("a number")
        };
        let (m, b, mqq) = (value(0), value(1), value(2));
        let m0 = spec.rigid_body.mass;
        assert!((0.97 * m0..1.03 * m0).contains(&m), "{m}");
        assert!((m * 9.81..1.03 * m * 9.81).contains(&b), "{b}");
        assert!((-188.0 * 1.2..=-188.0 * 0.8).contains(&mqq), "{mqq}");
        let c = d.current[0].hypot(d.current[1]);
        assert!((0.0..0.2).contains(&c) && d.current[2] == 0.0, "{c}");
    }
    // a path without a number there names it
    let bad = Randomisation {
        coefficient: Scaled {
            path: "hydrodynamics.Coefficients.Mzz",
            range: (1.0, 1.0),
        },
        ..r
    };
    let err = bad
        .draw(&mut SplitMix64::new(0), &spec, 9.81)
        .expect_err("no Mzz");
    assert!(err.contains("Mzz") && err.contains("no number"), "{err}");
}

#[test]
fn every_task_is_found_by_its_id_and_an_unknown_one_lists_them() {
    for k in TaskKind::ALL {
        assert_eq!(TaskKind::from_id(k.id()), Ok(k));
        assert_eq!(TaskKind::from_id(&format!("BevyHydro/{}", k.id())), Ok(k));
        assert_eq!(k.observation_len(), k.observation_names().len());
    }
    let err = TaskKind::from_id("RemusDepth-v1").expect_err("unknown");
    assert!(
        err.contains("RemusDepth-v0, RemusWaypoints-v0, RovStation-v0"),
        "{err}"
    );
}

#[test]
fn the_observation_scaling_table_is_what_observe_computes() {
    // the depth task: z − z_d = −2, θ = 0.1, q = −0.02, w = 0.05, u = 1.4
    let s = state(
        [0.0, 0.0, 12.0],
        [0.0, 0.1, 0.0],
        [1.4, 0.0, 0.05, 0.0, -0.02, 0.0],
    );
    let (eta, nu) = (s.eta(), s.nu);
    let quantities = [eta[2] - 14.0, eta[4], nu[4], nu[2], nu[0]];
    let mut obs = [0.0f32; 5];
    Episode::Depth { target: 14.0 }.observe(&eta, &nu, None, &mut obs);
    let table = TaskKind::RemusDepth.observation_scaling();
    for (k, ((scale, offset), q)) in table.iter().zip(quantities).enumerate() {
        assert_eq!(obs[k], (scale * q + offset) as f32, "value {k}");
    }
    // a waypoint 30 m ahead, none reached: 30/50, sin 0, cos 0 … and 3/3 left
    let ep = Goal::Waypoints {
        points: [[30.0, 0.0], [60.0, 0.0], [90.0, 0.0]],
    }
    .episode(&Vector6::zeros());
    let mut obs = [0.0f32; 6];
    ep.observe(&Vector6::zeros(), &Vector6::zeros(), None, &mut obs);
    let quantities = [30.0, 0.0, 1.0, 0.0, 0.0, 3.0];
    let table = TaskKind::RemusWaypoints.observation_scaling();
    for (k, ((scale, offset), q)) in table.iter().zip(quantities).enumerate() {
        assert_eq!(obs[k], (scale * q + offset) as f32, "value {k}");
    }
    for kind in TaskKind::ALL {
        assert_eq!(kind.observation_scaling().len(), kind.observation_len());
    }
}

#[test]
fn a_goal_is_its_episodes_and_reads_back_from_its_json() {
    let goals = [
        Goal::Depth { target: 0.1 + 0.2 },
        Goal::Waypoints {
            points: [[40.0, -1.0 / 3.0], [80.5, 2.0], [1e-300, -0.0]],
        },
        Goal::Station {
            station: [1.0, 2.0, 3.0, -PI],
        },
    ];
    for goal in goals {
        let back: Goal = serde_json::from_str(&goal.to_json()).expect("its JSON parses");
        assert_eq!(back, goal);
        assert_eq!(back.to_json(), goal.to_json(), "to the bit");
        // as a scenario file writes it
        let ron_text = ron::to_string(&goal).expect("RON");
        assert_eq!(
            ron::from_str::<Goal>(&ron_text).expect("its RON parses"),
            goal
        );
        let ep = goal.episode(&Vector6::zeros());
        assert_eq!(ep.goal(), goal);
        assert_eq!(goal.check(), Ok(()));
    }
    // the first waypoint's distance is measured from the start
    let Episode::Waypoints { distance, .. } = goals[1].episode(&Vector6::zeros()) else {
        panic!("a waypoint episode")
    };
    assert_eq!(distance, 40.0f64.hypot(1.0 / 3.0));
    let bad = Goal::Depth { target: f64::NAN };
    assert!(bad.check().expect_err("NaN").contains("value 0"));
}
