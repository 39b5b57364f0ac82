//! The URDF text as an XML tree with byte positions, so diagnostics can point
//! at the offending element or attribute.
//!
//! urdf-rs reads the semantic model but keeps no positions; this index is built
//! from the same text by roxmltree and matched to urdf-rs's links and joints by
//! their order in the file (urdf-rs keeps that order).

use std::ops::Range;

use roxmltree::{Document, Node};

/// Byte positions of one `<link>` or `<joint>` element and the parts of it that
/// diagnostics point at.
#[derive(Clone, Debug, Default)]
pub(crate) struct ElementSpans {
    /// The whole element.
    pub element: Range<usize>,
    /// The value of its `name` attribute (the element's start tag if absent).
    pub name: Range<usize>,
    /// The element's own attributes.
    pub own: ChildSpans,
    /// Child elements by tag (first occurrence), e.g. `axis`, `limit`, `mimic`;
    /// grandchildren as `child/grandchild`, e.g. `inertial/mass`.
    children: Vec<(String, ChildSpans)>,
}

/// A child element and its attributes' values.
#[derive(Clone, Debug, Default)]
pub(crate) struct ChildSpans {
    /// The whole child element.
    pub element: Range<usize>,
    /// `(attribute name, value range, value text)` in document order.
    attributes: Vec<(String, Range<usize>, String)>,
}

impl ChildSpans {
    fn of(node: Node<'_, '_>) -> ChildSpans {
        ChildSpans {
            element: node.range(),
            attributes: node
                .attributes()
                .map(|a| (a.name().to_string(), a.range_value(), a.value().to_string()))
                .collect(),
        }
    }

    /// The value range of attribute `name`.
    pub fn attribute(&self, name: &str) -> Option<Range<usize>> {
        self.attributes
            .iter()
            .find(|(n, _, _)| n == name)
            .map(|(_, r, _)| r.clone())
    }

    /// The value of attribute `name`.
    pub fn value(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(n, _, _)| n == name)
            .map(|(_, _, v)| v.as_str())
    }
}

impl ElementSpans {
    /// The first child element with this tag, if present.
    pub fn child(&self, tag: &str) -> Option<&ChildSpans> {
        self.children.iter().find(|(t, _)| t == tag).map(|(_, c)| c)
    }

    /// The value range of `attribute` on child `tag`, else the child, else the name.
    pub fn at(&self, tag: &str, attribute: &str) -> Range<usize> {
        self.attribute_of(tag, attribute)
            .unwrap_or_else(|| self.name.clone())
    }

    /// The value range of `attribute` on child `tag`, else the child, if present.
    pub fn attribute_of(&self, tag: &str, attribute: &str) -> Option<Range<usize>> {
        self.child(tag)
            .map(|c| c.attribute(attribute).unwrap_or_else(|| c.element.clone()))
    }
}

/// Positions of the robot's name and of every link and joint, in file order.
#[derive(Clone, Debug, Default)]
pub(crate) struct SourceIndex {
    /// The value of the robot's `name` attribute (the start tag if absent).
    pub robot_name: Range<usize>,
    /// The robot's name as written (empty if absent).
    pub robot_name_text: String,
    /// Links in file order.
    pub links: Vec<ElementSpans>,
    /// Joints in file order.
    pub joints: Vec<ElementSpans>,
}

/// Why the text is not a well-formed URDF document.
#[derive(Clone, Debug)]
pub(crate) struct SyntaxError {
    /// What is wrong.
    pub message: String,
    /// Where (a byte range, possibly empty).
    pub span: Range<usize>,
    /// The label under the span.
    pub label: String,
}

