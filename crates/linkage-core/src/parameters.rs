//! A specimen's parameters by key ([`Parameters`]): a small map kept sorted in one vector.
//!
//! A specimen has a handful of parameters, and a run resolves, reads and frees them once per
//! specimen: keys that are the mechanism's own `'static` names are borrowed, not copied, and
//! the whole map is one allocation.

use crate::mechanism::{Key, ParamValue};

/// Parameters by key, iterated in key order (as a `BTreeMap<String, ParamValue>` would be).
///
/// ```
/// use linkage_core::mechanism::{ParamValue, Parameters};
/// let mut p = Parameters::new();
/// p.insert("steps", ParamValue::Number(20.0));
/// p.insert("lp_shortening", ParamValue::Number(0.1));
/// assert_eq!(p.get("steps"), Some(&ParamValue::Number(20.0)));
/// assert_eq!(p.keys().collect::<Vec<_>>(), ["lp_shortening", "steps"]);
/// assert_eq!(p.insert("steps", ParamValue::Number(30.0)), Some(ParamValue::Number(20.0)));
/// assert_eq!(p.len(), 2);
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Parameters(Vec<(Key, ParamValue)>);

impl Parameters {
    /// No parameters.
    pub const fn new() -> Self {
        Self(Vec::new())
    }

    /// No parameters, with room for `n` without reallocating.
    pub fn with_capacity(n: usize) -> Self {
        Self(Vec::with_capacity(n))
    }

    /// Makes room for `n` more parameters.
    pub fn reserve(&mut self, n: usize) {
        self.0.reserve(n);
    }

    fn position(&self, key: &str) -> Result<usize, usize> {
        self.0.binary_search_by(|(k, _)| key_order(k, key))
    }

    /// Where `key` is: a specimen has few parameters, and comparing lengths first (then the
    /// bytes of the few of equal length) is cheaper than a binary search's ordered compares.
    fn find(&self, key: &str) -> Option<usize> {
        if self.0.len() > 16 {
            return self.position(key).ok();
        }
        self.0
            .iter()
            .position(|(k, _)| k.len() == key.len() && k.as_bytes() == key.as_bytes())
    }

    /// The value of `key`, if given.
    pub fn get(&self, key: &str) -> Option<&ParamValue> {
        self.find(key).map(|i| &self.0[i].1)
    }

    /// The value of `key` for changing in place, if given.
    pub fn get_mut(&mut self, key: &str) -> Option<&mut ParamValue> {
        self.find(key).map(|i| &mut self.0[i].1)
    }

    /// Whether `key` is given.
    pub fn contains_key(&self, key: &str) -> bool {
        self.find(key).is_some()
    }

    /// Sets `key` to `value`, returning the value it replaces.
    pub fn insert(&mut self, key: impl Into<Key>, value: ParamValue) -> Option<ParamValue> {
        let key = key.into();
        // Readers insert in key order often enough that the end is worth checking first.
        if self
            .0
            .last()
            .is_none_or(|(last, _)| key_order(last, &key).is_lt())
        {
            self.0.push((key, value));
            return None;
        }
        match self.position(&key) {
            Ok(i) => Some(std::mem::replace(&mut self.0[i].1, value)),
            Err(i) => {
                self.0.insert(i, (key, value));
                None
            }
        }
    }

    /// Removes `key`, returning its value.
    pub fn remove(&mut self, key: &str) -> Option<ParamValue> {
        self.find(key).map(|i| self.0.remove(i).1)
    }

    /// The keys, in order.
    pub fn keys(&self) -> impl DoubleEndedIterator<Item = &str> + ExactSizeIterator {
        self.0.iter().map(|(k, _)| k.as_ref())
    }

    /// The keys with their values, in key order.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = (&str, &ParamValue)> + ExactSizeIterator {
        self.0.iter().map(|(k, v)| (k.as_ref(), v))
    }

    /// How many parameters are given.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether none is given.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Removes every parameter, keeping the storage.
    pub fn clear(&mut self) {
        self.0.clear();
    }
}

/// The order of two keys (`str`'s): the first bytes decide most comparisons of parameter
/// names without a call to compare the rest.
#[inline]
fn key_order(a: &str, b: &str) -> std::cmp::Ordering {
    match (a.as_bytes().first(), b.as_bytes().first()) {
        (Some(x), Some(y)) if x != y => x.cmp(y),
        _ => a.cmp(b),
    }
}

impl<K: Into<Key>> Extend<(K, ParamValue)> for Parameters {
    fn extend<I: IntoIterator<Item = (K, ParamValue)>>(&mut self, items: I) {
        for (k, v) in items {
            self.insert(k, v);
        }
    }
}

impl<K: Into<Key>> FromIterator<(K, ParamValue)> for Parameters {
    fn from_iter<I: IntoIterator<Item = (K, ParamValue)>>(items: I) -> Self {
        let mut p = Self::new();
        p.extend(items);
        p
    }
}

impl<'a> IntoIterator for &'a Parameters {
    type Item = (&'a str, &'a ParamValue);
    type IntoIter = std::iter::Map<
        std::slice::Iter<'a, (Key, ParamValue)>,
        fn(&'a (Key, ParamValue)) -> (&'a str, &'a ParamValue),
    >;

    fn into_iter(self) -> Self::IntoIter {
        self.0.iter().map(|(k, v)| (k.as_ref(), v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::collections::BTreeMap;

    proptest! {
        /// Any sequence of inserts and removes leaves what a BTreeMap would hold, in order.
        #[test]
        fn behaves_as_a_sorted_map(ops in proptest::collection::vec((0u8..30, any::<bool>(), -5.0f64..5.0), 0..80)) {
            let mut ours = Parameters::new();
            let mut map = BTreeMap::new();
            for (k, insert, v) in ops {
                let key = format!("{}{k}", char::from(b'a' + k % 5));
                if insert {
                    prop_assert_eq!(
                        ours.insert(key.clone(), ParamValue::Number(v)),
                        map.insert(key, ParamValue::Number(v))
                    );
                } else {
                    prop_assert_eq!(ours.remove(&key), map.remove(&key));
                }
            }
            let expected: Vec<(&str, &ParamValue)> = map.iter().map(|(k, v)| (k.as_str(), v)).collect();
            prop_assert_eq!(ours.iter().collect::<Vec<_>>(), expected);
            for k in 0..30 {
                let key = format!("{}{k}", char::from(b'a' + k % 5));
                prop_assert_eq!(ours.get(&key), map.get(&key));
                prop_assert_eq!(ours.contains_key(&key), map.contains_key(&key));
            }
        }
    }
}
