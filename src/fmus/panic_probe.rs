//! PanicProbe: a test-only model (cargo feature `test-models`, never in the default build) whose
//! hooks panic on request, to prove that the C boundary turns every panic into fmi2Fatal.
//!
//! It has no modelDescription XML (one of its hooks is in the variable store, which generated
//! tables do not have): its variable table is written out here. It is registered only in
//! [`super::TEST_MODELS`], which `fmi2Instantiate` consults by GUID but the packager and the
//! default registry never see.
//!
//! Variables: input `u`, calculated output `y = 2u + x`, state output `x` (x += u·h per step) and
//! the tunable Integer parameter `panic_in`, which selects the hook that panics (see [`hook`]).
#![forbid(unsafe_code)]

use super::FmuKind;
use fmi2_slave::model::{
    access_table, Access, Causality, HostSet, Initial, Model, ParamError, Start, VarInfo, VarStore, VarType,
    Variability,
};

pub const MODEL_NAME: &str = "PanicProbe";
pub const GUID: &str = "{7e57a11c-0000-4000-8000-70616e696321}";

/// Value references.
#[allow(non_upper_case_globals)]
pub mod vr {
    pub const u: u32 = 0;
    pub const y: u32 = 1;
    pub const x: u32 = 2;
    pub const panic_in: u32 = 3;
}

/// Values of `panic_in`: which hook panics.
pub mod hook {
    pub const NONE: i32 = 0;
    /// `Model::configure` (fmi2EnterInitializationMode, or the set of `panic_in` itself while
    /// stepping, which re-configures at once).
    pub const CONFIGURE: i32 = 1;
    /// `Model::compute_outputs` (fmi2GetReal of `y`).
    pub const COMPUTE_OUTPUTS: i32 = 2;
    /// `Model::do_step` (fmi2DoStep), with a `&str` payload.
    pub const DO_STEP: i32 = 3;
    /// `Model::save` (fmi2GetFMUstate, and the runtime's backup and finiteness check around a
    /// step).
    pub const SAVE: i32 = 4;
    /// `Model::load` (fmi2SetFMUstate / fmi2DeSerializeFMUstate of a configured state, and
    /// the set of `panic_in` while stepping: the default `Model::reconfigure` loads).
    pub const LOAD: i32 = 5;
    /// `VarStore::set_integer`: setting `panic_in = 6` panics in that very fmi2SetInteger.
    pub const SET_INTEGER: i32 = 6;
    /// `Model::do_step` with a non-string payload (`panic_any(42)`).
    pub const DO_STEP_ANY_PAYLOAD: i32 = 7;
}

const MD_XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- PanicProbe: test-only model of the test-models feature; never packaged. -->
<fmiModelDescription fmiVersion="2.0" modelName="PanicProbe" guid="{7e57a11c-0000-4000-8000-70616e696321}"/>
"#;

const VARIABLES_TABLE: [VarInfo; 4] = [
    VarInfo {
        name: "u",
        vr: vr::u,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        initial: Initial::None,
        start: Start::Real(0.0),
        min: f64::NEG_INFINITY,
        max: f64::INFINITY,
        unit: "",
        description: "Input",
        enum_items: &[],
        depends_on_inputs: false,
        real_slot: 2,
    },
    VarInfo {
        name: "y",
        vr: vr::y,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Initial::Calculated,
        start: Start::None,
        min: f64::NEG_INFINITY,
        max: f64::INFINITY,
        unit: "",
        description: "y = 2u + x, computed when read",
        enum_items: &[],
        depends_on_inputs: true,
        real_slot: 0,
    },
    VarInfo {
        name: "x",
        vr: vr::x,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Initial::Exact,
        start: Start::Real(0.0),
        min: f64::NEG_INFINITY,
        max: f64::INFINITY,
        unit: "",
        description: "State, x += u h per step",
        enum_items: &[],
        depends_on_inputs: false,
        real_slot: 1,
    },
    VarInfo {
        name: "panic_in",
        vr: vr::panic_in,
        ty: VarType::Integer,
        causality: Causality::Parameter,
        variability: Variability::Tunable,
        initial: Initial::Exact,
        start: Start::Integer(hook::NONE),
        min: 0.0,
        max: 7.0,
        unit: "",
        description: "Which hook panics (0 none, see panic_probe::hook)",
        enum_items: &[],
        depends_on_inputs: false,
        real_slot: u16::MAX,
    },
];

