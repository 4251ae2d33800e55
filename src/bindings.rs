//! The `ballplate._core` extension: converts arguments, arrays and errors, and nothing else.
//! Heavy work runs with the interpreter detached, in the extension's thread pool; a panic in the
//! core becomes a `RuntimeError`. Long work runs in chunks, with a check for signals (Ctrl-C)
//! between them.

use crate::budget::{self, TooLarge};
use crate::curves::Segment;
use crate::families::{Method, MovementStep, Piece};
use crate::geodesic::{self, ContactState, Geodesic, Way};
use crate::integration::{self, Scheme};
use crate::kinematics::{BodyCurve, HalfAngle, PlaneState};
use crate::{execution, families, maps, planner, time_law, topp, trajectory};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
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
    Method::parse(name).ok_or_else(|| PyValueError::new_err(format!("method: must be {}, not {name:?}", Method::names())))
}

fn slice<'a>(array: &'a PyReadonlyArray1<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    array.as_slice().map_err(|_| PyValueError::new_err(format!("{name}: must be a contiguous float64 array")))
}

fn check_lengths(a: &[f64], b: &[f64]) -> PyResult<()> {
    if a.len() == b.len() {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!("b: must have the length of a, {}, not {}", a.len(), b.len())))
    }
}

fn plan_error(error: planner::PlanError) -> PyErr {
    match error {
        planner::PlanError::InvalidArgument { .. } => PyValueError::new_err(error.to_string()),
        _ => InfeasibleTarget::new_err(error.to_string()),
    }
}

fn steps(n: Option<usize>) -> planner::Steps {
    n.map_or(planner::Steps::Auto, planner::Steps::Given)
}

/// Plans `n` equal movement steps (`None`: the fewest that work) from the origin to `target`
/// with relative angle `psi`, every body point within `max_polar_angle` of the south pole.
#[pyfunction]
#[pyo3(signature = (method_name, target, psi, n, radius, max_polar_angle))]
fn plan<'py>(
    py: Python<'py>,
    method_name: &str,
    target: (f64, f64),
    psi: f64,
    n: Option<usize>,
    radius: f64,
    max_polar_angle: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let request = planner::Request {
        method: method(method_name)?,
        radius,
        n: steps(n),
        target: [target.0, target.1],
        psi,
        max_polar_angle,
    };
    let plan = guarded(py, || planner::plan(&request))?.map_err(plan_error)?;
    plan_dict(py, &plan)
}

fn plan_dict<'py>(py: Python<'py>, plan: &planner::Plan) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("n", plan.n)?;
    out.set_item("a", plan.step.a)?;
    out.set_item("b", plan.step.b)?;
    out.set_item("theta", plan.step.theta)?;
    out.set_item("h_step", plan.h_step)?;
    out.set_item("eta_step", plan.eta_step)?;
    out.set_item("residual", plan.residual)?;
    out.set_item("max_polar_angle_reached", plan.max_polar_angle_reached)?;
    Ok(out)
}

/// Plans every row of `targets` (N, 2) with `psis` (N,) and `n` (N,; 0 for the fewest steps
/// that work), in parallel, `chunk` rows at a time; between chunks `progress(rows_done)` is
/// called (if given) and Ctrl-C is honoured. Failed rows are NaN (n = -1) with a short reason.
#[pyfunction]
#[pyo3(signature = (method_name, targets, psis, n, radius, max_polar_angle, chunk, progress=None))]
#[allow(clippy::too_many_arguments)]
fn plan_many<'py>(
    py: Python<'py>,
    method_name: &str,
    targets: PyReadonlyArray2<'py, f64>,
    psis: PyReadonlyArray1<'py, f64>,
    n: PyReadonlyArray1<'py, i64>,
    radius: f64,
    max_polar_angle: f64,
    chunk: usize,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let method = method(method_name)?;
    let (rows, columns) = (targets.shape()[0], targets.shape()[1]);
    let targets = targets.as_slice().map_err(|_| PyValueError::new_err("targets: must be a contiguous float64 array"))?;
    let psis = slice(&psis, "psis")?;
    let n = n.as_slice().map_err(|_| PyValueError::new_err("n: must be a contiguous int64 array"))?;
    if columns != 2 || psis.len() != rows || n.len() != rows || chunk == 0 {
        return Err(PyValueError::new_err("targets: must have shape (N, 2), with psis and n of shape (N,)"));
    }
    // The arguments every row shares are checked once: an invalid one is the call's error, not each row's.
    let shared = planner::Request { method, radius, n: planner::Steps::Auto, target: [0.0; 2], psi: 0.0, max_polar_angle };
    planner::validate(&shared).map_err(plan_error)?;
    let requests = (0..rows)
        .map(|i| {
            let steps = match usize::try_from(n[i]) {
                Ok(0) => planner::Steps::Auto,
                Ok(k) => planner::Steps::Given(k),
                Err(_) => return Err(PyValueError::new_err(format!("n: must be >= 0 (0: auto), not {}", n[i]))),
            };
            let target = [targets[2 * i], targets[2 * i + 1]];
            Ok(planner::Request { method, radius, n: steps, target, psi: psis[i], max_polar_angle })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let mut outcomes = Vec::with_capacity(rows);
    for part in requests.chunks(chunk) {
        outcomes.extend(guarded(py, || planner::plan_many(part))?);
        py.check_signals()?;
        if let Some(callback) = &progress {
            callback.call1((outcomes.len(),))?;
        }
    }
    let out = PyDict::new(py);
    let column = |f: fn(&planner::Plan) -> f64| {
        outcomes.iter().map(|o| o.as_ref().map_or(f64::NAN, f)).collect::<Vec<f64>>().into_pyarray(py)
    };
    out.set_item("a", column(|p| p.step.a))?;
    out.set_item("b", column(|p| p.step.b))?;
    out.set_item("theta", column(|p| p.step.theta))?;
    out.set_item("h_step", column(|p| p.h_step))?;
    out.set_item("eta_step", column(|p| p.eta_step))?;
    out.set_item("residual", column(|p| p.residual))?;
    out.set_item("max_polar_angle_reached", column(|p| p.max_polar_angle_reached))?;
    let steps: Vec<i64> = outcomes.iter().map(|o| o.as_ref().map_or(-1, |p| p.n as i64)).collect();
    out.set_item("n", steps.into_pyarray(py))?;
    let ok: Vec<bool> = outcomes.iter().map(|o| o.is_ok()).collect();
    out.set_item("ok", ok.into_pyarray(py))?;
    let reasons: Vec<String> = outcomes.iter().map(|o| o.as_ref().err().map_or(String::new(), |e| e.short())).collect();
    out.set_item("reason", reasons)?;
    Ok(out)
}

fn step_count(n: usize) -> PyResult<usize> {
    if n == 0 {
        return Err(PyValueError::new_err("n: must be an integer >= 1"));
    }
    Ok(n)
}

/// The reachable set of `n` steps of `method` (see `planner::reachable_bounds`): the branches
/// `k` of (12) and the lower and upper bounds of `h_des / R`, shape (branches, len(psi)).
#[pyfunction]
#[allow(clippy::type_complexity, reason = "the tuple of arrays the Python function returns, spelled out")]
fn reachable<'py>(
    py: Python<'py>,
    method_name: &str,
    n: usize,
    max_polar_angle: f64,
    psi: PyReadonlyArray1<'py, f64>,
) -> PyResult<(Bound<'py, PyArray1<i64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
    let (method, n) = (method(method_name)?, step_count(n)?);
    let psi = slice(&psi, "psi")?;
    let (branches, bounds) = guarded(py, || planner::reachable_bounds(&families::Image::new(method, max_polar_angle), n, psi))?;
    let rows = branches.len();
    let side = |k: usize| bounds.iter().flat_map(|row| row.iter().map(move |b| b[k])).collect::<Vec<f64>>();
    Ok((
        branches.into_pyarray(py),
        PyArray1::from_vec(py, side(0)).reshape([rows, psi.len()])?,
        PyArray1::from_vec(py, side(1)).reshape([rows, psi.len()])?,
    ))
}

