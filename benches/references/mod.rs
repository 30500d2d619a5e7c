//! Comparison implementations of G and J for the benchmarks (`benches/kinematics.rs`) and their
//! correctness test (`tests/bench_references.rs`), on two shipped models: the paper's printed
//! Eqs. (1)-(3) (`models/dragline_paper.loop`) and the four-bar (`models/fourbar.loop`).
//!
//! - [`gen`]: the code `dragline::mechanism!` generates (what everything is compared with);
//! - [`PaperHand`], [`FourbarHand`]: closed-form transcriptions by hand, one `sin_cos` per
//!   distinct angle argument, parameters folded into constants ([`PaperHandChecksAfter`]: the
//!   same with the output length checks placed as in generated code);
//! - [`CentralFd`]: G of any mechanism, J by central finite differences of that G;
//! - [`PaperDual`], [`FourbarDual`]: G written once, generically over `num_dual::DualNum`, and
//!   J by forward-mode dual numbers (`num_dual::jacobian` with `DualSVec64`);
//! - the run-time evaluator `dragline::Model` needs no code here;
//! - [`solvers`]: hand-written Newton (nalgebra's LU) and Baumgarte RK4 on hand-written G, J,
//!   G_t and gamma, the baselines of the solver benchmarks;
//! - [`paper_workload`]: the hand-written reference of the paper workload
//!   (`benches/paper_workload.rs`): plain Newton, tracking and Baumgarte RK4 from a fixed start.
//!
//! [`Swapped`] turns any of these into a full [`Mechanism`] (G and J from the alternative,
//! G_t, gamma and the rest from the generated model), so the same solvers run on each.
//! [`check_gj`] compares an implementation's G and J with the generated ones.

use dragline::{BoundInfo, Describe, Dims, Mechanism, Newton, NewtonOptions};
use nalgebra::SVector;
use num_dual::{DualNum, DualSVec64};

// (used by benches/paper_workload.rs, benches/profile.rs and the tests, not the other benches)
#[allow(dead_code)]
pub mod paper_workload;
pub mod solvers;

/// The generated models.
pub mod gen {
    dragline::mechanism!("models/dragline_paper.loop");
    dragline::mechanism!("models/fourbar.loop");
}

/// Largest n (and m) the fixed-size scratch buffers below hold.
const MAX_N: usize = 8;

/// G and J of an alternative implementation (supplied inputs are not supported: neither
/// benchmarked model has any).
pub trait ResidualJacobian {
    /// G(q, t), length m.
    fn residual(&self, q: &[f64], t: f64, g: &mut [f64]);
    /// G and J (m x n, row-major) together.
    fn residual_jacobian(&self, q: &[f64], t: f64, g: &mut [f64], j: &mut [f64]);
}

/// A mechanism taking G and J from `alt` and everything else from the generated `base`.
#[derive(Clone, Debug)]
pub struct Swapped<B, A> {
    /// Supplies names, inputs, G_t, G_tt, J_t, gamma, points, outputs and bounds.
    pub base: B,
    /// Supplies G and J.
    pub alt: A,
}

impl<B: Mechanism, A: ResidualJacobian> Describe for Swapped<B, A> {
    fn name(&self) -> &str {
        self.base.name()
    }
    fn coord_name(&self, i: usize) -> &str {
        self.base.coord_name(i)
    }
    fn constraint_name(&self, i: usize) -> &str {
        self.base.constraint_name(i)
    }
    fn input_name(&self, i: usize) -> &str {
        self.base.input_name(i)
    }
    fn point_name(&self, i: usize) -> &str {
        self.base.point_name(i)
    }
    fn output_name(&self, i: usize) -> &str {
        self.base.output_name(i)
    }
    fn bound_info(&self, i: usize) -> BoundInfo<'_> {
        self.base.bound_info(i)
    }
    fn initial_guess(&self, q: &mut [f64]) {
        self.base.initial_guess(q)
    }
    fn coord_range(&self, i: usize) -> Option<(f64, f64)> {
        self.base.coord_range(i)
    }
}

