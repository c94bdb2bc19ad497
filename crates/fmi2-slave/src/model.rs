//! The small interface between the generic FMI layer and a model.
//!
//! A model is plain Rust: it sees its generated `Vars` struct (one field per declared variable)
//! and never a C type, and implements [`Model`]: configure, compute outputs, do step, save, load.
//! The FMI layer ([`crate::instance`]) does everything else: the state machine, value-reference
//! lookup, type/causality/finiteness checks, each variable's declared range, time keeping, FMU
//! state, and the backup that keeps every call atomic. A model refuses parameters that break a
//! rule between several of them with one [`ParamError`].
#![forbid(unsafe_code)]

/// FMI 2.0 base type of a variable as seen through the C API (Enumeration is `Integer`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
    /// No `initial` attribute (inputs).
    None,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    None,
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// One declared variable (generated from the modelDescription by build.rs).
#[derive(Debug)]
pub struct VarInfo {
    pub name: &'static str,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Initial,
    pub start: Start,
    /// Declared range (for an Enumeration: the smallest and largest item value).
    pub min: f64,
    pub max: f64,
    pub unit: &'static str,
    pub description: &'static str,
    /// Enumeration items (name, value); empty for other types.
    pub enum_items: &'static [(&'static str, i32)],
    /// True for an output that depends on inputs (direct feedthrough).
    pub depends_on_inputs: bool,
    /// For a Real: its index in [`VarStore::reals`] (computed variables first); `u16::MAX`
    /// for the other types.
    pub real_slot: u16,
}

impl VarInfo {
    /// FMI 2.0 §2.2.7: may `fmi2SetXXX` be called on this variable before initialization
    /// (state Instantiated)?
    pub const fn settable_instantiated(&self) -> bool {
        !matches!(self.variability, Variability::Constant)
            && (matches!(self.initial, Initial::Exact | Initial::Approx) || matches!(self.causality, Causality::Input))
    }
    /// ... in Initialization Mode?
    pub const fn settable_initialization(&self) -> bool {
        !matches!(self.variability, Variability::Constant)
            && (matches!(self.initial, Initial::Exact) || matches!(self.causality, Causality::Input))
    }
    /// ... during stepping (StepComplete)?
    pub const fn settable_step(&self) -> bool {
        matches!(self.causality, Causality::Input)
            || (matches!(self.causality, Causality::Parameter) && matches!(self.variability, Variability::Tunable))
    }
    /// The declared range as a rule ([`range_rule`]), for messages.
    pub fn range_rule(&self) -> String {
        range_rule(self.min, self.max)
    }
    /// True when `v` lies within the declared range.
    pub fn in_range(&self, v: f64) -> bool {
        v >= self.min && v <= self.max
    }
    /// Written by the model (compute_outputs, do_step), never by fmi2SetXXX: outputs, locals
    /// and calculated parameters.
    pub const fn computed(&self) -> bool {
        matches!(self.causality, Causality::Output | Causality::Local | Causality::CalculatedParameter)
    }
}

/// What get and set need of one variable, packed (derived from its [`VarInfo`] by
/// [`Access::of`] at compile time, so the two cannot disagree).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Access {
    pub min: f64,
    pub max: f64,
    pub flags: u16,
    /// [`VarInfo::real_slot`].
    pub slot: u16,
    /// For a Real: how many variables from this one on have the next value references, the
    /// next slots and the same flags (at least 1). A get or set of such references, as hosts
    /// pass them, moves a run of them as one slice ([`access_table`] derives it).
    pub run: u16,
}

impl Access {
    pub const REAL: u16 = 1 << 0;
    pub const INTEGER: u16 = 1 << 1;
    pub const BOOLEAN: u16 = 1 << 2;
    pub const SET_INSTANTIATED: u16 = 1 << 3;
    pub const SET_INITIALIZATION: u16 = 1 << 4;
    pub const SET_STEP: u16 = 1 << 5;
    pub const PARAMETER: u16 = 1 << 6;
    /// `initial = calculated`: reading it needs the outputs computed.
    pub const CALCULATED: u16 = 1 << 7;
    /// A declared range narrower than all finite values: `fmi2SetReal` compares against it.
    pub const BOUNDED: u16 = 1 << 8;

