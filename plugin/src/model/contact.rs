//! Contacts resolved with the full mass matrix M = M_RB + M_A.
//!
//! A body under water that touches the seabed or a wall pushes the water around it too: the
//! contact stops the body *and* its entrained water, so the impulse it takes is the one that
//! changes the momentum M ν, not the rigid body's alone. Rapier knows only a scalar mass and a
//! principal inertia, and handed the force that gives the free body the model's ν̇ it would
//! press a REMUS (W − B = 99 N, m = 30.5 kg, m − Z_ẇ = 66 kg) on the seabed with
//! 99 · 30.5/66 = 46 N, and exchange energy between the rigid and the added mass on every
//! contact (it rocked at 0.25 rad/s forever).
//!
//! The design: the plugin finds the contacts of each hydrodynamic body against fixed geometry
//! itself, at its own start pose (`plugins::fixed_contacts`: points, normals, separations,
//! friction), and solves them here with the body's 6×6 inverse mass about the centre of mass in
//! earth axes, `Q H M⁻¹ Hᵀ Qᵀ` (H moves the origin to the centre of mass, Q turns body axes
//! into earth axes). The solver is projected Gauss–Seidel on velocities (Catto 2005, "Iterative
//! dynamics with temporal coherence"; Erleben 2007 for the PGS/LCP view):
//!
//! - a normal row per point with `λ_n ≥ 0` and the end-of-step separating velocity
//!   `v_n ≥ −max(d, 0)/dt` (a speculative contact: a body may close a gap `d` within the step
//!   but not pass it), inelastic;
//! - two friction rows per point, the tangential impulse held inside Coulomb's disc
//!   `|λ_t| ≤ μ λ_n` with the normal impulse of the full mass;
//! - penetration removed by a separate pseudo-velocity pass (split impulses) that moves the pose
//!   and never the velocity, so a contact never adds kinetic energy.
//!
//! An impulse `P` changes the velocity by `M⁻¹ P` and the kinetic energy `½ uᵀ M u` by
//! `Pᵀ(u + ½ M⁻¹ P)`; every projection above stops at the velocity its row allows, so the
//! energy never grows (tested with random bodies and contacts).
//!
//! A step with contacts ends at [`end_state`]: the solved centre-of-mass velocity, and the pose
//! moved from the start by it (symplectic Euler, as the speculative rows assume).

use nalgebra::{Matrix3, Matrix6, UnitQuaternion, Vector3, Vector6};

use super::dynamics::VehicleState;
use super::kinematics::{body_velocity, world_velocity};
use super::math::{ang, lin, smtrx, stack};

/// Most sweeps of the velocity and of the position pass; they stop earlier once no impulse
/// changes by more than [`TOLERANCE`] of the largest.
const ITERATIONS: usize = 400;
/// Relative change of the impulses below which the sweeps stop.
const TOLERANCE: f64 = 1e-13;
/// Penetration left alone \[m\] (Rapier's `allowed_linear_error` for a 1 m length unit).
const SLOP: f64 = 1e-4;
/// Share of the penetration beyond the slop removed per step.
const ERP: f64 = 0.5;

/// One body in the contact solve, in earth axes about its centre of mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactBody {
    /// Inverse generalized mass [1/kg, 1/(kg m), 1/(kg m²)], earth axes, about the centre of
    /// mass, for velocities u = (v_G, ω).
    pub inverse_mass: Matrix6<f64>,
    /// Velocity u = (v_G \[m/s\], ω \[rad/s\]) at the end of the step without the contacts.
    pub velocity: Vector6<f64>,
}

/// The inverse mass of [`ContactBody`] from the model's mass matrix `m` about the body origin
/// in body axes, the centre of mass `r_g` [m, body axes] and the attitude:
/// `Q H M⁻¹ Hᵀ Qᵀ`, with `u_G = H ν`, `H = [[I, −S(r_G)], [0, I]]` and `Q = diag(R, R)`.
pub fn earth_inverse_mass(
    m: &Matrix6<f64>,
    r_g: &Vector3<f64>,
    attitude: &UnitQuaternion<f64>,
) -> Option<Matrix6<f64>> {
    let m_inv = m.try_inverse()?;
    let mut h = Matrix6::identity();
    h.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-smtrx(r_g)));
    let r: Matrix3<f64> = *attitude.to_rotation_matrix().matrix();
    let mut q = Matrix6::zeros();
    q.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    q.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    let qh = q * h;
    Some(qh * m_inv * qh.transpose())
}