impl<B: Mechanism, A: ResidualJacobian> Mechanism for Swapped<B, A> {
    fn dims(&self) -> Dims {
        self.base.dims()
    }
    fn supplied_input(&self, k: usize) -> usize {
        self.base.supplied_input(k)
    }
    fn inputs(&self, t: f64, u: &[[f64; 3]], out: &mut [[f64; 3]]) {
        self.base.inputs(t, u, out)
    }
    fn residual(&self, q: &[f64], t: f64, _u: &[[f64; 3]], g: &mut [f64]) {
        self.alt.residual(q, t, g)
    }
    fn jacobian(&self, q: &[f64], t: f64, _u: &[[f64; 3]], j: &mut [f64]) {
        let mut g = [0.0; MAX_N];
        self.alt.residual_jacobian(q, t, &mut g[..self.base.dims().m], j)
    }
    fn residual_jacobian(&self, q: &[f64], t: f64, _u: &[[f64; 3]], g: &mut [f64], j: &mut [f64]) {
        self.alt.residual_jacobian(q, t, g, j)
    }
    fn g_t(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.base.g_t(q, t, u, out)
    }
    fn g_tt(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.base.g_tt(q, t, u, out)
    }
    fn j_t(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.base.j_t(q, t, u, out)
    }
    fn gamma(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.base.gamma(q, qd, t, u, out)
    }
    fn points(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [[f64; 3]]) {
        self.base.points(q, t, u, out)
    }
    fn point_velocities(&self, q: &[f64], qd: &[f64], t: f64, u: &[[f64; 3]], out: &mut [[f64; 3]]) {
        self.base.point_velocities(q, qd, t, u, out)
    }
    fn outputs(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.base.outputs(q, t, u, out)
    }
    fn bound_values(&self, q: &[f64], t: f64, u: &[[f64; 3]], out: &mut [f64]) {
        self.base.bound_values(q, t, u, out)
    }
}

// ---------------------------------------------------------------------------------------------
// The paper's Eqs. (1)-(3) with q7 = 75 - 1.32 t, q8 = 75 + 2.54 t (all lengths in m):
//   eq1: (L5 + L6) c2 + L7 s2 + L8 c4 - q8 s4 - (L9 + L10) c5 - q7 c6
//   eq2: L0 + (L5 + L6) s2 - L7 c2 - L8 s4 + q8 c4 - (L9 + L10) s5 + q7 s6
//   eq3: -11986.81 + 220 cos(37 pi/180 + q6) q7 - q7^2 + q8^2 - 21 cos(1.57 + q4 + q5) sqrt(2.94 + q8^2)
// with L0 = 7, L5 = L6 = 45.7, L7 = L8 = 1.715, L9 = L10 = 5.25 and q2 = 32 deg.
// ---------------------------------------------------------------------------------------------

/// The paper model's fixed numbers (the `.loop` file's defaults).
pub mod paper {
    /// L7 = L8 = 1.715 m: sheave offset and radius.
    pub const L8: f64 = 1.715;
    /// L9 + L10: the dump rope.
    pub const DUMP: f64 = 10.5;
    /// 37 pi / 180: the sheave direction in Eq. (3).
    pub const LAMBDA: f64 = 37.0 * std::f64::consts::PI / 180.0;
    /// The phase in Eq. (3), 1.57 as printed.
    pub const PHASE: f64 = 1.57;
    /// (L5 + L6) cos q2 + L7 sin q2, folded (checked against the formula in the tests).
    pub const K1: f64 = 78.42040752685729;
    /// L0 + (L5 + L6) sin q2 - L7 cos q2, folded.
    pub const K2: f64 = 53.98021826600666;

    /// The constants K1 and K2 from the file's parameters (to check the folded values).
    pub fn k1_k2() -> (f64, f64) {
        let (s2, c2) = (32f64).to_radians().sin_cos();
        (91.4 * c2 + 1.715 * s2, 7.0 + 91.4 * s2 - 1.715 * c2)
    }

    /// Drag and hoist rope lengths (q7, q8) at time t.
    #[inline(always)]
    pub fn ropes(t: f64) -> (f64, f64) {
        (75.0 - 1.32 * t, 75.0 + 2.54 * t)
    }
}

/// The paper's Eqs. (1)-(3) transcribed by hand.
#[derive(Clone, Copy, Debug, Default)]
pub struct PaperHand;

impl PaperHand {
    /// G and J (row-major) as fixed-size arrays.
    #[inline(always)]
    pub fn eval(q: &[f64], t: f64) -> ([f64; 3], [f64; 9]) {
        use paper::*;
        let (q7, q8) = ropes(t);
        let (s4, c4) = q[0].sin_cos();
        let (s5, c5) = q[1].sin_cos();
        let (s6, c6) = q[2].sin_cos();
        let (sl6, cl6) = (q[2] + LAMBDA).sin_cos();
        let (s45, c45) = (q[0] + q[1] + PHASE).sin_cos();
        let root = (2.94 + q8 * q8).sqrt();
        let g = [
            K1 + L8 * c4 - q8 * s4 - DUMP * c5 - q7 * c6,
            K2 - L8 * s4 + q8 * c4 - DUMP * s5 + q7 * s6,
            -11986.81 + 220.0 * q7 * cl6 - q7 * q7 + q8 * q8 - 21.0 * root * c45,
        ];
        let d45 = 21.0 * root * s45;
        #[rustfmt::skip]
        let j = [
            -L8 * s4 - q8 * c4, DUMP * s5, q7 * s6,
            -L8 * c4 - q8 * s4, -DUMP * c5, q7 * c6,
            d45, d45, -220.0 * q7 * sl6,
        ];
        (g, j)
    }
}

