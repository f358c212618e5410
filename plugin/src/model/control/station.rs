//! Station keeping for a vehicle that thrusts in surge and heave and turns in yaw (no sway
//! thrust, as the RRC ROV's allocation): face the station's heading (into the current), hold
//! the along-heading position with a surge force, the depth with a heave force, and steer the
//! cross-track offset into the along-heading axis by turning a little towards the station.
//!
//! With Δ = (x_s − x, y_s − y) the station's offset (earth, north-east) and ψ the heading:
//!
//! ```text
//! e_x =  cos ψ Δx + sin ψ Δy          along the heading \[m\]
//! e_y = −sin ψ Δx + cos ψ Δy          to starboard \[m\]
//! X   = PID_x(e_x)                    surge force \[N\]
//! Z   = PID_z(z_s − z)                heave force \[N\] (+ down)
//! ψ_d = ψ_s + clamp(atan(e_y / L), ±χ_max)   heading set-point for the heading loop
//! ```

use serde::{Deserialize, Serialize};

use super::heading::wrap_angle;
use super::pid::{Pid, PidGains};

/// A station: where to hold and facing which way.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Station {
    /// North \[m\].
    pub north: f64,
    /// East \[m\].
    pub east: f64,
    /// Depth \[m\].
    pub depth: f64,
    /// Heading to hold \[rad\] (into the current).
    pub heading: f64,
}

/// The station keeper's design.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StationGains {
    /// Along-heading position error \[m\] → surge force \[N\].
    pub surge: PidGains,
    /// Depth error \[m\] → heave force \[N\].
    pub heave: PidGains,
    /// Distance L over which a cross-track offset turns the heading by 45° \[m\] (> 0).
    pub lookahead: f64,
    /// Largest turn away from the station's heading χ_max \[rad\] (> 0).
    pub max_correction: f64,
}

/// What the station keeper asks for in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationCommand {
    /// Surge force X \[N\].
    pub surge: f64,
    /// Heave force Z \[N\].
    pub heave: f64,
    /// Heading set-point ψ_d \[rad\].
    pub heading: f64,
    /// Horizontal distance to the station \[m\].
    pub distance: f64,
}

/// The station keeper with its PIDs.
#[derive(Clone, Debug, PartialEq)]
pub struct StationKeeper {
    /// Its design.
    pub gains: StationGains,
    surge: Pid,
    heave: Pid,
}

impl StationKeeper {
    /// A station keeper at rest.
    pub fn new(gains: StationGains) -> Self {
        Self {
            gains,
            surge: Pid::new(gains.surge),
            heave: Pid::new(gains.heave),
        }
    }

    /// One step of length `dt` \[s\] at position (x, y, z) \[m\] and heading ψ \[rad\].
    pub fn update(
        &mut self,
        station: &Station,
        (x, y, z): (f64, f64, f64),
        psi: f64,
        dt: f64,
    ) -> StationCommand {
        let (dx, dy) = (station.north - x, station.east - y);
        let (s, c) = psi.sin_cos();
        let (e_x, e_y) = (c * dx + s * dy, -s * dx + c * dy);
        let g = &self.gains;
        let correction = (e_y / g.lookahead)
            .atan()
            .clamp(-g.max_correction, g.max_correction);
        StationCommand {
            // the error is the set-point minus the measurement: e_x − 0
            surge: self.surge.update(e_x, 0.0, dt),
            heave: self.heave.update(station.depth, z, dt),
            heading: wrap_angle(station.heading + correction),
            distance: dx.hypot(dy),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> StationGains {
        StationGains {
            surge: PidGains::pid(40.0, 4.0, 120.0, 5.0).with_limits(-60.0, 60.0),
            heave: PidGains::pid(40.0, 4.0, 120.0, 5.0).with_limits(-60.0, 60.0),
            lookahead: 2.0,
            max_correction: 0.5,
        }
    }

    #[test]
    fn errors_resolve_into_the_heading_frame() {
        let mut k = StationKeeper::new(gains());
        let station = Station {
            north: 10.0,
            east: 0.0,
            depth: 20.0,
            heading: 0.0,
        };
        // heading east, the station 10 m north: it is 10 m to port (e_y = −10), nothing ahead
        let c = k.update(
            &station,
            (0.0, 0.0, 20.0),
            std::f64::consts::FRAC_PI_2,
            0.01,
        );
        assert!(c.surge.abs() < 1e-9 && c.heave.abs() < 1e-9);
        assert!(
            (c.heading + 0.5).abs() < 1e-12,
            "turns to port, limited: {}",
            c.heading
        );
        assert!((c.distance - 10.0).abs() < 1e-12);
    }

    /// A surge-only body (m ẍ = X − d |ẋ − u_c| (ẋ − u_c), in a current u_c = −0.3 m/s) held at
    /// the station: the integral takes the drag d u_c² = 38 N, the position error vanishes.
    #[test]
    fn the_surge_loop_holds_against_a_current() {
        let mut k = StationKeeper::new(gains());
        let station = Station {
            north: 0.0,
            east: 0.0,
            depth: 20.0,
            heading: 0.0,
        };
        let (m, d, uc, h) = (193.2, 424.0, -0.3, 0.01);
        let (mut x, mut v) = (0.0f64, 0.0f64);
        let mut force = 0.0;
        for _ in 0..20_000 {
            force = k.update(&station, (x, 0.0, 20.0), 0.0, h).surge;
            let ur = v - uc;
            v += h * (force - d * ur.abs() * ur) / m;
            x += h * v;
        }
        assert!(x.abs() < 1e-3, "x = {x} m");
        assert!(
            (force - d * uc * uc).abs() < 0.1,
            "X = {force} N vs {}",
            d * uc * uc
        );
    }
}
