//! The boundary criteria against independent references (library level).

use std::path::Path;

use pneuflutter::boundary::{DampingOptions, perturbation_damping};
use pneuflutter::linear_flutter::linear_flutter;
use pneuflutter::model::parse;
use pneuflutter::simulate::{SimulationOptions, options_for_model};
use pneuflutter::system::AeroelasticSystem;

fn example_with(from: &str, to: &str) -> AeroelasticSystem {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/clamped_fin.toml"
    ))
    .unwrap();
    assert!(text.contains(from));
    let model = parse(&text.replacen(from, to, 1), Path::new("edited.toml")).expect("valid");
    AeroelasticSystem::build(&model, Some(0.0)).expect("modes")
}

#[test]
fn perturbation_damping_of_an_uncoupled_actuator_is_the_linear_flutter_root() {
    // Reference: with a 1 µm actuator arm the gas neither drives nor stiffens the fin, so the
    // perturbation dynamics are those of the free-pitch linear system; the least stable root of
    // its state-space A (root locus, Eq 9) is the growth rate the strobed pencil must return.
    // The velocities avoid the strobe's blind spot: at 530 m/s this fin's root is at 125.6 Hz,
    // 0.6 Hz from the 5th PWM harmonic, so strobed at 25 Hz it aliases to a 0.6 Hz tone that
    // one second does not resolve (σ 1 % off); at 545, 560, 575 m/s it aliases to 3.8-10.6 Hz.
    let sys = example_with("arm_m = 0.020", "arm_m = 1.0e-6");
    let opts = SimulationOptions {
        duration_s: 1.0,
        ..options_for_model(&sys.model)
    };
    for u in [545.0, 560.0, 575.0] {
        let d = perturbation_damping(&sys, 0.4, u, &opts, &DampingOptions::default())
            .expect("estimate");
        let lf = linear_flutter(&sys, &[u - 1.0, u]).expect("locus");
        let (re, f) = lf
            .locus
            .branches
            .iter()
            .map(|b| *b.points.last().unwrap())
            .map(|p| (p.eigenvalue_re, p.frequency_hz))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap();
        assert!(
            (d.growth_rate_per_s - re).abs() < 1e-3 * re.abs().max(1.0),
            "{u} m/s: pencil σ {} vs root {re}",
            d.growth_rate_per_s
        );
        let fd = d.frequency_hz.expect("frequency");
        assert!((fd - f).abs() < 0.01, "{u} m/s: {fd} Hz vs {f} Hz");
    }
}
