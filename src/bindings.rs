//! The `ballplate._core` extension: converts arguments, arrays and errors, and nothing else.
//! Heavy work runs with the interpreter detached, in the extension's thread pool; a panic in the
//! core becomes a `RuntimeError`. Long work runs in chunks, with a check for signals (Ctrl-C)
//! between them.

use crate::budget::{self, TooLarge};
use crate::curves::{Method, MovementStep};
use crate::integration::{self, Scheme};
use crate::{curves, maps, planner, trajectory};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Arc, RwLock};

create_exception!(
    _core,
    InfeasibleTarget,
    PyValueError,
    "No admissible movement step reaches the target with the requested number of steps."
);

/// The pool that `set_num_threads` made, or `None` for rayon's global pool (`RAYON_NUM_THREADS`).
static POOL: RwLock<Option<Arc<rayon::ThreadPool>>> = RwLock::new(None);

/// Runs core work without the interpreter, in the extension's pool, turning a panic into a
/// Python exception.
fn guarded<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    let pool = POOL.read().unwrap_or_else(|e| e.into_inner()).clone();
    let work = || catch_unwind(AssertUnwindSafe(work));
    py.detach(|| match pool {
        Some(pool) => pool.install(work),
        None => work(),
    })
    .map_err(|panic| {
        let text = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        PyRuntimeError::new_err(format!("internal error in ballplate's core: {text}"))
    })
}

/// Cells or points per chunk of long array work: a chunk takes well under 0.1 s, so that Ctrl-C
/// is answered within it.
const CHUNK: usize = 1 << 14;

fn too_large(e: TooLarge) -> PyErr {
    PyMemoryError::new_err(e.to_string())
}

/// The threads of the pool that the extension's parallel work runs on from now on.
#[pyfunction]
fn set_num_threads(threads: usize) -> PyResult<()> {
    if threads < 1 {
        return Err(PyValueError::new_err(format!("threads: must be an integer >= 1, not {threads}")));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(format!("threads: cannot start {threads} threads: {e}")))?;
    *POOL.write().unwrap_or_else(|e| e.into_inner()) = Some(Arc::new(pool));
    Ok(())
}

/// The threads of the pool that the extension's parallel work runs on.
#[pyfunction]
fn get_num_threads(py: Python<'_>) -> PyResult<usize> {
    guarded(py, rayon::current_num_threads)
}

/// Raises `MemoryError` naming `name` and the size if `bytes` would not fit in memory.
#[pyfunction]
fn check_memory(name: &str, bytes: u64) -> PyResult<()> {
    budget::check(name, bytes as u128, 1).map_err(too_large)
}

/// The lanes the kernels run on: "avx2", or "baseline" (SSE2; forced by `BALLPLATE_SIMD=baseline`).
#[pyfunction]
fn simd() -> &'static str {
    integration::lane_path()
}

fn method(name: &str) -> PyResult<Method> {
    Method::parse(name).ok_or_else(|| {
        PyValueError::new_err(format!("method: must be 'circles' or 'viviani', not {name:?}"))
    })
}

fn slice<'a>(array: &'a PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    array
        .as_slice()
        .map_err(|_| PyValueError::new_err(format!("{name}: must be a contiguous float64 array")))
}

fn check_lengths(a: &[f64], b: &[f64]) -> PyResult<()> {
    if a.len() == b.len() {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!("b: must have the length of a, {}, not {}", a.len(), b.len())))
    }
}

/// Plans `n` equal movement steps from the origin to `target` with relative angle `psi`.
#[pyfunction]
#[pyo3(signature = (method_name, target, psi, n, radius))]
fn plan<'py>(
    py: Python<'py>,
    method_name: &str,
    target: (f64, f64),
    psi: f64,
    n: usize,
    radius: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let request = planner::Request { method: method(method_name)?, radius, n, target: [target.0, target.1], psi };
    let plan = guarded(py, || planner::plan(&request))?.map_err(|e| match e {
        planner::PlanError::InvalidArgument { .. } => PyValueError::new_err(e.to_string()),
        planner::PlanError::Infeasible { .. } => InfeasibleTarget::new_err(e.to_string()),
    })?;
    let out = PyDict::new(py);
    out.set_item("a", plan.step.a)?;
    out.set_item("b", plan.step.b)?;
    out.set_item("theta", plan.step.theta)?;
    out.set_item("h_step", plan.h_step)?;
    out.set_item("eta_step", plan.eta_step)?;
    out.set_item("residual", plan.residual)?;
    Ok(out)
}

