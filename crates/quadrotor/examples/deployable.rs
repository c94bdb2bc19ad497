//! Issue 15's goal figures on the combined realistic case (docs/equations.md §8.10): the
//! deployable profile (improved BP), 2-SMC and SE(3) with the same options, over seeds and
//! true masses. `cargo run --release --example deployable [seeds] [t_end]`.
use quadrotor::control::Method;
use quadrotor::realistic::{case, deployable, measure, Figures};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    let t_end: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(60.0);
    println!("method       mass  seed diverged  sat%   rms_mm  max_ez_mm  hf_u1_N  thr_lim%  tilt_lim%  frozen%");
    let row = |m: Method, mass: f64, seed: u64, f: &Figures| {
        println!(
            "{:<12} {:>4.2} {:>5} {:>8} {:>6.2} {:>8.1} {:>10.1} {:>8.4} {:>9.2} {:>10.2} {:>8.2}",
            m.name(),
            mass,
            seed,
            f.diverged,
            100.0 * f.saturated,
            1e3 * f.rms_pos_m,
            1e3 * f.max_ez_m,
            f.hf_u1_n,
            100.0 * f.thrust_limited,
            100.0 * f.tilt_limited,
            100.0 * f.tuning_frozen
        )
    };
    for method in [Method::ImprovedBp, Method::TwoSmc, Method::Se3] {
        for seed in 1..=seeds {
            let f = measure(&case(deployable(method), seed, 1.1), t_end);
            row(method, 1.1, seed, &f);
        }
    }
    for mass in [0.7, 0.85, 1.0, 1.15, 1.3] {
        let f = measure(&case(deployable(Method::ImprovedBp), 1, mass), t_end);
        row(Method::ImprovedBp, mass, 1, &f);
    }
}
