//! The robot.toml front end: TOML text → [`Description`].
//!
//! The format (docs/robot-toml.md) is defined here as data: one key list per table
//! kind. Decoding walks toml's spanned document tree (`toml::de::DeTable`) by hand
//! rather than through `serde::Deserialize`, so that one run reports every unknown
//! key, wrong type and missing field — each at its own span, with a did-you-mean —
//! instead of stopping at the first. Semantic checks (names, tree, inertia, axes)
//! are left to [`validate`](super::validate) so that every front end shares them.

use toml::de::{DeArray, DeTable, DeValue};
use toml::Spanned;

use super::description::{
    CouplingDesc, Description, DhParams, FrameDesc, Geometry, InertialDesc, JointDesc, JointType,
    LinkDesc, Located, LoopDesc,
};
use super::diagnostic::{did_you_mean, Diagnostic, Span};
use crate::robot::{Base, Friction, Limits, LoopKind};

/// Keys of the top-level table.
pub const TOP_KEYS: &[&str] = &[
    "name", "gravity", "base", "link", "joint", "frame", "coupling", "loop",
];
/// Keys of a `[[link]]` table.
pub const LINK_KEYS: &[&str] = &["name", "mass", "com", "inertia", "pseudo_inertia"];
/// Keys of a link's `inertia` table.
pub const INERTIA_KEYS: &[&str] = &["ixx", "iyy", "izz", "ixy", "ixz", "iyz"];
/// Keys of a `[[joint]]` table.
pub const JOINT_KEYS: &[&str] = &[
    "name", "type", "parent", "child", "xyz", "rpy", "axis", "axes", "dh", "mdh", "offset",
    "limits", "actuated", "friction",
];
/// Keys of a joint's `dh` or `mdh` table.
pub const DH_KEYS: &[&str] = &["a", "alpha", "d", "theta"];
/// Keys of a joint's `limits` table.
pub const LIMIT_KEYS: &[&str] = &["lower", "upper", "velocity", "effort"];
/// Keys of a joint's `friction` table.
pub const FRICTION_KEYS: &[&str] = &["viscous", "coulomb"];
/// Keys of a `[[frame]]` table.
pub const FRAME_KEYS: &[&str] = &["name", "link", "xyz", "rpy"];
/// Keys of a `[[coupling]]` table.
pub const COUPLING_KEYS: &[&str] = &["follower", "leader", "multiplier", "offset"];
/// Keys of a `[[loop]]` table.
pub const LOOP_KEYS: &[&str] = &["name", "frame_a", "frame_b", "kind"];
/// Default gravity, m/s².
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// Words people write for a key that has another name here: (table, written, meant).
const ALIASES: &[(&str, &str, &str)] = &[
    ("joint", "kind", "type"),
    ("joint", "limit", "limits"),
    ("joint", "origin", "xyz"),
    ("joint", "mimic", "[[coupling]]"),
    ("joint", "damping", "friction"),
    ("friction table", "damping", "viscous"),
    ("friction table", "static", "coulomb"),
    ("loop", "type", "kind"),
    ("link", "inertial", "inertia"),
    ("link", "parent", "a [[joint]] with `parent` and `child`"),
    ("frame", "parent", "link"),
    ("coupling", "ratio", "multiplier"),
    ("coupling", "gear", "multiplier"),
];

/// The result of decoding: a description (absent when the text is not TOML at all),
/// the diagnostics found, and whether every joint made it into the description.
#[derive(Clone, Debug)]
pub struct Decoded {
    /// The description, with defaults filled in and faulty items left out.
    pub description: Option<Description>,
    /// Syntax, key and type errors.
    pub diagnostics: Vec<Diagnostic>,
    /// False when a joint or link was left out, so that tree-shape checks (roots)
    /// would report consequences rather than causes.
    pub complete: bool,
}

