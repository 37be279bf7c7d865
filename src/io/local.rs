//! Contact lists from `dump local`: LAMMPS `compute property/local patom1 patom2` with
//! `compute pair/local`, or LIGGGHTS `compute pair/gran/local` (also as the VTK file of
//! `dump local/gran/vtk`, whose arrays are named). Their columns are only named
//! `c_ID[N]`, so a [`LocalMap`] says which column holds what; the entries are then mapped to
//! particle indices of a [`Packing`].

use super::frame::{self, RawFrame, Section};
use super::lines::LineReader;
use crate::error::{Error, ParseErrorKind, Result};
use crate::packing::{Field, Packing};
use std::path::Path;

/// What a column of a contact dump holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LocalRole {
    /// Id of the first particle.
    Id1,
    /// Id of the second particle.
    Id2,
    /// Centre distance.
    Dist,
    /// Overlap `r_a + r_b - |l|`.
    Overlap,
    /// Force components (on the first particle by the second, as the engine defines it).
    Fx,
    /// See [`LocalRole::Fx`].
    Fy,
    /// See [`LocalRole::Fx`].
    Fz,
    /// A second force group, added to the first: LAMMPS `compute pair/local fx fy fz` gives
    /// only the normal part of a granular contact force, and its `p1 p2 p3` the tangential
    /// part, so the whole force is the sum of the two triples.
    Ftx,
    /// See [`LocalRole::Ftx`].
    Fty,
    /// See [`LocalRole::Ftx`].
    Ftz,
}

impl LocalRole {
    fn from_name(s: &str) -> Option<LocalRole> {
        Some(match s {
            "id1" => LocalRole::Id1,
            "id2" => LocalRole::Id2,
            "dist" => LocalRole::Dist,
            "overlap" | "delta" => LocalRole::Overlap,
            "fx" => LocalRole::Fx,
            "fy" => LocalRole::Fy,
            "fz" => LocalRole::Fz,
            "ftx" => LocalRole::Ftx,
            "fty" => LocalRole::Fty,
            "ftz" => LocalRole::Ftz,
            _ => return None,
        })
    }
}

/// Which column (0-based) holds what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LocalMap {
    /// `(role, column)` pairs.
    pub roles: Vec<(LocalRole, usize)>,
}

/// Where a contact dump's columns are described.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum LocalLayout {
    /// Columns named `id1`, `id2`, ... (as granmod writes them), else ids in the first two
    /// columns other than `index` and nothing else interpreted.
    #[default]
    Auto,
    /// A spec such as `id1=1,id2=2,dist=3,fx=4,fy=5,fz=6` (1-based column numbers or column
    /// names from the `ITEM: ENTRIES` line).
    Spec(String),
}

impl LocalLayout {
    /// Resolve against the column names of a frame.
    pub fn resolve(&self, columns: &[String]) -> std::result::Result<LocalMap, ParseErrorKind> {
        let find = |c: &str| columns.iter().position(|x| x == c);
        match self {
            LocalLayout::Auto => {
                let mut roles = Vec::new();
                for name in [
                    "id1", "id2", "dist", "overlap", "delta", "fx", "fy", "fz", "ftx", "fty", "ftz",
                ] {
                    if let (Some(c), Some(role)) = (find(name), LocalRole::from_name(name)) {
                        roles.push((role, c));
                    }
                }
                if !roles.iter().any(|(r, _)| *r == LocalRole::Id1) {
                    // The first two columns other than `dump local`'s own `index`.
                    let ids: Vec<usize> = (0..columns.len())
                        .filter(|&k| columns[k] != "index")
                        .take(2)
                        .collect();
                    if ids.len() < 2 {
                        return Err(ParseErrorKind::MissingColumn {
                            needed: "two id columns in a contact dump".into(),
                        });
                    }
                    roles = vec![(LocalRole::Id1, ids[0]), (LocalRole::Id2, ids[1])];
                }
                Ok(LocalMap { roles })
            }
            LocalLayout::Spec(spec) => {
                let mut roles = Vec::new();
                for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
                    let bad = || {
                        ParseErrorKind::Other(format!(
                            "contact column spec `{part}`: expected role=column with role one of id1, id2, dist, overlap, fx, fy, fz, ftx, fty, ftz (a second force triple added to the first, as LAMMPS pair/local's p1 p2 p3 hold the tangential part) and column a 1-based number or a name of the ENTRIES line ({})",
                            columns.join(" ")
                        ))
                    };
                    let (role, c) = part.split_once('=').ok_or_else(bad)?;
                    let role = LocalRole::from_name(role.trim()).ok_or_else(bad)?;
                    let c = c.trim();
                    let col = match c.parse::<usize>() {
                        Ok(k) if k >= 1 && k <= columns.len() => k - 1,
                        Ok(_) => return Err(bad()),
                        Err(_) => find(c).ok_or_else(bad)?,
                    };
                    roles.push((role, col));
                }
                for need in [LocalRole::Id1, LocalRole::Id2] {
                    if !roles.iter().any(|(r, _)| *r == need) {
                        return Err(ParseErrorKind::MissingColumn {
                            needed: format!("{need:?} in the contact column spec").to_lowercase(),
                        });
                    }
                }
                Ok(LocalMap { roles })
            }
        }
    }
}

