//! One adapter per FMU: its generated variable table <-> its model.
#![forbid(unsafe_code)]

pub mod closed_loop;
pub mod controller;
pub mod plant;
pub mod trajectory;

/// Test-only model whose hooks panic on request (tests/robust_panic.rs).
#[cfg(feature = "test-models")]
pub mod panic_probe;

use crate::instance::{Component, Instance, Logger};
use crate::model::generated;

/// A model the library can instantiate: its identity and its packaged description.
pub struct FmuKind {
    pub model_name: &'static str,
    pub guid: &'static str,
    pub description: &'static str,
    pub model_description_xml: &'static str,
    pub variables: &'static [crate::model::VarInfo],
    /// The equations and notes for documentation/index.html (HTML fragment).
    pub doc_html: &'static str,
    pub new_instance: fn(Logger, bool) -> Box<dyn Component>,
}

fn make<M: crate::model::Model>(logger: Logger, logging_on: bool) -> Box<dyn Component> {
    Box::new(Instance::<M>::new(logger, logging_on))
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
            new_instance: make::<$model>,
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
pub static TEST_MODELS: &[&FmuKind] = &[&panic_probe::KIND];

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