pub static VARIABLES: [VarInfo; 4] = VARIABLES_TABLE;
static ACCESS: [Access; 4] = access_table(&VARIABLES_TABLE);

/// Slots in [`Vars::r`]: the computed outputs first (as generated models order them).
const Y: usize = 0;
const X: usize = 1;
const U: usize = 2;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vars {
    /// y, x, u
    pub r: [f64; 3],
    pub panic_in: i32,
    /// What the host set (the runtime keeps it, as in generated models).
    pub set_by_host: HostSet,
}

impl VarStore for Vars {
    const MODEL_NAME: &'static str = MODEL_NAME;
    const GUID: &'static str = GUID;
    const LOG_CATEGORIES: &'static [&'static str] = &["logStatusError", "logStatusWarning", "logAll"];
    fn variables() -> &'static [VarInfo] {
        &VARIABLES
    }
    const N_COMPUTED_REALS: usize = 2;
    fn access() -> &'static [Access] {
        &ACCESS
    }
    fn reals(&self) -> &[f64] {
        &self.r
    }
    fn reals_mut(&mut self) -> &mut [f64] {
        &mut self.r
    }
    // Small enough to back up whole.
    type Computed = Vars;
    fn computed(&self) -> Vars {
        *self
    }
    fn restore_computed(&mut self, c: &Vars) {
        *self = *c;
    }
    fn get_integer(&self, vr: u32) -> Option<i32> {
        (vr == vr::panic_in).then_some(self.panic_in)
    }
    fn set_by_host(&self) -> &HostSet {
        &self.set_by_host
    }
    fn set_by_host_mut(&mut self) -> &mut HostSet {
        &mut self.set_by_host
    }
    fn set_integer(&mut self, vr: u32, value: i32) -> bool {
        if vr == vr::panic_in && value == hook::SET_INTEGER {
            panic!("PanicProbe: panic in set_integer (panic_in = {value})");
        }
        if vr == vr::panic_in {
            self.panic_in = value;
        }
        vr == vr::panic_in
    }
    fn get_boolean(&self, _vr: u32) -> Option<bool> {
        None
    }
    fn set_boolean(&mut self, _vr: u32, _value: bool) -> bool {
        false
    }
}

/// The configured probe: which hook panics, and a step counter (its internal state).
#[derive(Clone, Debug)]
pub struct PanicProbe {
    code: i32,
    steps: f64,
}

impl Model for PanicProbe {
    type Vars = Vars;

    fn configure(v: &Vars) -> Result<Self, ParamError> {
        if v.panic_in == hook::CONFIGURE {
            panic!("PanicProbe: panic in configure (panic_in = {})", v.panic_in);
        }
        Ok(PanicProbe { code: v.panic_in, steps: 0.0 })
    }

    fn compute_outputs(&self, v: &mut Vars, _time_s: f64) -> Result<(), String> {
        if self.code == hook::COMPUTE_OUTPUTS {
            panic!("PanicProbe: panic in compute_outputs");
        }
        v.r[Y] = 2.0 * v.r[U] + v.r[X];
        Ok(())
    }

    fn do_step(&mut self, v: &mut Vars, t_s: f64, h_s: f64) -> Result<(), String> {
        match self.code {
            hook::DO_STEP => panic!("PanicProbe: panic in do_step at t = {t_s} s"),
            hook::DO_STEP_ANY_PAYLOAD => std::panic::panic_any(42_i32),
            _ => {}
        }
        v.r[X] += v.r[U] * h_s;
        self.steps += 1.0;
        Ok(())
    }

    const N_INTERNAL: usize = 1;

    fn save(&self, out: &mut Vec<f64>) {
        if self.code == hook::SAVE {
            panic!("PanicProbe: panic in save");
        }
        out.push(self.steps);
    }

    fn load(&mut self, values: &[f64]) -> Result<(), String> {
        if self.code == hook::LOAD {
            panic!("PanicProbe: panic in load");
        }
        self.steps = values[0];
        Ok(())
    }
}

/// The registry entry (in [`super::TEST_MODELS`] only).
pub static KIND: FmuKind = FmuKind {
    model_name: MODEL_NAME,
    guid: GUID,
    description: "Test-only model whose hooks panic on request (feature test-models)",
    model_description_xml: MD_XML,
    variables: &VARIABLES,
    doc_html: "",
    new_instance: |logger, logging_on| Box::new(fmi2_slave::instance::Instance::<PanicProbe>::new(logger, logging_on)),
};