/// Whether `n` steps reach each `(h_des / R, psi_des)`.
#[pyfunction]
fn reachable_mask<'py>(
    py: Python<'py>,
    method_name: &str,
    n: usize,
    max_polar_angle: f64,
    h: PyReadonlyArray1<'py, f64>,
    psi: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<bool>>> {
    let (method, n) = (method(method_name)?, step_count(n)?);
    let (h, psi) = (slice(&h, "h_des")?, slice(&psi, "psi_des")?);
    if h.len() != psi.len() {
        return Err(PyValueError::new_err("psi_des: must have the shape of h_des"));
    }
    let mask = guarded(py, || {
        let image = families::Image::new(method, max_polar_angle);
        h.iter().zip(psi).map(|(&h, &psi)| planner::reachable(&image, n, h, psi)).collect::<Vec<bool>>()
    })?;
    Ok(mask.into_pyarray(py))
}

/// A contact state `(u_o, v_o, u_a, v_a, psi)`.
type State = (f64, f64, f64, f64, f64);

fn contact_state(s: State) -> ContactState {
    ContactState { u_o: s.0, v_o: s.1, u_a: s.2, v_a: s.3, psi: s.4 }
}

fn state_tuple(s: &ContactState) -> State {
    (s.u_o, s.v_o, s.u_a, s.v_a, s.psi)
}

/// Plans from the contact state `start` to `goal`: the stages (`None` where of zero length), the
/// planned state at every junction, and the end-to-end residual.
#[pyfunction]
#[pyo3(signature = (method_name, start, goal, n, radius, max_polar_angle))]
fn plan_between<'py>(
    py: Python<'py>,
    method_name: &str,
    start: State,
    goal: State,
    n: Option<usize>,
    radius: f64,
    max_polar_angle: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let request = planner::BetweenRequest {
        method: method(method_name)?,
        radius,
        n: steps(n),
        start: contact_state(start),
        goal: contact_state(goal),
        max_polar_angle,
    };
    let composite = guarded(py, || planner::plan_between(&request))?.map_err(plan_error)?;
    composite_dict(py, &composite)
}

/// A composite plan as `plan_between` returns it to Python.
fn composite_dict<'py>(py: Python<'py>, composite: &planner::CompositePlan) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("first", composite.first.is_some())?;
    out.set_item("last", composite.last.is_some())?;
    match &composite.parking {
        Some(p) => {
            let parking = plan_dict(py, p)?;
            parking.set_item("target", (p.request.target[0], p.request.target[1]))?;
            parking.set_item("psi", p.request.psi)?;
            out.set_item("parking", parking)?
        }
        None => out.set_item("parking", py.None())?,
    }
    let junctions: Vec<State> = composite.junctions().iter().map(state_tuple).collect();
    out.set_item("junctions", junctions)?;
    out.set_item("residual", composite.residual)?;
    Ok(out)
}

/// The execution's request from the arguments of `execute` and `monte_carlo`.
#[allow(clippy::too_many_arguments)]
fn execution_request(
    method_name: &str,
    start: State,
    goal: State,
    radius: f64,
    disturbance: (f64, f64, f64, f64, f64, u64),
    feedback: &str,
    rate: f64,
    tolerance: f64,
    max_steps: Option<usize>,
) -> PyResult<execution::ExecutionRequest> {
    let (speed_gain, heading, slip, noise, measurement, seed) = disturbance;
    let feedback = execution::Feedback::parse(feedback)
        .ok_or_else(|| PyValueError::new_err(format!("feedback: must be 'none', 'step' or 'rate', not {feedback:?}")))?;
    Ok(execution::ExecutionRequest {
        plan: planner::BetweenRequest {
            method: method(method_name)?,
            radius,
            n: planner::Steps::Auto,
            start: contact_state(start),
            goal: contact_state(goal),
            max_polar_angle: std::f64::consts::FRAC_PI_2,
        },
        disturbance: execution::Disturbance { speed_gain, heading, slip, noise, measurement, seed },
        feedback,
        rate,
        tolerance,
        max_steps,
    })
}

fn states_array<'py>(py: Python<'py>, states: impl Iterator<Item = ContactState>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = states.flat_map(|s| [s.u_o, s.v_o, s.u_a, s.v_a, s.psi]).collect();
    let rows = flat.len() / 5;
    PyArray1::from_vec(py, flat).reshape([rows, 5])
}

