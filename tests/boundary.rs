//! The boundary criteria against independent references (library level).

use std::path::Path;

use pneuflutter::analysis::linear_flutter::linear_flutter;
use pneuflutter::boundary::{DampingOptions, perturbation_damping};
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

#[test]
fn the_vented_equilibrium_jacobian_gives_the_floquet_multipliers_of_the_exact_map() {
    // Reference: at DC 0 the one-cycle map of the exact coupled simulation (time marching of
    // structure and gas, src/simulate) has the vented equilibrium as its fixed point, and its
    // monodromy (central differences, src/stability/floquet.rs) has the multipliers
    // μ = e^{λ T_p} of the Jacobian's eigenvalues λ (constant-coefficient Floquet). The
    // largest modulus must agree to 1e-6, below (570 m/s) and above (590 m/s) the DC-0
    // boundary (581.5 m/s).
    use pneuflutter::boundary::equilibrium::{vented_jacobian, vented_stability};
    use pneuflutter::simulate::{DutyCommand, setup};
    use pneuflutter::stability::floquet::{monodromy, multipliers};
    let sys = example_with("arm_m = 0.020", "arm_m = 0.020");
    let period = 1.0 / sys.model.actuator.unwrap().pwm_frequency_hz;
    for u in [570.0, 590.0] {
        let base = options_for_model(&sys.model);
        let point = vented_stability(&sys, u, &base).expect("eigenvalues");
        let expected = (point.growth_rate_per_s * period).exp();
        assert_eq!(point.growth_rate_per_s > 0.0, u > 581.5, "{u}: {point:?}");
        // The map's error is the time marching's (second order in Δt): halving Δt must cut the
        // difference about four times, and its Richardson extrapolation to Δt → 0 must vanish
        // (below 3e-7; measured −1.87e-6 and −4.5e-7 at 570 m/s, −1.95e-5 and −4.8e-6 at 590 m/s).
        let mut diffs = Vec::new();
        for dt in [1e-4, 5e-5] {
            let opts = SimulationOptions {
                time_step_s: dt,
                ..base.clone()
            };
            let n2 = vented_jacobian(&sys, u, &opts).expect("Jacobian").nrows() - 2;
            let mut sim = setup(
                &sys,
                u,
                &DutyCommand::step(0.0).expect("a duty cycle in -1 to 1"),
                opts,
            )
            .expect("set-up");
            let gas0 = sim.actuator().initial_state(0.0).unwrap();
            let mut x0 = vec![0.0; n2];
            x0.extend_from_slice(&gas0.gas_mass_kg);
            let mut scales = vec![1e-6; n2];
            scales[n2 / 2..].iter_mut().for_each(|s| *s = 1e-3);
            scales.extend_from_slice(&gas0.gas_mass_kg);
            let map = |z: &[f64],
                       out: &mut [f64]|
             -> Result<(), pneuflutter::simulate::SimulationError> {
                let mut g = gas0;
                g.gas_mass_kg = [z[n2], z[n2 + 1]];
                sim.restart_from(z[..n2].to_vec(), g, period)?;
                let r = sim.run()?;
                out[..n2].copy_from_slice(&r.final_state);
                out[n2..].copy_from_slice(&r.final_gas.gas_mass_kg);
                Ok(())
            };
            let m = monodromy(map, &x0, &scales, 1e-3).expect("monodromy");
            let mu = multipliers(m.as_ref(), period).expect("multipliers")[0];
            diffs.push(mu.modulus - expected);
        }
        eprintln!("{u} m/s: {diffs:?}");
        let ratio = diffs[0] / diffs[1];
        assert!((3.0..5.0).contains(&ratio), "{u} m/s: {diffs:?}");
        let extrapolated = diffs[1] - (diffs[0] - diffs[1]) / 3.0;
        assert!(
            extrapolated.abs() < 3e-7,
            "{u} m/s: {diffs:?} → {extrapolated:e}"
        );
    }
}
