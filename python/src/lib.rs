//! `dragline._dragline`: the compiled half of the Python package. Every computation is the
//! CLI's own (`dragline_cli`'s run layer), run with the interpreter released; the Python half
//! (`dragline/__init__.py`) turns the results into numpy arrays, dicts and `Run` objects.
//!
//! A model sits in a `Mutex`: it keeps scratch space between evaluations, so one thread at a
//! time runs it. The lock is taken only inside `Python::detach`, so a thread waiting for it never
//! holds the interpreter that the running thread needs to return.

use dragline::dynamics::SimStart;
use dragline::{Describe, LoadError, Mechanism, Model, SplineInputs, TimeGrid};
use dragline_cli::args::{self, LoadFailure};
use dragline_cli::integrate::{self, StartValues};
use dragline_cli::{check, dynamics, eval, field_data, run, solve, table::Table, track, Failure};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyKeyError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

create_exception!(
    _dragline,
    ModelError,
    PyValueError,
    "A model that does not compile: `file`, `line`, `column` and `message` of its first error, \
     `diagnostics` a list of (severity, line, column, message); `str()` is the CLI's text with \
     the source line and a caret."
);
create_exception!(
    _dragline,
    SolveError,
    PyRuntimeError,
    "A computation that could not go on: a failed solve, a singular configuration, a value \
     outside its domain. (A run that stops early returns its points instead.)"
);

/// A failure of the run layer as the Python exception for its exit code: usage (2) is a
/// `ValueError`, an output (3) an `OSError`, a stop (1, 4) a `SolveError`.
fn to_py(f: Failure) -> PyErr {
    let message = f.message.trim_end().to_string();
    match f.code {
        2 => PyValueError::new_err(message),
        3 => PyOSError::new_err(message),
        _ => SolveError::new_err(message),
    }
}

/// A `ModelError` with the first error's place and every diagnostic.
fn model_error(py: Python<'_>, file: &str, error: LoadError, source: &str) -> PyErr {
    let LoadError::Model { diagnostics, rendered } = error else {
        return PyOSError::new_err(error.to_string());
    };
    let err = ModelError::new_err(rendered.trim_end().to_string());
    let located: Vec<(String, usize, usize, String)> = diagnostics
        .iter()
        .map(|d| {
            let (line, col) = d.line_col(source);
            (format!("{:?}", d.severity).to_lowercase(), line, col, d.message.clone())
        })
        .collect();
    let first = located.iter().find(|d| d.0 == "error").or(located.first()).cloned();
    let value = err.value(py);
    let (line, column, message) = match first {
        Some((_, l, c, m)) => (Some(l), Some(c), m),
        None => (None, None, rendered.clone()),
    };
    let set = || -> PyResult<()> {
        value.setattr("file", file)?;
        value.setattr("line", line)?;
        value.setattr("column", column)?;
        value.setattr("message", message)?;
        value.setattr("diagnostics", located)?;
        Ok(())
    };
    match set() {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// Samples of one supplied input, copied out of numpy before the interpreter is released.
type Samples = (String, Vec<f64>, Vec<f64>);

/// The model's supplied inputs from `inputs={name: (t, values)}`, through the CLI's own rules.
fn splines(model: &Model, samples: Vec<Samples>) -> Result<SplineInputs, Failure> {
    let items = samples.into_iter().map(|(name, t, v)| {
        let what = format!("inputs[{name:?}]");
        (name, move || field_data::from_samples(&what, t, v))
    });
    run::assign_inputs(model, items, "inputs", "inputs={name: (t, values)}")
}

fn owned(
    samples: Vec<(String, PyReadonlyArray1<'_, f64>, PyReadonlyArray1<'_, f64>)>,
) -> PyResult<Vec<Samples>> {
    samples.into_iter().map(|(n, t, v)| Ok((n, t.to_vec()?, v.to_vec()?))).collect()
}

fn vector(a: Option<PyReadonlyArray1<'_, f64>>) -> PyResult<Option<Vec<f64>>> {
    a.map(|a| a.to_vec().map_err(PyErr::from)).transpose()
}

/// A run's columns as `(name, numpy array)` pairs.
type Columns<'py> = Vec<(String, Bound<'py, PyArray1<f64>>)>;

/// The columns of a run; each column moves into its array (no copy).
fn columns(py: Python<'_>, table: Table) -> Columns<'_> {
    table.columns.into_iter().map(|(name, values)| (name, PyArray1::from_vec(py, values))).collect()
}

/// The JSON objects `a` and `b` as one (keys of `b` win), as text.
fn merged(a: serde_json::Map<String, serde_json::Value>, b: serde_json::Value) -> String {
    let mut obj = a;
    if let serde_json::Value::Object(b) = b {
        obj.extend(b);
    }
    serde_json::Value::Object(obj).to_string()
}

/// A loaded model (the Python `dragline.Model` wraps it).
#[pyclass(frozen, module = "dragline._dragline", name = "_Model")]
struct PyModel {
    inner: Mutex<Model>,
}

impl PyModel {
    fn lock(&self) -> MutexGuard<'_, Model> {
        // a panic inside a run cannot leave a model half-changed (runs only read it)
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Runs `f` on the model with the interpreter released.
    fn detached<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut Model) -> Result<T, Failure> + Send,
    ) -> PyResult<T> {
        py.detach(|| f(&mut self.lock())).map_err(to_py)
    }
}

