//! Geometry files: the TOML form of a [`Geometry`], read where the scenario files are read.
//!
//! ```toml
//! base_joints = [[0.1414, 0.1414, -0.3], [0.1414, -0.1414, -0.3]]
//! platform_joints = [[0.106, 0.106, 0.05], [0.106, -0.106, 0.05]]
//! length_offsets = [0.001, -0.0005]   # optional, default [0, 0]
//! ```
//!
//! A wrist has exactly two limbs: two base joints, two platform joints, three coordinates
//! each and two offsets. Any other count is refused by key (TOML arrays read into fixed
//! arrays would silently drop extra entries).

use nswrist_geometry::{Geometry, GeometryError, GeometrySpec};
use serde::{Deserialize, Deserializer};

use crate::SimError;

/// A geometry table as written, before the counts are checked.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGeometry {
    base_joints: Vec<Vec<f64>>,
    platform_joints: Vec<Vec<f64>>,
    #[serde(default)]
    length_offsets: Option<Vec<f64>>,
}

/// A wrong count: the key at fault and what is wrong.
struct CountError {
    key: String,
    message: String,
}

fn joints(key: &'static str, rows: &[Vec<f64>]) -> Result<[[f64; 3]; 2], CountError> {
    if rows.len() != 2 {
        return Err(CountError {
            key: key.into(),
            message: format!(
                "a wrist has exactly two `{key}` (one per limb), found {}",
                rows.len()
            ),
        });
    }
    let mut out = [[0.0; 3]; 2];
    for (i, row) in rows.iter().enumerate() {
        out[i] = row.as_slice().try_into().map_err(|_| CountError {
            key: format!("{key}[{i}]"),
            message: format!(
                "a joint has three coordinates (x, y, z), found {}",
                row.len()
            ),
        })?;
    }
    Ok(out)
}

impl RawGeometry {
    fn spec(&self) -> Result<GeometrySpec, CountError> {
        let length_offsets = match &self.length_offsets {
            None => [0.0; 2],
            Some(o) => o.as_slice().try_into().map_err(|_| CountError {
                key: "length_offsets".into(),
                message: format!(
                    "a wrist has exactly two `length_offsets`, found {}",
                    o.len()
                ),
            })?,
        };
        Ok(GeometrySpec {
            base_joints: joints("base_joints", &self.base_joints)?,
            platform_joints: joints("platform_joints", &self.platform_joints)?,
            length_offsets,
        })
    }
}

/// Parse and validate a geometry file's text; `origin` (a file name) prefixes messages.
///
/// # Errors
/// - [`SimError::Scenario`] with the line for a text nested too deep or with too long an
///   array ([`crate::bounds`]); with the line and the key for malformed TOML, a missing or
///   unknown key, a wrong type, or a count other than two joints per body, three
///   coordinates per joint and two offsets;
/// - [`SimError::Geometry`] for a layout [`Geometry::new`] refuses.
///
/// ```
/// use nswrist_sim::geometry_from_toml_str;
/// let text = "base_joints = [[0.1414, 0.1414, -0.3], [0.1414, -0.1414, -0.3]]
/// platform_joints = [[0.106, 0.106, 0.05], [0.106, -0.106, 0.05]]
/// length_offsets = [0.001, -0.0005]";
/// let g = geometry_from_toml_str(text, "wrist.toml").unwrap();
/// assert_eq!(g.length_offsets(), [0.001, -0.0005]);
/// // A third base joint is refused by key, at its line.
/// let three = text.replace("-0.3]]", "-0.3], [0.0, 0.2, -0.3]]");
/// let e = geometry_from_toml_str(&three, "wrist.toml").unwrap_err();
/// assert_eq!(e.key().as_deref(), Some("base_joints"));
/// assert!(e.to_string().starts_with("wrist.toml:1:"), "{e}");
/// ```
pub fn geometry_from_toml_str(text: &str, origin: &str) -> Result<Geometry, SimError> {
    crate::bounds::check_toml_bounds(text, origin)?;
    let raw: RawGeometry =
        toml::from_str(text).map_err(|e| crate::source::syntax_error(origin, text, &e))?;
    let spec = raw.spec().map_err(|e| SimError::Scenario {
        origin: origin.into(),
        line: key_line(text, &e.key),
        key: Some(e.key),
        message: e.message,
    })?;
    Geometry::try_from(spec).map_err(|e| SimError::Located {
        origin: origin.into(),
        line: key_line(text, layout_key(&e)),
        source: Box::new(SimError::Geometry(e)),
    })
}

/// The key of a geometry file that a layout error is about (the limbs' joints when the
/// error is about the layout as a whole).
fn layout_key(e: &GeometryError) -> &'static str {
    match e {
        GeometryError::NonFinite { field }
        | GeometryError::JointAtCentre { field, .. }
        | GeometryError::OffsetTooLarge { field, .. } => field.name,
        GeometryError::CoincidentJoints { field, .. } => field,
        _ => "base_joints",
    }
}

