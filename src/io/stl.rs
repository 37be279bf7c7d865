//! STL files (triangle meshes, ASCII or binary), as LIGGGHTS's `fix mesh/surface` reads them
//! for mesh walls. The reader hands back the triangles as the file states them
//! ([`StlMesh`]); the wall model builds its own mesh from them
//! ([`crate::wall::mesh::MeshWall`]).
//!
//! A binary file is an 80-byte header, a little-endian `u32` triangle count and 50 bytes per
//! triangle (normal, three vertices as `f32`, a `u16` attribute). It is recognised by its
//! size (`84 + 50 n`), since binary files from some exporters also begin with `solid`. Any
//! other file must be ASCII: `solid NAME`, then `facet normal nx ny nz`, `outer loop`, three
//! `vertex x y z`, `endloop`, `endfacet` per triangle, and `endsolid`.

use crate::error::{Error, ParseErrorKind, Result};
use std::path::Path;

/// One triangle as the file states it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StlTriangle {
    /// The facet normal as written (often zero or unnormalised; the mesh recomputes it).
    pub normal: [f64; 3],
    /// The three vertices.
    pub vertices: [[f64; 3]; 3],
    /// The line of its `facet` keyword (ASCII), 0 in a binary file.
    pub line: usize,
}

/// The triangles of an STL file.
#[derive(Debug, Clone, PartialEq)]
pub struct StlMesh {
    /// The solid's name (ASCII), or the header's printable text (binary).
    pub name: String,
    /// Whether the file was binary.
    pub binary: bool,
    /// The triangles, in the file's order.
    pub triangles: Vec<StlTriangle>,
}

/// Read an STL file (ASCII or binary).
pub fn read_stl(path: &Path) -> Result<StlMesh> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        file: path.to_path_buf(),
        source,
    })?;
    parse_stl(&bytes, path)
}

/// Parse the bytes of an STL file; `file` names it in errors.
pub fn parse_stl(bytes: &[u8], file: &Path) -> Result<StlMesh> {
    if let Some(n) = binary_count(bytes) {
        return parse_binary(bytes, n, file);
    }
    let text = std::str::from_utf8(bytes).map_err(|_| err(file, 0, ParseErrorKind::NotText))?;
    parse_ascii(text, file)
}

fn err(file: &Path, line: usize, kind: ParseErrorKind) -> Error {
    Error::Parse {
        file: file.to_path_buf(),
        line,
        kind,
    }
}

/// The triangle count of a binary file whose size matches it.
fn binary_count(bytes: &[u8]) -> Option<usize> {
    let word: [u8; 4] = bytes.get(80..84)?.try_into().ok()?;
    let n = u32::from_le_bytes(word) as usize;
    (n.checked_mul(50)?.checked_add(84)? == bytes.len()).then_some(n)
}

fn parse_binary(bytes: &[u8], n: usize, file: &Path) -> Result<StlMesh> {
    let name: String = bytes[..80]
        .iter()
        .take_while(|b| **b != 0)
        .map(|b| *b as char)
        .filter(|c| c.is_ascii_graphic() || *c == ' ')
        .collect();
    let mut triangles = Vec::with_capacity(n);
    for t in 0..n {
        let rec = &bytes[84 + 50 * t..84 + 50 * (t + 1)];
        let f = |k: usize| {
            let w: [u8; 4] = [rec[4 * k], rec[4 * k + 1], rec[4 * k + 2], rec[4 * k + 3]];
            f64::from(f32::from_le_bytes(w))
        };
        let v = |k: usize| [f(3 * k), f(3 * k + 1), f(3 * k + 2)];
        let tri = StlTriangle {
            normal: v(0),
            vertices: [v(1), v(2), v(3)],
            line: 0,
        };
        if !tri.vertices.iter().flatten().all(|x| x.is_finite()) {
            return Err(err(
                file,
                0,
                ParseErrorKind::Other(format!(
                    "binary STL triangle {}: a vertex coordinate is NaN or infinite",
                    t + 1
                )),
            ));
        }
        triangles.push(tri);
    }
    Ok(StlMesh {
        name: name.trim().to_string(),
        binary: true,
        triangles,
    })
}

/// The tokens of an ASCII file with their line numbers.
struct Tokens<'a> {
    words: Vec<(usize, &'a str)>,
    at: usize,
    file: &'a Path,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str, file: &'a Path) -> Tokens<'a> {
        let words = text
            .lines()
            .enumerate()
            .flat_map(|(i, l)| l.split_whitespace().map(move |w| (i + 1, w)))
            .collect();
        Tokens { words, at: 0, file }
    }

    fn line(&self) -> usize {
        self.words
            .get(self.at)
            .or(self.words.last())
            .map_or(0, |w| w.0)
    }

    fn peek(&self) -> Option<&'a str> {
        self.words.get(self.at).map(|w| w.1)
    }

    /// The next token, which must be `word` (ASCII case ignored).
    fn expect(&mut self, word: &str) -> Result<()> {
        match self.words.get(self.at) {
            Some((_, w)) if w.eq_ignore_ascii_case(word) => {
                self.at += 1;
                Ok(())
            }
            Some((line, w)) => Err(err(
                self.file,
                *line,
                ParseErrorKind::UnexpectedItem {
                    expected: format!("`{word}`"),
                    found: w.chars().take(40).collect(),
                },
            )),
            None => Err(err(
                self.file,
                self.line(),
                ParseErrorKind::Truncated {
                    expected: format!("`{word}`"),
                },
            )),
        }
    }

    /// Three finite numbers; `what` names them in errors.
    fn vector(&mut self, what: &str) -> Result<[f64; 3]> {
        let mut v = [0.0; 3];
        for (k, x) in v.iter_mut().enumerate() {
            let column = format!("{what} {}", ['x', 'y', 'z'][k]);
            let Some(&(line, w)) = self.words.get(self.at) else {
                return Err(err(
                    self.file,
                    self.line(),
                    ParseErrorKind::Truncated { expected: column },
                ));
            };
            *x = w.parse::<f64>().map_err(|_| {
                err(
                    self.file,
                    line,
                    ParseErrorKind::NotANumber {
                        column: column.clone(),
                        token: w.chars().take(40).collect(),
                    },
                )
            })?;
            if !x.is_finite() {
                return Err(err(self.file, line, ParseErrorKind::NonFinite { column }));
            }
            self.at += 1;
        }
        Ok(v)
    }
}

