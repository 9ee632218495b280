//! Bond oracle 1: elastic stiffness of the parallel bond in each pure mode.
//!
//! What it proves: a bonded pair (radii R_a = R_b = 1 mm, λ̄ = 0.8, Ē = 7 GPa,
//! κ̄ = 1.25, strengths infinite, balls exactly touching so the linear contact carries
//! nothing) driven by a prescribed small relative motion (all DOFs fixed, velocities and
//! spins set) carries exactly the force of the linear bond law in that mode and nothing
//! in the others.
//!
//! Closed form (computed here from the inputs, not from the solver's stored k̄):
//! R̄ = λ̄ min(R_a, R_b), Ā = πR̄², Ī = πR̄⁴/4, J̄ = πR̄⁴/2, k̄_n = Ē/(R_a+R_b),
//! k̄_s = k̄_n/κ̄. After N steps of constant relative motion:
//! * normal: ball b moves along n = +x by Δu: F̄_n = −k̄_n Ā Δu (compression positive);
//! * shear: ball b moves by Δu_s ⊥ n: F̄_s = −k̄_s Ā Δu_s (force on b opposes its motion);
//! * twist: ω_a = −ω n, ω_b = +ω n: Δθ_t = 2ωNΔt, M̄_t = −k̄_s J̄ Δθ_t; the contact point
//!   does not move (ω × (x_c − x) = 0 since x_c − x ∥ n);
//! * bending: ω_a = −ω, ω_b = +ω with ω ⊥ n: the contact-point velocities
//!   ω_b × (x_c − x_b) = ω × (−R n) and ω_a × (x_c − x_a) = −ω × (R n) are equal, so
//!   V = 0 (no shear), and Δθ_b = 2ωNΔt, M̄_b = −k̄_n Ī Δθ_b.
//!
//! Tolerance: the increments are exact up to round-off (≈1e-13 relative after 1000
//! sums), and the geometry changes by at most Δu/d = 5e-7 rad in the shear case, whose
//! effect on |F̄_s| is second order (1e-13); so 1e-9 relative on the loaded component.
//! (In the shear case the stored F̄_s is turned into the current contact plane, as it
//! must be, so the closed form is projected into that plane before comparing.)
//! The other components, compared in stress units (F̄_n/Ā, |F̄_s|/Ā, |M̄_t|R̄/J̄,
//! |M̄_b|R̄/Ī), must be below 1e-6 of the loaded one: the only non-zero cross term is
//! the geometric normal stretch of the shear case, k̄_n Δu²/(2d) against k̄_s Δu, i.e.
//! κ̄ Δu/(2d) = 3.1e-7.

mod bondkit;
mod measured;
use bondkit::{PairSpec, prescribe};
use glam::DVec3;
use rstest::rstest;

#[derive(Clone, Copy, Debug)]
enum Mode {
    Normal,
    Shear,
    Twist,
    Bending,
}

#[rstest]
#[case::normal(Mode::Normal)]
#[case::shear(Mode::Shear)]
#[case::twist(Mode::Twist)]
#[case::bending(Mode::Bending)]
fn pure_mode_matches_bond_stiffness(#[case] mode: Mode) {
    let spec = PairSpec::default();
    let c = spec.consts();
    let mut w = spec.build();
    let n_steps = 1000u32;
    let t = n_steps as f64 * spec.dt;
    let v = 1e-6; // m/s: 1e-9 m in total
    let om = 5e-4; // rad/s: relative rotation 2 om t = 1e-6 rad
    let dir_s = DVec3::new(0.0, 0.6, 0.8);
    let dir_b = DVec3::new(0.0, 0.8, -0.6);
    let z = DVec3::ZERO;
    match mode {
        Mode::Normal => prescribe(&mut w, z, z, DVec3::X * v, z),
        Mode::Shear => prescribe(&mut w, z, z, dir_s * v, z),
        Mode::Twist => prescribe(&mut w, z, -DVec3::X * om, z, DVec3::X * om),
        Mode::Bending => prescribe(&mut w, z, -dir_b * om, z, dir_b * om),
    }
    w.prepare().unwrap();
    w.run(n_steps as u64).unwrap();
    assert!(w.bonds.rec[0].intact);
    assert!(
        !w.contacts.rec.iter().any(|r| r.active),
        "linear part must stay out"
    );
    let f = w.bonds.rec[0].force;
    // Stress-unit components: normal, shear, twist, bending.
    let s = [
        f.fn_.abs() / c.a,
        f.fs.length() / c.a,
        f.mt.abs() * c.r / c.j,
        f.mb.length() * c.r / c.i,
    ];
    let (err, loaded) = match mode {
        Mode::Normal => {
            let expect = -c.kn * c.a * v * t;
            (((f.fn_ - expect) / expect).abs(), 0)
        }
        Mode::Shear => {
            // The stored shear force lies in the current contact plane, whose normal
            // has turned by Δu/d = 5e-7 rad: compare with the closed form projected
            // into that plane (the projection changes its length at second order).
            let expect = -dir_s * (c.ks * c.a * v * t);
            let d = w.balls.pos[1] - w.balls.pos[0];
            let n = d / d.length();
            let expect_p = expect - n * expect.dot(n);
            ((f.fs - expect_p).length() / expect.length(), 1)
        }
        Mode::Twist => {
            let expect = -c.ks * c.j * 2.0 * om * t;
            (((f.mt - expect) / expect).abs(), 2)
        }
        Mode::Bending => {
            let expect = -dir_b * (c.kn * c.i * 2.0 * om * t);
            ((f.mb - expect).length() / expect.length(), 3)
        }
    };
    let cross = (0..4)
        .filter(|&k| k != loaded)
        .map(|k| s[k] / s[loaded])
        .fold(0.0, f64::max);
    eprintln!("{mode:?}: relative error {err:.3e}; largest other component {cross:.3e}");
    let name = format!("{mode:?}").to_lowercase();
    measured::record(&format!("bond01_elastic.err_{name}"), err);
    measured::record(&format!("bond01_elastic.cross_{name}"), cross);
    assert!(err < 1e-9, "{mode:?}: {f:?}");
    assert!(cross < 1e-6, "{mode:?}: other components {s:?}");
}
