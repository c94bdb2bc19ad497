//! The map file of `quadrotor-fmu fly` and `quadrotor-fmu ssp`: how a plant FMU someone else
//! wrote is connected to our trajectory and controller (docs/own-plant.md).
//!
//! ```toml
//! # to = scale·from + offset (SSP's LinearTransformation); scale 1 and offset 0 by default
//! [inputs]
//! controller.x     = "plant.x"                                  # same as { from = "plant.x" }
//! controller.z     = { from = "plant.z", scale = -1.0 }
//! controller.x_d_dddot = "default"                              # left at its start value
//! plant.w1         = "controller.w1"
//!
//! # every output of the first FMU that is an input of the second and not in [inputs]
//! by_name = ["trajectory -> controller"]
//!
//! [parameters]
//! controller.g = 9.80665
//! plant.mass   = 1.3
//! controller.frame = "ned"                                      # an Enumeration by item name
//!
//! [trajectory]
//! waypoints = [[0, 0, 0, 0, 0], [10, 0.3, 0.6, 0.6, 0.5]]      # t, x, y, z, psi
//! ```
//!
//! The three instances are `trajectory` (ReferenceTrajectory), `controller` (SmcBpController)
//! and `plant` (the FMU of `--plant`). [`Map::parse`] checks the file's shape; [`Map::resolve`]
//! checks every name against the FMUs' modelDescriptions, with "did you mean" suggestions, and
//! gives the connections and parameter values ([`System`]) that `fly` and `ssp` then use.
#![forbid(unsafe_code)]

use std::collections::BTreeMap;
use std::path::Path;

use quadrotor::trajectory::Waypoint;
use quadrotor_fmu_host::{edit_distance, Causality, Fmu, Link, VarType, Variable};
use serde::Deserialize;

/// The instance names, in the order of the system.
pub const INSTANCES: [&str; 3] = ["trajectory", "controller", "plant"];

/// The controller's measured-state inputs of each `rate_input` choice.
const EULER_RATE_INPUTS: [&str; 3] = ["phi_dot", "theta_dot", "psi_dot"];
const BODY_RATE_INPUTS: [&str; 3] = ["p", "q", "r"];

/// A map file as written.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Map {
    /// A free text, for the reader.
    #[serde(default)]
    pub description: Option<String>,
    /// instance -> input -> where it comes from.
    #[serde(default)]
    pub inputs: BTreeMap<String, BTreeMap<String, Source>>,
    /// "A -> B": connect same-named outputs of A to inputs of B.
    #[serde(default)]
    pub by_name: Vec<String>,
    /// instance -> parameter -> value.
    #[serde(default)]
    pub parameters: BTreeMap<String, BTreeMap<String, toml::Value>>,
    #[serde(default)]
    pub trajectory: Option<TrajectorySection>,
}

/// Where an input comes from.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum Source {
    /// `"instance.output"`, or `"default"`.
    Name(String),
    /// A constant value, set before initialization and held.
    Constant(f64),
    /// `{ from = "instance.output", scale = .., offset = .. }`.
    Linear(LinearSource),
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearSource {
    pub from: String,
    #[serde(default = "one")]
    pub scale: f64,
    #[serde(default)]
    pub offset: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySection {
    /// (t, x, y, z, psi) rows; the first is the start.
    pub waypoints: Vec<[f64; 5]>,
}

/// A parameter value, typed by the variable it sets.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    /// The integer of the item and its name.
    Enumeration(i32, String),
    Boolean(bool),
}

/// One parameter setting of a resolved system.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    pub instance: String,
    pub name: String,
    pub value: Value,
    /// The unit in the modelDescription, if any.
    pub unit: Option<String>,
}

/// One connection of a resolved system.
#[derive(Clone, Debug, PartialEq)]
pub struct Connection {
    pub from: String,
    pub to: String,
    pub link: Link,
}

/// The map resolved against the three FMUs: everything `fly` and `ssp` need.
#[derive(Clone, Debug, Default)]
pub struct System {
    /// In the order: trajectory -> controller, plant -> controller, controller -> plant, then any
    /// other pair; within a pair, by input name.
    pub connections: Vec<Connection>,
    /// Inputs held at a constant (instance, input, value).
    pub constants: Vec<(String, String, f64)>,
    /// Inputs the map leaves at their start value (instance, input).
    pub defaults: Vec<(String, String)>,
    /// Controller inputs its `rate_input` setting does not read, left unconnected.
    pub ignored: Vec<String>,
    pub parameters: Vec<Parameter>,
    /// The waypoints of the reference (those of the map, or Table 3).
    pub waypoints: Vec<Waypoint>,
}

