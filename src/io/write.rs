//! Writers: packings as LAMMPS `dump custom` text (readable by LAMMPS tools, OVITO and granmod
//! itself), and contact lists as CSV or as a LAMMPS `dump local`. Floats are written with the
//! shortest representation that reads back exactly, so nothing is lost in a round trip.

use super::atomic::AtomicFile;
use crate::cell::Boundary;
use crate::contact::{Contact, Contacts};
use crate::error::{Error, Result};
use crate::packing::Packing;
use flate2::Compression;
use flate2::write::GzEncoder;
use std::io::Write;
use std::path::Path;

/// A file being written, plain or gzip (by its name ending in `.gz`), through a temporary
/// file renamed into place by [`Output::finish`] (see [`super::atomic`]).
pub enum Output {
    /// Plain text.
    Plain(AtomicFile),
    /// Gzip-compressed.
    Gz(GzEncoder<AtomicFile>),
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Output::Plain(w) => w.write(buf),
            Output::Gz(w) => w.write(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Output::Plain(w) => w.flush(),
            Output::Gz(w) => w.flush(),
        }
    }
}

impl Output {
    /// Write the rest (and the gzip trailer), sync, and rename the file into place; on
    /// failure nothing is left under the file's name but what was there before.
    pub fn finish(self) -> Result<()> {
        match self {
            Output::Plain(w) => w.commit(),
            Output::Gz(w) => {
                // The encoder's error drops the file inside it, which removes the temporary.
                let path = w.get_ref().target().to_path_buf();
                w.finish()
                    .map_err(|e| super::atomic::write_error(&path, e))?
                    .commit()
            }
        }
    }
}

/// Start writing a file (renamed into place by [`Output::finish`]); gzip it when the name
/// ends in `.gz`.
pub fn create(path: &Path) -> Result<Output> {
    let w = AtomicFile::create(path)?;
    if path.extension().is_some_and(|e| e == "gz") {
        Ok(Output::Gz(GzEncoder::new(w, Compression::fast())))
    } else {
        Ok(Output::Plain(w))
    }
}

/// Write a file with `body`, whole or not at all, naming the file in any error.
pub fn write_file(
    path: &Path,
    body: impl FnOnce(&mut Output) -> std::io::Result<()>,
) -> Result<()> {
    let mut out = create(path)?;
    body(&mut out).map_err(|e| super::atomic::write_error(path, e))?;
    out.finish()
}

fn flags(p: &Packing) -> String {
    p.cell
        .boundary
        .iter()
        .map(|b| b.iter().map(|x| Boundary::as_char(*x)).collect::<String>())
        .collect::<Vec<_>>()
        .join(" ")
}

/// Write the `ITEM: BOX BOUNDS` block of a packing's cell (restricted triclinic when tilted;
/// a cell that LAMMPS's restricted form cannot hold is written as `abc origin`).
fn write_box(w: &mut dyn Write, p: &Packing) -> std::io::Result<()> {
    let c = &p.cell;
    let e = c.edges;
    let restricted = e[0][1] == 0.0 && e[0][2] == 0.0 && e[1][2] == 0.0;
    if c.is_orthogonal() {
        writeln!(w, "ITEM: BOX BOUNDS {}", flags(p))?;
        for k in 0..3 {
            writeln!(w, "{:?} {:?}", c.origin[k], c.origin[k] + e[k][k])?;
        }
    } else if restricted {
        let [xy, xz, yz] = c.tilt();
        let (xlo, ylo, zlo) = (c.origin[0], c.origin[1], c.origin[2]);
        let (xhi, yhi, zhi) = (xlo + e[0][0], ylo + e[1][1], zlo + e[2][2]);
        writeln!(w, "ITEM: BOX BOUNDS xy xz yz {}", flags(p))?;
        let xlb = xlo + 0f64.min(xy).min(xz).min(xy + xz);
        let xhb = xhi + 0f64.max(xy).max(xz).max(xy + xz);
        writeln!(w, "{xlb:?} {xhb:?} {xy:?}")?;
        writeln!(
            w,
            "{:?} {:?} {xz:?}",
            ylo + 0f64.min(yz),
            yhi + 0f64.max(yz)
        )?;
        writeln!(w, "{zlo:?} {zhi:?} {yz:?}")?;
    } else {
        writeln!(w, "ITEM: BOX BOUNDS abc origin {}", flags(p))?;
        for k in 0..3 {
            writeln!(
                w,
                "{:?} {:?} {:?} {:?}",
                e[k][0], e[k][1], e[k][2], c.origin[k]
            )?;
        }
    }
    Ok(())
}

