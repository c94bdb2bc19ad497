//! Tests of the options beyond the paper (docs/equations.md §8, issue 15).
#![forbid(unsafe_code)]

use super::*;
use crate::dynamics::plant::PlantOptions;
use crate::dynamics::{advance, idx, PlantParams};
use crate::flight::{fly, FlightConfig};
use crate::sim::plants;
use crate::trajectory::{Trajectory, Waypoint};

fn paper_with(method: Method, f: impl FnOnce(&mut ControlOptions)) -> ControllerConfig {
    let mut c = ControllerConfig::paper(method);
    f(&mut c.options);
    c
}

/// The paper's plant with another true vehicle.
fn plant(p: PlantParams) -> PlantOptions {
    let mut o = PlantOptions::paper();
    o.airframe.plant = p;
    o
}

#[test]
fn the_default_options_are_the_paper() {
    for m in Method::ALL {
        assert!(ControllerConfig::paper(m).options.is_paper());
    }
    assert!(!paper_with(Method::ImprovedBp, |o| o.any_heading = true).options.is_paper());
    assert_eq!(Method::from_value(4), Some(Method::Se3));
    assert_eq!(Method::Se3.name(), "se3");
    assert_eq!(Method::from_i32(4), None, "from_i32 takes the paper's methods 1-3 only");
}

/// §8.6: heavy plant (m·1.2), thrust limited to 1.2 m g of the nominal mass, i.e. the heavy
/// vehicle's weight: the climbs of Table 3 cannot be followed. Without anti-windup the
/// z-channel's gains run to their bounds; with it they stay where they were when the limit
/// began to act.
#[test]
fn anti_windup_keeps_the_gains_off_their_bounds_under_a_thrust_limit() {
    let run = |aw: bool| {
        let mut cfg = FlightConfig::paper(Method::ImprovedBp);
        cfg.plant = plant(plants::heavy());
        let n = cfg.controller.nominal;
        cfg.controller.options.limits.thrust_max_n = 1.2 * n.m_kg * n.g;
        cfg.controller.options.anti_windup = aw;
        let (mut limited, mut frozen) = (0usize, 0usize);
        let f = fly(&cfg, 20.0, |s| {
            limited += usize::from(s.output.thrust_limited);
            frozen += usize::from(s.output.tuning_frozen);
            assert!(s.output.u[0] <= 1.2 * n.m_kg * n.g);
        })
        .unwrap();
        (f.controller().gains(), limited, frozen)
    };
    let t = TuningParams::DEFAULT;
    let (g, limited, frozen) = run(false);
    assert!(limited > 1000 && frozen == 0, "{limited} {frozen}");
    assert!(g.c_z == t.c_max && g.eps_z == t.eps_max, "without anti-windup: {g:?}");
    let (g, limited, frozen) = run(true);
    assert!(limited > 1000 && frozen == limited, "{limited} {frozen}");
    assert!(g.c_z < 0.5 * t.c_max && g.eps_z < 0.5 * t.eps_max, "with anti-windup: {g:?}");
}

/// §8.4: ±30 % mass error (the controller keeps Table 1): with k_iz the altitude error at
/// hover goes to zero; without, it does not.
#[test]
fn integral_action_on_z_removes_the_mass_error_offset() {
    for scale in [0.7, 1.3] {
        let hold = Trajectory::new(&[Waypoint::new(0.0, 0.0, 0.0, 1.0, 0.0)]).unwrap();
        let run = |k_iz: f64| {
            let mut cfg = FlightConfig::paper(Method::ImprovedBp);
            cfg.plant = plant(PlantParams { m_kg: PlantParams::TABLE1.m_kg * scale, ..PlantParams::TABLE1 });
            cfg.trajectory = hold;
            cfg.x0[idx::Z] = 1.0;
            cfg.controller.options.integral.k_iz = k_iz;
            let mut last = 0.0;
            fly(&cfg, 60.0, |s| last = s.output.e_z).unwrap();
            last
        };
        let (without, with) = (run(0.0), run(0.5));
        assert!(without.abs() > 0.01, "scale {scale}: no integral {without}");
        assert!(with.abs() < 1e-4, "scale {scale}: integral {with}");
    }
}