/// Decodes robot.toml text.
pub fn decode(text: &str) -> Decoded {
    let root = match DeTable::parse(text) {
        Ok(root) => root,
        Err(error) => {
            let message = error.message().trim().to_string();
            let span = error.span();
            let diagnostic = Diagnostic::error(format!("TOML syntax error: {message}"))
                .at(span, message_label(&message))
                .help("robot.toml must be valid TOML; see https://toml.io for the syntax");
            return Decoded {
                description: None,
                diagnostics: vec![diagnostic],
                complete: false,
            };
        }
    };
    let mut decoder = Decoder {
        diagnostics: Vec::new(),
        complete: true,
    };
    let description = decoder.top(root.get_ref());
    Decoded {
        description: Some(description),
        diagnostics: decoder.diagnostics,
        complete: decoder.complete,
    }
}

/// A short label for a syntax error: the part of toml's message before the
/// "expected …" clause.
fn message_label(message: &str) -> String {
    match message.split_once(", expected") {
        Some((head, _)) => head.to_string(),
        None => "here".to_string(),
    }
}

type Value<'i> = Spanned<DeValue<'i>>;

struct Decoder {
    diagnostics: Vec<Diagnostic>,
    complete: bool,
}

/// A table being read, with the span that stands for it (its header).
struct Table<'t, 'i> {
    entries: &'t DeTable<'i>,
    span: Span,
    what: &'static str,
}

impl<'t, 'i> Table<'t, 'i> {
    fn get(&self, key: &str) -> Option<&'t Value<'i>> {
        self.entries.get(key)
    }

    fn has(&self, key: &str) -> bool {
        self.entries.contains_key(key)
    }

    fn key_span(&self, key: &str) -> Option<Span> {
        self.entries.get_key_value(key).map(|(k, _)| k.span())
    }
}

impl Decoder {
    fn push(&mut self, diagnostic: Diagnostic) {
        self.diagnostics.push(diagnostic);
    }

    /// Reports every key of `table` that is not in `known`.
    fn check_keys(&mut self, table: &Table<'_, '_>, known: &[&str]) {
        for (key, _) in table.entries.iter() {
            let word = key.get_ref().as_ref();
            if known.contains(&word) {
                continue;
            }
            let alias = ALIASES
                .iter()
                .find(|(what, written, _)| *what == table.what && *written == word)
                .map(|(_, _, meant)| *meant);
            let suggestion = alias.or_else(|| did_you_mean(word, known.iter().copied()));
            let help = match suggestion {
                Some(s) if s.starts_with('[') || s.contains(' ') => format!("did you mean {s}?"),
                Some(s) => format!("did you mean `{s}`?"),
                None if table.what == "robot" => format!("the top-level keys are {}", list(known)),
                None => format!("a {} has the keys {}", table.what, list(known)),
            };
            let place = if table.what == "robot" {
                "at the top level".to_string()
            } else {
                format!("in {}", table.what)
            };
            self.push(
                Diagnostic::error(format!("unknown key `{word}` {place}"))
                    .at(Some(key.span()), "unknown key")
                    .help(help),
            );
        }
    }

    fn type_error(&mut self, value: &Value<'_>, key: &str, expected: &str) {
        self.push(
            Diagnostic::error(format!("`{key}` must be {expected}"))
                .at(
                    Some(value.span()),
                    format!("found {}", describe(value.get_ref())),
                )
                .help(format!("write {}", example_of(expected))),
        );
    }

    fn missing(&mut self, table: &Table<'_, '_>, key: &str, example: &str) {
        self.push(
            Diagnostic::error(format!("{} is missing `{key}`", table.what))
                .at(
                    Some(table.span.clone()),
                    format!("this {} has no `{key}`", table.what),
                )
                .help(format!("add `{key} = {example}`")),
        );
    }

    fn number(&mut self, value: &Value<'_>, key: &str) -> Option<f64> {
        match number_of(value.get_ref()) {
            Some(x) => Some(x),
            None => {
                self.type_error(value, key, "a number");
                None
            }
        }
    }

    fn string(&mut self, value: &Value<'_>, key: &str) -> Option<String> {
        match value.get_ref() {
            DeValue::String(s) => Some(s.to_string()),
            _ => {
                self.type_error(value, key, "a string");
                None
            }
        }
    }