#[pymethods]
impl PyModel {
    /// Loads and compiles a `.loop` file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let file = path.display().to_string();
        match py.detach(|| args::load_model(&path)) {
            Ok(model) => Ok(PyModel { inner: Mutex::new(model) }),
            Err(LoadFailure::File(f)) => Err(PyOSError::new_err(f.message)),
            Err(LoadFailure::Model { error, source }) => Err(model_error(py, &file, error, &source)),
        }
    }

    /// Compiles a model from source text; `name` names it in messages.
    #[staticmethod]
    fn from_source(py: Python<'_>, text: &str, name: &str) -> PyResult<Self> {
        let source = args::lone_cr_as_lf(text);
        match py.detach(|| Model::from_source(name, &source)) {
            Ok(model) => Ok(PyModel { inner: Mutex::new(model) }),
            Err(error) => Err(model_error(py, name, error, &source)),
        }
    }

    /// What the model declares, as JSON text (names, kinds, warnings).
    fn describe(&self, py: Python<'_>) -> PyResult<String> {
        self.detached(py, |model| {
            let m = &model.compiled().model;
            let d = model.dims();
            let names = |k: usize, f: &dyn Fn(usize) -> String| (0..k).map(f).collect::<Vec<_>>();
            Ok(serde_json::json!({
                "file": model.file(),
                "name": model.name(),
                "description": m.description,
                "coords": names(d.n, &|i| model.coord_name(i).to_string()),
                "constraints": m.constraints.iter().map(|c| &c.name).collect::<Vec<_>>(),
                "inputs": names(d.inputs, &|i| model.input_name(i).to_string()),
                "supplied_inputs": names(d.supplied, &|k| model.input_name(model.supplied_input(k)).to_string()),
                "points": names(d.points, &|i| model.point_name(i).to_string()),
                "outputs": names(d.outputs, &|i| model.output_name(i).to_string()),
                "bounds": m.bounds.iter().map(|b| &b.name).collect::<Vec<_>>(),
                "params": m.params.iter().map(|p| &p.name).collect::<Vec<_>>(),
                "warnings": model.warnings(),
                "source": model.source(),
            })
            .to_string())
        })
    }

    /// The current parameter values, file order.
    fn param_values(&self, py: Python<'_>) -> PyResult<Vec<f64>> {
        self.detached(py, |model| Ok(model.params().to_vec()))
    }

    /// Changes a parameter.
    fn set_param(&self, py: Python<'_>, name: &str, value: f64) -> PyResult<()> {
        if !value.is_finite() {
            return Err(PyValueError::new_err(format!("parameter `{name}`: {value} is not a finite number")));
        }
        py.detach(|| self.lock().set_param(name, value)).map_err(PyKeyError::new_err)
    }

    /// The file's start guesses at the current parameters.
    fn initial_guess<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.detached(py, |model| {
            let mut q = vec![0.0; model.dims().n];
            model.initial_guess(&mut q);
            Ok(q)
        })?;
        Ok(PyArray1::from_vec(py, q))
    }

    /// The `check --json` object, as JSON text.
    fn check(&self, py: Python<'_>) -> PyResult<String> {
        self.detached(py, |model| Ok(check::report(model).to_string()))
    }

    /// G, J, G_t, G_tt, J_t and gamma: `(name, values, columns)` (matrices row-major).
    #[allow(clippy::type_complexity)]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        q: PyReadonlyArray1<'py, f64>,
        qd: Option<PyReadonlyArray1<'py, f64>>,
        t: f64,
        supplied: Vec<(String, [f64; 3])>,
    ) -> PyResult<Vec<(String, Bound<'py, PyArray1<f64>>, Option<usize>)>> {
        let (q, qd) = (q.to_vec()?, vector(qd)?);
        let entries = self.detached(py, |model| {
            let n = model.dims().n;
            let names = args::coord_names(model);
            let length = |v: &[f64], what: &str| {
                if v.len() == n {
                    Ok(())
                } else {
                    Err(Failure::usage(format!(
                        "error: {what} needs {n} values ({names}), found {}",
                        v.len()
                    )))
                }
            };
            length(&q, "q")?;
            let qd = qd.unwrap_or_else(|| vec![0.0; n]);
            length(&qd, "qd")?;
            if !t.is_finite() {
                return Err(Failure::usage(format!("error: t: {t} is not a finite number")));
            }
            let values = supplied.into_iter().map(|(name, v)| (name, move || Ok(v)));
            let u = eval::assign_supplied(model, values, "supplied", |name| {
                format!("supplied={{{name:?}: (value, d1, d2)}}")
            })?;
            Ok(eval::compute(model, &q, &qd, t, &u)?.entries)
        })?;
        Ok(entries
            .into_iter()
            .map(|(name, values, cols)| (name.to_string(), PyArray1::from_vec(py, values), cols))
            .collect())
    }

    /// A consistent configuration at `t`: the `solve --json` object as JSON text.
    fn solve(
        &self,
        py: Python<'_>,
        t: f64,
        q0: Option<PyReadonlyArray1<'_, f64>>,
        inputs: Vec<(String, PyReadonlyArray1<'_, f64>, PyReadonlyArray1<'_, f64>)>,
    ) -> PyResult<String> {
        let (q0, samples) = (vector(q0)?, owned(inputs)?);
        self.detached(py, |model| {
            run::require_square(model)?;
            let t = finite(t, "t")?;
            let mut inputs = splines(model, samples)?;
            run::check_coverage(model, &inputs, t, t)?;
            let q = run::start_guess(model, q0, "q0")?;
            Ok(solve::compute(model, &mut inputs, t, q)?.to_json(model).to_string())
        })
    }

    /// Tracks the motion: the columns and the run's summary as JSON text.
    #[allow(clippy::too_many_arguments)]
    fn track<'py>(
        &self,
        py: Python<'py>,
        t0: f64,
        t_end: f64,
        dt: f64,
        q0: Option<PyReadonlyArray1<'py, f64>>,
        inputs: Vec<(String, PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>)>,
        stop_on_bound: bool,
        exact_cond: bool,
    ) -> PyResult<(Columns<'py>, String)> {
        let (q0, samples) = (vector(q0)?, owned(inputs)?);
        let (table, meta) = self.detached(py, |model| {
            run::require_square(model)?;
            run::check_grid(t0, t_end, dt)?;
            let mut inputs = splines(model, samples)?;
            run::check_coverage(model, &inputs, t0, t_end)?;
            let q0 = run::start_guess(model, q0, "q0")?;
            let opts = track::options(model, stop_on_bound, exact_cond);
            let result = track::compute(model, &mut inputs, &TimeGrid::new(t0, t_end, dt), &q0, &opts);
            let meta = merged(result.extra(model), result.summary(model));
            Ok((result.table, meta))
        })?;
        Ok((columns(py, table), meta))
    }

    /// Integrates with Baumgarte stabilization: the columns and the summary as JSON text.
    #[allow(clippy::too_many_arguments)]
    fn integrate<'py>(
        &self,
        py: Python<'py>,
        t0: f64,
        t_end: f64,
        dt: f64,
        alpha: f64,
        beta: f64,
        method: &str,
        as_given: bool,
        q0: Option<PyReadonlyArray1<'py, f64>>,
        qd0: Option<PyReadonlyArray1<'py, f64>>,
        inputs: Vec<(String, PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>)>,
    ) -> PyResult<(Columns<'py>, String)> {
        let (q0, qd0, samples) = (vector(q0)?, vector(qd0)?, owned(inputs)?);
        let method = method.to_string();
        let (table, meta) = self.detached(py, |model| {
            run::require_square(model)?;
            run::check_grid(t0, t_end, dt)?;
            let (alpha, beta) = (finite(alpha, "alpha")?, finite(beta, "beta")?);
            let method = integrate::method_named(&method)?;
            let mut inputs = splines(model, samples)?;
            run::check_coverage(model, &inputs, t0, t_end)?;
            let start = StartValues::new(
                model,
                run::start_guess(model, q0, "q0")?,
                qd0,
                as_given,
                ("qd0", "as_given=True"),
            )?;
            let opts = integrate::options(alpha, beta, method);
            let grid = TimeGrid::new(t0, t_end, dt);
            let result = integrate::compute(model, &mut inputs, &grid, start.start(), &opts)?;
            let meta = merged(result.extra(model, alpha, beta), result.summary(model));
            Ok((result.table, meta))
        })?;
        Ok((columns(py, table), meta))
    }

    /// Inverse dynamics along a tracked run: the columns and the summary as JSON text.
    fn dynamics<'py>(
        &self,
        py: Python<'py>,
        t0: f64,
        t_end: f64,
        dt: f64,
        q0: Option<PyReadonlyArray1<'py, f64>>,
        inputs: Vec<(String, PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>)>,
    ) -> PyResult<(Columns<'py>, String)> {
        let (q0, samples) = (vector(q0)?, owned(inputs)?);
        let (table, meta) = self.detached(py, |model| {
            dynamics::require_dynamic(model, "dynamics")?;
            run::require_square(model)?;
            run::check_grid(t0, t_end, dt)?;
            let mut inputs = splines(model, samples)?;
            run::check_coverage(model, &inputs, t0, t_end)?;
            let q0 = run::start_guess(model, q0, "q0")?;
            let opts = track::options(model, false, false);
            let grid = TimeGrid::new(t0, t_end, dt);
            let result = dynamics::compute_inverse(model, &mut inputs, &grid, &q0, &opts)?;
            let meta = merged(result.extra(model), result.summary(model));
            Ok((result.table, meta))
        })?;
        Ok((columns(py, table), meta))
    }

    /// Forward dynamics: the columns and the summary as JSON text.
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        t0: f64,
        t_end: f64,
        dt: f64,
        alpha: f64,
        beta: f64,
        method: &str,
        rtol: f64,
        atol: f64,
        as_given: bool,
        q0: Option<PyReadonlyArray1<'py, f64>>,
        qd0: Option<PyReadonlyArray1<'py, f64>>,
        inputs: Vec<(String, PyReadonlyArray1<'py, f64>, PyReadonlyArray1<'py, f64>)>,
    ) -> PyResult<(Columns<'py>, String)> {
        let (q0, qd0, samples) = (vector(q0)?, vector(qd0)?, owned(inputs)?);
        let method = method.to_string();
        let (table, meta) = self.detached(py, |model| {
            dynamics::require_dynamic(model, "simulate")?;
            dynamics::require_free(model)?;
            run::check_grid(t0, t_end, dt)?;
            let (alpha, beta) = (finite(alpha, "alpha")?, finite(beta, "beta")?);
            let tolerances = match integrate::method_named(&method)? {
                integrate::MethodArg::Rk4 => None,
                integrate::MethodArg::Dopri => Some((finite(rtol, "rtol")?, finite(atol, "atol")?)),
            };
            let mut inputs = splines(model, samples)?;
            run::check_coverage(model, &inputs, t0, t_end)?;
            let q0 = run::start_guess(model, q0, "q0")?;
            // the same length and finiteness rule as q0's; the default is at rest
            let qd0 = match qd0 {
                Some(v) => run::start_guess(model, Some(v), "qd0")?,
                None => vec![0.0; model.dims().n],
            };
            let start = if as_given {
                SimStart::AsGiven { q0: &q0, qd0: &qd0 }
            } else {
                SimStart::Consistent { q0: &q0, qd0: &qd0 }
            };
            let opts = dynamics::simulate_options_of(alpha, beta, tolerances);
            let grid = TimeGrid::new(t0, t_end, dt);
            let result = dynamics::compute_forward(model, &mut inputs, &grid, start, &opts)?;
            let meta = merged(result.extra(model, &opts), result.summary(model));
            Ok((result.table, meta))
        })?;
        Ok((columns(py, table), meta))
    }
}

