//! The warnings about gains and step: critical damping (the paper's Eq. (13)) and RK4's step
//! against the error dynamics' rate (see the [module docs](super)).

use std::fmt;

use super::Method;

/// Largest rho * dt (see the module docs) for which RK4 gets no step warning.
pub const RK4_RHO_DT_LIMIT: f64 = 0.25;

/// Something questionable about the settings (the run goes on).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Warning {
    /// alpha or beta is negative: constraint errors grow instead of decaying.
    NegativeGain {
        /// alpha.
        alpha: f64,
        /// beta.
        beta: f64,
    },
    /// alpha^2 != 4 beta: not the critically damped choice of the paper's Eq. (13).
    NotCriticallyDamped {
        /// alpha.
        alpha: f64,
        /// beta.
        beta: f64,
    },
    /// The RK4 step is large for the error dynamics: rho * dt exceeds the limit.
    StepTooLarge {
        /// rho * dt, rho the largest |root| of lambda^2 + alpha lambda + beta.
        rho_dt: f64,
        /// The limit ([`RK4_RHO_DT_LIMIT`]).
        limit: f64,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Warning::NegativeGain { alpha, beta } => write!(
                f,
                "negative Baumgarte gain (alpha = {alpha}, beta = {beta}): \
                 constraint errors grow instead of decaying"
            ),
            Warning::NotCriticallyDamped { alpha, beta } => write!(
                f,
                "alpha^2 = {} != 4 beta = {}: not critically damped (paper Eq. (13))",
                alpha * alpha,
                4.0 * beta
            ),
            Warning::StepTooLarge { rho_dt, limit } => write!(
                f,
                "RK4 step large for the Baumgarte dynamics: rho * dt = {rho_dt:.3} > {limit} \
                 (for critical damping: alpha * dt > {})",
                2.0 * limit
            ),
        }
    }
}

/// The largest |lambda| of lambda^2 + alpha lambda + beta = 0 (the error dynamics' fastest rate).
pub fn error_dynamics_rate(alpha: f64, beta: f64) -> f64 {
    let disc = alpha * alpha - 4.0 * beta;
    if disc >= 0.0 {
        let s = disc.sqrt();
        ((-alpha + s) / 2.0).abs().max(((-alpha - s) / 2.0).abs())
    } else {
        beta.sqrt()
    }
}

/// The warnings [`integrate`](super::integrate) would return for these gains, step and method.
pub fn check_gains(alpha: f64, beta: f64, dt: f64, method: &Method) -> Vec<Warning> {
    let mut w = Vec::new();
    if alpha < 0.0 || beta < 0.0 {
        w.push(Warning::NegativeGain { alpha, beta });
    }
    if (alpha * alpha - 4.0 * beta).abs() > 1e-9 * (alpha * alpha + 4.0 * beta.abs()) {
        w.push(Warning::NotCriticallyDamped { alpha, beta });
    }
    if matches!(method, Method::Rk4) {
        let rho_dt = error_dynamics_rate(alpha, beta) * dt;
        if rho_dt > RK4_RHO_DT_LIMIT {
            w.push(Warning::StepTooLarge { rho_dt, limit: RK4_RHO_DT_LIMIT });
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn critical_gains_give_the_double_root() {
        assert_eq!(error_dynamics_rate(6.0, 9.0), 3.0);
        assert_eq!(error_dynamics_rate(0.0, 4.0), 2.0);
        assert!(check_gains(6.0, 9.0, 1e-3, &Method::Rk4).is_empty());
    }
}