    fn boolean(&mut self, value: &Value<'_>, key: &str) -> Option<bool> {
        match value.get_ref() {
            DeValue::Boolean(b) => Some(*b),
            _ => {
                self.type_error(value, key, "a boolean");
                None
            }
        }
    }

    fn array<'t, 'i>(
        &mut self,
        value: &'t Value<'i>,
        key: &str,
        len: usize,
        expected: &str,
    ) -> Option<&'t DeArray<'i>> {
        match value.get_ref() {
            DeValue::Array(items) if items.len() == len => Some(items),
            DeValue::Array(items) => {
                self.push(
                    Diagnostic::error(format!("`{key}` must be {expected}"))
                        .at(
                            Some(value.span()),
                            format!("{} elements, expected {len}", items.len()),
                        )
                        .help(format!("write {}", example_of(expected))),
                );
                None
            }
            _ => {
                self.type_error(value, key, expected);
                None
            }
        }
    }

    fn vec3(&mut self, value: &Value<'_>, key: &str) -> Option<[f64; 3]> {
        const EXPECTED: &str = "an array of 3 numbers";
        let items = self.array(value, key, 3, EXPECTED)?;
        let mut out = [0.0; 3];
        for (slot, item) in out.iter_mut().zip(items.iter()) {
            match number_of(item.get_ref()) {
                Some(x) => *slot = x,
                None => {
                    self.type_error(item, key, "an array of 3 numbers");
                    return None;
                }
            }
        }
        Some(out)
    }

    fn table<'t, 'i>(
        &mut self,
        value: &'t Value<'i>,
        key: &str,
        what: &'static str,
    ) -> Option<Table<'t, 'i>> {
        match value.get_ref() {
            DeValue::Table(entries) => Some(Table {
                entries,
                span: value.span(),
                what,
            }),
            _ => {
                self.type_error(value, key, "a table");
                None
            }
        }
    }

    /// The tables of an array of tables such as `[[link]]`.
    fn tables<'t, 'i>(
        &mut self,
        top: &Table<'t, 'i>,
        key: &str,
        what: &'static str,
    ) -> Vec<Table<'t, 'i>> {
        let Some(value) = top.get(key) else {
            return Vec::new();
        };
        let DeValue::Array(items) = value.get_ref() else {
            self.push(
                Diagnostic::error(format!("`{key}` must be an array of tables"))
                    .at(
                        top.key_span(key).or(Some(value.span())),
                        format!("found {}", describe(value.get_ref())),
                    )
                    .help(format!(
                        "write `[[{key}]]` (two brackets) before each {what}"
                    )),
            );
            self.complete = false;
            return Vec::new();
        };
        let mut out = Vec::new();
        for item in items.iter() {
            match item.get_ref() {
                DeValue::Table(entries) => out.push(Table {
                    entries,
                    span: item.span(),
                    what,
                }),
                other => {
                    self.push(
                        Diagnostic::error(format!("each `{key}` must be a table"))
                            .at(Some(item.span()), format!("found {}", describe(other)))
                            .help(format!("write `[[{key}]]` followed by the {what}'s keys")),
                    );
                    self.complete = false;
                }
            }
        }
        out
    }

    fn located_string(
        &mut self,
        table: &Table<'_, '_>,
        key: &str,
        required: bool,
    ) -> Option<Located<String>> {
        match table.get(key) {
            Some(value) => {
                let text = self.string(value, key)?;
                Some(Located::new(text, Some(value.span())))
            }
            None => {
                if required {
                    self.missing(table, key, "\"...\"");
                }
                None
            }
        }
    }

    fn located_number(&mut self, table: &Table<'_, '_>, key: &str) -> Option<Located<f64>> {
        let value = table.get(key)?;
        let x = self.number(value, key)?;
        Some(Located::new(x, Some(value.span())))
    }

    fn located_vec3(
        &mut self,
        table: &Table<'_, '_>,
        key: &str,
        default: [f64; 3],
    ) -> Located<[f64; 3]> {
        match table.get(key) {
            Some(value) => match self.vec3(value, key) {
                Some(v) => Located::new(v, Some(value.span())),
                None => Located::new(default, Some(value.span())),
            },
            None => Located::unlocated(default),
        }
    }

