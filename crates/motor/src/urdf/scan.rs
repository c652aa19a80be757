//! The first pass over a URDF file's XML (quick-xml): each top-level `<joint>`'s line, type
//! and whether it has an `<axis>` — what urdf-rs's parse does not keep (it defaults a missing
//! axis and has no line numbers).

use std::collections::HashMap;
use std::path::Path;

use super::UrdfError;

/// What the first pass over the XML saw of each top-level `<joint>`: its line, type and
/// whether it has an `<axis>` (urdf-rs defaults a missing one).
#[derive(Debug, Clone)]
pub(super) struct JointSeen {
    pub line: usize,
    pub kind: String,
    pub has_axis: bool,
}

pub(super) fn scan_joints(
    text: &str,
    path: &Path,
) -> Result<HashMap<String, JointSeen>, UrdfError> {
    use quick_xml::events::Event;
    let xml_err = |message: String| UrdfError::Xml { path: path.to_path_buf(), message };
    let mut reader = quick_xml::Reader::from_str(text);
    let mut stack: Vec<Vec<u8>> = Vec::new();
    let mut out = HashMap::new();
    let mut current: Option<(String, JointSeen)> = None;
    loop {
        let pos = reader.buffer_position() as usize;
        let ev = reader.read_event().map_err(|e| {
            let line = text[..pos.min(text.len())].matches('\n').count() + 1;
            xml_err(format!("line {line}: {e}"))
        })?;
        let (start, empty) = match &ev {
            Event::Start(e) => (Some(e.clone()), false),
            Event::Empty(e) => (Some(e.clone()), true),
            _ => (None, false),
        };
        if let Some(e) = start {
            let name = e.name().as_ref().to_vec();
            let top_joint = name == b"joint" && stack.len() == 1 && stack[0] == b"robot";
            if top_joint {
                let attr = |key: &str| {
                    e.try_get_attribute(key)
                        .ok()
                        .flatten()
                        .map(|a| String::from_utf8_lossy(&a.value).into_owned())
                };
                let line = text[..pos.min(text.len())].matches('\n').count() + 1;
                let jname = attr("name").unwrap_or_default();
                let kind = attr("type").unwrap_or_default();
                let seen = JointSeen { line, kind, has_axis: false };
                if empty {
                    out.insert(jname, seen);
                } else {
                    current = Some((jname, seen));
                }
            } else if name == b"axis" && stack.len() == 2 && stack[1] == b"joint" {
                if let Some((_, s)) = current.as_mut() {
                    s.has_axis = true;
                }
            }
            if !empty {
                stack.push(name);
            }
        } else if let Event::End(_) = ev {
            if stack.len() == 2 && stack[1] == b"joint" {
                if let Some((n, s)) = current.take() {
                    out.insert(n, s);
                }
            }
            stack.pop();
        } else if let Event::Eof = ev {
            break;
        }
    }
    Ok(out)
}
