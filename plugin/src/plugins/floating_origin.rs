//! The floating origin: Rapier's world is kept near the hydrodynamic bodies.
//!
//! The plugin integrates every body's pose in f64 ([`EarthPose`]); Rapier works in f32 and
//! only resolves contacts. Their precision depends on the distance from Rapier's origin (an
//! f32 ulp is ≈ 1 mm at 8 km), so when the bodies' mean position is further than
//! [`FloatingOrigin::recentre_beyond`] from the world origin, the origin moves to it (rounded to
//! whole metres) and every root entity's `Transform` moves back by the same amount, in north
//! and east only (world Y stays −depth). A hydrodynamic body's `Transform` is rewritten from
//! its f64 state, so the shift loses nothing.
//!
//! Why not [big_space](https://crates.io/crates/big_space) (0.13 is the bevy 0.19 release,
//! weighed in round 3): it places entities in integer grid cells with an f32 offset and
//! propagates its own transforms, which the plugin does not need (its state is f64, 1 µm out
//! to 10⁹ m) and bevy_rapier 0.36 does not know: Rapier would see each cell change as every
//! body teleported, and its sets would still be one f32 world. Moving the origin of that one
//! world, in step with Rapier, takes the 60 lines here.

use bevy::prelude::*;
use nalgebra::Vector3;

use crate::components::*;
use crate::frames::ned_to_bevy;

impl FloatingOrigin {
    /// Moves the origin to the bodies' mean position `mean` [m, NED] (rounded to whole metres,
    /// north and east only) where it lies further than [`Self::recentre_beyond`] from it, and
    /// returns how far every other root entity's `Transform` moves back (Bevy axes \[m\]).
    pub fn recentre(&mut self, mean: &Vector3<f64>) -> Option<Vec3> {
        let (north, east) = (mean.x - self.north, mean.y - self.east);
        if north.hypot(east) <= self.recentre_beyond {
            return None;
        }
        let shift = Vector3::new(north.round(), east.round(), 0.0);
        self.north += shift.x;
        self.east += shift.y;
        Some(ned_to_bevy(&shift))
    }
}

/// A root entity's transform, and its pose and model if it is a hydrodynamic body.
type RootQuery<'a> = (
    &'a mut Transform,
    Option<&'a mut EarthPose>,
    Option<&'a HydroBody>,
);

/// The hydrodynamic bodies still stepping.
type BodiesQuery<'w, 's> = Query<'w, 's, &'static EarthPose, (With<HydroBody>, Without<Diverged>)>;
/// Every root entity.
type RootsQuery<'w, 's> = Query<'w, 's, RootQuery<'static>, Without<ChildOf>>;

/// ReadState, first: moves the world origin to the bodies when they are far from it.
pub fn recentre(
    mut origin: ResMut<FloatingOrigin>,
    mut queries: ParamSet<(BodiesQuery, RootsQuery)>,
) {
    let (mut sum, mut n) = (Vector3::zeros(), 0.0);
    for pose in &queries.p0() {
        if let Some(s) = pose.state {
            sum += s.position;
            n += 1.0;
        }
    }
    if n == 0.0 {
        return;
    }
    // on a copy: the resource changes only when the origin moves
    let mut moved_origin = *origin;
    let Some(moved) = moved_origin.recentre(&(sum / n)) else {
        return;
    };
    *origin = moved_origin;
    let world_origin = origin.ned();
    for (mut transform, pose, body) in &mut queries.p1() {
        match (pose, body) {
            (Some(mut pose), Some(_)) if pose.written.is_some() => {
                let Some(state) = pose.state else { continue };
                // the body origin's place (state_to_bevy's translation)
                let translation = ned_to_bevy(&(state.position - world_origin));
                transform.translation = translation;
                if let Some(written) = pose.written.as_mut() {
                    written.0 = translation;
                }
            }
            _ => transform.translation -= moved,
        }
    }
}
