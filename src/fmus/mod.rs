//! One adapter per FMU: its generated variable table <-> its model, in plain functions (set
//! the model up from the parameters, compute the outputs, do a step; see
//! [`fmi2_slave::model::Model`]). Each variable's own range is its `min`/`max` in the XML,
//! which the runtime enforces; an adapter checks only the rules that relate several variables.
#![forbid(unsafe_code)]

pub mod control_options;

use fmi2_slave::model::ParamError;
use quadrotor::control::ControllerConfig;
use quadrotor::trajectory::{Trajectory, TrajectoryError, Waypoint};

/// The controller's rules that relate several parameters (docs/equations.md §5): the
/// projection bounds in order, and the start gains within them; with the options (§8.5) a
/// thrust range that is not empty. Shared by SmcBpController and QuadrotorClosedLoop, which
/// declare these parameters under the same names; `vr` holds their value references in the
/// model's table.
pub(crate) struct TuningVrs {
    pub thrust_min: u32,
    pub thrust_max: u32,
    pub c_min: u32,
    pub c_max: u32,
    pub eps_min: u32,
    pub eps_max: u32,
    pub c_z0: u32,
    pub c_psi0: u32,
    pub eps_z0: u32,
    pub eps_psi0: u32,
}

pub(crate) fn check_tuning(c: &ControllerConfig, vr: &TuningVrs) -> Result<(), ParamError> {
    let (s, t) = (&c.smc, &c.tuning);
    if t.c_min > t.c_max {
        return Err(ParamError::new(&[vr.c_min, vr.c_max], "c_min must not exceed c_max"));
    }
    if t.eps_min > t.eps_max {
        return Err(ParamError::new(&[vr.eps_min, vr.eps_max], "eps_min must not exceed eps_max"));
    }
    for (v, at) in [(s.c_z0, vr.c_z0), (s.c_psi0, vr.c_psi0)] {
        if v < t.c_min || v > t.c_max {
            return Err(ParamError::new(&[at, vr.c_min, vr.c_max], "c_z0 and c_psi0 must lie in [c_min, c_max]"));
        }
    }
    for (v, at) in [(s.eps_z0, vr.eps_z0), (s.eps_psi0, vr.eps_psi0)] {
        if v < t.eps_min || v > t.eps_max {
            return Err(ParamError::new(
                &[at, vr.eps_min, vr.eps_max],
                "eps_z0 and eps_psi0 must lie in [eps_min, eps_max]",
            ));
        }
    }
    Ok(())
}

/// The trajectory through the first `n` waypoints (`n` within its declared range 1..=10),
/// refused unless their times increase; `t_vrs` are the value references of `wp0_t`..`wp9_t`.
pub(crate) fn trajectory_of(
    waypoints: &[Waypoint],
    n: i32,
    n_vr: u32,
    t_vrs: &[u32; 10],
) -> Result<Trajectory, ParamError> {
    let used = waypoints.get(..usize::try_from(n).unwrap_or(0)).unwrap_or(waypoints);
    Trajectory::new(used).map_err(|e| match e {
        TrajectoryError::TimeOrder { index, .. } => {
            ParamError::new(&[t_vrs[index - 1], t_vrs[index]], "waypoint times must be strictly increasing")
        }
        // Not reached: the count and the values are within their declared ranges.
        other => ParamError::new(&[n_vr], other.to_string()),
    })
}

pub mod closed_loop;
pub mod controller;
pub mod plant;
pub mod plant_options;
pub mod trajectory;

/// Test-only model whose hooks panic on request (tests/robust_panic.rs).
#[cfg(feature = "test-models")]
pub mod panic_probe;

/// Test-only example model: a first-order lag (tests/example_model.rs).
#[cfg(feature = "test-models")]
pub mod first_order_lag;

use crate::generated;
use fmi2_slave::ffi::NewInstance;
use fmi2_slave::instance::Instance;

/// A model the library can instantiate: its identity and its packaged description.
pub struct FmuKind {
    pub model_name: &'static str,
    pub guid: &'static str,
    pub description: &'static str,
    pub model_description_xml: &'static str,
    pub variables: &'static [fmi2_slave::model::VarInfo],
    /// The equations and notes for documentation/index.html (HTML fragment).
    pub doc_html: &'static str,
    pub new_instance: NewInstance,
}

macro_rules! kind {
    ($gen:ident, $model:ty, $doc:expr) => {
        FmuKind {
            model_name: generated::$gen::MODEL_NAME,
            guid: generated::$gen::GUID,
            description: generated::$gen::DESCRIPTION,
            model_description_xml: generated::$gen::MODEL_DESCRIPTION_XML,
            variables: &generated::$gen::VARIABLES,
            doc_html: $doc,
            new_instance: |logger, logging_on| Box::new(Instance::<$model>::new(logger, logging_on)),
        }
    };
}

/// Every FMU this library serves, chosen at `fmi2Instantiate` by GUID.
pub static REGISTRY: &[FmuKind] = &[
    kind!(quadrotor_plant, plant::Plant, plant::DOC_HTML),
    kind!(smc_bp_controller, controller::SmcBpControllerFmu, controller::DOC_HTML),
    kind!(reference_trajectory, trajectory::ReferenceTrajectoryFmu, trajectory::DOC_HTML),
    kind!(quadrotor_closed_loop, closed_loop::ClosedLoop, closed_loop::DOC_HTML),
];

/// Test-only models (cargo feature `test-models`): instantiable by GUID, but not in
/// [`REGISTRY`], so never packaged, listed or looked up by name.
#[cfg(feature = "test-models")]
pub static TEST_MODELS: &[&FmuKind] =
    &[&panic_probe::KIND, &kind!(first_order_lag, first_order_lag::FirstOrderLag, first_order_lag::DOC_HTML)];

/// Look a model up by its GUID (with feature `test-models`, the test-only models too).
pub fn by_guid(guid: &str) -> Option<&'static FmuKind> {
    #[cfg(feature = "test-models")]
    {
        if let Some(k) = TEST_MODELS.iter().copied().find(|k| k.guid == guid) {
            return Some(k);
        }
    }
    REGISTRY.iter().find(|k| k.guid == guid)
}

/// Look a model up by its name.
pub fn by_name(name: &str) -> Option<&'static FmuKind> {
    REGISTRY.iter().find(|k| k.model_name == name)
}

/// The lookup `fmi2Instantiate` uses: the constructor of the model with this GUID.
pub fn lookup(guid: &str) -> Result<NewInstance, String> {
    match by_guid(guid) {
        Some(k) => Ok(k.new_instance),
        None => {
            let known: Vec<String> = REGISTRY.iter().map(|k| format!("{} {}", k.model_name, k.guid)).collect();
            Err(format!("unknown GUID {guid} (this library serves: {})", known.join(", ")))
        }
    }
}