/// §8.4: a constant wind on a vehicle with linear drag leaves a steady x/y offset without
/// k_ixy, none with it.
#[test]
fn integral_action_on_x_y_removes_the_wind_offset() {
    let run = |k_ixy: f64| {
        let mut cfg = FlightConfig::paper(Method::TwoSmc);
        cfg.plant.airframe.drag.linear = [0.3, 0.3, 0.3];
        cfg.plant.wind.mean = [2.0, -1.5, 0.0];
        cfg.trajectory = Trajectory::new(&[Waypoint::new(0.0, 0.0, 0.0, 1.0, 0.0)]).unwrap();
        cfg.x0[idx::Z] = 1.0;
        cfg.controller.options.integral = IntegralGains { k_iz: 0.5, k_ixy };
        let mut last = [0.0; 2];
        fly(&cfg, 60.0, |s| last = [s.output.options.e_x, s.output.options.e_y]).unwrap();
        last
    };
    let (without, with) = (run(0.0), run(0.3));
    assert!(without[0].abs() > 0.05 && without[1].abs() > 0.05, "{without:?}");
    assert!(with[0].abs() < 1e-3 && with[1].abs() < 1e-3, "{with:?}");
}

/// Bumpless start of the integral action: the integrals start at zero, so the first sample's
/// sliding variables are the paper's; U1 differs only by the integral's own derivative
/// m k_iz e_z/(cosθ cosφ), zero on the reference (where the whole output is the paper's).
#[test]
fn integral_action_starts_bumpless() {
    let tr = Trajectory::table3();
    let mut s = State::zeros();
    s[idx::Z] = -0.1;
    s[idx::X] = 0.05;
    let b = Controller::new(ControllerConfig::default());
    let ob = b.output(&tr.update(1.0), &s).unwrap();
    // x/y alone: the same U1, hence the same c1 … c6 and sliding variables
    let cfg = paper_with(Method::ImprovedBp, |o| o.integral = IntegralGains { k_iz: 0.0, k_ixy: 0.3 });
    let oa = Controller::new(cfg).output(&tr.update(1.0), &s).unwrap();
    assert_eq!((oa.u[0], oa.s_z, oa.s_phi, oa.s_theta), (ob.u[0], ob.s_z, ob.s_phi, ob.s_theta));
    let cfg = paper_with(Method::ImprovedBp, |o| o.integral = IntegralGains { k_iz: 0.5, k_ixy: 0.3 });
    let a = Controller::new(cfg);
    let oa = a.output(&tr.update(1.0), &s).unwrap();
    assert_eq!(oa.s_z, ob.s_z);
    assert!((oa.u[0] - ob.u[0] - ob.b_z * 0.5 * ob.e_z).abs() < 1e-12);
    let (r, x) = (tr.update(0.0), State::zeros());
    assert_eq!(a.output(&r, &x).unwrap().u, b.output(&r, &x).unwrap().u);
}

/// The gains c_z, ε_z, c_ψ, ε_ψ of a run at sample period `t_s` at the times `at`.
fn gains_at(cfg: ControllerConfig, t_s: f64, at: &[f64]) -> Vec<Gains> {
    let mut fc = FlightConfig::paper(cfg.method);
    fc.controller = cfg;
    fc.controller.options.sample_period_s = t_s;
    fc.plant = plant(plants::heavy());
    fc.period_s = t_s;
    let mut out = Vec::new();
    fly(&fc, *at.last().unwrap(), |s| {
        if at.iter().any(|t| (s.t_s - t).abs() < 0.25 * t_s) {
            out.push(s.output.gains);
        }
    })
    .unwrap();
    assert_eq!(out.len(), at.len());
    out
}

