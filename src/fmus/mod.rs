//! One adapter per FMU: its generated variable table <-> its model.
#![forbid(unsafe_code)]

pub mod plant;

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

/// Every FMU this library serves, chosen at `fmi2Instantiate` by GUID.
pub static REGISTRY: &[FmuKind] = &[FmuKind {
    model_name: generated::quadrotor_plant::MODEL_NAME,
    guid: generated::quadrotor_plant::GUID,
    description: generated::quadrotor_plant::DESCRIPTION,
    model_description_xml: generated::quadrotor_plant::MODEL_DESCRIPTION_XML,
    variables: &generated::quadrotor_plant::VARIABLES,
    doc_html: plant::DOC_HTML,
    new_instance: make::<plant::Plant>,
}];

/// Look a model up by its GUID.
pub fn by_guid(guid: &str) -> Option<&'static FmuKind> {
    REGISTRY.iter().find(|k| k.guid == guid)
}

/// Look a model up by its name.
pub fn by_name(name: &str) -> Option<&'static FmuKind> {
    REGISTRY.iter().find(|k| k.model_name == name)
}
