//! The check every run makes before any work: no output path is (or resolves to, through
//! symbolic or hard links) an input of the run, and no two outputs name the same file. A file is
//! identified by its device and inode where it exists, else by its canonical folder and its
//! name, so `./a.dump`, `dir/../a.dump` and a link to `a.dump` are all `a.dump`.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// A path with the role it plays in the run (`input dump`, `--vtu`, `series`), for messages.
#[derive(Debug, Clone)]
pub struct Named {
    /// What the path is to the run.
    pub role: String,
    /// The path as the user gave it.
    pub path: PathBuf,
}

impl Named {
    /// A path and its role.
    pub fn new(role: impl Into<String>, path: &Path) -> Named {
        Named {
            role: role.into(),
            path: path.to_path_buf(),
        }
    }
}

/// Where a path leads: the file itself where it exists, or where it would be created.
#[derive(Debug, PartialEq, Eq)]
enum Identity {
    /// An existing file: device and inode (the same for every link to it).
    Inode(u64, u64),
    /// A file that does not exist yet: its canonical folder joined with its name.
    Path(PathBuf),
}

fn identity(path: &Path) -> Identity {
    #[cfg(unix)]
    if let Ok(m) = std::fs::metadata(path) {
        use std::os::unix::fs::MetadataExt;
        return Identity::Inode(m.dev(), m.ino());
    }
    Identity::Path(resolved(path))
}

/// The canonical form of a path that may not exist yet: its folder canonicalized (through
/// links) and its name; a dangling link leads to where it points.
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = std::fs::canonicalize(path) {
        return p;
    }
    if let Ok(target) = std::fs::read_link(path) {
        let base = path.parent().unwrap_or(Path::new("."));
        return resolved(&base.join(target));
    }
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    match (abs.parent(), abs.file_name()) {
        (Some(dir), Some(name)) => std::fs::canonicalize(dir)
            .map(|d| d.join(name))
            .unwrap_or(abs.clone()),
        _ => abs,
    }
}

/// Refuse outputs that are inputs, or that name the same file as another output; the error
/// names both paths and their roles.
pub fn check(inputs: &[Named], outputs: &[Named]) -> Result<()> {
    let ins: Vec<(Identity, &Named)> = inputs.iter().map(|n| (identity(&n.path), n)).collect();
    let mut outs: Vec<(Identity, &Named)> = Vec::with_capacity(outputs.len());
    for o in outputs {
        let id = identity(&o.path);
        if let Some((_, i)) = ins.iter().find(|(k, _)| *k == id) {
            return Err(Error::Invalid(format!(
                "refusing to write {} `{}`: it is the {} `{}`; an output never replaces an input, name another file",
                o.role,
                o.path.display(),
                i.role,
                i.path.display()
            )));
        }
        if let Some((_, other)) = outs.iter().find(|(k, _)| *k == id) {
            return Err(Error::Invalid(format!(
                "{} `{}` and {} `{}` name the same file: give each output its own",
                other.role,
                other.path.display(),
                o.role,
                o.path.display()
            )));
        }
        outs.push((id, o));
    }
    Ok(())
}

/// The inputs of a scene: its dump (every member of a `%` or `*` file set) and its contact
/// dump, with `extra` (the scene file itself, say).
pub fn scene_inputs(scene: &crate::app::scene::Scene, extra: &[Named]) -> Vec<Named> {
    let mut ins = input_files(&scene.input);
    ins.extend(extra.iter().cloned());
    ins
}

/// The files an input reads: the dump (every member of a `%` or `*` file set) and the
/// contact dump.
pub fn input_files(input: &crate::app::scene::InputSpec) -> Vec<Named> {
    let mut ins = vec![Named::new("input dump", &input.dump)];
    if !input.dump.exists()
        && let Ok((_, members)) = crate::io::fileset::members(&input.dump)
    {
        ins.extend(
            members
                .iter()
                .map(|(_, p)| Named::new("input dump (a member of the file set)", p)),
        );
    }
    if let Some(c) = &input.contacts {
        ins.push(Named::new("contact dump", c));
    }
    ins
}

/// The files a scene writes, each with the output key that names it.
pub fn scene_outputs(scene: &crate::app::scene::Scene) -> Vec<Named> {
    let o = &scene.output;
    let mut outs = Vec::new();
    for (role, path) in [
        ("output json", &o.json),
        ("output csv", &o.csv),
        ("output series", &o.series),
        ("output vtu", &o.vtu),
        ("output particles", &o.particles),
    ] {
        if let Some(p) = path {
            outs.push(Named::new(role, p));
        }
    }
    if let Some(dir) = &o.plots {
        for name in crate::app::scene::outputs::PLOTS {
            for ext in ["svg", "csv"] {
                outs.push(Named::new(
                    "a plot of output plots",
                    &dir.join(format!("{name}.{ext}")),
                ));
            }
        }
    }
    outs
}

/// [`check`] for a scene: its outputs against its inputs and `extra` inputs, and each other.
pub fn check_scene(scene: &crate::app::scene::Scene, extra: &[Named]) -> Result<()> {
    check(&scene_inputs(scene, extra), &scene_outputs(scene))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_over_an_input_is_refused_through_a_symlink() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.dump");
        std::fs::write(&input, "x").unwrap();
        let link = dir.path().join("link.dump");
        std::os::unix::fs::symlink(&input, &link).unwrap();
        let e = check(
            &[Named::new("input dump", &input)],
            &[Named::new("--particles", &link)],
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("link.dump") && e.contains("in.dump"), "{e}");
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let other = dir.path().join("sub").join("..").join("in.dump");
        assert!(check(&[Named::new("in", &input)], &[Named::new("out", &other)]).is_err());
    }

    #[test]
    fn two_new_outputs_of_one_name_are_refused_and_distinct_ones_pass() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.csv");
        let same = dir.path().join(".").join("a.csv");
        let b = dir.path().join("b.csv");
        assert!(
            check(
                &[],
                &[Named::new("--csv", &a), Named::new("--series", &same)]
            )
            .is_err()
        );
        check(&[], &[Named::new("--csv", &a), Named::new("--series", &b)]).unwrap();
    }
}