/// §8.7: per-second mode at T = 1 ms is the paper's per-sample mode to rounding: the
/// per-sample constants are recomputed as α0 = (α0/T_ref)·T, k = exp((ln k/T_ref)·T),
/// η = exp(−T/τ_η), equal to the paper's within an ulp or two (the product α0/T_ref·T is
/// exact here, exp∘ln is not), so the gains agree to a relative 1e-9 over the run, not
/// bit for bit.
#[test]
fn per_second_tuning_at_one_millisecond_is_the_paper_to_rounding() {
    let per_s = RateTuning::paper().per_sample(&TuningParams::DEFAULT, 1e-3);
    let p = TuningParams::DEFAULT;
    for (a, b) in [(per_s.alpha_z0, p.alpha_z0), (per_s.k_inc, p.k_inc), (per_s.k_dec, p.k_dec), (per_s.eta, p.eta)] {
        assert!((a - b).abs() <= 4.0 * f64::EPSILON * b, "{a} vs {b}");
    }
    let at = [0.5, 1.0, 2.0, 4.0, 8.0];
    let paper = gains_at(ControllerConfig::default(), 1e-3, &at);
    let per = gains_at(paper_with(Method::ImprovedBp, |o| o.per_second_tuning = true), 1e-3, &at);
    for (a, b) in paper.iter().zip(&per) {
        for (x, y) in [(a.c_z, b.c_z), (a.eps_z, b.eps_z), (a.c_psi, b.c_psi), (a.eps_psi, b.eps_psi)] {
            assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-3), "{a:?} vs {b:?}");
        }
    }
}

/// §8.7: the same per-second constants adapt the same way at T = 1, 2, 4 and 10 ms. The
/// tuning is a forward-Euler discretisation of ċ = −α g_c (and ε likewise) along a loop that
/// is itself sampled and held at T: each differs from its T → 0 limit by a first-order term,
/// so the gains at a given time differ from the 1 ms run's by a relative K·(T − 1 ms) + o(T).
/// K is of the order of the gains' relative rate of change, |ċ/c| ≲ 1/s on this run, times
/// the few seconds over which the errors the tuning feeds on persist: we allow 4/s, i.e.
/// 0.4 % at 2 ms, 1.2 % at 4 ms and 3.6 % at 10 ms (measured: 0.08 %, 0.34 %, 1.6 %), and
/// check the trend (the 10 ms run is further off than the 2 ms one).
#[test]
fn per_second_tuning_adapts_alike_at_every_sample_period() {
    let cfg = paper_with(Method::ImprovedBp, |o| o.per_second_tuning = true);
    let at = [1.0, 2.0, 3.0, 4.0, 6.0];
    let base = gains_at(cfg, 1e-3, &at);
    let mut worst = Vec::new();
    for t_s in [2e-3, 4e-3, 10e-3] {
        let g = gains_at(cfg, t_s, &at);
        let mut w = 0.0f64;
        for (a, b) in base.iter().zip(&g) {
            for (x, y) in [(a.c_z, b.c_z), (a.eps_z, b.eps_z), (a.c_psi, b.c_psi), (a.eps_psi, b.eps_psi)] {
                w = w.max((x - y).abs() / x.abs().max(0.1));
            }
        }
        assert!(w <= 4.0 * (t_s - 1e-3), "T = {t_s}: relative difference {w}");
        worst.push(w);
    }
    assert!(worst[2] > worst[0], "{worst:?}");
    // while per-sample constants at 10 ms adapt ten times as fast per second
    let g = gains_at(ControllerConfig::default(), 10e-3, &at);
    assert!((g[0].c_z - base[0].c_z).abs() > 0.5 * (base[0].c_z - 0.1), "{:?} vs {:?}", g[0], base[0]);
}

/// §8.3: the yaw-frame mapping is the paper's at ψ = 0, to rounding.
#[test]
fn any_heading_equals_the_paper_at_zero_yaw() {
    let tr = Trajectory::table3();
    let a = Controller::new(ControllerConfig::default());
    let b = Controller::new(paper_with(Method::ImprovedBp, |o| o.any_heading = true));
    for k in 0..200 {
        let t = 0.3 * k as f64;
        let mut x = State::zeros();
        for i in 0..12 {
            x[i] = 0.05 * (1.7 * t + i as f64).sin();
        }
        x[idx::PSI] = 0.0;
        let (oa, ob) = (a.output(&tr.update(t), &x).unwrap(), b.output(&tr.update(t), &x).unwrap());
        for i in 0..4 {
            assert!((oa.u[i] - ob.u[i]).abs() <= 1e-12 * (1.0 + oa.u[i].abs()), "t {t}: {:?} vs {:?}", oa.u, ob.u);
        }
        assert!((oa.s_phi - ob.s_phi).abs() <= 1e-12 && (oa.s_theta - ob.s_theta).abs() <= 1e-12);
    }
}