    fn top(&mut self, entries: &DeTable<'_>) -> Description {
        let top = Table {
            entries,
            span: 0..0,
            what: "robot",
        };
        self.check_keys(&top, TOP_KEYS);
        let name = match top.get("name") {
            Some(value) => {
                let text = self.string(value, "name").unwrap_or_default();
                Located::new(text, Some(value.span()))
            }
            None => {
                self.push(
                    Diagnostic::error("the robot has no `name`")
                        .at(Some(0..0), "expected a top-level `name` key")
                        .help("add `name = \"my_robot\"` at the top of the file"),
                );
                Located::unlocated(String::new())
            }
        };
        let gravity = self.located_vec3(&top, "gravity", DEFAULT_GRAVITY);
        let base = match top.get("base") {
            Some(value) => {
                let base = self.string(value, "base").and_then(|word| {
                    self.keyword(
                        &word,
                        value,
                        "base",
                        &[("fixed", Base::Fixed), ("floating", Base::Floating)],
                    )
                });
                Located::new(base.unwrap_or(Base::Fixed), Some(value.span()))
            }
            None => Located::unlocated(Base::Fixed),
        };
        let links = self.tables(&top, "link", "link");
        let links = links.iter().filter_map(|t| self.link(t)).collect();
        let joints = self.tables(&top, "joint", "joint");
        let joints = joints.iter().filter_map(|t| self.joint(t)).collect();
        let frames = self.tables(&top, "frame", "frame");
        let frames = frames.iter().filter_map(|t| self.frame(t)).collect();
        let couplings = self.tables(&top, "coupling", "coupling");
        let couplings = couplings.iter().filter_map(|t| self.coupling(t)).collect();
        let loops = self.tables(&top, "loop", "loop closure");
        let loops = loops.iter().filter_map(|t| self.loop_closure(t)).collect();
        Description {
            name,
            gravity,
            base,
            links,
            joints,
            frames,
            couplings,
            loops,
        }
    }

    /// Reads a keyword from a fixed set, suggesting the closest on a typo.
    fn keyword<T: Copy>(
        &mut self,
        word: &str,
        value: &Value<'_>,
        key: &str,
        choices: &[(&str, T)],
    ) -> Option<T> {
        if let Some((_, v)) = choices.iter().find(|(w, _)| *w == word) {
            return Some(*v);
        }
        let names: Vec<&str> = choices.iter().map(|(w, _)| *w).collect();
        let help = match did_you_mean(word, names.iter().copied()) {
            Some(s) => format!("did you mean `{s}`? (one of {})", list(&names)),
            None => format!("`{key}` is one of {}", list(&names)),
        };
        self.push(
            Diagnostic::error(format!("unknown {key} `{word}`"))
                .at(Some(value.span()), format!("not a known {key}"))
                .help(help),
        );
        None
    }

    fn link(&mut self, table: &Table<'_, '_>) -> Option<LinkDesc> {
        self.check_keys(table, LINK_KEYS);
        let name = self.located_string(table, "name", true);
        let inertial = self.inertial(table);
        match name {
            Some(name) => Some(LinkDesc {
                name,
                inertial,
                span: Some(table.span.clone()),
            }),
            None => {
                self.complete = false;
                None
            }
        }
    }

    fn inertial(&mut self, table: &Table<'_, '_>) -> InertialDesc {
        if let Some(value) = table.get("pseudo_inertia") {
            for other in ["mass", "com", "inertia"] {
                if table.has(other) {
                    self.push(
                        Diagnostic::error(format!(
                            "`pseudo_inertia` and `{other}` cannot both be given"
                        ))
                        .at(
                            table.key_span("pseudo_inertia"),
                            "the pseudo-inertia holds the mass, COM and inertia",
                        )
                        .also(table.key_span(other), "also given here")
                        .help("give either `pseudo_inertia` or `mass`/`com`/`inertia`"),
                    );
                }
            }
            return match self.matrix4(value) {
                Some(m) => InertialDesc::PseudoInertia(Located::new(m, Some(value.span()))),
                None => InertialDesc::massless(),
            };
        }
        let mass = self
            .located_number(table, "mass")
            .unwrap_or_else(|| Located::new(0.0, table.get("mass").map(|v| v.span())));
        let com = self.located_vec3(table, "com", [0.0; 3]);
        let inertia = match table.get("inertia") {
            Some(value) => {
                let mut out = [0.0; 6];
                if let Some(t) = self.table(value, "inertia", "inertia table") {
                    self.check_keys(&t, INERTIA_KEYS);
                    for (slot, key) in out.iter_mut().zip(INERTIA_KEYS) {
                        if let Some(x) = self.located_number(&t, key) {
                            *slot = x.value;
                        }
                    }
                }
                Located::new(out, Some(value.span()))
            }
            None => Located::unlocated([0.0; 6]),
        };
        InertialDesc::Parameters { mass, com, inertia }
    }

