//! A user's own effect: the drag of a tether trailing from the hybrid AUV's tail (seed 002's
//! vehicle, straight-line stable), registered with the
//! plugin through the same door as the built-in effects (`add_hydro_effect`), so the solve
//! includes it in every step. The AUV runs straight for 60 s at 25 rev/s in its own water
//! (1025 kg/m³), without and with the tether, and the example prints both steady speeds.
//!
//! ```text
//! cargo run -p bevy_hydrodynamics --example custom_effect
//! ```

mod common;

use std::sync::Arc;

use bevy_hydrodynamics::model::{Effect, EffectContext};
use bevy_hydrodynamics::nalgebra::{UnitQuaternion, Vector3, Vector6};
use bevy_hydrodynamics::prelude::*;

/// The drag of a tether of `length` \[m\] and `diameter` \[m\] streaming behind `attachment` (body
/// axes about the origin \[m\]), lumped at the attachment: the skin friction over its wetted
/// surface π d L, `F = −½ ρ C_t π d L |v| v`, with v the attachment's velocity through the water,
/// `v_r + ω × r`, and its moment `r × F`. C_t ≈ 0.01 is a smooth cable's tangential coefficient;
/// a tether held across the flow would add pressure drag on d·L, which this one leaves out.
struct TetherDrag {
    attachment: Vector3<f64>,
    length: f64,
    diameter: f64,
    friction_coefficient: f64,
}

impl Effect for TetherDrag {
    fn name(&self) -> &'static str {
        "tether drag"
    }

    fn tau(&self, ctx: &EffectContext) -> Vector6<f64> {
        let (v, w) = (ctx.nu_r.fixed_rows::<3>(0), ctx.nu_r.fixed_rows::<3>(3));
        let velocity = v + w.cross(&self.attachment);
        let area = std::f64::consts::PI * self.diameter * self.length;
        let k = 0.5 * ctx.environment.density * self.friction_coefficient * area;
        // only the submerged part of the vehicle drags its tether through water
        let force = -ctx.wetted() * k * velocity.norm() * velocity;
        let moment = self.attachment.cross(&force);
        Vector6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z)
    }
}

fn main() {
    let auv = Arc::new(
        load_vehicle("assets/vehicles/hybrid_auv.ron".as_ref(), &[]).expect("the shipped file"),
    );
    let free = steady_speed(&auv, None);
    let tethered = steady_speed(
        &auv,
        Some(TetherDrag {
            attachment: Vector3::new(-0.93, 0.0, 0.0), // at the tail [m]
            length: 200.0,
            diameter: 0.004,
            friction_coefficient: 0.01,
        }),
    );
    println!(
        "steady speed at 25 rev/s: {free:.3} m/s free, {tethered:.3} m/s towing 200 m of 4 mm tether"
    );
}

/// The AUV's speed after 60 s straight at 25 rev/s from 1 m/s, with `tether` added if given.
fn steady_speed(auv: &Arc<VehicleModel>, tether: Option<TetherDrag>) -> f64 {
    let dt = 0.01;
    let mut app = common::headless_app(dt);
    app.insert_resource(WaterEnvironment(Environment {
        density: 1025.0,
        ..Environment::default()
    }));
    if let Some(tether) = tether {
        app.add_hydro_effect(tether);
    }
    let start = InitialState {
        position: Vector3::new(0.0, 0.0, 30.0),
        attitude: UnitQuaternion::identity(),
        nu: Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };
    let mut controls = Controls::for_model(auv);
    controls
        .set("propeller", 25.0)
        .expect("the AUV has a propeller");
    let vehicle = app
        .world_mut()
        .spawn(hydro_body_bundle(auv.clone(), &start))
        .insert(controls)
        .id();
    common::run_for(&mut app, 60.0, dt);
    app.world()
        .get::<HydroState>(vehicle)
        .map_or(f64::NAN, |s| s.nu[0])
}