/// x/y moves at a constant heading; returns the largest position error after the start.
fn fly_at_heading(cfg: ControllerConfig, psi: f64) -> Result<f64, crate::flight::FlightError> {
    let mut fc = FlightConfig::paper(cfg.method);
    fc.controller = cfg;
    fc.trajectory = Trajectory::new(&[
        Waypoint::new(0.0, 0.0, 0.0, 1.0, psi),
        Waypoint::new(5.0, 1.0, 0.5, 1.2, psi),
        Waypoint::new(10.0, -0.5, 1.0, 1.0, psi),
        Waypoint::new(15.0, 0.0, 0.0, 1.0, psi),
    ])
    .unwrap();
    fc.x0[idx::Z] = 1.0;
    fc.x0[idx::PSI] = psi;
    let mut worst = 0.0f64;
    fly(&fc, 30.0, |s| {
        let e = (s.reference.x[0] - s.state[idx::X]).hypot(s.reference.y[0] - s.state[idx::Y]);
        worst = worst.max(if e.is_finite() { e } else { f64::INFINITY });
    })?;
    Ok(worst)
}

/// §8.3: at ψ_d = 1.2 rad the paper's mapping loses the x/y channels (docs/equations.md §7
/// item 7), the yaw-frame mapping tracks.
#[test]
fn any_heading_tracks_at_a_yaw_of_1_2_rad() {
    let paper = fly_at_heading(ControllerConfig::default(), 1.2);
    assert!(paper.as_ref().map_or(true, |w| *w > 1.0), "paper mapping: {paper:?}");
    let ours = fly_at_heading(paper_with(Method::ImprovedBp, |o| o.any_heading = true), 1.2).unwrap();
    assert!(ours < 0.02, "any heading: {ours} m");
}

/// §8.2–8.3: ψ_d ramps from 0 to 4.5 rad (past π) while the measured ψ arrives wrapped to
/// (−π, π]: with the wrapped yaw error and the yaw-frame mapping the loop tracks; the
/// paper's law does not (its yaw error jumps by 2π).
#[test]
fn a_yaw_ramp_past_pi_with_a_wrapped_measurement_tracks() {
    let run = |cfg: ControllerConfig| -> Result<(f64, f64), ControlError> {
        let tr = Trajectory::new(&[
            Waypoint::new(0.0, 0.0, 0.0, 1.0, 0.0),
            Waypoint::new(10.0, 0.5, 0.3, 1.0, 4.5),
            Waypoint::new(15.0, 0.5, 0.3, 1.0, 4.5),
        ])
        .unwrap();
        let mut c = Controller::new(cfg);
        let p = PlantParams::TABLE1;
        let mut x = State::zeros();
        x[idx::Z] = 1.0;
        let (mut worst_pos, mut worst_yaw) = (0.0f64, 0.0f64);
        for k in 0..15_000 {
            let t = k as f64 * 1e-3;
            let r = tr.update(t);
            let mut meas = x;
            meas[idx::PSI] = options::wrap_angle(x[idx::PSI]);
            let o = c.output(&r, &meas)?;
            c.tune(&o)?;
            advance(&p, &mut x, &o.u, t, 1e-3, 1e-3).map_err(|e| ControlError::InvalidState(format!("{e:?}")))?;
            worst_pos = worst_pos.max((r.x[0] - x[idx::X]).hypot(r.y[0] - x[idx::Y]));
            worst_yaw = worst_yaw.max((r.psi[0] - x[idx::PSI]).abs());
        }
        Ok((worst_pos, worst_yaw))
    };
    let (pos, yaw) = run(paper_with(Method::ImprovedBp, |o| (o.any_heading, o.wrap_yaw_error) = (true, true))).unwrap();
    assert!(pos < 0.02 && yaw < 0.02, "{pos} m, {yaw} rad");
    let paper = run(ControllerConfig::default());
    assert!(paper.as_ref().map_or(true, |(p, y)| *p > 0.5 || *y > 1.0), "{paper:?}");
}