fn movement_step(method_name: &str, a: f64, b: f64, theta: f64, radius: f64) -> PyResult<MovementStep> {
    Ok(MovementStep { method: method(method_name)?, a, b, radius, theta })
}

/// The whole maneuver through the kinematics, every RK4 node recorded.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    method_name: &str,
    a: f64,
    b: f64,
    theta: f64,
    radius: f64,
    n: usize,
    samples_per_step: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let step = movement_step(method_name, a, b, theta, radius)?;
    let sim = guarded(py, || planner::simulate(&step, n, samples_per_step))?.map_err(too_large)?;
    let out = PyDict::new(py);
    let rows = sim.body.len();
    let body: Vec<f64> = sim.body.into_iter().flatten().collect();
    out.set_item("body", PyArray1::from_vec(py, body).reshape([rows, 3])?)?;
    for (key, values) in [("phi", sim.phi), ("u_o", sim.u_o), ("v_o", sim.v_o), ("u_a", sim.u_a), ("v_a", sim.v_a), ("psi", sim.psi)] {
        out.set_item(key, values.into_pyarray(py))?;
    }
    Ok(out)
}

/// Body-frame points of one movement step at the step's `phi` (in `[0, 4 pi]`).
#[pyfunction]
fn body_curve<'py>(
    py: Python<'py>,
    method_name: &str,
    a: f64,
    b: f64,
    theta: f64,
    radius: f64,
    phi: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let step = movement_step(method_name, a, b, theta, radius)?;
    let phi = slice(&phi, "phi")?;
    let points: Vec<f64> = phi.iter().flat_map(|&p| step.point(p)).collect();
    PyArray1::from_vec(py, points).reshape([phi.len(), 3])
}

/// The contact state and the plane path's `phi`-derivatives `d^k u_ca / d phi^k` (`k = 1..4`) at
/// `(piece, phi)` pairs of the maneuver: piece `p` is segment `p % m` of step `p / m`, `phi` the
/// piece's own parameter. NaN where `phi` is not finite.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn path_points<'py>(
    py: Python<'py>,
    method_name: &str,
    a: f64,
    b: f64,
    theta: f64,
    radius: f64,
    n: usize,
    piece: PyReadonlyArray1<'py, i64>,
    phi: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let step = movement_step(method_name, a, b, theta, radius)?;
    let phi = slice(&phi, "phi")?;
    let pieces = step.segments().len() * n;
    let piece: Vec<usize> = piece
        .as_slice()
        .map_err(|_| PyValueError::new_err("piece: must be a contiguous int64 array"))?
        .iter()
        .map(|&p| usize::try_from(p).ok().filter(|&p| p < pieces))
        .collect::<Option<_>>()
        .ok_or_else(|| PyValueError::new_err(format!("piece: must lie in [0, {pieces})")))?;
    if piece.len() != phi.len() {
        return Err(PyValueError::new_err("phi: must have the length of piece"));
    }
    let maneuver = guarded(py, || trajectory::Maneuver::new(&step, n))?.map_err(too_large)?;
    let mut points = Vec::with_capacity(phi.len());
    for (piece, phi) in piece.chunks(CHUNK).zip(phi.chunks(CHUNK)) {
        points.extend(guarded(py, || maneuver.at_many(piece, phi))?);
        py.check_signals()?;
    }
    let rows = points.len();
    let out = PyDict::new(py);
    let column = |f: fn(&trajectory::PathPoint) -> f64| points.iter().map(f).collect::<Vec<f64>>().into_pyarray(py);
    out.set_item("u_a", column(|p| p.state.u_a))?;
    out.set_item("v_a", column(|p| p.state.v_a))?;
    out.set_item("psi", column(|p| p.state.psi))?;
    out.set_item("u_o", column(|p| p.u_o))?;
    out.set_item("v_o", column(|p| p.v_o))?;
    let body: Vec<f64> = points.iter().flat_map(|p| p.body).collect();
    out.set_item("body", PyArray1::from_vec(py, body).reshape([rows, 3])?)?;
    let derivatives: Vec<f64> = points.iter().flat_map(|p| p.derivatives.into_iter().flatten()).collect();
    out.set_item("derivatives", PyArray1::from_vec(py, derivatives).reshape([rows, 4, 2])?)?;
    Ok(out)
}