/// One contact point between body `a` and body `b` or an obstacle that does not move under
/// the contact (fixed, kinematic, or a body outside the solve).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    /// Index of the first body.
    pub a: usize,
    /// Index of the second body, `None` for an obstacle.
    pub b: Option<usize>,
    /// Unit normal from `a` to the other side (earth axes); `a` is pushed along −normal.
    pub normal: Vector3<f64>,
    /// Point relative to `a`'s centre of mass [m, earth axes].
    pub r_a: Vector3<f64>,
    /// Point relative to `b`'s centre of mass [m, earth axes] (unused for an obstacle).
    pub r_b: Vector3<f64>,
    /// Velocity of the obstacle's material at the point \[m/s\] (zero for a fixed one).
    pub obstacle_velocity: Vector3<f64>,
    /// Separation along the normal at the start of the step \[m\]; negative: penetration.
    pub separation: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
}

/// What the contacts did over the step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactSolution {
    /// Velocity change of each body, u = (v_G, ω) [m/s, rad/s], earth axes.
    pub velocity_change: Vec<Vector6<f64>>,
    /// Pose correction of each body over the step (displacement of the centre of mass \[m\],
    /// rotation vector \[rad\], earth axes) that removes penetration.
    pub correction: Vec<Vector6<f64>>,
    /// Generalized impulse on each body about its centre of mass [N s, N m s], earth axes.
    pub impulse: Vec<Vector6<f64>>,
    /// Normal impulse of each point \[N s\].
    pub normal_impulse: Vec<f64>,
}

/// A constraint row: the direction's Jacobian on each side and its effective mass.
struct Row {
    j_a: Vector6<f64>,
    j_b: Vector6<f64>,
    /// M_a⁻¹ j_aᵀ and M_b⁻¹ j_bᵀ: the velocity changes of a unit impulse.
    m_a: Vector6<f64>,
    m_b: Vector6<f64>,
    /// 1 / (j M⁻¹ jᵀ) \[kg\].
    mass: f64,
}

impl Row {
    fn new(bodies: &[ContactBody], c: &ContactPoint, dir: &Vector3<f64>) -> Self {
        let j_a = -stack(dir, &c.r_a.cross(dir));
        let j_b = stack(dir, &c.r_b.cross(dir));
        let m_a = bodies[c.a].inverse_mass * j_a;
        let m_b =
            c.b.map_or(Vector6::zeros(), |b| bodies[b].inverse_mass * j_b);
        let k = j_a.dot(&m_a) + j_b.dot(&m_b);
        Self {
            j_a,
            j_b,
            m_a,
            m_b,
            mass: if k > 0.0 { 1.0 / k } else { 0.0 },
        }
    }

    /// Relative velocity along the row (positive: separating).
    fn velocity(&self, u: &[Vector6<f64>], c: &ContactPoint, dir: &Vector3<f64>) -> f64 {
        let mut v = self.j_a.dot(&u[c.a]);
        match c.b {
            Some(b) => v += self.j_b.dot(&u[b]),
            None => v += dir.dot(&c.obstacle_velocity),
        }
        v
    }

    fn apply(&self, u: &mut [Vector6<f64>], c: &ContactPoint, dl: f64) {
        u[c.a] += self.m_a * dl;
        if let Some(b) = c.b {
            u[b] += self.m_b * dl;
        }
    }
}

/// Two unit tangents completing `n` to a right-handed basis.
fn tangents(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let seed = if n.x.abs() < 0.6 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t1 = n.cross(&seed).normalize();
    (t1, n.cross(&t1))
}

/// The rows of one point: normal, two tangents.
struct PointRows {
    normal: Row,
    t: [(Vector3<f64>, Row); 2],
}