/// Executes the plans from `start` to `goal` under the disturbance (run 0 of its seed): the true
/// states at every tick, the measurements, every plan made, the units run and why it stopped.
#[pyfunction]
#[pyo3(signature = (method_name, start, goal, radius, disturbance, feedback, rate, tolerance, max_steps))]
#[allow(clippy::too_many_arguments)]
fn execute<'py>(
    py: Python<'py>,
    method_name: &str,
    start: State,
    goal: State,
    radius: f64,
    disturbance: (f64, f64, f64, f64, f64, u64),
    feedback: &str,
    rate: f64,
    tolerance: f64,
    max_steps: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let request = execution_request(method_name, start, goal, radius, disturbance, feedback, rate, tolerance, max_steps)?;
    let run = guarded(py, || execution::execute(&request, 0))?.map_err(plan_error)?;
    let out = PyDict::new(py);
    let samples = &run.samples;
    out.set_item("time", samples.iter().map(|s| s.time).collect::<Vec<f64>>().into_pyarray(py))?;
    out.set_item("unit", samples.iter().map(|s| s.unit as i64).collect::<Vec<i64>>().into_pyarray(py))?;
    out.set_item("phi", samples.iter().map(|s| s.phi).collect::<Vec<f64>>().into_pyarray(py))?;
    out.set_item("states", states_array(py, samples.iter().map(|s| s.state))?)?;
    let noise: Vec<f64> = samples.iter().flat_map(|s| s.noise).collect();
    out.set_item("noise", PyArray1::from_vec(py, noise).reshape([samples.len(), 3])?)?;
    out.set_item("measured_time", run.measurements.iter().map(|m| m.0).collect::<Vec<f64>>().into_pyarray(py))?;
    out.set_item("measured", states_array(py, run.measurements.iter().map(|m| m.1))?)?;
    let plans = run
        .plans
        .iter()
        .map(|p| {
            let d = composite_dict(py, &p.plan)?;
            d.set_item("time", p.time)?;
            d.set_item("seconds", p.seconds)?;
            d.set_item("start", state_tuple(&p.plan.request.start))?;
            d.set_item("max_polar_angle", p.plan.request.max_polar_angle)?;
            d.set_item(
                "n",
                match p.plan.request.n {
                    planner::Steps::Given(n) => Some(n),
                    planner::Steps::Auto => None,
                },
            )?;
            Ok(d)
        })
        .collect::<PyResult<Vec<_>>>()?;
    out.set_item("plans", plans)?;
    let units = &run.units;
    for (key, values) in [
        ("unit_plan", units.iter().map(|u| u.plan as i64).collect::<Vec<i64>>()),
        ("unit_stage", units.iter().map(|u| u.stage as i64).collect()),
        ("unit_repetition", units.iter().map(|u| u.repetition as i64).collect()),
    ] {
        out.set_item(key, values.into_pyarray(py))?;
    }
    for (key, values) in [
        ("unit_start_time", units.iter().map(|u| u.start_time).collect::<Vec<f64>>()),
        ("speed_gain", units.iter().map(|u| u.speed_gain).collect()),
        ("heading", units.iter().map(|u| u.heading).collect()),
        ("slip", units.iter().map(|u| u.slip).collect()),
    ] {
        out.set_item(key, values.into_pyarray(py))?;
    }
    out.set_item("steps", run.steps)?;
    out.set_item("final_error", run.final_error.to_vec().into_pyarray(py))?;
    out.set_item("stop", run.stop.name())?;
    out.set_item(
        "stop_detail",
        match &run.stop {
            execution::Stop::ReplanFailed(reason) => reason.clone(),
            _ => String::new(),
        },
    )?;
    Ok(out)
}

/// `runs` executions (run k on stream k of the seed) in parallel: each run's final error, stop
/// reason, units, plans, planning time and simulated time. The first failed run's error is raised.
#[pyfunction]
#[pyo3(signature = (method_name, start, goal, radius, disturbance, feedback, rate, tolerance, max_steps, runs))]
#[allow(clippy::too_many_arguments)]
fn monte_carlo<'py>(
    py: Python<'py>,
    method_name: &str,
    start: State,
    goal: State,
    radius: f64,
    disturbance: (f64, f64, f64, f64, f64, u64),
    feedback: &str,
    rate: f64,
    tolerance: f64,
    max_steps: Option<usize>,
    runs: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let request = execution_request(method_name, start, goal, radius, disturbance, feedback, rate, tolerance, max_steps)?;
    let results = guarded(py, || execution::monte_carlo(&request, runs))?;
    let runs: Vec<execution::RunSummary> = results.into_iter().collect::<Result<_, _>>().map_err(plan_error)?;
    let out = PyDict::new(py);
    let errors: Vec<f64> = runs.iter().flat_map(|r| r.final_error).collect();
    out.set_item("final_errors", PyArray1::from_vec(py, errors).reshape([runs.len(), 5])?)?;
    out.set_item("stop", runs.iter().map(|r| r.stop.name()).collect::<Vec<&str>>())?;
    out.set_item("steps", runs.iter().map(|r| r.steps as i64).collect::<Vec<i64>>().into_pyarray(py))?;
    out.set_item("plans", runs.iter().map(|r| r.plans as i64).collect::<Vec<i64>>().into_pyarray(py))?;
    out.set_item("planning_seconds", runs.iter().map(|r| r.planning_seconds).collect::<Vec<f64>>().into_pyarray(py))?;
    out.set_item("duration", runs.iter().map(|r| r.duration).collect::<Vec<f64>>().into_pyarray(py))?;
    Ok(out)
}

/// Integrates the stages of a composite plan from `start`: the geodesic from `first` to the pole,
/// `parking = (method, a, b, theta, n)`, the geodesic from the pole to `last` (each optional).
#[pyfunction]
#[pyo3(signature = (radius, start, first, parking, last, samples_per_step))]
fn simulate_between<'py>(
    py: Python<'py>,
    radius: f64,
    start: State,
    first: Option<(f64, f64)>,
    parking: Option<(String, f64, f64, f64, usize)>,
    last: Option<(f64, f64)>,
    samples_per_step: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let geodesic =
        |point: Option<(f64, f64)>, way| point.and_then(|(u, v)| Geodesic::new(u, v, way, radius)).map(planner::Motion::Geodesic);
    let steps = match parking {
        Some((name, a, b, theta, n)) => Some(planner::Motion::Steps(movement_step(&name, a, b, theta, radius)?, n)),
        None => None,
    };
    let motions: Vec<planner::Motion> =
        [geodesic(first, Way::ToPole), steps, geodesic(last, Way::FromPole)].into_iter().flatten().collect();
    let start = contact_state(start);
    let sim = guarded(py, || planner::simulate_motions(&start, &motions, samples_per_step))?.map_err(too_large)?;
    simulation_dict(py, sim)
}

