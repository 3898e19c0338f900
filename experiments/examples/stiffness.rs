//! Static joint stiffness and undamped natural frequencies of the arm at the
//! centres of the workspaces, with the first λ set of the plans
//! (docs/experiments.md, "Why the hand paths differ from the command").
//!
//! cargo run --release -p experiments --example stiffness

use lambda_arm::model::arm::{inverse_kinematics, mass_matrix};
use lambda_arm::model::statics::{equilibrium_lambda, joint_stiffness};
use lambda_arm::model::Parameters;

fn main() {
    let p = Parameters::default();
    for (name, hand) in [
        ("left (-0.20, 0.35)", [-0.20, 0.35]),
        ("right (0.15, 0.45)", [0.15, 0.45]),
        ("isometric (0, 0.40)", [0.0, 0.40]),
    ] {
        let q = inverse_kinematics(&p, hand).unwrap();
        let l = equilibrium_lambda(&p, q).unwrap();
        let k = joint_stiffness(&p, q, &l);
        let m = mass_matrix(&p, q[1]);
        // Generalized eigenvalues of K v = ω² M v (2×2): det(K − ω² M) = 0.
        let a = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let b = -(k[0][0] * m[1][1] + k[1][1] * m[0][0] - k[0][1] * m[1][0] - k[1][0] * m[0][1]);
        let c = k[0][0] * k[1][1] - k[0][1] * k[1][0];
        let disc = (b * b - 4.0 * a * c).sqrt();
        let w = [(-b - disc) / (2.0 * a), (-b + disc) / (2.0 * a)];
        let hz = w.map(|x| x.sqrt() / (2.0 * std::f64::consts::PI));
        println!(
            "{name}: q = ({:.1}°, {:.1}°), K = [[{:.1}, {:.1}], [{:.1}, {:.1}]] N m/rad, \
             M = [[{:.3}, {:.3}], [{:.3}, {:.3}]] kg m², natural frequencies {:.2} and {:.2} Hz",
            q[0].to_degrees(),
            q[1].to_degrees(),
            k[0][0],
            k[0][1],
            k[1][0],
            k[1][1],
            m[0][0],
            m[0][1],
            m[1][0],
            m[1][1],
            hz[0],
            hz[1]
        );
    }
}