/// Parses `text` as XML and indexes its links and joints.
pub(crate) fn index(text: &str) -> Result<SourceIndex, SyntaxError> {
    let doc = Document::parse(text).map_err(|e| {
        let pos = e.pos();
        let offset = offset_of(text, pos.row as usize, pos.col as usize);
        SyntaxError {
            message: format!("malformed XML: {e}"),
            span: offset..offset,
            label: "here".to_string(),
        }
    })?;
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(SyntaxError {
            message: format!(
                "the root element is <{}>, but a URDF document starts with <robot>",
                robot.tag_name().name()
            ),
            span: start_tag(robot),
            label: "expected <robot>".to_string(),
        });
    }
    check_structure(robot)?;
    check_numbers(robot)?;
    let mut index = SourceIndex {
        robot_name: robot
            .attribute_node("name")
            .map(|a| a.range_value())
            .unwrap_or_else(|| start_tag(robot)),
        robot_name_text: robot.attribute("name").unwrap_or_default().to_string(),
        ..SourceIndex::default()
    };
    for node in robot.children().filter(Node::is_element) {
        let spans = ElementSpans {
            element: node.range(),
            name: node
                .attribute_node("name")
                .map(|a| a.range_value())
                .unwrap_or_else(|| start_tag(node)),
            own: ChildSpans::of(node),
            children: node
                .children()
                .filter(Node::is_element)
                .flat_map(|c| {
                    let tag = c.tag_name().name().to_string();
                    let nested: Vec<(String, ChildSpans)> = c
                        .children()
                        .filter(Node::is_element)
                        .map(|g| (format!("{tag}/{}", g.tag_name().name()), ChildSpans::of(g)))
                        .collect();
                    std::iter::once((tag, ChildSpans::of(c))).chain(nested)
                })
                .collect(),
        };
        match node.tag_name().name() {
            "link" => index.links.push(spans),
            "joint" => index.joints.push(spans),
            _ => {}
        }
    }
    Ok(index)
}

/// The joint types URDF (and urdf-rs) know.
const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

/// Checks the required attributes and elements of links and joints, so that
/// their absence is reported where it is rather than by urdf-rs without a
/// position.
fn check_structure(robot: Node<'_, '_>) -> Result<(), SyntaxError> {
    let missing = |node: Node<'_, '_>, what: String, label: &str| SyntaxError {
        message: what,
        span: start_tag(node),
        label: label.to_string(),
    };
    for node in robot.children().filter(Node::is_element) {
        let tag = node.tag_name().name();
        if tag != "link" && tag != "joint" {
            continue;
        }
        if node.attribute("name").is_none() {
            return Err(missing(
                node,
                format!("a <{tag}> has no `name`"),
                "needs name=\"…\"",
            ));
        }
        let name = node.attribute("name").unwrap_or_default();
        if tag == "link" {
            for inertial in node.children().filter(|c| c.has_tag_name("inertial")) {
                for part in ["mass", "inertia"] {
                    if !inertial.children().any(|c| c.has_tag_name(part)) {
                        return Err(missing(
                            inertial,
                            format!("the <inertial> of link `{name}` has no <{part}>"),
                            &format!("needs <{part}>"),
                        ));
                    }
                }
                for c in inertial.children().filter(Node::is_element) {
                    let needed: &[&str] = match c.tag_name().name() {
                        "mass" => &["value"],
                        "inertia" => &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
                        _ => &[],
                    };
                    if let Some(a) = needed.iter().find(|a| c.attribute(**a).is_none()) {
                        return Err(missing(
                            c,
                            format!("<{}> of link `{name}` has no `{a}`", c.tag_name().name()),
                            &format!("needs {a}=\"…\""),
                        ));
                    }
                }
            }
            continue;
        }
        match node.attribute_node("type") {
            None => {
                return Err(missing(
                    node,
                    format!("joint `{name}` has no `type`"),
                    "needs type=\"…\"",
                ))
            }
            Some(t) if !JOINT_TYPES.contains(&t.value()) => {
                return Err(SyntaxError {
                    message: format!("joint `{name}` has unknown type `{}`", t.value()),
                    span: t.range_value(),
                    label: format!("not one of {}", JOINT_TYPES.join(", ")),
                })
            }
            Some(_) => {}
        }
        if let Some(mimic) = node.children().find(|c| c.has_tag_name("mimic")) {
            if mimic.attribute("joint").is_none() {
                return Err(missing(
                    mimic,
                    format!("the <mimic> of joint `{name}` has no `joint`"),
                    "needs joint=\"…\"",
                ));
            }
        }
        for end in ["parent", "child"] {
            match node.children().find(|c| c.has_tag_name(end)) {
                None => {
                    return Err(missing(
                        node,
                        format!("joint `{name}` has no <{end}>"),
                        &format!("needs <{end} link=\"…\"/>"),
                    ))
                }
                Some(c) if c.attribute("link").is_none() => {
                    return Err(missing(
                        c,
                        format!("the <{end}> of joint `{name}` has no `link`"),
                        "needs link=\"…\"",
                    ))
                }
                Some(_) => {}
            }
        }
    }
    Ok(())
}