/// §8.5: the limits hold and are reported.
#[test]
fn limits_hold_and_are_reported() {
    let cfg = paper_with(Method::ImprovedBp, |o| {
        o.limits = Limits { thrust_min_n: 10.8, thrust_max_n: 10.85, tilt_max_rad: 0.1, torque_max_nm: [0.2, 0.2, 0.1] }
    });
    let c = Controller::new(cfg);
    let r = Reference::hold(&Waypoint::new(0.0, 2.0, -2.0, 3.0, 0.0));
    let o = c.output(&r, &State::zeros()).unwrap();
    assert!(o.thrust_limited && o.tilt_limited, "{o:?}");
    assert_eq!(o.u[0], 10.85);
    let n = cfg.nominal;
    assert!((n.l_m * o.u[1]).abs() <= 0.2 + 1e-15 && (n.l_m * o.u[2]).abs() <= 0.2 + 1e-15);
    // the commanded roll and pitch sit at the limit: s_φ = c3 (±0.1 − φ) + c4 ė_φ
    assert!((o.s_phi.abs() - 6.0 * 0.1).abs() < 1e-12 && (o.s_theta.abs() - 6.0 * 0.1).abs() < 1e-12, "{o:?}");
    let o = c.output(&Reference::hold(&Waypoint::new(0.0, 0.0, 0.0, -3.0, 0.0)), &State::zeros()).unwrap();
    assert!(o.thrust_limited);
    assert_eq!(o.u[0], 10.8);
}

/// §8.8: method 4 is the SE(3) law, does not tune, and flies.
#[test]
fn method_four_is_se3() {
    let cfg = ControllerConfig::paper(Method::Se3);
    let mut c = Controller::new(cfg);
    let tr = Trajectory::table3();
    let mut x = State::zeros();
    x[idx::Z] = -0.05;
    let r = tr.update(12.0);
    let o = c.output(&r, &x).unwrap();
    let n = cfg.nominal;
    let want = se3::se3_output(&n, &se3::Se3Gains::for_vehicle(&n), &r, &x).unwrap();
    assert_eq!((o.u, o.phi_d, o.theta_d), (want.u, want.phi_d, want.theta_d));
    let before = c.gains();
    c.tune(&o).unwrap();
    assert_eq!(c.gains(), before);
    let mut worst = 0.0f64;
    fly(&FlightConfig::paper(Method::Se3), 60.0, |s| {
        worst = worst.max((s.reference.z[0] - s.state[idx::Z]).abs());
    })
    .unwrap();
    assert!(worst < 0.05, "{worst}");
}

/// The options' state (integrators, filter) round-trips through to_f64s bit for bit.
#[test]
fn option_state_round_trips() {
    let cfg = paper_with(Method::ImprovedBp, |o| {
        o.integral = IntegralGains { k_iz: 0.5, k_ixy: 0.2 };
        o.rate_filter_tau_s = 0.01;
    });
    let mut fc = FlightConfig::paper(Method::ImprovedBp);
    fc.controller = cfg;
    let f = fly(&fc, 3.0, |_| {}).unwrap();
    let c = *f.controller();
    assert!(c.option_state().int_z != 0.0 && c.option_state().rates[2] != 0.0);
    let mut buf = [0.0; Controller::N_STATE_F64];
    c.to_f64s(&mut buf).unwrap();
    assert_eq!(Controller::from_f64s(cfg, &buf).unwrap(), c);
    buf[Controller::N_STATE_F64 - 1] = f64::NAN;
    assert!(Controller::from_f64s(cfg, &buf).is_err());
}

/// §8.6 for the ψ channel: while U4 is limited its tuning is frozen, the z channel's not.
#[test]
fn anti_windup_freezes_the_yaw_tuning_while_u4_is_limited() {
    let cfg = paper_with(Method::ImprovedBp, |o| {
        o.anti_windup = true;
        o.limits.torque_max_nm = [f64::INFINITY, f64::INFINITY, 0.01];
    });
    let mut c = Controller::new(cfg);
    let r = Reference::hold(&Waypoint::new(0.0, 0.0, 0.0, 1.0, 1.0));
    let o = c.output(&r, &State::zeros()).unwrap();
    assert!(o.options.psi_frozen && !o.options.z_frozen && o.tuning_frozen && !o.thrust_limited);
    assert_eq!(o.u[3] * cfg.nominal.d, 0.01);
    let before = *c.tuner();
    c.tune(&o).unwrap();
    let t = c.tuner();
    assert_eq!((t.c_psi, t.eps_psi, t.alpha_psi, t.delta_c_psi), (before.c_psi, before.eps_psi, before.alpha_psi, 0.0));
    assert!(t.c_z > before.c_z);
}