    pub const fn of(i: &VarInfo) -> Access {
        let mut flags = match i.ty {
            VarType::Real => Access::REAL,
            VarType::Integer => Access::INTEGER,
            VarType::Boolean => Access::BOOLEAN,
        };
        if i.settable_instantiated() {
            flags |= Access::SET_INSTANTIATED;
        }
        if i.settable_initialization() {
            flags |= Access::SET_INITIALIZATION;
        }
        if i.settable_step() {
            flags |= Access::SET_STEP;
        }
        if matches!(i.causality, Causality::Parameter) {
            flags |= Access::PARAMETER;
        }
        if matches!(i.initial, Initial::Calculated) {
            flags |= Access::CALCULATED;
        }
        if i.min > f64::MIN || i.max < f64::MAX {
            flags |= Access::BOUNDED;
        }
        Access { min: i.min, max: i.max, flags, slot: i.real_slot, run: 1 }
    }
}

/// The [`Access`] table of a variable table, indexed by value reference (a `const fn`:
/// generated tables are computed by the compiler from the same `VarInfo` values the layer
/// reads).
pub const fn access_table<const N: usize>(vars: &[VarInfo; N]) -> [Access; N] {
    let mut out = [Access { min: 0.0, max: 0.0, flags: 0, slot: u16::MAX, run: 1 }; N];
    let mut i = 0;
    while i < N {
        out[i] = Access::of(&vars[i]);
        i += 1;
    }
    // The runs, from the end (value references are the indices 0..N-1).
    let mut i = N;
    while i > 1 {
        i -= 1;
        let (a, b) = (out[i - 1], out[i]);
        if a.flags & Access::REAL != 0
            && a.flags == b.flags
            && b.slot as usize == a.slot as usize + 1
            && b.run < u16::MAX
        {
            out[i - 1].run = b.run + 1;
        }
    }
    out
}

/// Generated per model: typed access to the variable values by value reference.
pub trait VarStore: Clone + Default + Send + std::fmt::Debug + 'static {
    const MODEL_NAME: &'static str;
    const GUID: &'static str;
    const LOG_CATEGORIES: &'static [&'static str];
    /// Number of computed Real variables: `reals()[..N_COMPUTED_REALS]`.
    const N_COMPUTED_REALS: usize;
    fn variables() -> &'static [VarInfo];
    /// Every Real variable's value, at its [`VarInfo::real_slot`].
    fn reals(&self) -> &[f64];
    fn reals_mut(&mut self) -> &mut [f64];
    #[inline(always)]
    fn get_real(&self, vr: u32) -> Option<f64> {
        let slot = Self::access().get(vr as usize)?.slot as usize;
        self.reals().get(slot).copied()
    }
    #[inline(always)]
    fn set_real(&mut self, vr: u32, value: f64) -> bool {
        let Some(a) = Self::access().get(vr as usize) else {
            return false;
        };
        match self.reals_mut().get_mut(a.slot as usize) {
            Some(r) => {
                *r = value;
                true
            }
            None => false,
        }
    }
    fn get_integer(&self, vr: u32) -> Option<i32>;
    /// The variables the host set since instantiation or the last reset ([`HostSet`]).
    fn set_by_host(&self) -> &HostSet;
    fn set_by_host_mut(&mut self) -> &mut HostSet;
    fn set_integer(&mut self, vr: u32, value: i32) -> bool;
    fn get_boolean(&self, vr: u32) -> Option<bool>;
    fn set_boolean(&mut self, vr: u32, value: bool) -> bool;

    /// [`Access::of`] each variable, indexed by value reference.
    fn access() -> &'static [Access];

    /// The variables the model writes ([`VarInfo::computed`]), as a copyable snapshot: what a
    /// step or an output computation can change, so what the layer backs up to undo one.
    type Computed: Copy + std::fmt::Debug;
    fn computed(&self) -> Self::Computed;
    fn restore_computed(&mut self, c: &Self::Computed);

    /// The declaration of value reference `vr` (references are 0..N-1, checked by build.rs).
    #[inline]
    fn info(vr: u32) -> Option<&'static VarInfo> {
        Self::variables().get(vr as usize)
    }

    /// True when every Real variable is finite.
    #[inline]
    fn reals_finite(&self) -> bool {
        all_finite(self.reals())
    }

    /// True when every computed Real variable is finite. The others are finite already:
    /// fmi2SetReal and FMU-state restore refuse anything else, and models never write them
    /// (tests/model_writes.rs).
    #[inline]
    fn computed_reals_finite(&self) -> bool {
        all_finite(&self.reals()[..Self::N_COMPUTED_REALS])
    }
}

