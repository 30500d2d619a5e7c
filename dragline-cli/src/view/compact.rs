//! Numbers for the page: six significant digits (a pixel of a 1000-pixel drawing is 1e-3 of
//! it, so six digits are exact on screen and keep the page small), non-finite values as null.

use serde_json::Value;

/// `v` rounded to six significant digits, as a JSON number (null when not finite).
pub fn number(v: f64) -> Value {
    if !v.is_finite() {
        return Value::Null;
    }
    // `{:.5e}` rounds to six digits; read back, it prints in the fewest digits that give it
    let rounded: f64 = format!("{v:.5e}").parse().unwrap_or(v);
    serde_json::Number::from_f64(rounded).map_or(Value::Null, Value::Number)
}

/// The values at the frames `keep`, each with [`number`].
pub fn series(values: &[f64], keep: &[usize]) -> Value {
    Value::Array(keep.iter().map(|&i| number(values[i])).collect())
}

/// The frames a page shows of `steps` steps: every one up to `max_frames`; above, every k-th
/// with the smallest k that fits, and always the last.
pub fn frames(steps: usize, max_frames: usize) -> (Vec<usize>, usize) {
    if steps <= max_frames {
        return ((0..steps).collect(), 1);
    }
    // k-th steps 0, k, 2k, .. up to steps - 1, plus the last: at most (steps - 2) / k + 2
    let every = (steps - 2).div_ceil(max_frames.max(3) - 2);
    let mut keep: Vec<usize> = (0..steps).step_by(every).collect();
    if keep.last() != Some(&(steps - 1)) {
        keep.push(steps - 1);
    }
    (keep, every)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_significant_digits() {
        assert_eq!(number(0.123456789).to_string(), "0.123457");
        assert_eq!(number(-45.7).to_string(), "-45.7");
        assert_eq!(number(123456789.0).to_string(), "123457000.0");
        assert_eq!(number(1.0e-17).to_string(), "1e-17");
        assert_eq!(number(f64::NAN), Value::Null);
        assert_eq!(number(f64::INFINITY), Value::Null);
        // the relative error is at most half a unit of the sixth digit
        for v in [std::f64::consts::PI, 9.99999949, 1.0 / 3.0, 2.5e-300] {
            let r = number(v).as_f64().unwrap();
            assert!(((r - v) / v).abs() <= 5e-6, "{v} -> {r}");
        }
    }

    #[test]
    fn frames_keep_the_last_and_stay_within_the_limit() {
        assert_eq!(frames(5, 10), (vec![0, 1, 2, 3, 4], 1));
        for steps in [11, 12, 20, 21, 22, 1001, 30_001, 1_000_000] {
            for max in [10, 11, 20_001] {
                if steps <= max {
                    continue;
                }
                let (keep, every) = frames(steps, max);
                assert!(keep.len() <= max, "{steps} steps, max {max}: {} frames", keep.len());
                assert_eq!(*keep.last().unwrap(), steps - 1);
                assert!(keep.windows(2).all(|w| w[1] > w[0] && w[1] - w[0] <= every));
                assert_eq!(keep[1], every);
            }
        }
    }
}