    fn matrix4(&mut self, value: &Value<'_>) -> Option<[[f64; 4]; 4]> {
        const EXPECTED: &str = "a 4×4 array of numbers";
        let rows = self.array(value, "pseudo_inertia", 4, EXPECTED)?;
        let mut out = [[0.0; 4]; 4];
        for (row_out, row) in out.iter_mut().zip(rows.iter()) {
            let items = self.array(row, "pseudo_inertia", 4, EXPECTED)?;
            for (slot, item) in row_out.iter_mut().zip(items.iter()) {
                *slot = self.number(item, "pseudo_inertia")?;
            }
        }
        Some(out)
    }

    fn joint(&mut self, table: &Table<'_, '_>) -> Option<JointDesc> {
        self.check_keys(table, JOINT_KEYS);
        let name = self.located_string(table, "name", true);
        let kind = match table.get("type") {
            Some(value) => self.string(value, "type").and_then(|word| {
                let choices: Vec<(&str, JointType)> =
                    JointType::ALL.iter().map(|t| (t.keyword(), *t)).collect();
                self.keyword(&word, value, "joint type", &choices)
                    .map(|t| Located::new(t, Some(value.span())))
            }),
            None => {
                self.missing(table, "type", "\"revolute\"");
                None
            }
        };
        let parent = self.located_string(table, "parent", true);
        let child = self.located_string(table, "child", true);
        let offset = self.located_number(table, "offset");
        let actuated = table.get("actuated").and_then(|value| {
            self.boolean(value, "actuated")
                .map(|b| Located::new(b, Some(value.span())))
        });
        let limits = table.get("limits").and_then(|value| {
            let t = self.table(value, "limits", "limits table")?;
            self.check_keys(&t, LIMIT_KEYS);
            let limits = Limits {
                lower: self.located_number(&t, "lower").map(|x| x.value),
                upper: self.located_number(&t, "upper").map(|x| x.value),
                velocity: self.located_number(&t, "velocity").map(|x| x.value),
                effort: self.located_number(&t, "effort").map(|x| x.value),
            };
            Some(Located::new(limits, Some(value.span())))
        });
        let friction = table.get("friction").and_then(|value| {
            let t = self.table(value, "friction", "friction table")?;
            self.check_keys(&t, FRICTION_KEYS);
            let friction = Friction {
                viscous: self.located_number(&t, "viscous").map_or(0.0, |x| x.value),
                coulomb: self.located_number(&t, "coulomb").map_or(0.0, |x| x.value),
            };
            Some(Located::new(friction, Some(value.span())))
        });
        let geometry = kind.as_ref().map(|k| self.geometry(table, k));
        match (name, kind, parent, child, geometry) {
            (Some(name), Some(kind), Some(parent), Some(child), Some(geometry)) => {
                Some(JointDesc {
                    name,
                    kind,
                    parent,
                    child,
                    geometry,
                    offset,
                    limits,
                    actuated,
                    friction,
                    span: Some(table.span.clone()),
                })
            }
            _ => {
                self.complete = false;
                None
            }
        }
    }

