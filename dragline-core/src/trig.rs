//! `sin` and `cos` of one argument together, inlined into generated code.
//!
//! Generated kinematics spend a third of a Newton iterate or a Baumgarte stage in `sin_cos`
//! (docs/benchmarks.md). The platform's `sincos` is an out-of-line call that handles every
//! argument up to 1e308 (about 125 instructions per call on the benchmark machine's glibc); the
//! `libm` crate's port of musl is also a call and branches on the argument's size (about 95).
//! Mechanism angles are moderate, so this one reduces by pi/2 in three parts (Cody-Waite, exact
//! products for |x| <= 1024), evaluates fdlibm's minimax kernels on [-pi/4, pi/4] once each,
//! and picks the quadrant: about 60 instructions, inlined, the range check its only branch
//! that depends on the value's size. Outside |x| <= 1024 (and for NaN and infinities) it is
//! the platform's `sin_cos`.
//!
//! Accuracy: within 2 ulp of the platform's `sin_cos` and 1.2e-16 absolute over
//! |x| <= 1024, including arguments next to multiples of pi/2 (tests below).

/// `(sin x, cos x)`.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // pi/2 in three parts: the first two have 33 significant bits, so k * PIO2_1 and
    // k * PIO2_2 are exact for |k| < 2^20; together 119 bits of pi/2 (fdlibm's e_rem_pio2.c)
    const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
    const PIO2_1: f64 = 1.5707963267341256;
    const PIO2_2: f64 = 6.077100506303966e-11;
    const PIO2_2T: f64 = 2.0222662487959506e-21;
    // adding 1.5 * 2^52 rounds to the nearest integer (`f64::round` is a libm call without
    // SSE4.1) and leaves it in the low bits of the sum, the quadrant among them
    const TO_INT: f64 = 6755399441055744.0;
    // fdlibm's k_sin.c and k_cos.c kernels, |r| <= pi/4
    const S1: f64 = -0.16666666666666632;
    const S2: f64 = 0.00833333333332249;
    const S3: f64 = -0.0001984126982985795;
    const S4: f64 = 2.7557313707070068e-06;
    const S5: f64 = -2.5050760253406863e-08;
    const S6: f64 = 1.58969099521155e-10;
    const C1: f64 = 0.0416666666666666;
    const C2: f64 = -0.001388888888887411;
    const C3: f64 = 2.480158728947673e-05;
    const C4: f64 = -2.7557314351390663e-07;
    const C5: f64 = 2.087572321298175e-09;
    const C6: f64 = -1.1359647557788195e-11;

    if x.is_nan() || x.abs() > 1024.0 {
        return x.sin_cos();
    }
    let shifted = x * INV_PIO2 + TO_INT;
    let k = shifted - TO_INT;
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_2T;
    let z = r * r;
    let sin_r = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    // sin(-0) = -0 (the sum above is +0 there)
    let sin_r = if z == 0.0 { r } else { sin_r };
    let tail = z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    // 1 - z/2 + tail, with the rounding of 1 - z/2 recovered (fdlibm's k_cos.c)
    let half_z = 0.5 * z;
    let w = 1.0 - half_z;
    let cos_r = w + (((1.0 - w) - half_z) + tail);
    let quadrant = shifted.to_bits() & 3;
    let (s, c) = if quadrant & 1 == 0 { (sin_r, cos_r) } else { (cos_r, -sin_r) };
    if quadrant & 2 == 0 {
        (s, c)
    } else {
        (-s, -c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        if a.signum() != b.signum() {
            return (a.to_bits() & !(1 << 63)) + (b.to_bits() & !(1 << 63));
        }
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// (worst ulps, worst absolute difference) against the platform's sin_cos.
    fn against_std(xs: impl Iterator<Item = f64>) -> (u64, f64) {
        xs.fold((0, 0.0f64), |(u, d), x| {
            let ((s, c), (s0, c0)) = (sin_cos(x), x.sin_cos());
            (u.max(ulps(s, s0)).max(ulps(c, c0)), d.max((s - s0).abs()).max((c - c0).abs()))
        })
    }

    fn uniform(n: usize, lo: f64, hi: f64) -> impl Iterator<Item = f64> {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        (0..n).map(move |_| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
        })
    }

    #[test]
    fn agrees_with_std_over_the_fast_range() {
        for (lo, hi) in [(-1.0, 1.0), (-8.0, 8.0), (-1024.0, 1024.0), (-1e-3, 1e-3)] {
            let (u, d) = against_std(uniform(400_000, lo, hi));
            assert!(u <= 2 && d <= 1.2e-16, "[{lo}, {hi}]: {u} ulp, {d:e}");
        }
    }

    #[test]
    fn arguments_next_to_multiples_of_a_quarter_turn() {
        // the reduced argument is tiny here, and the sine or cosine with it; any loss in the
        // reduction shows as ulps of the small result
        let near = (-652i32..=652).flat_map(|k| {
            let x = f64::from(k) * FRAC_PI_2;
            let mut v = vec![x, x.next_up(), x.next_down()];
            v.extend((1..40).flat_map(|j| [x + f64::from(j) * 1e-9, x - f64::from(j) * 3e-14]));
            v
        });
        let (u, d) = against_std(near);
        assert!(u <= 2 && d <= 1.2e-16, "{u} ulp, {d:e}");
    }

    #[test]
    fn special_values_and_the_fallback() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(-0.0);
        assert!(s == 0.0 && s.is_sign_negative() && c == 1.0);
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
        // beyond the fast range: exactly the platform's
        for x in [1024.0000000001, -5000.25, 1e10, -1e300, f64::MAX] {
            assert_eq!(sin_cos(x), x.sin_cos(), "{x}");
        }
        // the boundary itself is reduced
        let (u, _) = against_std([1024.0, -1024.0].into_iter());
        assert!(u <= 2);
    }

    #[test]
    fn odd_and_even() {
        for x in uniform(100_000, 0.0, 1024.0) {
            let ((s, c), (sn, cn)) = (sin_cos(x), sin_cos(-x));
            assert!(sn == -s && cn == c, "{x}");
        }
    }
}