impl ResidualJacobian for PaperHand {
    fn residual(&self, q: &[f64], t: f64, g: &mut [f64]) {
        // G alone: the same expressions without J (the compiler drops the unused part)
        g[..3].copy_from_slice(&Self::eval(q, t).0);
    }
    fn residual_jacobian(&self, q: &[f64], t: f64, g: &mut [f64], j: &mut [f64]) {
        // length checks first: with a panic branch between them, LLVM sinks the sines only J
        // needs past it, and then no longer fuses sin and cos of an angle into one sincos
        let (g, j) = (&mut g[..3], &mut j[..9]);
        let (gv, jv) = Self::eval(q, t);
        g.copy_from_slice(&gv);
        j.copy_from_slice(&jv);
    }
}

/// [`PaperHand`] with the output length checks after the evaluation, as generated code does
/// them: LLVM then moves the sines only J needs below the check of `g` and computes them with
/// separate `sin` and `cos` calls instead of one `sincos` (8 libm calls instead of 5).
#[derive(Clone, Copy, Debug, Default)]
pub struct PaperHandChecksAfter;

impl ResidualJacobian for PaperHandChecksAfter {
    fn residual(&self, q: &[f64], t: f64, g: &mut [f64]) {
        g[..3].copy_from_slice(&PaperHand::eval(q, t).0);
    }
    fn residual_jacobian(&self, q: &[f64], t: f64, g: &mut [f64], j: &mut [f64]) {
        let (gv, jv) = PaperHand::eval(q, t);
        g[..3].copy_from_slice(&gv);
        j[..9].copy_from_slice(&jv);
    }
}

/// The paper's G written once for any dual number type (`f64` included).
pub fn paper_g<D: DualNum<Primitive = f64> + Copy>(q: [D; 3], t: f64) -> [D; 3] {
    use paper::*;
    let (q7, q8) = ropes(t);
    let (s4, c4) = q[0].sin_cos();
    let (s5, c5) = q[1].sin_cos();
    let (s6, c6) = q[2].sin_cos();
    let cl6 = (q[2] + LAMBDA).cos();
    let c45 = (q[0] + q[1] + PHASE).cos();
    let root = (2.94 + q8 * q8).sqrt();
    [
        c4 * L8 - s4 * q8 - c5 * DUMP - c6 * q7 + K1,
        c4 * q8 - s4 * L8 - s5 * DUMP + s6 * q7 + K2,
        cl6 * (220.0 * q7) - c45 * (21.0 * root) + (q8 * q8 - q7 * q7 - 11986.81),
    ]
}

/// The paper's G as [`paper_g`], J by forward-mode dual numbers.
#[derive(Clone, Copy, Debug, Default)]
pub struct PaperDual;

impl ResidualJacobian for PaperDual {
    fn residual(&self, q: &[f64], t: f64, g: &mut [f64]) {
        g[..3].copy_from_slice(&paper_g([q[0], q[1], q[2]], t));
    }
    fn residual_jacobian(&self, q: &[f64], t: f64, g: &mut [f64], j: &mut [f64]) {
        let x = SVector::from([q[0], q[1], q[2]]);
        let (gv, jv) = num_dual::jacobian(
            |x: SVector<DualSVec64<3>, 3>| SVector::from(paper_g([x[0], x[1], x[2]], t)),
            &x,
        );
        write_dual(gv.as_slice(), |r, c| jv[(r, c)], g, j);
    }
}

// ---------------------------------------------------------------------------------------------
// The four-bar: crank theta2 = 2 pi t, unknowns (theta3, theta4),
//   closure.x: a cos th2 + b cos th3 - d - c cos th4
//   closure.y: a sin th2 + b sin th3 - c sin th4
// with a = 0.05, b = 0.20, c = 0.15, d = 0.18 (m).
// ---------------------------------------------------------------------------------------------