/// Which variables the host set (fmi2SetReal, fmi2SetInteger, fmi2SetBoolean, accepted)
/// since instantiation or the last reset, by value reference. The runtime keeps it in every
/// `Vars` (the field `set_by_host`) and saves it with the FMU state; a model reads it where a
/// parameter's default depends on another parameter (an explicitly set value wins over a
/// profile's, docs/equations.md §8.10) or to tell an input the host never set.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HostSet {
    words: [u64; HostSet::WORDS],
}

impl HostSet {
    const WORDS: usize = 8;
    /// Most value references a model may declare (checked in the generated code).
    pub const CAPACITY: usize = 64 * HostSet::WORDS;

    /// True when the host set `vr`.
    #[inline]
    pub fn contains(&self, vr: u32) -> bool {
        let i = vr as usize;
        self.words.get(i / 64).is_some_and(|w| w & (1 << (i % 64)) != 0)
    }

    /// Record that the host set `vr` (a reference beyond [`HostSet::CAPACITY`] is ignored).
    #[inline]
    pub fn insert(&mut self, vr: u32) {
        let i = vr as usize;
        if let Some(w) = self.words.get_mut(i / 64) {
            *w |= 1 << (i % 64);
        }
    }

    /// The first `n` bits as ceil(n/8) bytes, little endian (the FMU-state format).
    pub fn to_bytes(&self, n: usize, out: &mut Vec<u8>) {
        for b in 0..n.div_ceil(8) {
            out.push((self.words[b / 8] >> (8 * (b % 8))) as u8);
        }
    }

    /// Inverse of [`HostSet::to_bytes`]; bits at or beyond `n` must be clear.
    pub fn from_bytes(n: usize, bytes: &[u8]) -> Result<HostSet, String> {
        if n > HostSet::CAPACITY || bytes.len() != n.div_ceil(8) {
            return Err(format!("host-set bits: {} bytes for {n} variables", bytes.len()));
        }
        let mut s = HostSet::default();
        for (b, &byte) in bytes.iter().enumerate() {
            s.words[b / 8] |= u64::from(byte) << (8 * (b % 8));
        }
        for vr in n..n.div_ceil(8) * 8 {
            if s.contains(vr as u32) {
                return Err(format!("host-set bit {vr} is set, but only {n} variables are declared"));
            }
        }
        Ok(s)
    }
}

/// True when every value is finite, without a branch per value in the common case: a sum of
/// values that includes ±inf or NaN is not finite (inf + -inf and anything + NaN are NaN), so a
/// finite sum proves every value finite. A non-finite sum (a non-finite value, or finite values
/// so large that the sum overflows) is settled value by value. Four independent partial sums,
/// for instruction-level parallelism.
#[inline]
pub fn all_finite(values: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    let chunks = values.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for j in 0..4 {
            acc[j] += c[j];
        }
    }
    for (j, v) in rest.iter().enumerate() {
        acc[j] += v;
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3])).is_finite() || all_finite_each(values)
}

