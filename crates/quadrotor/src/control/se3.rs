//! A geometric tracking controller on SE(3) (T. Lee, M. Leok, N. H. McClamroch, "Geometric
//! tracking control of a quadrotor UAV on SE(3)", CDC 2010): the standard baseline users compare
//! a new quadrotor controller against. **Not part of the paper** (docs/equations.md describes
//! the paper's law); it takes the same inputs (reference, the 12-component measured state) and
//! gives the same outputs U1..U4 as [`crate::control::Controller`], so a loop can fly either.
//!
//! Written in this project's frames (world z up, body FLU, R = Rz(ψ) Ry(θ) Rx(φ) body to world,
//! thrust along +b3), so Lee's z-down signs flip where gravity and thrust appear:
//!
//! ```text
//! e_x = x − x_d,  e_v = v − v_d
//! F   = −k_x e_x − k_v e_v + m g e3 + m ẍ_d          (desired force, world)
//! f   = F · R e3                                      (thrust U1)
//! b3d = F/|F|,  b1c = (cos ψ_d, sin ψ_d, 0),  b2d = b3d × b1c / |b3d × b1c|,  b1d = b2d × b3d
//! R_d = [b1d b2d b3d]
//! e_R = ½ (R_dᵀ R − Rᵀ R_d)^∨,   e_Ω = Ω − Rᵀ R_d Ω_d
//! M   = −k_R e_R − k_Ω e_Ω + Ω × JΩ − J (Ω̂ Rᵀ R_d Ω_d)   (Ω̇_d feed-forward omitted)
//! ```
//!
//! Ω_d comes from the reference's jerk by differential flatness (Mellinger and Kumar 2011):
//! with a = |ẍ_d + g e3|, h = (x_d⃛ − (b3d·x_d⃛) b3d)/a, Ω_d = (−h·b2d, h·b1d, ψ̇_d b3d·e3).
//! The angular-acceleration feed-forward J Rᵀ R_d Ω̇_d is left out (as RotorPy's SE3Control
//! does); it matters only for aggressive references.
//!
//! Outputs in the paper's inputs: U1 = f, U2 = M_x/l, U3 = M_y/l, U4 = M_z/d, with the nominal
//! l and d. Default gains ([`Se3Gains::for_vehicle`]) are Lee's, expressed per unit mass and
//! inertia so that they scale to any vehicle: position natural frequency 4 rad/s with damping
//! 0.7 (k_x = 16 m, k_v = 5.6 m, Lee's values for m = 4.34 kg), attitude k_R = 107 J,
//! k_Ω = 31 J per axis (Lee's 8.81 and 2.54 for J ≈ 0.082 kg·m²).
#![forbid(unsafe_code)]

use nalgebra::{Matrix3, Vector3};

use super::frames::body_rates_from_euler;
use super::NominalParams;
use crate::dynamics::rigid_body::rotation_from_euler;
use crate::dynamics::State;
use crate::trajectory::Reference;

/// Gains of the SE(3) controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3Gains {
    /// k_x \[N/m\], k_v [N/(m/s)]
    pub k_x: f64,
    pub k_v: f64,
    /// k_R [N·m/rad], k_Ω [N·m/(rad/s)] per body axis
    pub k_r: [f64; 3],
    pub k_omega: [f64; 3],
}

impl Se3Gains {
    /// Lee's gains per unit mass and inertia (module docs) for the nominal vehicle `n`.
    pub fn for_vehicle(n: &NominalParams) -> Se3Gains {
        let j = [n.ix, n.iy, n.iz];
        Se3Gains { k_x: 16.0 * n.m_kg, k_v: 5.6 * n.m_kg, k_r: j.map(|j| 107.4 * j), k_omega: j.map(|j| 31.0 * j) }
    }
}

/// The output of one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3Output {
    /// U1..U4 in the paper's convention (thrust, then torques over l, l, d).
    pub u: [f64; 4],
    /// Desired attitude's roll and pitch (ZYX Euler angles of R_d) \[rad\].
    pub phi_d: f64,
    pub theta_d: f64,
    /// Attitude error e_R (body) and rate error e_Ω [rad, rad/s].
    pub e_r: [f64; 3],
    pub e_omega: [f64; 3],
}

