//! Adaptive Dormand-Prince 5(4) with error control, steps clipped to hit every grid point.

use super::system::{StepStop, System};
use super::DopriOptions;
use crate::trajectory::TimeGrid;

// Dormand-Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// fifth-order weights (= the last stage's row: FSAL)
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// fifth minus fourth order weights: the error estimate
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Adaptive Dormand-Prince 5(4) from the state `y` at the first point of `grid` (valid,
/// already recorded), steps clipped to hit every grid point, recording the others.
pub(crate) fn dopri<S: System>(
    rhs: &mut S,
    y: &mut [f64],
    grid: &TimeGrid,
    d: &DopriOptions,
) -> Result<(), S::Error> {
    let len = y.len();
    let mut ks = [(); 7].map(|_| vec![0.0; len]);
    let [k1, k2, k3, k4, k5, k6, k7] = &mut ks;
    let mut tmp = vec![0.0; len];
    let mut y_new = vec![0.0; len];
    let steps = grid.len() - 1;
    let mut t = grid.t0;
    let mut h_prop = d.h_init.unwrap_or(grid.dt).min(d.h_max);
    let mut tries = 0usize;
    let mut just_rejected = false;
    rhs.eval(t, y, k1)?;
    for kk in 1..=steps {
        let t_next = grid.time(kk);
        loop {
            if tries >= d.max_steps {
                return Err(rhs.stopped(StepStop::TooManySteps { t, steps: tries }));
            }
            let remaining = t_next - t;
            let clipped = h_prop >= remaining - 1e-10 * grid.dt;
            let h = if clipped { remaining } else { h_prop };
            tries += 1;
            combo(&mut tmp, y, h, &[(A21, k1)]);
            rhs.eval(t + C2 * h, &tmp, k2)?;
            combo(&mut tmp, y, h, &[(A31, k1), (A32, k2)]);
            rhs.eval(t + C3 * h, &tmp, k3)?;
            combo(&mut tmp, y, h, &[(A41, k1), (A42, k2), (A43, k3)]);
            rhs.eval(t + C4 * h, &tmp, k4)?;
            combo(&mut tmp, y, h, &[(A51, k1), (A52, k2), (A53, k3), (A54, k4)]);
            rhs.eval(t + C5 * h, &tmp, k5)?;
            combo(&mut tmp, y, h, &[(A61, k1), (A62, k2), (A63, k3), (A64, k4), (A65, k5)]);
            rhs.eval(t + h, &tmp, k6)?;
            combo(&mut y_new, y, h, &[(B1, k1), (B3, k3), (B4, k4), (B5, k5), (B6, k6)]);
            rhs.eval(t + h, &y_new, k7)?;
            let mut err = 0.0;
            for i in 0..len {
                let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
                let sc = d.atol + d.rtol * y[i].abs().max(y_new[i].abs());
                err += (e / sc) * (e / sc);
            }
            let err = (err / len.max(1) as f64).sqrt();
            if !err.is_finite() {
                let e = |i: usize| {
                    h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i])
                };
                let sc = |i: usize| d.atol + d.rtol * y[i].abs().max(y_new[i].abs());
                return Err(rhs.non_finite_error(t + h, &y_new, |i| e(i) / sc(i)));
            }
            if err <= 1.0 {
                let fac_max = if just_rejected { 1.0 } else { d.fac_max };
                let fac =
                    if err == 0.0 { fac_max } else { (d.safety * err.powf(-0.2)).clamp(d.fac_min, fac_max) };
                let h_next = h * fac;
                h_prop = if clipped && h < h_prop {
                    // a step shortened to reach the grid says little about the step size,
                    // unless its error shows the proposal itself is too long
                    let admissible = if err == 0.0 { f64::INFINITY } else { h * d.safety * err.powf(-0.2) };
                    h_prop.max(h_next).min(admissible)
                } else {
                    h_next
                }
                .min(d.h_max);
                t = if clipped { t_next } else { t + h };
                y.copy_from_slice(&y_new);
                k1.copy_from_slice(k7);
                rhs.stats().steps += 1;
                just_rejected = false;
                if clipped {
                    break;
                }
            } else {
                let fac = (d.safety * err.powf(-0.2)).clamp(d.fac_min, 1.0);
                h_prop = h * fac;
                rhs.stats().rejected += 1;
                just_rejected = true;
                if h_prop < d.h_min {
                    return Err(rhs.stopped(StepStop::StepTooSmall { t, h: h_prop }));
                }
            }
        }
        rhs.record(t, y)?;
    }
    Ok(())
}

/// out = y + h * sum_j a_j k_j.
fn combo(out: &mut [f64], y: &[f64], h: f64, terms: &[(f64, &Vec<f64>)]) {
    for (i, o) in out.iter_mut().enumerate() {
        let s: f64 = terms.iter().map(|(a, k)| a * k[i]).sum();
        *o = y[i] + h * s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dormand_prince_tableau_is_consistent() {
        let rows: [(f64, &[f64]); 5] = [
            (C2, &[A21]),
            (C3, &[A31, A32]),
            (C4, &[A41, A42, A43]),
            (C5, &[A51, A52, A53, A54]),
            (1.0, &[A61, A62, A63, A64, A65]),
        ];
        for (c, a) in rows {
            assert!((a.iter().sum::<f64>() - c).abs() < 1e-14, "row of c = {c}");
        }
        assert!((B1 + B3 + B4 + B5 + B6 - 1.0).abs() < 1e-14);
        assert!((E1 + E3 + E4 + E5 + E6 + E7).abs() < 1e-15);
        // fifth order: sum b_i c_i^4 = 1/5
        let c = [0.0, C2, C3, C4, C5, 1.0];
        let b = [B1, 0.0, B3, B4, B5, B6];
        let s: f64 = b.iter().zip(c).map(|(b, c)| b * c.powi(4)).sum();
        assert!((s - 0.2).abs() < 1e-14);
    }
}
