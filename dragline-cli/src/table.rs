//! The columns of a run's output (CSV and JSON): `t`, each coordinate, each input,
//! `<coord>_dot`, `<coord>_ddot`, each output, each point's world `<P>_x/_y/_z` and
//! `<P>_vx/_vy/_vz`, `residual` (max|G|), `cond`; runs may append their own (e.g. Baumgarte
//! drift).

use dragline::{Describe, Mechanism, Model};

/// One state of a run.
pub struct Row<'a> {
    /// Time.
    pub t: f64,
    /// Coordinates.
    pub q: &'a [f64],
    /// Velocities.
    pub qd: &'a [f64],
    /// Accelerations.
    pub qdd: &'a [f64],
    /// max |G|.
    pub residual: f64,
    /// Condition estimate of J.
    pub cond: f64,
}

/// The inputs that get a column of their own: those that are not also a coordinate.
fn shown_inputs(model: &Model) -> impl Iterator<Item = usize> + '_ {
    let d = model.dims();
    (0..d.inputs).filter(move |&i| !(0..d.n).any(|k| model.coord_name(k) == model.input_name(i)))
}

/// Named columns of equal length.
#[derive(Default)]
pub struct Table {
    /// (name, values), in output order.
    pub columns: Vec<(String, Vec<f64>)>,
}

impl Table {
    /// The header and column order for `model`.
    pub fn for_model(model: &Model) -> Table {
        let d = model.dims();
        let mut names = vec!["t".to_string()];
        names.extend((0..d.n).map(|i| model.coord_name(i).to_string()));
        // a dynamic model's inputs are coordinates too: their columns are written once
        names.extend(shown_inputs(model).map(|i| model.input_name(i).to_string()));
        names.extend((0..d.n).map(|i| format!("{}_dot", model.coord_name(i))));
        names.extend((0..d.n).map(|i| format!("{}_ddot", model.coord_name(i))));
        names.extend((0..d.outputs).map(|i| model.output_name(i).to_string()));
        for i in 0..d.points {
            let p = model.point_name(i);
            names.extend(["x", "y", "z"].map(|c| format!("{p}_{c}")));
            names.extend(["vx", "vy", "vz"].map(|c| format!("{p}_{c}")));
        }
        names.extend(["residual".to_string(), "cond".to_string()]);
        Table { columns: names.into_iter().map(|n| (n, Vec::new())).collect() }
    }

    /// Appends one row, computing inputs, outputs and points from the state.
    pub fn push(&mut self, model: &Model, row: &Row, u: &[[f64; 3]]) {
        let d = model.dims();
        let mut inputs = vec![[0.0; 3]; d.inputs];
        model.inputs(row.t, u, &mut inputs);
        let mut outputs = vec![0.0; d.outputs];
        model.outputs(row.q, row.t, u, &mut outputs);
        let mut points = vec![[0.0; 3]; d.points];
        model.points(row.q, row.t, u, &mut points);
        let mut vel = vec![[0.0; 3]; d.points];
        model.point_velocities(row.q, row.qd, row.t, u, &mut vel);
        let mut values = vec![row.t];
        values.extend_from_slice(row.q);
        values.extend(shown_inputs(model).map(|i| inputs[i][0]));
        values.extend_from_slice(row.qd);
        values.extend_from_slice(row.qdd);
        values.extend_from_slice(&outputs);
        for (p, v) in points.iter().zip(&vel) {
            values.extend_from_slice(p);
            values.extend_from_slice(v);
        }
        values.extend([row.residual, row.cond]);
        for ((_, col), v) in self.columns.iter_mut().zip(values) {
            col.push(v);
        }
    }

    /// Adds a column (its length must match).
    pub fn add_column(&mut self, name: &str, values: Vec<f64>) {
        self.columns.push((name.to_string(), values));
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, |(_, c)| c.len())
    }

    /// No rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of a column by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, c)| c.as_slice())
    }

    /// CSV text: a header, then one line per row.
    pub fn to_csv(&self) -> String {
        let mut out = self.columns.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>().join(",");
        out.push('\n');
        for r in 0..self.len() {
            let row: Vec<String> = self.columns.iter().map(|(_, c)| format!("{:?}", c[r])).collect();
            out.push_str(&row.join(","));
            out.push('\n');
        }
        out
    }

    /// JSON text: an object of arrays (non-finite values as null).
    pub fn to_json(&self, extra: serde_json::Map<String, serde_json::Value>) -> String {
        let mut obj = extra;
        for (name, values) in &self.columns {
            obj.insert(name.clone(), serde_json::json!(values));
        }
        serde_json::to_string_pretty(&serde_json::Value::Object(obj)).unwrap_or_default()
    }
}