/// The FMUs a map is resolved against, by instance name.
pub struct Fmus<'a> {
    pub trajectory: &'a Fmu,
    pub controller: &'a Fmu,
    pub plant: &'a Fmu,
}

impl<'a> Fmus<'a> {
    fn get(&self, instance: &str) -> &'a Fmu {
        match instance {
            "trajectory" => self.trajectory,
            "controller" => self.controller,
            _ => self.plant,
        }
    }
}

/// The closest of `candidates` to `name` by edit distance, if it is close enough to be a typo.
pub fn closest<'c>(name: &str, candidates: impl IntoIterator<Item = &'c str>) -> Option<&'c str> {
    let lower = name.to_lowercase();
    let limit = (name.chars().count() / 3).max(2);
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let d = if c.to_lowercase() == lower { 0 } else { edit_distance(name, c) };
        if d <= limit && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

fn causality_text(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "a parameter",
        Causality::CalculatedParameter => "a calculated parameter",
        Causality::Input => "an input",
        Causality::Output => "an output",
        Causality::Local => "a local variable",
        Causality::Independent => "the independent variable",
    }
}

fn did_you_mean(s: Option<&str>) -> String {
    s.map(|s| format!("; did you mean '{s}'?")).unwrap_or_default()
}

impl Map {
    /// Parse a map file's text (`origin` names it in errors).
    pub fn parse(text: &str, origin: &str) -> Result<Map, String> {
        toml::from_str(text).map_err(|e| format!("{origin}: {e}"))
    }