    fn geometry(&mut self, table: &Table<'_, '_>, kind: &Located<JointType>) -> Geometry {
        let origin_keys = ["xyz", "rpy", "axis", "axes"];
        let dh_key = ["dh", "mdh"].into_iter().find(|k| table.has(k));
        if let Some(dh_key) = dh_key {
            if dh_key == "dh" && table.has("mdh") {
                self.push(
                    Diagnostic::error("a joint cannot have both `dh` and `mdh`")
                        .at(table.key_span("mdh"), "second geometry")
                        .also(table.key_span("dh"), "first geometry")
                        .help("use standard DH (`dh`) or modified DH (`mdh`), not both"),
                );
            }
            for key in origin_keys {
                if table.has(key) {
                    self.push(
                        Diagnostic::error(format!("`{key}` cannot be combined with `{dh_key}`"))
                            .at(table.key_span(key), "origin geometry")
                            .also(table.key_span(dh_key), "DH geometry")
                            .help("a joint's geometry is DH, modified DH, or xyz/rpy/axis: choose one"),
                    );
                }
            }
            let mut params = DhParams::default();
            let value = table.get(dh_key);
            if let Some(t) = value.and_then(|v| self.table(v, dh_key, "DH table")) {
                self.check_keys(&t, DH_KEYS);
                let slots = [
                    &mut params.a,
                    &mut params.alpha,
                    &mut params.d,
                    &mut params.theta,
                ];
                for (slot, key) in slots.into_iter().zip(DH_KEYS) {
                    if let Some(x) = self.located_number(&t, key) {
                        *slot = x.value;
                    }
                }
            }
            let params = Located::new(params, value.map(|v| v.span()));
            return if dh_key == "dh" {
                Geometry::Dh(params)
            } else {
                Geometry::ModifiedDh(params)
            };
        }
        let xyz = self.located_vec3(table, "xyz", [0.0; 3]);
        let rpy = self.located_vec3(table, "rpy", [0.0; 3]);
        let kind_word = kind.value.keyword();
        let axes = match (
            kind.value.axis_count(),
            table.get("axis"),
            table.get("axes"),
        ) {
            (_, Some(_), Some(_)) => {
                self.push(
                    Diagnostic::error("a joint cannot have both `axis` and `axes`")
                        .at(table.key_span("axes"), "second")
                        .also(table.key_span("axis"), "first")
                        .help("universal joints take `axes`; other joints take `axis`"),
                );
                kind.value
                    .default_axes()
                    .into_iter()
                    .map(Located::unlocated)
                    .collect()
            }
            (1, Some(value), None) => vec![match self.vec3(value, "axis") {
                Some(v) => Located::new(v, Some(value.span())),
                None => Located::new([0.0, 0.0, 1.0], Some(value.span())),
            }],
            (2, None, Some(value)) => self.axes(value),
            (count, Some(_), None) | (count, None, Some(_)) => {
                let given = if table.has("axis") { "axis" } else { "axes" };
                let help = match count {
                    0 if kind.value == JointType::Fixed => "a fixed joint has no axis; remove it".to_string(),
                    0 => format!(
                        "{kind_word} joints move along or about the joint frame's x, y, z; orient the frame with `rpy`"
                    ),
                    1 => "write `axis = [x, y, z]`".to_string(),
                    _ => "write `axes = [[x, y, z], [x, y, z]]`".to_string(),
                };
                self.push(
                    Diagnostic::error(format!("{kind_word} joints do not take `{given}`"))
                        .at(
                            table.key_span(given),
                            format!("not used by a {kind_word} joint"),
                        )
                        .help(help),
                );
                kind.value
                    .default_axes()
                    .into_iter()
                    .map(Located::unlocated)
                    .collect()
            }
            (_, None, None) => kind
                .value
                .default_axes()
                .into_iter()
                .map(Located::unlocated)
                .collect(),
        };
        Geometry::Origin { xyz, rpy, axes }
    }

    fn axes(&mut self, value: &Value<'_>) -> Vec<Located<[f64; 3]>> {
        const EXPECTED: &str = "an array of 2 axes";
        let defaults = || {
            JointType::Universal
                .default_axes()
                .into_iter()
                .map(|a| Located::new(a, Some(value.span())))
                .collect()
        };
        let Some(items) = self.array(value, "axes", 2, EXPECTED) else {
            return defaults();
        };
        let mut out = Vec::new();
        for item in items.iter() {
            match self.vec3(item, "axes") {
                Some(v) => out.push(Located::new(v, Some(item.span()))),
                None => return defaults(),
            }
        }
        out
    }