impl LocalMap {
    fn get(&self, role: LocalRole) -> Option<usize> {
        self.roles.iter().find(|(r, _)| *r == role).map(|(_, c)| *c)
    }
}

/// One frame of a contact dump.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactList {
    /// The timestep.
    pub timestep: u64,
    /// Particle id pairs, one per entry, in file order.
    pub pairs: Vec<(u64, u64)>,
    /// Centre distances, where the dump has them.
    pub dist: Option<Vec<f64>>,
    /// Overlaps, where the dump has them.
    pub overlap: Option<Vec<f64>>,
    /// Force vectors, where the dump has them.
    pub force: Option<Vec<[f64; 3]>>,
    /// Every column, by name.
    pub columns: Vec<Field>,
    /// Line of the first entry (for error messages).
    pub data_line: usize,
}

fn to_contacts(raw: &RawFrame, layout: &LocalLayout, file: &Path) -> Result<ContactList> {
    let h = &raw.header;
    let err = |line, kind| Error::Parse {
        file: file.to_path_buf(),
        line,
        kind,
    };
    if h.section != Section::Entries {
        return Err(err(
            h.first_line,
            ParseErrorKind::UnexpectedItem {
                expected: "a local dump (`ITEM: ENTRIES`)".into(),
                found: "a particle dump (`ITEM: ATOMS`)".into(),
            },
        ));
    }
    let map = layout
        .resolve(&h.columns)
        .map_err(|k| err(h.data_line.saturating_sub(1), k))?;
    let (Some(c1), Some(c2)) = (map.get(LocalRole::Id1), map.get(LocalRole::Id2)) else {
        return Err(err(
            h.data_line.saturating_sub(1),
            ParseErrorKind::MissingColumn {
                needed: "id1 and id2".into(),
            },
        ));
    };
    let pairs = id_pairs(raw, [c1, c2]).map_err(|(i, k)| err(h.data_line + i, k))?;
    let force = forces(raw, &map).map_err(|k| err(h.data_line.saturating_sub(1), k))?;
    let take = |role| map.get(role).map(|c| raw.column_values(c));
    Ok(ContactList {
        timestep: h.timestep,
        pairs,
        dist: take(LocalRole::Dist),
        overlap: take(LocalRole::Overlap),
        force,
        columns: h
            .columns
            .iter()
            .enumerate()
            .map(|(k, name)| Field {
                name: name.clone(),
                values: raw.column_values(k),
            })
            .collect(),
        data_line: h.data_line,
    })
}

/// The particle ids of each entry, from the columns `c1` and `c2`; the error names the entry.
fn id_pairs(
    raw: &RawFrame,
    [c1, c2]: [usize; 2],
) -> std::result::Result<Vec<(u64, u64)>, (usize, ParseErrorKind)> {
    let mut pairs = Vec::with_capacity(raw.header.count);
    for i in 0..raw.header.count {
        let (a, b) = (raw.at(i, c1), raw.at(i, c2));
        for v in [a, b] {
            if v < 0.0 || v.fract() != 0.0 || v > 9.0e15 {
                return Err((
                    i,
                    ParseErrorKind::OutOfRange {
                        column: "particle id".into(),
                        why: format!(
                            "{v} is not a valid id (say which columns hold the ids with --contact-columns id1=N,id2=M; LIGGGHTS `pair/gran/local pos id ...` puts them in columns 7 and 8)"
                        ),
                    },
                ));
            }
        }
        pairs.push((a as u64, b as u64));
    }
    Ok(pairs)
}