/// The closed-form contact states at the `phi` of a geodesic stage between `(u_o, v_o)` and the
/// pole (`to_pole` its way) that starts at the plane state `start = (u_a, v_a, psi)`.
#[pyfunction]
fn geodesic_states<'py>(
    py: Python<'py>,
    u_o: f64,
    v_o: f64,
    to_pole: bool,
    radius: f64,
    start: (f64, f64, f64),
    phi: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let way = if to_pole { Way::ToPole } else { Way::FromPole };
    let g = Geodesic::new(u_o, v_o, way, radius)
        .ok_or_else(|| PyValueError::new_err("(u_o, v_o): a geodesic stage needs a point other than the pole"))?;
    let start = PlaneState { u_a: start.0, v_a: start.1, psi: start.2 };
    let states: Vec<ContactState> = slice(&phi, "phi")?.iter().map(|&p| g.state_at(start, p)).collect();
    let out = PyDict::new(py);
    let column = |f: fn(&ContactState) -> f64| states.iter().map(f).collect::<Vec<f64>>().into_pyarray(py);
    for (key, f) in [
        ("u_o", (|s| s.u_o) as fn(&ContactState) -> f64),
        ("v_o", |s| s.v_o),
        ("u_a", |s| s.u_a),
        ("v_a", |s| s.v_a),
        ("psi", |s| s.psi),
    ] {
        out.set_item(key, column(f))?;
    }
    let body: Vec<f64> = states.iter().flat_map(|s| s.body(radius)).collect();
    out.set_item("body", PyArray1::from_vec(py, body).reshape([states.len(), 3])?)?;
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
    simulation_dict(py, sim)
}

fn simulation_dict(py: Python<'_>, sim: planner::Simulation) -> PyResult<Bound<'_, PyDict>> {
    let out = PyDict::new(py);
    let rows = sim.body.len();
    let body: Vec<f64> = sim.body.into_iter().flatten().collect();
    out.set_item("body", PyArray1::from_vec(py, body).reshape([rows, 3])?)?;
    for (key, values) in
        [("phi", sim.phi), ("u_o", sim.u_o), ("v_o", sim.v_o), ("u_a", sim.u_a), ("v_a", sim.v_a), ("psi", sim.psi)]
    {
        out.set_item(key, values.into_pyarray(py))?;
    }
    let stage: Vec<i64> = sim.stage.iter().map(|&k| k as i64).collect();
    out.set_item("stage", stage.into_pyarray(py))?;
    Ok(out)
}

/// The polar angles of the body points `(u_o[i], v_o[i])` (`geodesic::polar_angle`).
#[pyfunction]
fn polar_angles<'py>(
    py: Python<'py>,
    u_o: PyReadonlyArray1<'py, f64>,
    v_o: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (u_o, v_o) = (slice(&u_o, "u_o")?, slice(&v_o, "v_o")?);
    if u_o.len() != v_o.len() {
        return Err(PyValueError::new_err(format!("v_o: must have the length of u_o, {}, not {}", u_o.len(), v_o.len())));
    }
    Ok(u_o.iter().zip(v_o).map(|(&u, &v)| geodesic::polar_angle(u, v)).collect::<Vec<f64>>().into_pyarray(py))
}

/// The smooth pieces of one movement step: each piece's span of `phi` and the body speed
/// `|c_phi|` at its middle (constant along the piece for a family with several pieces).
#[pyfunction]
#[allow(clippy::type_complexity, reason = "the tuple of arrays the Python function returns, spelled out")]
fn pieces<'py>(
    py: Python<'py>,
    method_name: &str,
    a: f64,
    b: f64,
    radius: f64,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)> {
    let segments = movement_step(method_name, a, b, 0.0, radius)?.segments();
    let speed = |s: &Segment<Piece>| {
        let t = s.piece.at(&HalfAngle::new(0.5 * s.length)).tangent;
        (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt()
    };
    let lengths: Vec<f64> = segments.iter().map(|s| s.length).collect();
    let speeds: Vec<f64> = segments.iter().map(speed).collect();
    Ok((lengths.into_pyarray(py), speeds.into_pyarray(py)))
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

/// The indices `piece` of pieces, each in `[0, pieces)`.
fn piece_indices(piece: &PyReadonlyArray1<'_, i64>, pieces: usize) -> PyResult<Vec<usize>> {
    piece
        .as_slice()
        .map_err(|_| PyValueError::new_err("piece: must be a contiguous int64 array"))?
        .iter()
        .map(|&p| usize::try_from(p).ok().filter(|&p| p < pieces))
        .collect::<Option<_>>()
        .ok_or_else(|| PyValueError::new_err(format!("piece: must lie in [0, {pieces})")))
}

/// The contact state and the plane path's time derivatives `d^k u_ca / dt^k` (`k = 1..4`) at
/// `(piece, phi)` pairs of the maneuver, on a law with `d^k phi / dt^k = rates[k - 1]` (`rates`
/// `(N, 4)`): piece `p` is segment `p % m` of step `p / m`, `phi` the piece's own parameter. NaN
/// where `phi` is not finite.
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
    rates: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let step = movement_step(method_name, a, b, theta, radius)?;
    let phi = slice(&phi, "phi")?;
    let piece = piece_indices(&piece, step.segments().len() * n)?;
    if piece.len() != phi.len() {
        return Err(PyValueError::new_err("phi: must have the length of piece"));
    }
    let rates = rows::<4>(&rates, "rates")?;
    if rates.len() != phi.len() {
        return Err(PyValueError::new_err("rates: must have a row per phi"));
    }
    let maneuver = guarded(py, || trajectory::Maneuver::new(&step, n))?.map_err(too_large)?;
    let mut points = Vec::with_capacity(phi.len());
    for ((piece, phi), rates) in piece.chunks(CHUNK).zip(phi.chunks(CHUNK)).zip(rates.chunks(CHUNK)) {
        points.extend(guarded(py, || maneuver.at_many_in_time(piece, phi, rates))?);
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

fn timing_limits(speed: Option<f64>, acceleration: Option<f64>, jerk: Option<f64>, norm: &str) -> PyResult<topp::Limits> {
    let norm = match norm {
        "euclidean" => topp::Norm::Euclidean,
        "box" => topp::Norm::Box,
        _ => return Err(PyValueError::new_err(format!("norm: must be 'euclidean' or 'box', not {norm:?}"))),
    };
    topp::Limits::new(speed, acceleration, jerk, norm).map_err(timing_error)
}

fn timing_error(e: topp::TimingError) -> PyErr {
    match e {
        topp::TimingError::TooLarge(e) => too_large(e),
        e => PyValueError::new_err(e.to_string()),
    }
}

/// The fastest profile of `path` under `limits`, as a dictionary of arrays.
fn timed<'py>(py: Python<'py>, path: &dyn topp::Path, limits: &topp::Limits, grid: usize) -> PyResult<Bound<'py, PyDict>> {
    let constraints = limits.constraints();
    let profile = guarded(py, || topp::fastest_under(path, &constraints, grid))?.map_err(timing_error)?;
    let out = PyDict::new(py);
    let rows = profile.coefficients.len();
    out.set_item("knots", profile.knots.into_pyarray(py))?;
    out.set_item("values", profile.values.into_pyarray(py))?;
    let coefficients: Vec<f64> = profile.coefficients.iter().flatten().copied().collect();
    out.set_item("coefficients", PyArray1::from_vec(py, coefficients).reshape([rows, 4])?)?;
    out.set_item("s", profile.s.into_pyarray(py))?;
    out.set_item("t", profile.t.into_pyarray(py))?;
    out.set_item("x", profile.x.into_pyarray(py))?;
    out.set_item("mvc", profile.mvc.into_pyarray(py))?;
    out.set_item("offset", profile.offset.into_pyarray(py))?;
    out.set_item("scale", profile.scale.into_pyarray(py))?;
    out.set_item("piece_starts", profile.piece_starts.iter().map(|&i| i as i64).collect::<Vec<_>>().into_pyarray(py))?;
    let names: Vec<&str> = constraints.iter().map(|c| c.name()).collect();
    out.set_item("active", profile.active.iter().map(|a| a.map(|k| names[k])).collect::<Vec<_>>())?;
    let utilization = PyDict::new(py);
    for (name, used) in names.iter().zip(&profile.utilization) {
        utilization.set_item(name, used)?;
    }
    out.set_item("utilization", utilization)?;
    out.set_item("rounds", profile.rounds)?;
    out.set_item("unlimited_duration", profile.unlimited_duration)?;
    Ok(out)
}

/// The fastest profile of a plan's maneuver, its plane path turned by `R_z(-psi)`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (method_name, a, b, theta, radius, n, psi, speed, acceleration, jerk, norm, grid))]
fn fastest_plan<'py>(
    py: Python<'py>,
    method_name: &str,
    a: f64,
    b: f64,
    theta: f64,
    radius: f64,
    n: usize,
    psi: f64,
    speed: Option<f64>,
    acceleration: Option<f64>,
    jerk: Option<f64>,
    norm: &str,
    grid: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let step = movement_step(method_name, a, b, theta, radius)?;
    let limits = timing_limits(speed, acceleration, jerk, norm)?;
    let maneuver = guarded(py, || trajectory::Maneuver::new(&step, n))?.map_err(too_large)?;
    timed(py, &topp::TurnedManeuver { maneuver: &maneuver, psi }, &limits, grid)
}