/// Write a packing as one `dump custom` frame: `id type x y z radius`, then image flags where
/// known, then every field, then `extra` columns (name, one value per particle).
pub fn write_dump(w: &mut dyn Write, p: &Packing, extra: &[(&str, &[f64])]) -> std::io::Result<()> {
    writeln!(
        w,
        "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}",
        p.timestep,
        p.len()
    )?;
    write_box(w, p)?;
    write!(w, "ITEM: ATOMS id type x y z radius")?;
    if p.images.is_some() {
        write!(w, " ix iy iz")?;
    }
    for f in &p.fields {
        write!(w, " {}", f.name)?;
    }
    for (name, _) in extra {
        write!(w, " {name}")?;
    }
    writeln!(w)?;
    let mut line = String::with_capacity(256);
    for i in 0..p.len() {
        use std::fmt::Write as _;
        line.clear();
        let x = p.positions[i];
        let _ = write!(
            line,
            "{} {} {:?} {:?} {:?} {:?}",
            p.ids[i], p.types[i], x[0], x[1], x[2], p.radii[i]
        );
        if let Some(im) = &p.images {
            let _ = write!(line, " {} {} {}", im[i][0], im[i][1], im[i][2]);
        }
        for f in &p.fields {
            let _ = write!(line, " {:?}", f.values[i]);
        }
        for (_, v) in extra {
            let _ = write!(line, " {:?}", v[i]);
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}

fn row(c: &Contact, p: &Packing, force: Option<[f64; 3]>) -> String {
    let mut s = format!(
        "{} {} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {:?} {} {} {}",
        p.ids[c.a()],
        p.ids[c.b()],
        c.length(),
        c.overlap,
        c.l[0],
        c.l[1],
        c.l[2],
        c.n()[0],
        c.n()[1],
        c.n()[2],
        c.image[0],
        c.image[1],
        c.image[2]
    );
    if let Some(f) = force {
        s.push_str(&format!(" {:?} {:?} {:?}", f[0], f[1], f[2]));
    }
    s
}

const COLUMNS: &str = "id1 id2 dist overlap lx ly lz nx ny nz imx imy imz";

/// Write contacts as CSV with a header line: ids, distance, overlap, branch vector, normal,
/// image of the second particle.
pub fn write_contacts_csv(w: &mut dyn Write, p: &Packing, c: &Contacts) -> std::io::Result<()> {
    writeln!(w, "{}", COLUMNS.replace(' ', ","))?;
    for k in &c.list {
        writeln!(w, "{}", row(k, p, None).replace(' ', ","))?;
    }
    Ok(())
}

/// Write contacts as a LAMMPS `dump local` frame whose columns are named, so that
/// `granmod` reads it back without a column map.
pub fn write_contacts_local(w: &mut dyn Write, p: &Packing, c: &Contacts) -> std::io::Result<()> {
    writeln!(
        w,
        "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ENTRIES\n{}",
        p.timestep,
        c.len()
    )?;
    write_box(w, p)?;
    writeln!(w, "ITEM: ENTRIES {COLUMNS}")?;
    for k in &c.list {
        writeln!(w, "{}", row(k, p, None))?;
    }
    Ok(())
}

/// Map an I/O error while writing to `path` (in words, see [`super::atomic::in_words`]).
pub fn io_err(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| super::atomic::write_error(path, e)
}