#[cold]
#[inline(never)]
fn all_finite_each(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// Why a model refuses its parameters: a rule that relates several variables (each variable's
/// own range is its declared `min`/`max`, which the runtime checks when it is set). The runtime
/// turns it into the log message, naming every variable with its value.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The variables the rule relates, by value reference (the generated `vr::` constants).
    pub vrs: Vec<u32>,
    /// The rule they break, e.g. "c_min must not exceed c_max".
    pub rule: String,
}

impl ParamError {
    pub fn new(vrs: &[u32], rule: impl Into<String>) -> ParamError {
        ParamError { vrs: vrs.to_vec(), rule: rule.into() }
    }

    /// `"variable(s) <name> = <value>[, ...] rejected: <rule>"`, with the values from `vars`.
    pub fn describe<V: VarStore>(&self, vars: &V) -> String {
        let named: Vec<String> = self.vrs.iter().map(|&vr| name_and_value(vars, vr)).collect();
        let list = match named.split_last() {
            None => String::new(),
            Some((last, [])) => format!("variable {last}"),
            Some((last, rest)) => format!("variables {} and {last}", rest.join(", ")),
        };
        format!("{list} rejected: {}", self.rule)
    }
}

/// "<name> = <value>" of value reference `vr` in `vars`.
fn name_and_value<V: VarStore>(vars: &V, vr: u32) -> String {
    match V::info(vr) {
        None => format!("#{vr}"),
        Some(info) => match info.ty {
            VarType::Real => format!("{} = {}", info.name, vars.get_real(vr).unwrap_or(f64::NAN)),
            VarType::Integer => format!("{} = {}", info.name, vars.get_integer(vr).unwrap_or(0)),
            VarType::Boolean => format!("{} = {}", info.name, vars.get_boolean(vr).unwrap_or(false)),
        },
    }
}

/// The declared range of a variable as a rule, e.g. "it must be >= 1", "it must be in [0, 1)".
///
/// FMI's `min` and `max` are inclusive. A strict bound is declared as the next double after
/// the limit (`min="5e-324"` for "> 0", `max="0.9999999999999999"` for "< 1"); it is shown as
/// the limit it stands for: a bound whose neighbour outside the range has a shorter decimal form
/// is shown as that neighbour, exclusive.
pub fn range_rule(min: f64, max: f64) -> String {
    let lower = (min > f64::MIN).then(|| match exclusive(min, min.next_down()) {
        Some(limit) => ('(', "> ", limit),
        None => ('[', ">= ", min),
    });
    let upper = (max < f64::MAX).then(|| match exclusive(max, max.next_up()) {
        Some(limit) => (')', "< ", limit),
        None => (']', "<= ", max),
    });
    match (lower, upper) {
        (Some((open, _, lo)), Some((close, _, hi))) => format!("it must be in {open}{lo}, {hi}{close}"),
        (Some((_, op, lo)), None) => format!("it must be {op}{lo}"),
        (None, Some((_, op, hi))) => format!("it must be {op}{hi}"),
        (None, None) => "it must be finite".into(),
    }
}

/// `neighbour` when it reads as the intended limit of the inclusive `bound`.
fn exclusive(bound: f64, neighbour: f64) -> Option<f64> {
    (neighbour.is_finite() && format!("{neighbour}").len() < format!("{bound}").len()).then_some(neighbour)
}