/// `(h, eta)` of one movement step of `method` per cell, NaN outside the method's region; Viviani
/// steps on `steps` RK4 steps, Richardson-extrapolated with `steps / 2` if `extrapolate` (circles
/// are closed form).
#[pyfunction]
#[pyo3(signature = (method_name, a, b, radius, steps, extrapolate=false))]
fn movement_steps<'py>(
    py: Python<'py>,
    method_name: &str,
    a: PyReadonlyArray1<'py, f64>,
    b: PyReadonlyArray1<'py, f64>,
    radius: f64,
    steps: usize,
    extrapolate: bool,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
    let method = method(method_name)?;
    let (a, b) = (slice(&a, "a")?, slice(&b, "b")?);
    if steps < 1 || (extrapolate && !steps.is_multiple_of(2)) {
        return Err(PyValueError::new_err(format!(
            "steps: must be an integer >= 1, and even when extrapolating, not {steps}"
        )));
    }
    check_lengths(a, b)?;
    let scheme = if extrapolate { Scheme::Extrapolated } else { Scheme::Rk4 };
    let (mut h, mut eta) = (Vec::with_capacity(a.len()), Vec::with_capacity(a.len()));
    for (a, b) in a.chunks(CHUNK).zip(b.chunks(CHUNK)) {
        let (h_chunk, eta_chunk) = guarded(py, || match method {
            Method::Circles => Ok(maps::circle_steps(a, b, radius)),
            Method::Viviani => maps::viviani_steps(a, b, radius, steps, scheme),
        })?
        .map_err(too_large)?;
        h.extend(h_chunk);
        eta.extend(eta_chunk);
        py.check_signals()?;
    }
    Ok((h.into_pyarray(py), eta.into_pyarray(py)))
}

/// The mask of (35)-(37).
#[pyfunction]
fn viviani_admissible<'py>(
    py: Python<'py>,
    a: PyReadonlyArray1<'py, f64>,
    b: PyReadonlyArray1<'py, f64>,
    radius: f64,
) -> PyResult<Bound<'py, PyArray1<bool>>> {
    let (a, b) = (slice(&a, "a")?, slice(&b, "b")?);
    check_lengths(a, b)?;
    let mask: Vec<bool> = a.iter().zip(b).map(|(&a, &b)| curves::viviani_admissible(a, b, radius)).collect();
    Ok(mask.into_pyarray(py))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InfeasibleTarget", m.py().get_type::<InfeasibleTarget>())?;
    m.add("SOLVE_STEPS", planner::SOLVE_STEPS)?;
    m.add("MAX_RESIDUAL", planner::MAX_RESIDUAL)?;
    m.add("MAX_N", planner::MAX_N)?;
    m.add_function(wrap_pyfunction!(set_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(get_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(check_memory, m)?)?;
    m.add_function(wrap_pyfunction!(simd, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(body_curve, m)?)?;
    m.add_function(wrap_pyfunction!(path_points, m)?)?;
    m.add_function(wrap_pyfunction!(movement_steps, m)?)?;
    m.add_function(wrap_pyfunction!(viviani_admissible, m)?)?;
    Ok(())
}