/// The fastest profile along a straight segment of the plane: `phi` in `[0, length]`,
/// `dp / d phi = velocity`.
#[pyfunction]
#[pyo3(signature = (length, velocity, speed, acceleration, jerk, norm, grid))]
#[allow(clippy::too_many_arguments)]
fn fastest_line<'py>(
    py: Python<'py>,
    length: f64,
    velocity: [f64; 2],
    speed: Option<f64>,
    acceleration: Option<f64>,
    jerk: Option<f64>,
    norm: &str,
    grid: usize,
) -> PyResult<Bound<'py, PyDict>> {
    if !(length > 0.0 && length.is_finite() && velocity.iter().all(|v| v.is_finite())) || velocity == [0.0; 2] {
        return Err(PyValueError::new_err("length: must be a finite number > 0, along a finite, non-zero velocity"));
    }
    let limits = timing_limits(speed, acceleration, jerk, norm)?;
    timed(py, &topp::Line { length, velocity }, &limits, grid)
}

/// `(h, eta)` of one movement step of `method` per cell, NaN outside the method's region; a family
/// that integrates its step does so on `steps` RK4 steps, Richardson-extrapolated with `steps / 2`
/// if `extrapolate` (a closed form ignores both).
#[pyfunction]
#[pyo3(signature = (method_name, a, b, radius, steps, extrapolate=false))]
#[allow(clippy::type_complexity, reason = "the tuple of arrays the Python function returns, spelled out")]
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
        return Err(PyValueError::new_err(format!("steps: must be an integer >= 1, and even when extrapolating, not {steps}")));
    }
    check_lengths(a, b)?;
    let scheme = if extrapolate { Scheme::Extrapolated } else { Scheme::Rk4 };
    let (mut h, mut eta) = (Vec::with_capacity(a.len()), Vec::with_capacity(a.len()));
    for (a, b) in a.chunks(CHUNK).zip(b.chunks(CHUNK)) {
        let (h_chunk, eta_chunk) = guarded(py, || maps::steps(method, a, b, radius, steps, scheme))?.map_err(too_large)?;
        h.extend(h_chunk);
        eta.extend(eta_chunk);
        py.check_signals()?;
    }
    Ok((h.into_pyarray(py), eta.into_pyarray(py)))
}

/// The mask of `method`'s admissible region.
#[pyfunction]
#[pyo3(signature = (method_name, a, b, radius))]
fn admissible<'py>(
    py: Python<'py>,
    method_name: &str,
    a: PyReadonlyArray1<'py, f64>,
    b: PyReadonlyArray1<'py, f64>,
    radius: f64,
) -> PyResult<Bound<'py, PyArray1<bool>>> {
    let method = method(method_name)?;
    let (a, b) = (slice(&a, "a")?, slice(&b, "b")?);
    check_lengths(a, b)?;
    let mask: Vec<bool> = a.iter().zip(b).map(|(&a, &b)| method.admissible(a, b, radius)).collect();
    Ok(mask.into_pyarray(py))
}

// The time laws (module time_law): built and evaluated in the core; Python keeps their arrays.

fn timing(name: &str) -> PyResult<time_law::Timing> {
    time_law::Timing::parse(name).ok_or_else(|| {
        let names: Vec<&str> = time_law::Timing::ALL.iter().map(|t| t.name()).collect();
        PyValueError::new_err(format!("timing: must be one of {names:?}, not {name:?}"))
    })
}