/// Why no output could be computed.
#[derive(Clone, Debug, PartialEq)]
pub enum Se3Error {
    NonFinite {
        name: &'static str,
        value: f64,
    },
    /// The desired force is (nearly) zero or parallel to b1c: no desired attitude.
    Degenerate(&'static str),
}

impl std::fmt::Display for Se3Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Se3Error::NonFinite { name, value } => write!(f, "SE(3) controller: {name} = {value} is not finite"),
            Se3Error::Degenerate(what) => write!(f, "SE(3) controller: {what}"),
        }
    }
}

impl std::error::Error for Se3Error {}

fn hat(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(m[(2, 1)], m[(0, 2)], m[(1, 0)])
}

/// The SE(3) law for the reference and the measured state (12 components: position,
/// ZYX Euler angles, velocity, Euler-angle rates). Pure.
pub fn se3_output(n: &NominalParams, k: &Se3Gains, reference: &Reference, x: &State) -> Result<Se3Output, Se3Error> {
    for (i, v) in x.iter().enumerate() {
        if !v.is_finite() {
            return Err(Se3Error::NonFinite { name: crate::dynamics::STATE_NAMES[i], value: *v });
        }
    }
    let (phi, theta, psi) = (x[3], x[4], x[5]);
    let r = rotation_from_euler(phi, theta, psi);
    let omega = Vector3::from(body_rates_from_euler(phi, theta, [x[9], x[10], x[11]]));
    let (rx, ry, rz) = (&reference.x, &reference.y, &reference.z);
    let e3 = Vector3::z();
    let e_x = Vector3::new(x[0] - rx[0], x[1] - ry[0], x[2] - rz[0]);
    let e_v = Vector3::new(x[6] - rx[1], x[7] - ry[1], x[8] - rz[1]);
    let acc_d = Vector3::new(rx[2], ry[2], rz[2]);
    let jerk_d = Vector3::new(rx[3], ry[3], rz[3]);
    let force = -k.k_x * e_x - k.k_v * e_v + n.m_kg * (n.g * e3 + acc_d);
    let f = force.dot(&(r * e3));
    let norm = force.norm();
    if norm.is_nan() || norm <= 1e-9 * n.m_kg * n.g {
        return Err(Se3Error::Degenerate("the desired force is zero"));
    }
    let b3d = force / norm;
    let (s_psi, c_psi) = crate::fmath::sin_cos(reference.psi[0]);
    let b1c = Vector3::new(c_psi, s_psi, 0.0);
    let cross = b3d.cross(&b1c);
    if cross.norm().is_nan() || cross.norm() <= 1e-9 {
        return Err(Se3Error::Degenerate("the desired thrust direction is horizontal along the heading"));
    }
    let b2d = cross / cross.norm();
    let b1d = b2d.cross(&b3d);
    let r_d = Matrix3::from_columns(&[b1d, b2d, b3d]);
    // Ω_d by flatness from the reference's feed-forward thrust direction and jerk.
    let a_ff = (acc_d + n.g * e3).norm();
    let h = (jerk_d - b3d.dot(&jerk_d) * b3d) / a_ff.max(1e-9);
    let omega_d = Vector3::new(-h.dot(&b2d), h.dot(&b1d), reference.psi[1] * b3d.z);
    let e_r = 0.5 * vee(&(r_d.transpose() * r - r.transpose() * r_d));
    let rt_rd_wd = r.transpose() * r_d * omega_d;
    let e_omega = omega - rt_rd_wd;
    let j = Matrix3::from_diagonal(&Vector3::new(n.ix, n.iy, n.iz));
    let kr = Vector3::from(k.k_r);
    let kw = Vector3::from(k.k_omega);
    let m =
        -kr.component_mul(&e_r) - kw.component_mul(&e_omega) + omega.cross(&(j * omega)) - j * (hat(&omega) * rt_rd_wd);
    let u = [f, m.x / n.l_m, m.y / n.l_m, m.z / n.d];
    // Desired roll and pitch of R_d (ZYX): θ = −asin(R31), φ = atan2(R32, R33).
    let theta_d = -crate::fmath::asin(r_d[(2, 0)].clamp(-1.0, 1.0));
    let phi_d = crate::fmath::atan2(r_d[(2, 1)], r_d[(2, 2)]);
    for (name, v) in [("U1", u[0]), ("U2", u[1]), ("U3", u[2]), ("U4", u[3])] {
        if !v.is_finite() {
            return Err(Se3Error::NonFinite { name, value: v });
        }
    }
    Ok(Se3Output { u, phi_d, theta_d, e_r: e_r.into(), e_omega: e_omega.into() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::plant::{Dynamics, PlantInputs, PlantOptions, Vehicle};
    use crate::dynamics::vehicles::Preset;
    use crate::dynamics::PlantParams;
    use crate::trajectory::Trajectory;

    /// At hover on the reference, the thrust is the weight and there is no torque.
    #[test]
    fn hover_on_the_reference_is_the_weight() {
        let n = PlantParams::TABLE1;
        let r = Reference::hold(&crate::trajectory::Waypoint::new(0.0, 1.0, 2.0, 3.0, 0.4));
        let mut x = State::zeros();
        [x[0], x[1], x[2], x[5]] = [1.0, 2.0, 3.0, 0.4];
        let o = se3_output(&n, &Se3Gains::for_vehicle(&n), &r, &x).unwrap();
        assert!((o.u[0] - n.m_kg * n.g).abs() <= 4.0 * f64::EPSILON * n.m_kg * n.g, "{:?}", o.u);
        for v in &o.u[1..] {
            assert!(v.abs() < 1e-12, "{:?}", o.u);
        }
    }

    /// A yaw error gives a torque about body z of the restoring sign only; a position error
    /// in +x tilts the desired thrust towards −x (negative pitch torque for FLU: positive θ
    /// accelerates towards +x, so the controller asks for θ_d < 0).
    #[test]
    fn errors_give_restoring_outputs() {
        let n = PlantParams::TABLE1;
        let k = Se3Gains::for_vehicle(&n);
        let r = Reference::hold(&crate::trajectory::Waypoint::ORIGIN);
        let mut x = State::zeros();
        x[5] = 0.1;
        let o = se3_output(&n, &k, &r, &x).unwrap();
        assert!(o.u[3] < 0.0 && o.u[1].abs() < 1e-12 && o.u[2].abs() < 1e-12, "{:?}", o.u);
        let mut x = State::zeros();
        x[0] = 0.5;
        let o = se3_output(&n, &k, &r, &x).unwrap();
        assert!(o.theta_d < 0.0 && o.u[2] < 0.0, "{o:?}");
    }

    /// The realistic vehicle of the PX4 preset, rigid-body dynamics, flies the paper's
    /// trajectory (Table 3) with the SE(3) law at 2 ms: the position error stays small.
    #[test]
    fn flies_the_paper_trajectory_on_a_realistic_vehicle() {
        let mut opts = PlantOptions::preset(Preset::Px4SihQuadX);
        opts.dynamics = Dynamics::RigidBody;
        let n = opts.airframe.plant;
        let k = Se3Gains::for_vehicle(&n);
        let traj = Trajectory::table3();
        let mut v = Vehicle::new(opts, &State::zeros(), 0.0).unwrap();
        let (h, mut worst, mut sq, mut count) = (2e-3, 0.0f64, 0.0, 0.0);
        for step in 0..30_000 {
            let t = step as f64 * h;
            let x = v.outputs().state;
            let r = traj.update(t);
            let e = ((x[0] - r.x[0]).powi(2) + (x[1] - r.y[0]).powi(2) + (x[2] - r.z[0]).powi(2)).sqrt();
            worst = worst.max(e);
            sq += e * e;
            count += 1.0;
            let o = se3_output(&n, &k, &r, &x).unwrap();
            v.step(t, h, &PlantInputs { u: o.u, ..Default::default() }).unwrap();
        }
        let rms = (sq / count).sqrt();
        // The reference's accelerations are met by feed-forward, so the error is what the
        // discrete-time loop and the omitted Ω̇_d leave: a few millimetres.
        assert!(rms < 0.01 && worst < 0.05, "rms {rms} m, max {worst} m");
    }
}
