//! Where the supplied inputs' values come from.

/// Values of the supplied inputs over time (field-recorded rope lengths, a controller, ...).
pub trait InputSource {
    /// Writes `u(t)`: `[value, first derivative, second derivative]` per supplied input.
    /// `u` has one entry per supplied input (empty for models without any). Called often,
    /// also between grid points and at repeated times: it should not allocate.
    fn inputs_at(&mut self, t: f64, u: &mut [[f64; 3]]);
}

/// The input source of models without supplied inputs.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoInputs;

impl InputSource for NoInputs {
    fn inputs_at(&mut self, _t: f64, _u: &mut [[f64; 3]]) {}
}

impl<F: FnMut(f64, &mut [[f64; 3]])> InputSource for F {
    fn inputs_at(&mut self, t: f64, u: &mut [[f64; 3]]) {
        self(t, u)
    }
}