fn invalid_law(e: time_law::InvalidLaw) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The law of the arrays Python holds: `coefficients` `(P, D)` of `tau^0 .. tau^(D-1)`, `D` at
/// most 6, or `None` for smooth steps.
fn law_of(
    knots: &PyReadonlyArray1<'_, f64>,
    values: &PyReadonlyArray1<'_, f64>,
    coefficients: Option<&PyReadonlyArray2<'_, f64>>,
) -> PyResult<time_law::TimeLaw> {
    let pieces = match coefficients {
        None => time_law::Pieces::SmoothSteps,
        Some(c) => {
            let width = c.shape()[1];
            if width == 0 || width > time_law::DEGREE + 1 {
                return Err(PyValueError::new_err(format!("coefficients: must have 1 to 6 columns, not {width}")));
            }
            let flat = slice_2d(c, "coefficients")?;
            time_law::Pieces::Polynomials(
                flat.chunks_exact(width).map(|r| std::array::from_fn(|k| r.get(k).copied().unwrap_or(0.0))).collect(),
            )
        }
    };
    time_law::TimeLaw::new(slice(knots, "knots")?.to_vec(), slice(values, "values")?.to_vec(), pieces).map_err(invalid_law)
}

fn slice_2d<'a>(array: &'a PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    array.as_slice().map_err(|_| PyValueError::new_err(format!("{name}: must be a contiguous float64 array")))
}

/// The law `timing` over pieces of `lengths` in `duration`: its knots, values and coefficients
/// `(P, 6)` (`None` for "smooth").
#[pyfunction]
#[pyo3(name = "time_law")]
#[allow(clippy::type_complexity, reason = "the law's three arrays")]
fn law<'py>(
    py: Python<'py>,
    timing_name: &str,
    lengths: PyReadonlyArray1<'py, f64>,
    duration: f64,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Option<Bound<'py, PyArray2<f64>>>)> {
    let timing = timing(timing_name)?;
    let lengths = slice(&lengths, "lengths")?;
    let law = guarded(py, || time_law::TimeLaw::of(timing, lengths, duration))?.map_err(invalid_law)?;
    let coefficients = match law.pieces {
        time_law::Pieces::Polynomials(c) => Some(matrix(py, c.into_iter())?),
        time_law::Pieces::SmoothSteps => None,
    };
    Ok((law.knots.into_pyarray(py), law.values.into_pyarray(py), coefficients))
}

/// `x` and `d^k x / dt^k`, `k = 1..4`, of a law at times `t` on pieces `piece`: `(5, N)`.
#[pyfunction]
#[pyo3(signature = (knots, values, coefficients, t, piece))]
fn time_law_derivatives<'py>(
    py: Python<'py>,
    knots: PyReadonlyArray1<'py, f64>,
    values: PyReadonlyArray1<'py, f64>,
    coefficients: Option<PyReadonlyArray2<'py, f64>>,
    t: PyReadonlyArray1<'py, f64>,
    piece: PyReadonlyArray1<'py, i64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let law = law_of(&knots, &values, coefficients.as_ref())?;
    let t = slice(&t, "t")?;
    let piece = piece_indices(&piece, law.len())?;
    if piece.len() != t.len() {
        return Err(PyValueError::new_err("t: must have the length of piece"));
    }
    let rows = guarded(py, || t.iter().zip(&piece).map(|(&t, &p)| law.derivatives(t, p)).collect::<Vec<_>>())?;
    orders(py, &rows)
}

/// Derivatives `(N, 5)` as the `(5, N)` array Python indexes by order.
fn orders<'py>(py: Python<'py>, rows: &[[f64; time_law::ORDERS]]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = (0..time_law::ORDERS).flat_map(|k| rows.iter().map(move |r| r[k])).collect();
    PyArray1::from_vec(py, flat).reshape([time_law::ORDERS, rows.len()])
}

/// When a non-decreasing law reaches each of `targets`.
#[pyfunction]
#[pyo3(signature = (knots, values, coefficients, targets))]
fn time_law_times<'py>(
    py: Python<'py>,
    knots: PyReadonlyArray1<'py, f64>,
    values: PyReadonlyArray1<'py, f64>,
    coefficients: Option<PyReadonlyArray2<'py, f64>>,
    targets: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let law = law_of(&knots, &values, coefficients.as_ref())?;
    let targets = slice(&targets, "targets")?;
    Ok(guarded(py, || targets.iter().map(|&v| law.time_of(v)).collect::<Vec<f64>>())?.into_pyarray(py))
}

/// The smooth step and its derivatives 1..4 at `tau`: `(5, N)`.
#[pyfunction]
fn smooth_step<'py>(py: Python<'py>, tau: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows: Vec<_> = slice(&tau, "tau")?.iter().map(|&x| time_law::smooth_step(x)).collect();
    orders(py, &rows)
}