    /// Read and parse a map file.
    pub fn read(path: &Path) -> Result<Map, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Map::parse(&text, &path.display().to_string())
    }

    /// Check every name of the map against the FMUs and work out the system.
    pub fn resolve(&self, fmus: &Fmus) -> Result<System, String> {
        let instance = |name: &str, what: &str| -> Result<&'static str, String> {
            INSTANCES.iter().copied().find(|i| *i == name).ok_or_else(|| {
                format!(
                    "{what}: no FMU instance '{name}' (the instances are trajectory, controller, plant{})",
                    did_you_mean(closest(name, INSTANCES))
                )
            })
        };
        // "instance.variable" -> (instance, variable) of the wanted causality.
        let variable = |inst: &'static str, name: &str, causality: Causality, what: &str| -> Result<Variable, String> {
            let fmu = fmus.get(inst);
            let kind = match causality {
                Causality::Input => "input",
                Causality::Output => "output",
                _ => "parameter",
            };
            match fmu.variable(name) {
                Ok(v) if v.causality == causality => Ok(v.clone()),
                found => {
                    let same_kind =
                        fmu.variables().iter().filter(|v| v.causality == causality).map(|v| v.name.as_str());
                    let is = match found {
                        Ok(v) => format!(" ('{name}' is {})", causality_text(v.causality)),
                        Err(_) => String::new(),
                    };
                    Err(format!(
                        "{what}: {} (instance '{inst}') has no {kind} '{name}'{is}{}",
                        fmu.model_name(),
                        did_you_mean(closest(name, same_kind))
                    ))
                }
            }
        };
        let dotted = |s: &str, what: &str| -> Result<(&'static str, String), String> {
            let (i, v) = s
                .split_once('.')
                .ok_or_else(|| format!("{what}: '{s}' is not of the form instance.variable (e.g. plant.x)"))?;
            Ok((instance(i, what)?, v.to_string()))
        };

        let mut sys = System::default();
        // Parameters first: rate_input decides which controller inputs need a connection.
        let mut params: Vec<Parameter> = Vec::new();
        for (inst, values) in &self.parameters {
            let inst = instance(inst, "[parameters]")?;
            for (name, value) in values {
                let what = format!("[parameters] {inst}.{name}");
                let v = variable(inst, name, Causality::Parameter, &what)?;
                let value = typed_value(fmus.get(inst), &v, value).map_err(|e| format!("{what}: {e}"))?;
                params.push(Parameter {
                    instance: inst.into(),
                    name: name.clone(),
                    value,
                    unit: unit_of(fmus.get(inst), name),
                });
            }
        }
        if let Some(tr) = &self.trajectory {
            if params
                .iter()
                .any(|p| p.instance == "trajectory" && (p.name == "n_waypoints" || p.name.starts_with("wp")))
            {
                return Err(
                    "[trajectory] waypoints and [parameters] trajectory.wp*/n_waypoints: give the waypoints once"
                        .into(),
                );
            }
            let n = tr.waypoints.len();
            let max = (0..).take_while(|i| fmus.trajectory.variable(&format!("wp{i}_t")).is_ok()).count();
            if n == 0 || n > max {
                return Err(format!("[trajectory] waypoints: {n} given, ReferenceTrajectory takes 1 to {max}"));
            }
            for (i, w) in tr.waypoints.iter().enumerate() {
                if w.iter().any(|x| !x.is_finite()) {
                    return Err(format!("[trajectory] waypoint {i}: {w:?} is not finite"));
                }
                if i > 0 && w[0] <= tr.waypoints[i - 1][0] {
                    return Err(format!(
                        "[trajectory] waypoint {i}: its time {} must be after the previous one's",
                        w[0]
                    ));
                }
            }
            params.push(Parameter {
                instance: "trajectory".into(),
                name: "n_waypoints".into(),
                value: Value::Integer(n as i32),
                unit: None,
            });
            for (i, w) in tr.waypoints.iter().enumerate() {
                for (k, x) in ["t", "x", "y", "z", "psi"].iter().zip(w) {
                    let name = format!("wp{i}_{k}");
                    params.push(Parameter {
                        instance: "trajectory".into(),
                        unit: unit_of(fmus.trajectory, &name),
                        name,
                        value: Value::Real(*x),
                    });
                }
            }
            sys.waypoints = tr.waypoints.iter().map(|w| Waypoint::new(w[0], w[1], w[2], w[3], w[4])).collect();
        } else {
            sys.waypoints = quadrotor::trajectory::TABLE3.to_vec();
        }
        sys.parameters = params;

        // Explicit inputs.
        let mut driven: BTreeMap<(String, String), ()> = BTreeMap::new();
        let mut conns: Vec<Connection> = Vec::new();
        for (inst, inputs) in &self.inputs {
            let to = instance(inst, "[inputs]")?;
            for (name, source) in inputs {
                let what = format!("[inputs] {to}.{name}");
                variable(to, name, Causality::Input, &what)?;
                driven.insert((to.into(), name.clone()), ());
                let (from_s, scale, offset) = match source {
                    Source::Name(s) if s == "default" => {
                        sys.defaults.push((to.into(), name.clone()));
                        continue;
                    }
                    Source::Constant(c) => {
                        if !c.is_finite() {
                            return Err(format!("{what}: the constant {c} is not finite"));
                        }
                        sys.constants.push((to.into(), name.clone(), *c));
                        continue;
                    }
                    Source::Name(s) => (s.as_str(), 1.0, 0.0),
                    Source::Linear(l) => (l.from.as_str(), l.scale, l.offset),
                };
                if !(scale.is_finite() && offset.is_finite()) {
                    return Err(format!("{what}: scale {scale} and offset {offset} must be finite"));
                }
                let (from, out) = dotted(from_s, &what)?;
                if from == to {
                    return Err(format!("{what}: an FMU cannot feed itself"));
                }
                variable(from, &out, Causality::Output, &what)?;
                let v = fmus.get(from).variable(&out).expect("checked");
                if v.ty != VarType::Real {
                    return Err(format!("{what}: {from}.{out} is {:?}; only Real variables are connected", v.ty));
                }
                conns.push(Connection {
                    from: from.into(),
                    to: to.into(),
                    link: Link::linear(&out, name, scale, offset),
                });
            }
        }
        // Same-named connections.
        for pair in &self.by_name {
            let what = format!("by_name \"{pair}\"");
            let (a, b) = pair
                .split_once("->")
                .ok_or_else(|| format!("{what}: expected \"A -> B\", e.g. \"trajectory -> controller\""))?;
            let (a, b) = (instance(a.trim(), &what)?, instance(b.trim(), &what)?);
            if a == b {
                return Err(format!("{what}: an FMU cannot feed itself"));
            }
            let (fa, fb) = (fmus.get(a), fmus.get(b));
            let mut n = 0;
            for v in fa.variables().iter().filter(|v| v.causality == Causality::Output && v.ty == VarType::Real) {
                let takes =
                    fb.variable(&v.name).is_ok_and(|w| w.causality == Causality::Input && w.ty == VarType::Real);
                if takes && !driven.contains_key(&(b.to_string(), v.name.clone())) {
                    driven.insert((b.into(), v.name.clone()), ());
                    conns.push(Connection { from: a.into(), to: b.into(), link: Link::identity(&v.name, &v.name) });
                    n += 1;
                }
            }
            if n == 0 {
                return Err(format!("{what}: no output of {a} has the name of an undriven input of {b}"));
            }
        }
        // Every input must be driven, held or defaulted (the controller's unread rate inputs
        // excepted).
        let rate_input = sys
            .parameters
            .iter()
            .find(|p| p.instance == "controller" && p.name == "rate_input")
            .map(|p| match &p.value {
                Value::Enumeration(i, _) | Value::Integer(i) => *i,
                _ => 1,
            })
            .or_else(|| fmus.controller.variable("rate_input").ok().and_then(|v| v.start).map(|s| s as i32))
            .unwrap_or(1);
        let unread: &[&str] = if rate_input == 2 { &EULER_RATE_INPUTS } else { &BODY_RATE_INPUTS };
        for inst in INSTANCES {
            let mut open = Vec::new();
            for v in fmus.get(inst).variables().iter().filter(|v| v.causality == Causality::Input) {
                if driven.contains_key(&(inst.to_string(), v.name.clone())) {
                    continue;
                }
                if inst == "controller" && unread.contains(&v.name.as_str()) {
                    sys.ignored.push(v.name.clone());
                    continue;
                }
                // Our QuadrotorPlant's option inputs (rotor commands, wind): at their start
                // value unless the map connects them.
                if inst == "plant"
                    && fmus.get(inst).model_name() == "QuadrotorPlant"
                    && crate::paper::PLANT_OPTION_INPUTS.contains(&v.name.as_str())
                {
                    sys.defaults.push((inst.into(), v.name.clone()));
                    continue;
                }
                open.push(v.name.clone());
            }
            if !open.is_empty() {
                return Err(format!(
                    "{} (instance '{inst}'): input{} {} not connected; connect {} in [inputs] (e.g. {inst}.{} = \"plant.NAME\"), or write {inst}.{} = \"default\" to leave {} at {} start value{}",
                    fmus.get(inst).model_name(),
                    if open.len() > 1 { "s" } else { "" },
                    open.join(", "),
                    if open.len() > 1 { "them" } else { "it" },
                    open[0],
                    open[0],
                    if open.len() > 1 { "them" } else { "it" },
                    if open.len() > 1 { "their" } else { "its" },
                    if open.len() > 1 { "s" } else { "" },
                ));
            }
        }
        let rank = |c: &Connection| match (c.from.as_str(), c.to.as_str()) {
            ("trajectory", "controller") => 0,
            ("plant", "controller") => 1,
            ("controller", "plant") => 2,
            _ => 3,
        };
        conns.sort_by(|x, y| (rank(x), &x.from, &x.to, &x.link.to).cmp(&(rank(y), &y.from, &y.to, &y.link.to)));
        sys.connections = conns;
        Ok(sys)
    }
}

