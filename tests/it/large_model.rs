//! A large model through the macro: 40 four-bar loops in a chain (80 coordinates, 80 rows, so
//! n m = 6400 is above the dense threshold) is emitted in the sparse layout. Checked against
//! independent truth: central differences of G (for J) and of J (for J_t), and the run-time
//! evaluator, which never uses the pattern.

use dragline::{Mechanism, Model};

pub(crate) mod gen {
    dragline::mechanism!("tests/models/fourbar_chain40.loop");
}
use gen::FourbarChain40 as Chain;

const PATH: &str = "tests/models/fourbar_chain40.loop";

/// splitmix64 in [-1, 1).
fn rand(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    2.0 * ((z >> 11) as f64 / (1u64 << 53) as f64) - 1.0
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

/// Random states around the initial guess: (q, qd, t).
fn states(count: usize) -> Vec<(Vec<f64>, Vec<f64>, f64)> {
    let m = Chain::default();
    let guess = m.initial_guess();
    let mut s = 7u64;
    (0..count)
        .map(|_| {
            let q = guess.iter().map(|g| g + 0.5 * rand(&mut s)).collect();
            let qd = (0..Chain::N).map(|_| rand(&mut s)).collect();
            (q, qd, 0.5 + rand(&mut s))
        })
        .collect()
}

#[test]
fn the_chain_is_emitted_sparse() {
    let chain = Chain::default();
    let m: &dyn Mechanism = &chain;
    let d = m.dims();
    assert_eq!((d.n, d.m), (80, 80));
    let pattern = m.jacobian_pattern().expect("a large model returns its pattern");
    assert_eq!(pattern.len(), Chain::NNZ);
    assert_eq!(pattern, &Chain::JACOBIAN_PATTERN[..]);
    // sorted row-major and unique
    assert!(pattern.windows(2).all(|w| w[0] < w[1]), "pattern not strictly increasing");
    assert!(pattern.iter().all(|&(r, c)| (r as usize) < d.m && (c as usize) < d.n));
    // each loop's rows involve its own two angles and the previous loop's rocker: banded
    assert!(Chain::NNZ <= 3 * d.n, "{} nonzeros", Chain::NNZ);
}

#[test]
fn values_dense_j_and_finite_differences_agree() {
    let chain = Chain::default();
    let m: &dyn Mechanism = &chain;
    let (n, rows) = (Chain::N, Chain::M);
    let pattern = m.jacobian_pattern().unwrap();
    let evaluator = Model::load(PATH).unwrap_or_else(|e| panic!("{e}"));
    for (q, _, t) in states(10) {
        let mut values = vec![0.0; Chain::NNZ];
        m.jacobian_values(&q, t, &[], &mut values);
        let mut dense = vec![f64::NAN; rows * n];
        m.jacobian(&q, t, &[], &mut dense);
        let mut in_pattern = vec![false; rows * n];
        for (k, &(r, c)) in pattern.iter().enumerate() {
            let at = r as usize * n + c as usize;
            in_pattern[at] = true;
            assert_eq!(values[k], dense[at], "J[{r}][{c}]");
        }
        for (at, &inside) in in_pattern.iter().enumerate() {
            if !inside {
                assert_eq!(dense[at], 0.0, "J[{}][{}] off the pattern", at / n, at % n);
            }
        }
        // G and J together give the same values
        let (mut g, mut v2) = (vec![0.0; rows], vec![0.0; Chain::NNZ]);
        m.residual_jacobian_values(&q, t, &[], &mut g, &mut v2);
        assert_eq!(values, v2);
        let (mut g2, mut dense2) = (vec![0.0; rows], vec![f64::NAN; rows * n]);
        m.residual_jacobian(&q, t, &[], &mut g2, &mut dense2);
        assert_eq!(dense, dense2);
        assert_eq!(g, g2);

        // the evaluator's dense J (no pattern there)
        let mut de = vec![0.0; rows * n];
        evaluator.jacobian(&q, t, &[], &mut de);
        for k in 0..rows * n {
            assert!(
                close(dense[k], de[k], 1e-12),
                "J[{}][{}]: {} vs evaluator {}",
                k / n,
                k % n,
                dense[k],
                de[k]
            );
        }
        let mut ge = vec![0.0; rows];
        evaluator.residual(&q, t, &[], &mut ge);
        for i in 0..rows {
            assert!(close(g[i], ge[i], 1e-12), "G[{i}]: {} vs evaluator {}", g[i], ge[i]);
        }

        // central differences of G in each coordinate
        for c in 0..n {
            let h = 1e-6;
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[c] += h;
            qm[c] -= h;
            let (mut gp, mut gm) = (vec![0.0; rows], vec![0.0; rows]);
            m.residual(&qp, t, &[], &mut gp);
            m.residual(&qm, t, &[], &mut gm);
            for r in 0..rows {
                let fd = (gp[r] - gm[r]) / (2.0 * h);
                assert!(close(dense[r * n + c], fd, 1e-6), "J[{r}][{c}] = {} vs FD {fd}", dense[r * n + c]);
            }
        }
    }
}

#[test]
fn j_t_and_the_rest_agree() {
    let chain = Chain::default();
    let m: &dyn Mechanism = &chain;
    let (n, rows) = (Chain::N, Chain::M);
    let pattern = m.jacobian_pattern().unwrap();
    let evaluator = Model::load(PATH).unwrap_or_else(|e| panic!("{e}"));
    for (q, qd, t) in states(5) {
        let mut jt = vec![f64::NAN; rows * n];
        m.j_t(&q, t, &[], &mut jt);
        // J_t by central differences of J in t
        let h = 1e-6;
        let (mut jp, mut jm) = (vec![0.0; rows * n], vec![0.0; rows * n]);
        m.jacobian(&q, t + h, &[], &mut jp);
        m.jacobian(&q, t - h, &[], &mut jm);
        for k in 0..rows * n {
            let fd = (jp[k] - jm[k]) / (2.0 * h);
            assert!(close(jt[k], fd, 1e-6), "J_t[{}][{}] = {} vs FD {fd}", k / n, k % n, jt[k]);
        }
        let mut jtv = vec![0.0; Chain::NNZ];
        chain.j_t_values(q.as_slice().try_into().unwrap(), t, &[], (&mut jtv[..]).try_into().unwrap());
        for (k, &(r, c)) in pattern.iter().enumerate() {
            assert_eq!(jtv[k], jt[r as usize * n + c as usize]);
        }
        // every other quantity against the evaluator
        let both = |f: &dyn Fn(&dyn Mechanism, &mut [f64]), len: usize, what: &str| {
            let (mut a, mut b) = (vec![0.0; len], vec![0.0; len]);
            f(m, &mut a);
            f(&evaluator, &mut b);
            for k in 0..len {
                assert!(close(a[k], b[k], 1e-12), "{what}[{k}]: {} vs evaluator {}", a[k], b[k]);
            }
        };
        both(&|x, o| x.j_t(&q, t, &[], o), rows * n, "J_t");
        both(&|x, o| x.g_t(&q, t, &[], o), rows, "G_t");
        both(&|x, o| x.g_tt(&q, t, &[], o), rows, "G_tt");
        both(&|x, o| x.gamma(&q, &qd, t, &[], o), rows, "gamma");
        let d = m.dims();
        let (mut pa, mut pb) = (vec![[0.0; 3]; d.points], vec![[0.0; 3]; d.points]);
        m.point_velocities(&q, &qd, t, &[], &mut pa);
        evaluator.point_velocities(&q, &qd, t, &[], &mut pb);
        assert!(pa.iter().flatten().zip(pb.iter().flatten()).all(|(a, b)| close(*a, *b, 1e-12)));
    }
}

/// Newton through the trait's dense J assembles the chain from its initial guess.
#[test]
fn newton_solves_the_chain() {
    let chain = Chain::default();
    let m: &dyn Mechanism = &chain;
    let mut q = vec![0.0; Chain::N];
    m.initial_guess(&mut q);
    let mut newton = dragline::Newton::new(m).expect("square");
    let report = newton.solve(m, &mut q, 0.0, &[], &dragline::NewtonOptions::default());
    assert!(report.is_ok(), "{report:?}");
    let mut g = vec![0.0; Chain::M];
    m.residual(&q, 0.0, &[], &mut g);
    assert!(g.iter().all(|x| x.abs() < 1e-9));
}
