//! Checks a set against its mechanism and turns raw specimens into [`Specimen`]s: landmark
//! keys (names or numbers) resolved, unknown keys rejected with the closest name, parameters
//! merged (set, then specimen, then `--param`).

use std::collections::BTreeMap;
use std::sync::Arc;

use linkage_core::geometry::Point;
use linkage_core::mechanism::{Mechanism, ParamValue, Specimen};

use crate::diagnostics::{Failure, suggest};
use crate::params::Override;
use crate::registry::{self, MechanismRef};
use crate::set::{Loc, RawParam, RawSpecimen, SetHeader};

/// A set whose header has been checked: the mechanism to run and the merged set parameters.
#[derive(Debug, Clone)]
pub struct PreparedSet {
    /// The set's header as read.
    pub header: SetHeader,
    /// The mechanism (registered or declared).
    pub mechanism: MechanismRef,
    /// Landmark names in numbering order (tpsDig points map onto these by position).
    landmark_order: Vec<String>,
    /// Set parameters after `--param`, before specimen overrides.
    set_parameters: BTreeMap<String, ParamValue>,
    /// `--param` overrides (applied after specimen parameters).
    overrides: Vec<Override>,
}

impl PreparedSet {
    /// The set's label in outputs: its file name.
    pub fn label(&self) -> &str {
        &self.header.source.name
    }

    /// The mechanism.
    pub fn mechanism(&self) -> &dyn Mechanism {
        self.mechanism.get()
    }
}

/// Looks up the mechanism and checks the set parameters and overrides.
///
/// An unknown mechanism is a fatal failure; a bad parameter fails the whole set.
pub fn prepare(
    registry: &'static [&'static dyn Mechanism],
    header: SetHeader,
    overrides: &[Override],
) -> Result<PreparedSet, Failure> {
    let src = Arc::clone(&header.source);
    let id = &header.mechanism;
    let registered = registry::find(registry, &id.value).ok_or_else(|| {
        let ids: Vec<&str> = registry.iter().map(|m| m.id()).collect();
        let hint = match crate::diagnostics::closest(&id.value, ids.iter().copied()) {
            Some(k) => format!(
                "did you mean `{k}`? known mechanisms: {}",
                registry::known_ids(registry)
            ),
            None => format!("known mechanisms: {}", registry::known_ids(registry)),
        };
        Failure::fatal(
            &src,
            id.loc.clone(),
            format!("unknown mechanism `{}`", id.value),
        )
        .with_help(hint)
    })?;
    let mechanism = match &header.linkage {
        None => MechanismRef::Registered(registered),
        Some(decl) => match registered.declare(&decl.value) {
            Ok(Some(m)) => MechanismRef::Declared(Arc::from(m)),
            Ok(None) => {
                return Err(Failure::new(
                    &src,
                    decl.loc.clone(),
                    format!("mechanism `{}` does not take a `[linkage]` table", id.value),
                ));
            }
            Err(e) => {
                return Err(Failure::new(
                    &src,
                    decl.loc.clone(),
                    format!("[linkage]: {e}"),
                ));
            }
        },
    };
    let m = mechanism.get();
    let mut order: Vec<_> = m.landmarks().iter().collect();
    order.sort_by_key(|l| l.number);
    let landmark_order = order.iter().map(|l| l.name.to_string()).collect();
    let mut set_parameters = BTreeMap::new();
    for p in &header.parameters {
        check_parameter(m, &src, p)?;
        set_parameters.insert(p.key.value.clone(), p.value.clone());
    }
    for o in overrides {
        check_known(m, &o.key).map_err(|help| {
            Failure::new(
                &src,
                Loc::Unknown,
                format!(
                    "--param: unknown parameter `{}` for mechanism `{}`",
                    o.key,
                    m.id()
                ),
            )
            .with_help(help)
        })?;
    }
    Ok(PreparedSet {
        header,
        mechanism,
        landmark_order,
        set_parameters,
        overrides: overrides.to_vec(),
    })
}

fn check_known(m: &dyn Mechanism, key: &str) -> Result<(), String> {
    let keys: Vec<&str> = m.parameters().iter().map(|p| p.key.as_ref()).collect();
    if keys.contains(&key) {
        Ok(())
    } else {
        Err(suggest(key, "parameter", &keys))
    }
}

fn check_parameter(
    m: &dyn Mechanism,
    src: &Arc<crate::set::SourceFile>,
    p: &RawParam,
) -> Result<(), Failure> {
    check_known(m, &p.key.value).map_err(|help| {
        Failure::new(
            src,
            p.key.loc.clone(),
            format!("unknown parameter `{}`", p.key.value),
        )
        .with_help(help)
    })
}

/// Resolves one specimen against its prepared set.
pub fn specimen(set: &PreparedSet, raw: &RawSpecimen) -> Result<Specimen, Failure> {
    let src = &set.header.source;
    let m = set.mechanism();
    let fail = |loc: &Loc, msg: String| Failure::new(src, loc.clone(), msg).for_specimen(&raw.id);
    let mut out = Specimen::new(raw.id.clone());
    let mut seen = std::collections::BTreeSet::new();
    for l in &raw.landmarks {
        let key = l.key.value.as_str();
        let name = if set.header.positional {
            let i: usize = key.parse().unwrap_or(0);
            set.landmark_order
                .get(i.wrapping_sub(1))
                .cloned()
                .ok_or_else(|| {
                    fail(
                        &l.key.loc,
                        format!(
                            "landmark {i} is beyond the {} landmarks of mechanism `{}`",
                            set.landmark_order.len(),
                            m.id()
                        ),
                    )
                })?
        } else {
            resolve_landmark(m, key).ok_or_else(|| {
                let names: Vec<&str> = m.landmarks().iter().map(|d| d.name.as_ref()).collect();
                fail(
                    &l.key.loc,
                    format!("unknown landmark `{key}` for mechanism `{}`", m.id()),
                )
                .with_help(suggest(key, "landmark", &names))
            })?
        };
        if !seen.insert(name.clone()) {
            return Err(fail(
                &l.key.loc,
                format!("landmark `{name}` is given twice"),
            ));
        }
        if let Some([x, y]) = l.at {
            out.landmarks.insert(name, Point::new(x, y));
        }
    }
    out.parameters = set.set_parameters.clone();
    for p in &raw.parameters {
        check_parameter(m, src, p).map_err(|f| f.for_specimen(&raw.id))?;
        out.parameters.insert(p.key.value.clone(), p.value.clone());
    }
    for o in &set.overrides {
        out.parameters.insert(o.key.clone(), o.value.clone());
    }
    Ok(out)
}

/// The canonical name for a landmark key: a name, or a number of the mechanism's table.
pub fn resolve_landmark(m: &dyn Mechanism, key: &str) -> Option<String> {
    if let Some(l) = m.landmark_by_name(key) {
        return Some(l.name.to_string());
    }
    let n: u32 = key.trim().parse().ok()?;
    m.landmark_by_number(n).map(|l| l.name.to_string())
}
