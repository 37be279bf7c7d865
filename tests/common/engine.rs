//! The engines' own frames as the fixture tests read them: a fixture's packing, and the
//! engine's contact list as granmod contacts carrying the engine's force on each contact.

use granmod::contact::{Contacts, from_list};
use granmod::io::{FrameSelection, LocalLayout, ReadOptions, read_contacts, read_packing};
use granmod::packing::Packing;
use std::path::{Path, PathBuf};

/// `fixtures/<fixture>` of this checkout.
pub fn fixture_dir(fixture: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(fixture)
}

/// The last frame of a packing dump.
pub fn last_frame(path: &Path) -> Packing {
    read_packing(path, FrameSelection::Last, &ReadOptions::default()).unwrap()
}

/// The engine's contact list at `path` (its id columns `ids`, e.g. `id1=2,id2=3`) as contacts
/// of `p`, each with the engine's force on its `b`: the sum of the column triples whose 1-based
/// first columns are `groups` (normal and tangential parts, or the total), which the engines
/// write as the force on the entry's first particle.
pub fn engine_contacts(p: &Packing, path: &Path, ids: &str, groups: &[usize]) -> Contacts {
    let list = read_contacts(path, None, &LocalLayout::Spec(ids.into())).unwrap();
    let pairs = list.indices(p, path).unwrap();
    let mut c = from_list(p, &pairs).unwrap();
    let src = c.source.clone().unwrap();
    let forces = src
        .iter()
        .zip(&c.list)
        .map(|(&k, ct)| {
            let mut f = [0.0; 3];
            for g in groups {
                for (x, v) in f.iter_mut().enumerate() {
                    *v += list.columns[g - 1 + x].values[k];
                }
            }
            let s = if pairs[k].0 == ct.a() { -1.0 } else { 1.0 };
            f.map(|v| s * v)
        })
        .collect();
    c.forces = Some(forces);
    c
}