/// The four-bar's link lengths (the `.loop` file's defaults).
pub mod fourbar {
    /// Crank.
    pub const A: f64 = 0.05;
    /// Coupler.
    pub const B: f64 = 0.20;
    /// Rocker.
    pub const C: f64 = 0.15;
    /// Ground.
    pub const D: f64 = 0.18;
}

/// The four-bar transcribed by hand.
#[derive(Clone, Copy, Debug, Default)]
pub struct FourbarHand;

impl FourbarHand {
    /// G and J as fixed-size arrays.
    #[inline(always)]
    pub fn eval(q: &[f64], t: f64) -> ([f64; 2], [[f64; 2]; 2]) {
        use fourbar::*;
        let (s2, c2) = (std::f64::consts::TAU * t).sin_cos();
        let (s3, c3) = q[0].sin_cos();
        let (s4, c4) = q[1].sin_cos();
        let g = [A * c2 + B * c3 - D - C * c4, A * s2 + B * s3 - C * s4];
        let j = [[-B * s3, C * s4], [B * c3, -C * c4]];
        (g, j)
    }
}

impl ResidualJacobian for FourbarHand {
    fn residual(&self, q: &[f64], t: f64, g: &mut [f64]) {
        g[..2].copy_from_slice(&Self::eval(q, t).0);
    }
    fn residual_jacobian(&self, q: &[f64], t: f64, g: &mut [f64], j: &mut [f64]) {
        let (gv, jv) = Self::eval(q, t);
        g[..2].copy_from_slice(&gv);
        for (row, out) in jv.iter().zip(j.chunks_exact_mut(2)) {
            out.copy_from_slice(row);
        }
    }
}

/// The four-bar's G for any dual number type.
pub fn fourbar_g<D: DualNum<Primitive = f64> + Copy>(q: [D; 2], t: f64) -> [D; 2] {
    use fourbar::*;
    let (s2, c2) = (std::f64::consts::TAU * t).sin_cos();
    let (s3, c3) = q[0].sin_cos();
    let (s4, c4) = q[1].sin_cos();
    [c3 * B - c4 * C + (A * c2 - D), s3 * B - s4 * C + A * s2]
}

/// The four-bar's G as [`fourbar_g`], J by forward-mode dual numbers.
#[derive(Clone, Copy, Debug, Default)]
pub struct FourbarDual;

impl ResidualJacobian for FourbarDual {
    fn residual(&self, q: &[f64], t: f64, g: &mut [f64]) {
        g[..2].copy_from_slice(&fourbar_g([q[0], q[1]], t));
    }
    fn residual_jacobian(&self, q: &[f64], t: f64, g: &mut [f64], j: &mut [f64]) {
        let x = SVector::from([q[0], q[1]]);
        let (gv, jv) =
            num_dual::jacobian(|x: SVector<DualSVec64<2>, 2>| SVector::from(fourbar_g([x[0], x[1]], t)), &x);
        write_dual(gv.as_slice(), |r, c| jv[(r, c)], g, j);
    }
}