/// Solves the contacts of one step of `dt` \[s\]: velocity changes (inelastic, Coulomb
/// friction), pose corrections for penetration, impulses.
pub fn solve(bodies: &[ContactBody], points: &[ContactPoint], dt: f64) -> ContactSolution {
    let rows: Vec<PointRows> = points
        .iter()
        .map(|c| {
            let (t1, t2) = tangents(&c.normal);
            PointRows {
                normal: Row::new(bodies, c, &c.normal),
                t: [
                    (t1, Row::new(bodies, c, &t1)),
                    (t2, Row::new(bodies, c, &t2)),
                ],
            }
        })
        .collect();
    let mut u: Vec<Vector6<f64>> = bodies.iter().map(|b| b.velocity).collect();
    let mut lambda = vec![(0.0, [0.0; 2]); points.len()];
    for _ in 0..ITERATIONS {
        let mut change = 0.0f64;
        for ((c, r), l) in points.iter().zip(&rows).zip(lambda.iter_mut()) {
            // normal: v_n ≥ −max(d, 0)/dt (speculative), λ_n ≥ 0
            let target = -c.separation.max(0.0) / dt;
            let vn = r.normal.velocity(&u, c, &c.normal);
            let new = (l.0 + r.normal.mass * (target - vn)).max(0.0);
            r.normal.apply(&mut u, c, new - l.0);
            change = change.max((new - l.0).abs());
            l.0 = new;
            // friction: |λ_t| ≤ μ λ_n
            let mut wanted = [0.0; 2];
            for (k, (dir, row)) in r.t.iter().enumerate() {
                wanted[k] = l.1[k] - row.mass * row.velocity(&u, c, dir);
            }
            let (norm, limit) = (wanted[0].hypot(wanted[1]), c.friction * l.0);
            if norm > limit {
                let s = if norm > 0.0 { limit / norm } else { 0.0 };
                wanted = [wanted[0] * s, wanted[1] * s];
            }
            for (k, (_, row)) in r.t.iter().enumerate() {
                row.apply(&mut u, c, wanted[k] - l.1[k]);
                change = change.max((wanted[k] - l.1[k]).abs());
            }
            l.1 = wanted;
        }
        if converged(change, lambda.iter().map(|l| l.0)) {
            break;
        }
    }
    let velocity_change: Vec<Vector6<f64>> =
        u.iter().zip(bodies).map(|(u, b)| u - b.velocity).collect();
    let correction = position_pass(bodies, points, &rows, &u, dt);
    let mut impulse = vec![Vector6::zeros(); bodies.len()];
    for ((c, r), l) in points.iter().zip(&rows).zip(&lambda) {
        let mut add = |row: &Row, x: f64| {
            impulse[c.a] += row.j_a * x;
            if let Some(b) = c.b {
                impulse[b] += row.j_b * x;
            }
        };
        add(&r.normal, l.0);
        add(&r.t[0].1, l.1[0]);
        add(&r.t[1].1, l.1[1]);
    }
    ContactSolution {
        velocity_change,
        correction,
        impulse,
        normal_impulse: lambda.iter().map(|l| l.0).collect(),
    }
}

impl ContactSolution {
    /// Whether the contacts did nothing to body `i`: its impulse and pose correction exactly
    /// zero (no point, or speculative points it does not reach within the step). The body then
    /// keeps its free end to the bit.
    pub fn is_idle(&self, i: usize) -> bool {
        self.impulse[i] == Vector6::zeros() && self.correction[i] == Vector6::zeros()
    }

    /// The kinetic energy the contacts gave body `i` over the step \[J\]:
    /// `Pᵀ(u + ½ Δu)` with `Δu = M⁻¹ P` (never positive).
    pub fn work(&self, bodies: &[ContactBody], i: usize) -> f64 {
        self.impulse[i].dot(&(bodies[i].velocity + 0.5 * self.velocity_change[i]))
    }
}

/// The state at the end of a step with contacts, from its start `start`, its free end `free`
/// (the plugin's step without contacts), the contacts' change of the centre-of-mass velocity
/// `dv` = (Δv_G \[m/s\], Δω \[rad/s\], earth axes) and the pose correction `correction`
/// (displacement \[m\], rotation vector \[rad\], earth axes), for a centre of mass at `r_g` [m,
/// body axes]. The end velocity is the free one plus `dv`; the pose moves from the start by that
/// end velocity over `dt` \[s\] (symplectic Euler, as a rigid-body engine integrates contacts
/// and as the speculative rows assume: a gap d closed by v_n dt ≤ d), plus the correction. (The
/// free step's midpoint displacement, dt v_mid, would leave a body at rest on the seabed with a
/// velocity of ½ g′ dt into it, where g′ is its free acceleration.)
pub fn end_state(
    start: &VehicleState,
    free: &VehicleState,
    r_g: &Vector3<f64>,
    dv: &Vector6<f64>,
    correction: &Vector6<f64>,
    dt: f64,
) -> VehicleState {
    let (v, w) = world_velocity(&free.attitude, r_g, &free.nu);
    let (v, w) = (v + lin(dv), w + ang(dv));
    let com = start.position + start.attitude.transform_vector(r_g) + dt * v + lin(correction);
    let attitude = UnitQuaternion::from_scaled_axis(dt * w + ang(correction)) * start.attitude;
    VehicleState {
        position: com - attitude.transform_vector(r_g),
        attitude,
        nu: body_velocity(&attitude, r_g, &v, &w),
    }
}