/// The unit of a variable, read from the unpacked modelDescription.xml.
fn unit_of(fmu: &Fmu, name: &str) -> Option<String> {
    let text = std::fs::read_to_string(fmu.unpacked_dir().join("modelDescription.xml")).ok()?;
    let doc = roxmltree::Document::parse(&text).ok()?;
    let sv = doc.descendants().find(|n| n.has_tag_name("ScalarVariable") && n.attribute("name") == Some(name))?;
    sv.children().find(|n| n.is_element()).and_then(|t| t.attribute("unit")).map(str::to_string)
}

/// The items (name, value) of the Enumeration type of variable `name`.
pub fn enumeration_items(fmu: &Fmu, name: &str) -> Vec<(String, i32)> {
    let Ok(text) = std::fs::read_to_string(fmu.unpacked_dir().join("modelDescription.xml")) else { return Vec::new() };
    let Ok(doc) = roxmltree::Document::parse(&text) else { return Vec::new() };
    let Some(ty) = doc
        .descendants()
        .find(|n| n.has_tag_name("ScalarVariable") && n.attribute("name") == Some(name))
        .and_then(|sv| sv.children().find(|n| n.has_tag_name("Enumeration")))
        .and_then(|e| e.attribute("declaredType"))
    else {
        return Vec::new();
    };
    doc.descendants()
        .filter(|n| n.has_tag_name("SimpleType") && n.attribute("name") == Some(ty))
        .flat_map(|t| t.descendants().filter(|n| n.has_tag_name("Item")))
        .filter_map(|i| Some((i.attribute("name")?.to_string(), i.attribute("value")?.parse().ok()?)))
        .collect()
}