/// Copies a dual-number result (G, and J as a function of row and column) into the
/// row-major output slices.
#[inline(always)]
fn write_dual(gv: &[f64], jv: impl Fn(usize, usize) -> f64, g: &mut [f64], j: &mut [f64]) {
    let n = gv.len();
    g[..n].copy_from_slice(gv);
    for r in 0..n {
        for c in 0..n {
            j[r * n + c] = jv(r, c);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Finite differences
// ---------------------------------------------------------------------------------------------

/// G from `model`, J by central differences of that G: column k is
/// `(G(q + h e_k) - G(q - h e_k)) / 2h` with `h = eps^(1/3) max(1, |q_k|)`, 2n evaluations of G.
#[derive(Clone, Debug)]
pub struct CentralFd<M> {
    /// The mechanism whose G is differenced.
    pub model: M,
}

impl<M: Mechanism> ResidualJacobian for CentralFd<M> {
    fn residual(&self, q: &[f64], t: f64, g: &mut [f64]) {
        self.model.residual(q, t, &[], g)
    }
    fn residual_jacobian(&self, q: &[f64], t: f64, g: &mut [f64], j: &mut [f64]) {
        let Dims { n, m, .. } = self.model.dims();
        assert!(n <= MAX_N && m <= MAX_N, "CentralFd: at most {MAX_N} coordinates and rows");
        self.model.residual(q, t, &[], g);
        let mut x = [0.0; MAX_N];
        x[..n].copy_from_slice(q);
        let (mut gp, mut gm) = ([0.0; MAX_N], [0.0; MAX_N]);
        for k in 0..n {
            let h = f64::EPSILON.cbrt() * q[k].abs().max(1.0);
            x[k] = q[k] + h;
            self.model.residual(&x[..n], t, &[], &mut gp[..m]);
            x[k] = q[k] - h;
            self.model.residual(&x[..n], t, &[], &mut gm[..m]);
            x[k] = q[k];
            for r in 0..m {
                j[r * n + k] = (gp[r] - gm[r]) / (2.0 * h);
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Agreement checks and starting points
// ---------------------------------------------------------------------------------------------

/// splitmix64 in [-1, 1).
pub fn rand(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    2.0 * ((z >> 11) as f64 / (1u64 << 53) as f64) - 1.0
}

/// Compares G and J of `alt` with those of `reference` at `points` random states
/// `q = center +- spread`, `t` in `times`: they agree when `|a - b| <= tol max(1, |a|, |b|)`.
/// Returns the largest relative difference of G and of J, or the first disagreement.
pub fn check_gj(
    reference: &dyn Mechanism,
    alt: &dyn Mechanism,
    center: &[f64],
    spread: f64,
    times: (f64, f64),
    points: usize,
    tol: f64,
) -> Result<(f64, f64), String> {
    let Dims { n, m, .. } = reference.dims();
    assert_eq!(alt.dims(), reference.dims());
    let mut seed = 0x00be_0c4e_u64;
    let (mut worst_g, mut worst_j) = (0.0f64, 0.0f64);
    for _ in 0..points {
        let q: Vec<f64> = center.iter().map(|c| c + spread * rand(&mut seed)).collect();
        let t = times.0 + (times.1 - times.0) * 0.5 * (1.0 + rand(&mut seed));
        let (mut ga, mut ja) = (vec![0.0; m], vec![0.0; m * n]);
        let (mut gb, mut jb) = (vec![0.0; m], vec![0.0; m * n]);
        reference.residual_jacobian(&q, t, &[], &mut ga, &mut ja);
        alt.residual_jacobian(&q, t, &[], &mut gb, &mut jb);
        // G alone must agree too (the solvers call it separately)
        let mut g_only = vec![0.0; m];
        alt.residual(&q, t, &[], &mut g_only);
        for (what, a, b) in [("G", &ga, &gb), ("G alone", &ga, &g_only), ("J", &ja, &jb)] {
            for (k, (x, y)) in a.iter().zip(b.iter()).enumerate() {
                let rel = (x - y).abs() / x.abs().max(y.abs()).max(1.0);
                let worst = if what == "J" { &mut worst_j } else { &mut worst_g };
                *worst = worst.max(rel);
                if rel.is_nan() || rel > tol {
                    return Err(format!(
                        "{}: {what}[{k}] = {x} (generated) vs {y} at q = {q:?}, t = {t}: relative \
                         difference {rel:e} > {tol:e}",
                        reference.name()
                    ));
                }
            }
        }
    }
    Ok((worst_g, worst_j))
}

/// The paper's Newton options: max|G| <= 1e-10, as in the issue.
pub fn newton_options() -> NewtonOptions {
    NewtonOptions::default().with_tol_residual(1e-10)
}

/// A root of the paper's Eqs. (1)-(3) at t = 0, by Newton from (10, 30, -30) deg: near
/// (66.09, 48.80, -87.22) deg. (The paper's Table 2 angles are not a root of its printed
/// equations.)
pub fn paper_root(mech: &dyn Mechanism) -> [f64; 3] {
    let mut q = [10f64.to_radians(), 30f64.to_radians(), (-30f64).to_radians()];
    let mut newton = Newton::new(mech).expect("square");
    newton
        .solve(mech, &mut q, 0.0, &[], &newton_options())
        .expect("the paper model has a root near the guess");
    q
}

/// The four-bar's assembly at t = 0 from the file's initial guess.
pub fn fourbar_root(mech: &dyn Mechanism) -> [f64; 2] {
    let mut q = [0.0; 2];
    mech.initial_guess(&mut q);
    let mut newton = Newton::new(mech).expect("square");
    newton.solve(mech, &mut q, 0.0, &[], &newton_options()).expect("the four-bar assembles at t = 0");
    q
}

/// The Newton benchmark's starting point: every coordinate of `root` moved by 0.05 rad,
/// alternating in sign.
pub fn perturbed<const N: usize>(root: [f64; N]) -> [f64; N] {
    let mut q = root;
    for (k, x) in q.iter_mut().enumerate() {
        *x += if k % 2 == 0 { 0.05 } else { -0.05 };
    }
    q
}
