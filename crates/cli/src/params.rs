//! Command-line parameter overrides (`--param KEY=VALUE`).

use linkage_core::mechanism::ParamValue;

/// One `--param KEY=VALUE` override, applied to every specimen of every input.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Parameter key.
    pub key: String,
    /// Its value.
    pub value: ParamValue,
}

/// Parses `KEY=VALUE`: the value is read as TOML (`0.1`, `true`, `["a", "b"]`, `"text"`), and
/// as plain text when it is not valid TOML.
///
/// ```
/// use jawlink::params::parse_override;
/// use linkage_core::mechanism::ParamValue;
/// let o = parse_override("steps=20").unwrap();
/// assert_eq!((o.key.as_str(), o.value), ("steps", ParamValue::Number(20.0)));
/// assert_eq!(parse_override("mode=fast").unwrap().value, ParamValue::Text("fast".into()));
/// assert!(parse_override("steps").is_err());
/// ```
pub fn parse_override(arg: &str) -> Result<Override, String> {
    let (key, value) = arg
        .split_once('=')
        .ok_or_else(|| format!("expected KEY=VALUE, found `{arg}`"))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(format!("empty parameter key in `{arg}`"));
    }
    let value = value.trim();
    Ok(Override {
        key: key.to_owned(),
        value: parse_value(value).unwrap_or_else(|| ParamValue::Text(value.to_owned())),
    })
}

/// A TOML value text as a parameter value, if it is one.
fn parse_value(text: &str) -> Option<ParamValue> {
    let table: toml::Table = toml::from_str(&format!("v = {text}")).ok()?;
    from_toml(table.get("v")?)
}

/// A TOML value as a parameter value (`None` for dates and tables).
pub fn from_toml(v: &toml::Value) -> Option<ParamValue> {
    Some(match v {
        toml::Value::String(s) => ParamValue::Text(s.clone()),
        toml::Value::Integer(i) => ParamValue::Number(*i as f64),
        toml::Value::Float(f) => ParamValue::Number(*f),
        toml::Value::Boolean(b) => ParamValue::Flag(*b),
        toml::Value::Array(items) => {
            ParamValue::List(items.iter().map(from_toml).collect::<Option<_>>()?)
        }
        _ => return None,
    })
}