    fn frame(&mut self, table: &Table<'_, '_>) -> Option<FrameDesc> {
        self.check_keys(table, FRAME_KEYS);
        let name = self.located_string(table, "name", true);
        let link = self.located_string(table, "link", true);
        let xyz = self.located_vec3(table, "xyz", [0.0; 3]);
        let rpy = self.located_vec3(table, "rpy", [0.0; 3]);
        Some(FrameDesc {
            name: name?,
            link: link?,
            xyz,
            rpy,
            span: Some(table.span.clone()),
        })
    }

    fn coupling(&mut self, table: &Table<'_, '_>) -> Option<CouplingDesc> {
        self.check_keys(table, COUPLING_KEYS);
        let follower = self.located_string(table, "follower", true);
        let leader = self.located_string(table, "leader", true);
        let multiplier = self
            .located_number(table, "multiplier")
            .unwrap_or_else(|| Located::unlocated(1.0));
        let offset = self
            .located_number(table, "offset")
            .unwrap_or_else(|| Located::unlocated(0.0));
        Some(CouplingDesc {
            follower: follower?,
            leader: leader?,
            multiplier,
            offset,
            span: Some(table.span.clone()),
        })
    }

    fn loop_closure(&mut self, table: &Table<'_, '_>) -> Option<LoopDesc> {
        self.check_keys(table, LOOP_KEYS);
        let name = self.located_string(table, "name", true);
        let frame_a = self.located_string(table, "frame_a", true);
        let frame_b = self.located_string(table, "frame_b", true);
        let kind = match table.get("kind") {
            Some(value) => {
                let choices = [
                    ("point", LoopKind::Point),
                    ("revolute", LoopKind::Revolute),
                    ("weld", LoopKind::Weld),
                ];
                let kind = self
                    .string(value, "kind")
                    .and_then(|word| self.keyword(&word, value, "loop kind", &choices));
                Located::new(kind?, Some(value.span()))
            }
            None => Located::unlocated(LoopKind::Weld),
        };
        Some(LoopDesc {
            name: name?,
            frame_a: frame_a?,
            frame_b: frame_b?,
            kind,
            span: Some(table.span.clone()),
        })
    }
}

/// A TOML number as f64 (integers included); `None` for anything else.
fn number_of(value: &DeValue<'_>) -> Option<f64> {
    match value {
        DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
            .ok()
            .map(|x| x as f64),
        DeValue::Float(f) => f.as_str().parse::<f64>().ok(),
        _ => None,
    }
}

/// "a string `"abc"`", "an integer", … for messages.
fn describe(value: &DeValue<'_>) -> String {
    match value {
        DeValue::String(s) => format!("the string \"{s}\""),
        DeValue::Integer(_) => "an integer".to_string(),
        DeValue::Float(_) => "a float".to_string(),
        DeValue::Boolean(b) => format!("the boolean `{b}`"),
        DeValue::Datetime(_) => "a date-time".to_string(),
        DeValue::Array(a) => format!("an array of {} elements", a.len()),
        DeValue::Table(_) => "a table".to_string(),
    }
}

fn example_of(expected: &str) -> &'static str {
    match expected {
        "a number" => "a number, e.g. `1.5`",
        "a string" => "a quoted string, e.g. `\"base\"`",
        "a boolean" => "`true` or `false`",
        "a table" => "an inline table, e.g. `{ key = 1.0 }`",
        "an array of 3 numbers" => "three numbers, e.g. `[0.0, 0.0, 1.0]`",
        "an array of 2 axes" => "two axes, e.g. `[[1, 0, 0], [0, 1, 0]]`",
        _ => "four rows of four numbers, e.g. `[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]`",
    }
}

fn list(words: &[&str]) -> String {
    words
        .iter()
        .map(|w| format!("`{w}`"))
        .collect::<Vec<_>>()
        .join(", ")
}
