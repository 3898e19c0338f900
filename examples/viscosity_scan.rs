//! Why the model has joint viscosity: the response to a λ step at the default
//! co-contraction, for several joint viscosities (and the muscle law alone).
//! `cargo run --release --example viscosity_scan`

use lambda_arm::model::statics::{equilibrium_lambda, equilibrium_posture};
use lambda_arm::model::{Inputs, Parameters, Simulator};

fn main() {
    println!("distance from the static equilibrium (rad) after a 5 mm pectoralis λ step");
    println!(
        "{:>22} {:>10} {:>10} {:>10} {:>10}",
        "joint viscosity", "0.5 s", "1 s", "2 s", "4 s"
    );
    for b in [0.0, 0.5, 1.0, 2.0, 3.0] {
        let p = Parameters {
            joint_viscosity: [b, b],
            ..Parameters::default()
        };
        let q0 = p.initial_angles;
        let lambda = equilibrium_lambda(&p, q0).unwrap();
        let mut stepped = lambda;
        stepped[0] -= 0.005;
        let target = equilibrium_posture(&p, &stepped, [0.0; 2], q0).unwrap();
        let mut sim = Simulator::new(
            &p,
            &Inputs {
                lambda,
                hand_force: [0.0; 2],
            },
            0.0,
        )
        .unwrap();
        sim.set_inputs(&Inputs {
            lambda: stepped,
            hand_force: [0.0; 2],
        });
        let mut row = Vec::new();
        let mut t = 0.0;
        for until in [0.5, 1.0, 2.0, 4.0] {
            let mut failed = false;
            while t < until - 1e-9 {
                if sim.advance(0.001).is_err() {
                    failed = true;
                    break;
                }
                t += 0.001;
            }
            if failed {
                row.push("diverged".to_string());
                break;
            }
            let q = sim.state().q;
            row.push(format!(
                "{:.1e}",
                (q[0] - target[0]).abs().max((q[1] - target[1]).abs())
            ));
        }
        println!(
            "{:>15} N m s/rad {}",
            b,
            row.iter().map(|r| format!("{r:>10}")).collect::<String>()
        );
    }
}