/// The TOML text of a geometry, which [`geometry_from_toml_str`] reads back exactly.
/// Zero length offsets are not written.
///
/// ```
/// use nswrist_geometry::Geometry;
/// use nswrist_sim::{geometry_from_toml_str, geometry_to_toml_string};
/// let g = Geometry::default().with_length_offsets([1e-3, -1.2e-3]).unwrap();
/// let text = geometry_to_toml_string(&g);
/// assert_eq!(geometry_from_toml_str(&text, "fitted.toml").unwrap(), g); // bit for bit
/// assert!(!geometry_to_toml_string(&Geometry::default()).contains("length_offsets"));
/// ```
pub fn geometry_to_toml_string(geometry: &Geometry) -> String {
    // Two arrays of finite floats always serialise.
    toml::to_string(&GeometrySpec::from(geometry.clone())).unwrap_or_default()
}

/// The line of `key` (or of the key it indexes) in `text`, 1-based.
fn key_line(text: &str, key: &str) -> Option<usize> {
    let name = key.split('[').next().unwrap_or(key);
    text.lines()
        .position(|l| l.split_once('=').is_some_and(|(k, _)| k.trim() == name))
        .map(|i| i + 1)
}

/// `Option<Geometry>` from a scenario's `[geometry]` or `[true_geometry]` table, with the
/// counts checked as in [`geometry_from_toml_str`].
pub(crate) fn deserialize_optional<'de, D: Deserializer<'de>>(
    d: D,
) -> Result<Option<Geometry>, D::Error> {
    let Some(raw) = Option::<RawGeometry>::deserialize(d)? else {
        return Ok(None);
    };
    let spec = raw
        .spec()
        .map_err(|e| serde::de::Error::custom(format!("`{}`: {}", e.key, e.message)))?;
    Geometry::try_from(spec)
        .map(Some)
        .map_err(serde::de::Error::custom)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEFAULT_TOML: &str = "base_joints = [[0.1414213562373095, 0.1414213562373095, -0.3], \
        [0.1414213562373095, -0.1414213562373095, -0.3]]\n\
        platform_joints = [[0.10606601717798213, 0.10606601717798213, 0.05], \
        [0.10606601717798213, -0.10606601717798213, 0.05]]\n";

    fn read(text: &str) -> Result<Geometry, SimError> {
        geometry_from_toml_str(text, "g.toml")
    }

    #[test]
    fn round_trip() {
        let g = read(DEFAULT_TOML).unwrap();
        assert!((g.base_joint(1) - Geometry::default().base_joint(1)).norm() < 1e-15);
        let again = read(&geometry_to_toml_string(&g)).unwrap();
        assert_eq!(again, g);
        // Zero offsets are not written, so older files and outputs are unchanged.
        assert!(!geometry_to_toml_string(&Geometry::default()).contains("length_offsets"));
        let g = read(&format!(
            "{DEFAULT_TOML}length_offsets = [0.001, -0.0025]\n"
        ))
        .unwrap();
        assert_eq!(g.length_offsets(), [0.001, -0.0025]);
        assert_eq!(read(&geometry_to_toml_string(&g)).unwrap(), g);
    }

    #[test]
    fn refuses_counts_other_than_two_by_key() {
        let three = DEFAULT_TOML.replace("-0.3]]\nplatform", "-0.3], [0.1, 0.1, -0.3]]\nplatform");
        let e = read(&three).unwrap_err();
        assert!(
            matches!(&e, SimError::Scenario { key: Some(k), line: Some(1), .. } if k == "base_joints"),
            "{e}"
        );
        assert!(e.to_string().contains("found 3"), "{e}");
        let one = "base_joints = [[0.2, 0.0, -0.3]]\nplatform_joints = [[0.1, 0.1, 0.05], [0.1, -0.1, 0.05]]\n";
        let e = read(one).unwrap_err();
        assert!(e.to_string().contains("found 1"), "{e}");
        let four = DEFAULT_TOML.replace("0.05]]", "0.05, 1.0]]");
        let e = read(&four).unwrap_err();
        assert!(
            matches!(&e, SimError::Scenario { key: Some(k), line: Some(2), .. } if k == "platform_joints[1]"),
            "{e}"
        );
        let e = read(&format!("{DEFAULT_TOML}length_offsets = [0.0, 0.0, 0.0]\n")).unwrap_err();
        assert!(
            matches!(&e, SimError::Scenario { key: Some(k), line: Some(3), .. } if k == "length_offsets"),
            "{e}"
        );
    }

    #[test]
    fn parse_and_validation_errors_name_key_and_line() {
        let e = read("base_joints = [[1,2,3],[4,5,6]]\nplatfrom_joints = 3\n").unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("platfrom_joints") && msg.contains("g.toml:2"),
            "{msg}"
        );
        assert_eq!(msg.lines().count(), 1, "{msg}");
        let e = read(&format!("{DEFAULT_TOML}length_offsets = [0.5, 0]\n")).unwrap_err();
        assert!(
            matches!(&e, SimError::Located { line: Some(3), source, .. } if matches!(**source, SimError::Geometry(_))),
            "{e}"
        );
        assert!(
            e.to_string().starts_with("g.toml:3: `length_offsets[0]`"),
            "{e}"
        );
        // A layout refused as a whole names the file too.
        let same = "base_joints = [[0.2, 0.0, -0.3], [0.2, 0.0, -0.3]]\nplatform_joints = [[0.1, 0.1, 0.05], [0.1, -0.1, 0.05]]\n";
        let e = read(same).unwrap_err();
        assert!(
            e.to_string().starts_with("g.toml:1: the two `base_joints`"),
            "{e}"
        );
    }
}