/// Attributes that hold numbers: `(name, how many)`.
const NUMERIC_ATTRIBUTES: [(&str, usize); 17] = [
    ("xyz", 3),
    ("rpy", 3),
    ("value", 1),
    ("ixx", 1),
    ("ixy", 1),
    ("ixz", 1),
    ("iyy", 1),
    ("iyz", 1),
    ("izz", 1),
    ("lower", 1),
    ("upper", 1),
    ("effort", 1),
    ("velocity", 1),
    ("damping", 1),
    ("friction", 1),
    ("multiplier", 1),
    ("offset", 1),
];

/// Checks that the numeric attributes of origins, inertials, axes, limits and
/// mimics (and dynamics) hold the right count of finite numbers, so that such mistakes are
/// reported at the attribute rather than by urdf-rs without a position.
fn check_numbers(robot: Node<'_, '_>) -> Result<(), SyntaxError> {
    let tags = [
        "origin", "mass", "inertia", "axis", "limit", "mimic", "dynamics",
    ];
    for node in robot.descendants().filter(Node::is_element) {
        if !tags.contains(&node.tag_name().name()) {
            continue;
        }
        // Geometry and visuals are not read; only inertial and joint data matter.
        let in_visual = node.ancestors().any(|a| {
            let t = a.tag_name().name();
            t == "visual" || t == "collision"
        });
        if in_visual {
            continue;
        }
        for attribute in node.attributes() {
            let Some(&(_, count)) = NUMERIC_ATTRIBUTES
                .iter()
                .find(|(n, _)| *n == attribute.name())
            else {
                continue;
            };
            let words: Vec<&str> = attribute.value().split_whitespace().collect();
            let numbers: Vec<f64> = words.iter().filter_map(|w| w.parse().ok()).collect();
            let bad = |message: String, label: &str| SyntaxError {
                message,
                span: attribute.range_value(),
                label: label.to_string(),
            };
            if numbers.len() != words.len() {
                return Err(bad(
                    format!(
                        "attribute `{}` of <{}> is not a number list: \"{}\"",
                        attribute.name(),
                        node.tag_name().name(),
                        attribute.value()
                    ),
                    "not a number",
                ));
            }
            if numbers.len() != count {
                return Err(bad(
                    format!(
                        "attribute `{}` of <{}> needs {count} number{}, found {}",
                        attribute.name(),
                        node.tag_name().name(),
                        if count == 1 { "" } else { "s" },
                        numbers.len()
                    ),
                    &format!("expected {count}"),
                ));
            }
            let infinite_allowed =
                matches!(attribute.name(), "lower" | "upper" | "effort" | "velocity");
            if numbers
                .iter()
                .any(|x| x.is_nan() || (!infinite_allowed && x.is_infinite()))
            {
                return Err(bad(
                    format!(
                        "attribute `{}` of <{}> must be finite",
                        attribute.name(),
                        node.tag_name().name()
                    ),
                    "not finite",
                ));
            }
        }
    }
    Ok(())
}

/// The range of an element's start tag (up to the first `>`).
fn start_tag(node: Node<'_, '_>) -> Range<usize> {
    let range = node.range();
    let text = &node.document().input_text()[range.clone()];
    let end = text.find('>').map(|i| i + 1).unwrap_or(text.len());
    range.start..range.start + end
}

/// The byte offset of 1-based `row`, `col` (col counted in characters).
fn offset_of(text: &str, row: usize, col: usize) -> usize {
    let mut offset = 0;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        if i + 1 == row {
            return offset
                + line
                    .char_indices()
                    .nth(col.saturating_sub(1))
                    .map(|(b, _)| b)
                    .unwrap_or(line.len());
        }
        offset += line.len();
    }
    text.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_of_rows_and_columns() {
        let text = "ab\ncdé\nf";
        assert_eq!(offset_of(text, 1, 1), 0);
        assert_eq!(offset_of(text, 2, 3), 5);
        assert_eq!(offset_of(text, 3, 1), 8);
    }

    #[test]
    fn index_finds_names_and_children() {
        let text = r#"<robot name="r"><link name="a"/><joint name="j" type="fixed"><parent link="a"/><child link="a"/><axis xyz="0 0 1"/></joint></robot>"#;
        let index = index(text).unwrap();
        assert_eq!(&text[index.links[0].name.clone()], "a");
        assert_eq!(&text[index.joints[0].name.clone()], "j");
        assert_eq!(&text[index.joints[0].at("axis", "xyz")], "0 0 1");
    }

    #[test]
    fn syntax_error_points_at_its_line() {
        let text = "<robot name=\"r\">\n  <link name=\"a\">\n</robot>\n";
        let err = index(text).unwrap_err();
        let line = text[..err.span.start].matches('\n').count() + 1;
        assert_eq!(line, 3);
    }
}