fn add_time_laws(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("LAWS", time_law::Timing::ALL.iter().map(|t| t.name()).collect::<Vec<_>>())?;
    m.add_function(wrap_pyfunction!(law, m)?)?;
    m.add_function(wrap_pyfunction!(time_law_derivatives, m)?)?;
    m.add_function(wrap_pyfunction!(time_law_times, m)?)?;
    m.add_function(wrap_pyfunction!(smooth_step, m)?)?;
    Ok(())
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("InfeasibleTarget", m.py().get_type::<InfeasibleTarget>())?;
    m.add("SOLVE_STEPS", planner::SOLVE_STEPS)?;
    m.add("METHODS", Method::ALL.iter().map(|m| m.name()).collect::<Vec<_>>())?;
    let boxes = PyDict::new(m.py());
    for &method in Method::ALL {
        boxes.set_item(method.name(), method.map_box())?;
    }
    m.add("MAP_BOXES", boxes)?;
    m.add("CORNERED", Method::ALL.iter().filter(|m| m.corners()).map(|m| m.name()).collect::<Vec<_>>())?;
    m.add("MAX_RESIDUAL", planner::MAX_RESIDUAL)?;
    m.add("MAX_SEARCHED_N", planner::MAX_SEARCHED_N)?;
    m.add("MAX_N", planner::MAX_N)?;
    m.add_function(wrap_pyfunction!(set_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(get_num_threads, m)?)?;
    m.add_function(wrap_pyfunction!(check_memory, m)?)?;
    m.add_function(wrap_pyfunction!(simd, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(plan_many, m)?)?;
    m.add_function(wrap_pyfunction!(reachable, m)?)?;
    m.add_function(wrap_pyfunction!(reachable_mask, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(plan_between, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_between, m)?)?;
    m.add_function(wrap_pyfunction!(geodesic_states, m)?)?;
    m.add_function(wrap_pyfunction!(body_curve, m)?)?;
    m.add_function(wrap_pyfunction!(pieces, m)?)?;
    m.add_function(wrap_pyfunction!(polar_angles, m)?)?;
    m.add_function(wrap_pyfunction!(path_points, m)?)?;
    m.add_function(wrap_pyfunction!(fastest_plan, m)?)?;
    m.add_function(wrap_pyfunction!(fastest_line, m)?)?;
    m.add_function(wrap_pyfunction!(movement_steps, m)?)?;
    m.add_function(wrap_pyfunction!(admissible, m)?)?;
    m.add_function(wrap_pyfunction!(execute, m)?)?;
    m.add_function(wrap_pyfunction!(monte_carlo, m)?)?;
    m.add("PHI_RATE", execution::PHI_RATE)?;
    m.add("MAX_SPEED_GAIN", execution::MAX_SPEED_GAIN)?;
    m.add("MAX_RATE", execution::MAX_RATE)?;
    add_time_laws(m)?;
    add_dynamics(m)
}

// The hemisphere's dynamics (issue 20): the body, the statics, the forward and inverse dynamics,
// and the feedforward.

use crate::body::{Hemisphere, Parameters};
use crate::dynamics::{self as rolling, Load, Motion};
use crate::feedforward as inversion;
use rayon::prelude::*;

/// A body as Python passes it: radius, mass, load mass, load height, face radius, friction,
/// gravity, centre of mass and inertia (the last four `None` for the defaults).
type BodyArgs = (f64, f64, f64, f64, Option<f64>, Option<f64>, f64, Option<[f64; 3]>, Option<[[f64; 3]; 3]>);

fn hemisphere_of(args: BodyArgs) -> PyResult<Hemisphere> {
    let (radius, mass, load_mass, load_height, face_radius, friction, gravity, center_of_mass, inertia) = args;
    let p = Parameters { radius, mass, load_mass, load_height, face_radius, friction, gravity, center_of_mass, inertia };
    Hemisphere::new(&p).map_err(|e| PyValueError::new_err(e.to_string()))
}

fn rows<const N: usize>(array: &PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<Vec<[f64; N]>> {
    let shape = array.shape();
    if shape[1] != N {
        return Err(PyValueError::new_err(format!("{name}: must have {N} columns, not {}", shape[1])));
    }
    let flat = slice_2d(array, name)?;
    Ok(flat.chunks_exact(N).map(|r| std::array::from_fn(|k| r[k])).collect())
}

fn matrix<'py, const N: usize>(py: Python<'py>, rows: impl Iterator<Item = [f64; N]>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = rows.flat_map(|r| r.into_iter()).collect();
    let count = flat.len() / N;
    PyArray1::from_vec(py, flat).reshape([count, N])
}

fn same_rows(lengths: &[(usize, &str)]) -> PyResult<usize> {
    let first = lengths[0].0;
    match lengths.iter().find(|(n, _)| *n != first) {
        Some((n, name)) => Err(PyValueError::new_err(format!("{name}: must have {first} rows, not {n}"))),
        None => Ok(first),
    }
}

fn load_of(row: &[f64; 6]) -> Load {
    Load { position: [row[0], row[1]], velocity: [row[2], row[3]], acceleration: [row[4], row[5]] }
}

fn load_row(load: &Load) -> [f64; 6] {
    let (p, v, a) = (load.position, load.velocity, load.acceleration);
    [p[0], p[1], v[0], v[1], a[0], a[1]]
}

fn motions(radius: f64, states: &[[f64; 5]], velocity: &[[f64; 2]], acceleration: &[[f64; 2]]) -> Vec<Motion> {
    states
        .iter()
        .zip(velocity.iter().zip(acceleration))
        .map(|(s, (v, a))| Motion::of_plane_path(&contact_state((s[0], s[1], s[2], s[3], s[4])), *v, *a, radius))
        .collect()
}

fn reactions_dict<'py>(py: Python<'py>, out: &Bound<'py, PyDict>, reactions: &[rolling::Reaction]) -> PyResult<()> {
    out.set_item("force", matrix(py, reactions.iter().map(|r| [r.force.x, r.force.y, r.force.z]))?)?;
    out.set_item("torsion", reactions.iter().map(|r| r.torsion).collect::<Vec<_>>().into_pyarray(py))?;
    out.set_item("residual", matrix(py, reactions.iter().map(|r| r.residual))?)?;
    out.set_item("friction_ratio", reactions.iter().map(|r| r.friction_ratio()).collect::<Vec<_>>().into_pyarray(py))?;
    Ok(())
}

/// Checks a body; its resolved face radius, centre of mass and inertia, and its polar limit.
#[pyfunction]
fn hemisphere(py: Python<'_>, body: BodyArgs) -> PyResult<Bound<'_, PyDict>> {
    let b = hemisphere_of(body)?;
    let out = PyDict::new(py);
    out.set_item("face_radius", b.face_radius())?;
    out.set_item("center_of_mass", b.center_of_mass().as_slice().to_vec())?;
    let inertia: Vec<Vec<f64>> = (0..3).map(|i| (0..3).map(|j| b.inertia()[(i, j)]).collect()).collect();
    out.set_item("inertia", inertia)?;
    out.set_item("max_polar_angle", b.max_polar_angle())?;
    Ok(out)
}

/// The equilibrium loads `(N, 2)` of contact points `(u_o, v_o)`; NaN off the lower hemisphere.
#[pyfunction]
fn equilibrium_load<'py>(
    py: Python<'py>,
    body: BodyArgs,
    u_o: PyReadonlyArray1<'py, f64>,
    v_o: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let b = hemisphere_of(body)?;
    let (u, v) = (slice(&u_o, "u_o")?, slice(&v_o, "v_o")?);
    same_rows(&[(u.len(), "u_o"), (v.len(), "v_o")])?;
    let loads = guarded(py, || {
        u.iter()
            .zip(v)
            .map(|(&u, &v)| if u.cos() * v.cos() > 0.0 { b.equilibrium_load(u, v) } else { [f64::NAN; 2] })
            .collect::<Vec<_>>()
    })?;
    matrix(py, loads.into_iter())
}

/// The equilibrium load and its velocity and acceleration `(N, 6)` along a trajectory: its
/// contact states `(N, 5)`, plane velocities and accelerations `(N, 2)`.
#[pyfunction]
fn equilibrium_load_jets<'py>(
    py: Python<'py>,
    body: BodyArgs,
    states: PyReadonlyArray2<'py, f64>,
    velocity: PyReadonlyArray2<'py, f64>,
    acceleration: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let b = hemisphere_of(body)?;
    let (s, v, a) = (rows::<5>(&states, "states")?, rows::<2>(&velocity, "velocity")?, rows::<2>(&acceleration, "acceleration")?);
    same_rows(&[(s.len(), "states"), (v.len(), "velocity"), (a.len(), "acceleration")])?;
    let out = guarded(py, || {
        s.par_iter()
            .zip(v.par_iter().zip(&a))
            .map(|(s, (v, a))| {
                let jet = rolling::contact_jet(&contact_state((s[0], s[1], s[2], s[3], s[4])), *v, *a, b.radius());
                let [p, dp, ddp] = b.equilibrium_load_jet(&jet);
                [p[0], p[1], dp[0], dp[1], ddp[0], ddp[1]]
            })
            .collect::<Vec<_>>()
    })?;
    matrix(py, out.into_iter())
}

/// The inverse dynamics at instants: the contact force `(N, 3)`, torsional torque and moment
/// residual `(N, 2)` of a trajectory's motion with the loads `(N, 6)`.
#[pyfunction]
fn inverse_dynamics<'py>(
    py: Python<'py>,
    body: BodyArgs,
    states: PyReadonlyArray2<'py, f64>,
    velocity: PyReadonlyArray2<'py, f64>,
    acceleration: PyReadonlyArray2<'py, f64>,
    loads: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let b = hemisphere_of(body)?;
    let (s, v, a) = (rows::<5>(&states, "states")?, rows::<2>(&velocity, "velocity")?, rows::<2>(&acceleration, "acceleration")?);
    let l = rows::<6>(&loads, "loads")?;
    same_rows(&[(s.len(), "states"), (v.len(), "velocity"), (a.len(), "acceleration"), (l.len(), "loads")])?;
    let reactions = guarded(py, || {
        motions(b.radius(), &s, &v, &a)
            .iter()
            .zip(&l)
            .map(|(m, l)| rolling::inverse_dynamics(&b, m, &load_of(l)))
            .collect::<Vec<_>>()
    })?;
    let out = PyDict::new(py);
    reactions_dict(py, &out, &reactions)?;
    Ok(out)
}