fn finite(x: f64, what: &str) -> Result<f64, Failure> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Failure::usage(format!("error: {what}: {x} is not a finite number")))
    }
}

/// The Rust side of `examples/python/speed.py`: seconds to load `path` with
/// `dragline::Model::load` and track it from 0 to `t_end` by `dt` through the same
/// `track::compute` as `Model.track` (same options, same stored columns), with the interpreter
/// released; and the number of points.
#[pyfunction]
fn _rust_track_seconds(py: Python<'_>, path: PathBuf, t_end: f64, dt: f64) -> PyResult<(f64, usize)> {
    py.detach(|| {
        let start = std::time::Instant::now();
        let model = Model::load(&path).map_err(|e| Failure::usage(e.to_string()))?;
        run::require_square(&model)?;
        run::check_grid(0.0, t_end, dt)?;
        let mut inputs = splines(&model, Vec::new())?;
        let q0 = run::start_guess(&model, None, "q0")?;
        let opts = track::options(&model, false, false);
        let result = track::compute(&model, &mut inputs, &TimeGrid::new(0.0, t_end, dt), &q0, &opts);
        let points = result.table.len();
        std::hint::black_box(&result);
        Ok((start.elapsed().as_secs_f64(), points))
    })
    .map_err(to_py)
}

#[pymodule]
fn _dragline(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_function(wrap_pyfunction!(_rust_track_seconds, m)?)?;
    m.add("ModelError", m.py().get_type::<ModelError>())?;
    m.add("SolveError", m.py().get_type::<SolveError>())?;
    Ok(())
}