/// A model driven by the generic FMI layer, in the spirit of the Reference FMUs' `model.c`:
/// configure from the parameters, compute the outputs, do a step, save and load the internal
/// state. The runtime does everything else: the FMI state machine, every per-variable check
/// (type, causality, finiteness, the declared `min`/`max`), the clock, and FMU states.
///
/// Two small extras: the runtime records which variables the host set ([`HostSet`], in every
/// `Vars`), and a model may report a condition once with `fmi2Warning` ([`Model::warning`]).
///
/// The runtime also keeps each call atomic: it backs up the computed variables and the model
/// before [`Model::compute_outputs`] and [`Model::do_step`], checks that every computed value
/// is finite afterwards, and restores the backup when a call fails. A model just returns
/// `Err`, whatever it wrote before.
pub trait Model: Clone + Send + std::fmt::Debug + 'static {
    type Vars: VarStore;

    /// Build the model from the parameter values. Every variable is already within its
    /// declared range; refuse here what relates several of them (one typed validation per
    /// model, keyed by the generated value references). Called when entering and leaving
    /// Initialization Mode and whenever a parameter changed since.
    fn configure(vars: &Self::Vars) -> Result<Self, ParamError>;

    /// The model that continues from `self` with the parameter values `vars`: called when a
    /// `tunable` parameter is set during stepping (state StepComplete), before the set is
    /// accepted. Refuse what `configure` refuses (the set is then refused and nothing changes);
    /// otherwise keep the internal state (a tuner's adapted gains, a step count...), so that
    /// the new values act from the current communication point on without a restart.
    ///
    /// The default configures afresh from `vars` and loads what [`Model::save`] writes of
    /// `self`. A model whose internal state must fit the parameters (e.g. lie within bounds that
    /// are tunable) overrides it to bring the state into line instead of failing `load`.
    fn reconfigure(&self, vars: &Self::Vars) -> Result<Self, ParamError> {
        let mut m = Self::configure(vars)?;
        let mut internal = Vec::with_capacity(Self::N_INTERNAL);
        self.save(&mut internal);
        // No variable to name: the runtime names the ones being set.
        m.load(&internal).map_err(|e| ParamError::new(&[], format!("the model's state does not fit them: {e}")))?;
        Ok(m)
    }

    /// Compute the calculated outputs from the current inputs, time and internal state. Called
    /// before such an output is read, and before a step when the outputs are not current.
    fn compute_outputs(&self, _vars: &mut Self::Vars, _time_s: f64) -> Result<(), String> {
        Ok(())
    }

    /// Calculated Real outputs that hosts seldom read, as one range of value references (e.g.
    /// `Some(vr::tau_x..=vr::mixer_saturated)`); none by default. [`Model::compute_outputs`] leaves
    /// them alone: the runtime calls [`Model::compute_on_demand`] when a get asks for one of
    /// them, after the other calculated outputs are current.
    const ON_DEMAND: Option<std::ops::RangeInclusive<u32>> = None;

    /// Compute the [`Model::ON_DEMAND`] outputs at `time_s`; the other calculated outputs in
    /// `vars` are current.
    fn compute_on_demand(&self, _vars: &mut Self::Vars, _time_s: f64) -> Result<(), String> {
        Ok(())
    }

    /// Advance from `t_s` to `t_s + h_s`. The calculated outputs in `vars` are those at `t_s`
    /// for the current inputs (the runtime computes them first when they are not current).
    fn do_step(&mut self, vars: &mut Self::Vars, t_s: f64, h_s: f64) -> Result<(), String>;

    /// The most internal `f64` values [`Model::save`] writes.
    const N_INTERNAL: usize = 0;
    /// Internal state beyond the variables (for FMU state and the runtime's backup of a step),
    /// at most `N_INTERNAL` values; how many may depend on the parameters (e.g. a delay line).
    fn save(&self, _out: &mut Vec<f64>) {}
    /// Restore what [`Model::save`] wrote (called on a model freshly built by `configure`).
    fn load(&mut self, _values: &[f64]) -> Result<(), String> {
        Ok(())
    }

    /// A condition worth an `fmi2Warning` in the current variables, if any, that is not yet in
    /// `warned`: its number (0..=63) and the log line (naming the variable and its value). The
    /// runtime asks after every successful output computation and step, logs the line under
    /// `logStatusWarning`, returns `fmi2Warning` from that call and adds the number to
    /// `warned`, so each condition is reported once per instance (a reset clears `warned`; an
    /// FMU state does not hold it). A warning changes no value. None by default.
    fn warning(&self, _vars: &Self::Vars, _warned: u64) -> Option<(u32, String)> {
        None
    }
}