/// Integrates the equations of motion by RK4 from `start` (at `angular_velocity`) at `t0`, step
/// `step`, with the loads `(2 K + 1, 6)` at the nodes and midpoints.
#[pyfunction]
fn roll_dynamics<'py>(
    py: Python<'py>,
    body: BodyArgs,
    start: State,
    angular_velocity: [f64; 2],
    t0: f64,
    step: f64,
    loads: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let b = hemisphere_of(body)?;
    let loads: Vec<Load> = rows::<6>(&loads, "loads")?.iter().map(load_of).collect();
    let start = rolling::Start { state: contact_state(start), angular_velocity };
    let sim = guarded(py, || rolling::roll_dynamics(&b, &start, t0, step, &loads))?;
    let out = PyDict::new(py);
    out.set_item("t", sim.t.into_pyarray(py))?;
    out.set_item("states", states_array(py, sim.states.into_iter())?)?;
    out.set_item("angular_velocity", matrix(py, sim.angular_velocity.into_iter())?)?;
    reactions_dict(py, &out, &sim.reactions)?;
    out.set_item("lift_off", sim.lift_off.into_pyarray(py))?;
    out.set_item("slip", sim.slip.into_pyarray(py))?;
    out.set_item("rim", sim.rim)?;
    out.set_item("rocking", sim.rocking)?;
    Ok(out)
}

/// The dynamic feedforward of a trajectory sampled at `t_i = i step` (contact states `(N, 5)`,
/// plane velocities and accelerations `(N, 2)`): the loads `(M, 6)` from `t0`, the reactions, and
/// `limit`/`time` where the body cannot execute it.
#[pyfunction]
fn feedforward<'py>(
    py: Python<'py>,
    body: BodyArgs,
    step: f64,
    states: PyReadonlyArray2<'py, f64>,
    velocity: PyReadonlyArray2<'py, f64>,
    acceleration: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let b = hemisphere_of(body)?;
    let (s, v, a) = (rows::<5>(&states, "states")?, rows::<2>(&velocity, "velocity")?, rows::<2>(&acceleration, "acceleration")?);
    same_rows(&[(s.len(), "states"), (v.len(), "velocity"), (a.len(), "acceleration")])?;
    let result = guarded(py, || inversion::feedforward(&b, step, &motions(b.radius(), &s, &v, &a)))?;
    let out = PyDict::new(py);
    let message = result.as_ref().err().map(ToString::to_string);
    match result {
        Ok(ff) => {
            out.set_item("t0", ff.t0)?;
            out.set_item("step", ff.step)?;
            out.set_item("loads", matrix(py, ff.loads.iter().map(load_row))?)?;
            reactions_dict(py, &out, &ff.reactions)?;
            out.set_item("tail", ff.tail)?;
            out.set_item("iterations", ff.iterations)?;
        }
        Err(inversion::FeedforwardError::Limit { limit, time }) => {
            out.set_item("limit", limit.name())?;
            out.set_item("time", time)?;
            out.set_item("message", message)?;
        }
        Err(inversion::FeedforwardError::NoConvergence { .. }) => {
            out.set_item("limit", "convergence")?;
            out.set_item("time", f64::NAN)?;
            out.set_item("message", message)?;
        }
        Err(inversion::FeedforwardError::TooLarge(e)) => return Err(too_large(e)),
        Err(e) => return Err(PyValueError::new_err(e.to_string())),
    }
    Ok(out)
}

/// The decay rate of the feedforward's tails at rest at `state`.
#[pyfunction]
fn tail_rate(body: BodyArgs, state: State) -> PyResult<f64> {
    let b = hemisphere_of(body)?;
    Ok(inversion::tail_rate(&b, &Motion::at_rest(rolling::orientation(&contact_state(state), b.radius()))))
}

fn add_dynamics(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("FEEDFORWARD_TAIL", inversion::TAIL)?;
    m.add_function(wrap_pyfunction!(hemisphere, m)?)?;
    m.add_function(wrap_pyfunction!(equilibrium_load, m)?)?;
    m.add_function(wrap_pyfunction!(equilibrium_load_jets, m)?)?;
    m.add_function(wrap_pyfunction!(inverse_dynamics, m)?)?;
    m.add_function(wrap_pyfunction!(roll_dynamics, m)?)?;
    m.add_function(wrap_pyfunction!(feedforward, m)?)?;
    m.add_function(wrap_pyfunction!(tail_rate, m)?)?;
    Ok(())
}