/// [`solve`] island by island: the bodies joined by contact points (union–find over the
/// points) are solved together, each island on its own, so that a fleet resting on the
/// seabed costs in proportion to its vehicles and each island stops iterating when it has
/// converged. Bodies without points get zero changes. Islands are solved in the order of their
/// first point, each from its own data only: the result does not depend on the other islands.
pub fn solve_islands(bodies: &[ContactBody], points: &[ContactPoint], dt: f64) -> ContactSolution {
    let mut parent: Vec<usize> = (0..bodies.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for c in points {
        if let Some(b) = c.b {
            let (ra, rb) = (root(&mut parent, c.a), root(&mut parent, b));
            parent[ra.max(rb)] = ra.min(rb);
        }
    }
    // the points of each island, islands in the order of their first point
    let mut island_of_root: Vec<Option<usize>> = vec![None; bodies.len()];
    let mut islands: Vec<Vec<usize>> = Vec::new();
    for (k, c) in points.iter().enumerate() {
        let r = root(&mut parent, c.a);
        let island = *island_of_root[r].get_or_insert_with(|| {
            islands.push(Vec::new());
            islands.len() - 1
        });
        islands[island].push(k);
    }
    let mut out = ContactSolution {
        velocity_change: vec![Vector6::zeros(); bodies.len()],
        correction: vec![Vector6::zeros(); bodies.len()],
        impulse: vec![Vector6::zeros(); bodies.len()],
        normal_impulse: vec![0.0; points.len()],
    };
    let mut local_of: Vec<Option<usize>> = vec![None; bodies.len()];
    for list in &islands {
        let mut local: Vec<usize> = Vec::new();
        let mut at = |i: usize| {
            *local_of[i].get_or_insert_with(|| {
                local.push(i);
                local.len() - 1
            })
        };
        let island_points: Vec<ContactPoint> = list
            .iter()
            .map(|&k| {
                let c = points[k];
                ContactPoint {
                    a: at(c.a),
                    b: c.b.map(&mut at),
                    ..c
                }
            })
            .collect();
        let island_bodies: Vec<ContactBody> = local.iter().map(|&i| bodies[i]).collect();
        let s = solve(&island_bodies, &island_points, dt);
        for (l, &i) in local.iter().enumerate() {
            local_of[i] = None;
            out.velocity_change[i] = s.velocity_change[l];
            out.correction[i] = s.correction[l];
            out.impulse[i] = s.impulse[l];
        }
        for (l, &k) in list.iter().enumerate() {
            out.normal_impulse[k] = s.normal_impulse[l];
        }
    }
    out
}

/// Whether a sweep that changed no impulse by more than `change` has converged.
fn converged(change: f64, impulses: impl Iterator<Item = f64>) -> bool {
    let largest = impulses.fold(0.0f64, |m, l| m.max(l.abs()));
    change <= TOLERANCE * largest || largest == 0.0
}

/// The split-impulse pass: pseudo-velocities that remove ERP of the penetration left at the end
/// of the step (beyond the slop) along the normals, turned into pose corrections (× dt).
fn position_pass(
    bodies: &[ContactBody],
    points: &[ContactPoint],
    rows: &[PointRows],
    u: &[Vector6<f64>],
    dt: f64,
) -> Vec<Vector6<f64>> {
    let mut w = vec![Vector6::zeros(); bodies.len()];
    let depth: Vec<f64> = points
        .iter()
        .zip(rows)
        .map(|(c, r)| -(c.separation + dt * r.normal.velocity(u, c, &c.normal)) - SLOP)
        .collect();
    if depth.iter().all(|d| *d <= 0.0) {
        return w;
    }
    let mut lambda = vec![0.0; points.len()];
    for _ in 0..ITERATIONS {
        let mut change = 0.0f64;
        for (((c, r), l), d) in points.iter().zip(rows).zip(lambda.iter_mut()).zip(&depth) {
            // pseudo-velocities are relative to an obstacle that stays put
            let c = &ContactPoint {
                obstacle_velocity: Vector3::zeros(),
                ..*c
            };
            let target = ERP * d.max(0.0) / dt;
            let vn = r.normal.velocity(&w, c, &c.normal);
            let new = (*l + r.normal.mass * (target - vn)).max(0.0);
            r.normal.apply(&mut w, c, new - *l);
            change = change.max((new - *l).abs());
            *l = new;
        }
        if converged(change, lambda.iter().copied()) {
            break;
        }
    }
    w.iter().map(|w| dt * w).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body of mass matrix diag(m, m, m_z, ...) about its centre of mass, level.
    fn block(m: [f64; 6], velocity: Vector6<f64>) -> ContactBody {
        let mass = Matrix6::from_diagonal(&Vector6::from_row_slice(&m));
        ContactBody {
            inverse_mass: earth_inverse_mass(&mass, &Vector3::zeros(), &UnitQuaternion::identity())
                .expect("a diagonal mass is invertible"),
            velocity,
        }
    }

    /// Four corners of a 1 m × 0.2 m footprint 0.1 m below the centre, on a floor (z down).
    fn floor_points(friction: f64, separation: f64) -> Vec<ContactPoint> {
        [(0.5, 0.1), (0.5, -0.1), (-0.5, 0.1), (-0.5, -0.1)]
            .map(|(x, y)| ContactPoint {
                a: 0,
                b: None,
                normal: Vector3::z(),
                r_a: Vector3::new(x, y, 0.1),
                r_b: Vector3::zeros(),
                obstacle_velocity: Vector3::zeros(),
                separation,
                friction,
            })
            .to_vec()
    }

    #[test]
    fn a_body_resting_on_the_floor_takes_its_whole_net_weight_through_the_full_mass() {
        // heave mass 66 kg (30.5 rigid + 35.5 added), 99 N net weight over a step of 10 ms
        let dt = 0.01;
        let a = 99.0 / 66.0;
        let body = block(
            [31.4, 66.0, 66.0, 0.25, 8.3, 8.3],
            Vector6::new(0.0, 0.0, a * dt, 0.0, 0.0, 0.0),
        );
        let s = solve(&[body], &floor_points(0.5, 0.0), dt);
        let normal: f64 = s.normal_impulse.iter().sum::<f64>() / dt;
        assert!((normal - 99.0).abs() < 1e-6, "normal force {normal} N");
        let end = body.velocity + s.velocity_change[0];
        assert!(end.norm() < 1e-12, "comes to rest: {end}");
        assert_eq!(s.correction[0], Vector6::zeros());
    }

    #[test]
    fn friction_holds_below_mu_n_and_slips_above() {
        let dt = 0.01;
        let m = [31.4, 66.0, 66.0, 0.25, 8.3, 8.3];
        // pressed with 99 N; pushed forward with F: the end velocity without friction F/m dt
        for (push, slips) in [(45.0, false), (55.0, true)] {
            let v = Vector6::new(push / 31.4 * dt, 0.0, 99.0 / 66.0 * dt, 0.0, 0.0, 0.0);
            let s = solve(&[block(m, v)], &floor_points(0.5, 0.0), dt);
            let u = v[0] + s.velocity_change[0][0];
            if slips {
                let expected = (push - 0.5 * 99.0) / 31.4 * dt;
                assert!((u - expected).abs() < 1e-6, "{push} N: u = {u}");
            } else {
                assert!(u.abs() < 1e-9, "{push} N: u = {u}");
            }
        }
    }

    #[test]
    fn a_gap_is_closed_but_not_passed() {
        let dt = 0.01;
        // moving down at 2 m/s toward a floor 5 mm away: ends at 0.5 m/s
        let v = Vector6::new(0.0, 0.0, 2.0, 0.0, 0.0, 0.0);
        let s = solve(&[block([10.0; 6], v)], &floor_points(0.0, 0.005), dt);
        let end = v[2] + s.velocity_change[0][2];
        assert!((end - 0.5).abs() < 1e-6, "ends at {end} m/s");
        // separating: no impulse
        let up = Vector6::new(0.0, 0.0, -1.0, 0.0, 0.0, 0.0);
        let s = solve(&[block([10.0; 6], up)], &floor_points(0.5, 0.0), dt);
        assert_eq!(s.velocity_change[0], Vector6::zeros());
    }

    #[test]
    fn penetration_is_removed_through_the_pose_not_the_velocity() {
        let dt = 0.01;
        let s = solve(
            &[block([10.0; 6], Vector6::zeros())],
            &floor_points(0.5, -0.02),
            dt,
        );
        assert_eq!(s.velocity_change[0], Vector6::zeros());
        let lift = -s.correction[0][2];
        assert!((lift - ERP * (0.02 - SLOP)).abs() < 1e-6, "lift {lift}");
    }

    /// A deterministic generator for the random cases.
    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    #[test]
    fn no_contact_adds_kinetic_energy_for_random_bodies_and_points() {
        let mut seed = 7;
        for case in 0..300 {
            let mut r = || lcg(&mut seed);
            let n = 1 + case % 2;
            let bodies: Vec<ContactBody> = (0..n)
                .map(|_| {
                    // a random symmetric positive-definite mass matrix
                    let a = Matrix6::from_fn(|_, _| r());
                    let m = a * a.transpose() + Matrix6::identity() * 2.0;
                    let q = UnitQuaternion::from_scaled_axis(Vector3::new(r(), r(), r()));
                    ContactBody {
                        inverse_mass: earth_inverse_mass(&m, &Vector3::new(r(), r(), r()), &q)
                            .expect("positive definite"),
                        velocity: Vector6::from_fn(|_, _| 2.0 * r()),
                    }
                })
                .collect();
            let points: Vec<ContactPoint> = (0..1 + case % 5)
                .map(|k| ContactPoint {
                    a: 0,
                    b: (n == 2 && k % 2 == 0).then_some(1),
                    normal: Vector3::new(r(), r(), r()).normalize(),
                    r_a: Vector3::new(r(), r(), r()),
                    r_b: Vector3::new(r(), r(), r()),
                    obstacle_velocity: Vector3::zeros(),
                    separation: 0.01 * r(),
                    friction: 0.5 * (1.0 + r()),
                })
                .collect();
            let s = solve(&bodies, &points, 0.01);
            let total = |add: bool| -> f64 {
                bodies
                    .iter()
                    .zip(&s.velocity_change)
                    .map(|(b, dv)| {
                        let m = b.inverse_mass.try_inverse().expect("positive definite");
                        let u = if add { b.velocity + dv } else { b.velocity };
                        0.5 * u.dot(&(m * u))
                    })
                    .sum()
            };
            let (before, after) = (total(false), total(true));
            assert!(
                after <= before * (1.0 + 1e-9) + 1e-12,
                "case {case}: energy {before} → {after}"
            );
        }
    }

    #[test]
    fn islands_are_solved_each_on_its_own() {
        // two bodies on the floor apart, and a third touching nothing
        let dt = 0.01;
        let m = [31.4, 66.0, 66.0, 0.25, 8.3, 8.3];
        let v = Vector6::new(0.3, 0.0, 99.0 / 66.0 * dt, 0.0, 0.0, 0.0);
        let bodies = [block(m, v), block(m, 0.5 * v), block(m, v)];
        let mut points = floor_points(0.5, 0.0);
        points.extend(
            floor_points(0.5, 0.0)
                .into_iter()
                .map(|c| ContactPoint { a: 2, ..c }),
        );
        let both = solve_islands(&bodies, &points, dt);
        let alone = solve(&[bodies[2]], &floor_points(0.5, 0.0), dt);
        assert_eq!(both.velocity_change[2], alone.velocity_change[0]);
        assert_eq!(both.impulse[2], alone.impulse[0]);
        assert_eq!(both.normal_impulse[4..], alone.normal_impulse[..]);
        assert_eq!(both.velocity_change[1], Vector6::zeros(), "touches nothing");
        let first = solve(&[bodies[0]], &floor_points(0.5, 0.0), dt);
        assert_eq!(both.velocity_change[0], first.velocity_change[0]);
    }
}