fn typed_value(fmu: &Fmu, v: &Variable, value: &toml::Value) -> Result<Value, String> {
    match (v.ty, value) {
        (VarType::Real, toml::Value::Float(x)) if x.is_finite() => Ok(Value::Real(*x)),
        (VarType::Real, toml::Value::Integer(i)) => Ok(Value::Real(*i as f64)),
        (VarType::Integer, toml::Value::Integer(i)) => {
            i32::try_from(*i).map(Value::Integer).map_err(|_| format!("{i} does not fit an FMI Integer"))
        }
        (VarType::Boolean, toml::Value::Boolean(b)) => Ok(Value::Boolean(*b)),
        (VarType::Enumeration, toml::Value::Integer(i)) => {
            let items = enumeration_items(fmu, &v.name);
            match items.iter().find(|(_, k)| i64::from(*k) == *i) {
                Some((n, k)) => Ok(Value::Enumeration(*k, n.clone())),
                None if items.is_empty() => Ok(Value::Enumeration(*i as i32, i.to_string())),
                None => Err(format!("{i} is not one of {}", list_items(&items))),
            }
        }
        (VarType::Enumeration, toml::Value::String(s)) => {
            let items = enumeration_items(fmu, &v.name);
            match items.iter().find(|(n, _)| n == s) {
                Some((n, k)) => Ok(Value::Enumeration(*k, n.clone())),
                None => Err(format!(
                    "'{s}' is not one of {}{}",
                    list_items(&items),
                    did_you_mean(closest(s, items.iter().map(|(n, _)| n.as_str())))
                )),
            }
        }
        (ty, value) => Err(format!("a TOML {} does not fit a {ty:?} parameter", value.type_str())),
    }
}

fn list_items(items: &[(String, i32)]) -> String {
    items.iter().map(|(n, k)| format!("{k} {n}")).collect::<Vec<_>>().join(", ")
}

impl Value {
    /// As text, for messages and the SSP.
    pub fn text(&self) -> String {
        match self {
            Value::Real(x) => format!("{x:?}"),
            Value::Integer(i) => i.to_string(),
            Value::Enumeration(_, n) => n.clone(),
            Value::Boolean(b) => b.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_suggests_a_typo_and_not_a_stranger() {
        assert_eq!(closest("phi_dto", ["phi_dot", "theta_dot", "psi"]), Some("phi_dot"));
        assert_eq!(closest("plnt", INSTANCES), Some("plant"));
        assert_eq!(closest("Mass", ["mass", "m"]), Some("mass"));
        assert_eq!(closest("altitude", ["x", "y", "z"]), None);
    }

    #[test]
    fn parses_every_form_of_source() {
        let m = Map::parse(
            r#"
            by_name = ["trajectory -> controller"]
            [inputs]
            controller.x = "plant.x"
            controller.z = { from = "plant.z", scale = -1.0, offset = 0.5 }
            controller.x_d_dddot = "default"
            controller.y = 0.25
            [parameters]
            controller.g = 9.80665
            plant.mass = 1
            controller.frame = "ned"
            [trajectory]
            waypoints = [[0, 0, 0, 0, 0], [10, 0.3, 0.6, 0.6, 0.5]]
            "#,
            "test",
        )
        .unwrap();
        let c = &m.inputs["controller"];
        assert!(matches!(&c["x"], Source::Name(s) if s == "plant.x"));
        assert!(matches!(&c["z"], Source::Linear(l) if l.scale == -1.0 && l.offset == 0.5));
        assert!(matches!(&c["x_d_dddot"], Source::Name(s) if s == "default"));
        assert!(matches!(&c["y"], Source::Constant(v) if *v == 0.25));
        assert_eq!(m.parameters["plant"]["mass"], toml::Value::Integer(1));
        assert_eq!(m.trajectory.unwrap().waypoints[1], [10.0, 0.3, 0.6, 0.6, 0.5]);
    }

    #[test]
    fn refuses_unknown_keys() {
        let e = Map::parse("[paramters]\ncontroller.g = 9.8\n", "m.toml").unwrap_err();
        assert!(e.contains("m.toml") && e.contains("paramters"), "{e}");
        let e = Map::parse("[inputs]\ncontroller.x = { form = \"plant.x\" }\n", "m.toml").unwrap_err();
        assert!(e.contains("m.toml"), "{e}");
    }
}