/// Each entry's contact force, where the dump has one: `fx fy [fz]`, plus `ftx fty [ftz]`
/// where a second triple holds the tangential part.
fn forces(
    raw: &RawFrame,
    map: &LocalMap,
) -> std::result::Result<Option<Vec<[f64; 3]>>, ParseErrorKind> {
    let triple = |roles: [LocalRole; 3]| match roles.map(|r| map.get(r)) {
        [Some(x), Some(y), z] => Some((x, y, z)),
        _ => None,
    };
    let value = |i, (x, y, z): (usize, usize, Option<usize>)| {
        [raw.at(i, x), raw.at(i, y), z.map_or(0.0, |z| raw.at(i, z))]
    };
    let normal = triple([LocalRole::Fx, LocalRole::Fy, LocalRole::Fz]);
    let tangential = triple([LocalRole::Ftx, LocalRole::Fty, LocalRole::Ftz]);
    if tangential.is_some() && normal.is_none() {
        return Err(ParseErrorKind::MissingColumn {
            needed: "fx and fy beside ftx, fty (the second force triple adds to the first)".into(),
        });
    }
    Ok(normal.map(|n| {
        (0..raw.header.count)
            .map(|i| {
                let f = value(i, n);
                match tangential {
                    Some(t) => {
                        let g = value(i, t);
                        [f[0] + g[0], f[1] + g[1], f[2] + g[2]]
                    }
                    None => f,
                }
            })
            .collect()
    }))
}

/// Read frame `index` (0-based; `None` for the last) of a contact dump.
pub fn read_contacts(
    path: &Path,
    index: Option<usize>,
    layout: &LocalLayout,
) -> Result<ContactList> {
    use super::source::DumpFormat;
    if matches!(
        super::source::detect(path)?,
        DumpFormat::LegacyVtk | DumpFormat::XmlVtk
    ) {
        check_vtk_index(index, path)?;
        return to_contacts(&super::vtk::contacts_frame(path)?, layout, path);
    }
    read_contacts_from(LineReader::open(path)?, index, layout)
}

/// `dump local/gran/vtk` writes one frame per file.
fn check_vtk_index(index: Option<usize>, path: &Path) -> Result<()> {
    if index.is_some_and(|k| k > 0) {
        return Err(Error::Parse {
            file: path.to_path_buf(),
            line: 0,
            kind: ParseErrorKind::NoSuchFrame {
                requested: index.map_or("last".into(), |k| k.to_string()),
                available: 1,
            },
        });
    }
    Ok(())
}

/// [`read_contacts`] from any source, such as bytes in memory: `source` is plain or gzip and
/// `name` stands for the file in error messages.
pub fn read_contacts_from_reader(
    source: impl std::io::BufRead + Send + 'static,
    name: &Path,
    index: Option<usize>,
    layout: &LocalLayout,
) -> Result<ContactList> {
    let mut source = source;
    let head = source.fill_buf().map_err(|e| Error::Io {
        file: name.to_path_buf(),
        source: e,
    })?;
    let head = head[..head.len().min(64)].to_vec();
    use super::source::DumpFormat;
    if matches!(
        super::source::format_of(&head, name),
        DumpFormat::LegacyVtk | DumpFormat::XmlVtk
    ) {
        let mut bytes = Vec::new();
        source.read_to_end(&mut bytes).map_err(|e| Error::Io {
            file: name.to_path_buf(),
            source: e,
        })?;
        check_vtk_index(index, name)?;
        return to_contacts(
            &super::vtk::contacts_frame_from_bytes(&bytes, name)?,
            layout,
            name,
        );
    }
    let lines = LineReader::new(super::lines::maybe_gz(source, name)?, name);
    read_contacts_from(lines, index, layout)
}

fn read_contacts_from(
    mut lines: LineReader,
    index: Option<usize>,
    layout: &LocalLayout,
) -> Result<ContactList> {
    let path = lines.path().to_path_buf();
    let path = path.as_path();
    let mut block = Vec::new();
    let mut prev = None;
    let mut last = None;
    let mut k = 0;
    while let Some(raw) = frame::read_frame(&mut lines, prev, &mut block)? {
        prev = Some(raw.header.count);
        if index == Some(k) {
            return to_contacts(&raw, layout, path);
        }
        last = Some(raw);
        k += 1;
    }
    match (index, last) {
        (None, Some(raw)) => to_contacts(&raw, layout, path),
        _ => Err(lines.error_at(
            0,
            ParseErrorKind::NoSuchFrame {
                requested: index.map_or("last".into(), |i| i.to_string()),
                available: k,
            },
        )),
    }
}

impl ContactList {
    /// Number of entries.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// Whether there are no entries.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// Map the id pairs to particle indices of `packing`; an unknown id is an error naming the
    /// entry's line in `file`.
    pub fn indices(&self, packing: &Packing, file: &Path) -> Result<Vec<(usize, usize)>> {
        let by_id = packing.index_by_id();
        self.pairs
            .iter()
            .enumerate()
            .map(|(k, (a, b))| {
                let look = |id: &u64| {
                    by_id.get(id).copied().ok_or_else(|| Error::Parse {
                        file: file.to_path_buf(),
                        line: self.data_line + k,
                        kind: ParseErrorKind::UnknownId { id: *id },
                    })
                };
                Ok((look(a)?, look(b)?))
            })
            .collect()
    }
}