fn parse_ascii(text: &str, file: &Path) -> Result<StlMesh> {
    let mut t = Tokens::new(text, file);
    t.expect("solid")?;
    let first = t.line();
    let mut name = Vec::new();
    while t.words.get(t.at).is_some_and(|w| w.0 == first) {
        name.push(t.words[t.at].1);
        t.at += 1;
    }
    // A name on the `solid` line; a facet may follow on the same line only in broken files.
    if name
        .first()
        .is_some_and(|w| w.eq_ignore_ascii_case("facet"))
    {
        t.at -= name.len();
        name.clear();
    }
    let mut triangles = Vec::new();
    loop {
        match t.peek() {
            Some(w) if w.eq_ignore_ascii_case("endsolid") => break,
            None => {
                return Err(err(
                    file,
                    t.line(),
                    ParseErrorKind::Truncated {
                        expected: "`facet` or `endsolid`".into(),
                    },
                ));
            }
            _ => {}
        }
        let line = t.line();
        t.expect("facet")?;
        t.expect("normal")?;
        let normal = t.vector("facet normal")?;
        t.expect("outer")?;
        t.expect("loop")?;
        let mut vertices = [[0.0; 3]; 3];
        for v in &mut vertices {
            t.expect("vertex")?;
            *v = t.vector("vertex")?;
        }
        t.expect("endloop")?;
        t.expect("endfacet")?;
        triangles.push(StlTriangle {
            normal,
            vertices,
            line,
        });
    }
    Ok(StlMesh {
        name: name.join(" "),
        binary: false,
        triangles,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "solid plate\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 1 1 0\n  endloop\n endfacet\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 1 0\n   vertex 0 1 0.5e-1\n  endloop\n endfacet\nendsolid plate\n";

    /// The binary form of the same two triangles, written byte by byte here.
    fn binary() -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b[..5].copy_from_slice(b"plate");
        b.extend(2u32.to_le_bytes());
        let tris: [[f32; 12]; 2] = [
            [0., 0., 1., 0., 0., 0., 1., 0., 0., 1., 1., 0.],
            [0., 0., 1., 0., 0., 0., 1., 1., 0., 0., 1., 0.05],
        ];
        for t in tris {
            for x in t {
                b.extend(x.to_le_bytes());
            }
            b.extend(0u16.to_le_bytes());
        }
        b
    }

    #[test]
    fn ascii_and_binary_give_the_same_triangles() {
        let a = parse_stl(ASCII.as_bytes(), Path::new("a.stl")).unwrap();
        let b = parse_stl(&binary(), Path::new("b.stl")).unwrap();
        assert!(!a.binary && b.binary);
        assert_eq!((a.name.as_str(), b.name.as_str()), ("plate", "plate"));
        assert_eq!(a.triangles.len(), 2);
        assert_eq!(a.triangles[1].line, 9);
        for (x, y) in a.triangles.iter().zip(&b.triangles) {
            for k in 0..3 {
                for c in 0..3 {
                    // f32 in the binary file: 0.05 is not exact there.
                    assert!((x.vertices[k][c] - y.vertices[k][c]).abs() < 1e-8);
                }
            }
        }
    }

    #[test]
    fn a_binary_file_beginning_with_solid_is_read_as_binary() {
        let mut b = binary();
        b[..5].copy_from_slice(b"solid");
        let m = parse_stl(&b, Path::new("b.stl")).unwrap();
        assert!(m.binary && m.triangles.len() == 2);
    }

    #[test]
    fn errors_name_the_line_and_what_was_expected() {
        let f = Path::new("bad.stl");
        let bad = ASCII.replace("vertex 1 1 0\n  endloop", "vertex 1 x 0\n  endloop");
        let e = parse_stl(bad.as_bytes(), f).unwrap_err();
        assert_eq!(e.line(), Some(6), "{e}");
        assert!(e.to_string().contains("vertex y") && e.to_string().contains("bad.stl"));
        let cut = &ASCII[..ASCII.find("endloop").unwrap()];
        let e = parse_stl(cut.as_bytes(), f).unwrap_err();
        assert!(e.to_string().contains("`endloop`"), "{e}");
        let e = parse_stl(b"solid x\n facet normal 0 0 1\n  inner loop\n", f).unwrap_err();
        assert_eq!(e.line(), Some(3));
        assert!(e.to_string().contains("`outer`") && e.to_string().contains("inner"));
        let e = parse_stl(b"solid x\n facet normal 0 0 inf\n", f).unwrap_err();
        assert!(e.to_string().contains("NaN or infinite"), "{e}");
        // A binary file one byte short of its count is not binary, and not text either.
        let mut b = binary();
        b.pop();
        assert!(parse_stl(&b, f).is_err());
    }
}
