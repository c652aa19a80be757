//! A binding's variables — task variable → object id, in the task's parameter order — as a
//! JSON map in that order and as text for people.

use std::collections::BTreeMap;

use serde::ser::{Serialize, SerializeMap, Serializer};

/// The variables as a JSON map, in their order (`{"Obj": "o3", "Ref": "o1"}`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct VarsMap<'a>(pub &'a [(String, String)]);

impl Serialize for VarsMap<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, x) in self.0 {
            m.serialize_entry(k, x)?;
        }
        m.end()
    }
}

/// `serialize_with` for a field holding variables (see [`VarsMap`]).
pub(crate) fn ser_vars<S: Serializer>(v: &[(String, String)], s: S) -> Result<S::Ok, S::Error> {
    VarsMap(v).serialize(s)
}

/// The variables for people: `Obj = o3, Ref = o1`.
pub fn vars_text(v: &[(String, String)]) -> String {
    v.iter().map(|(k, x)| format!("{k} = {x}")).collect::<Vec<_>>().join(", ")
}

/// The binding as a map (for JSON built elsewhere).
pub fn binding_map(v: &[(String, String)]) -> BTreeMap<String, String> {
    v.iter().cloned().collect()
}
