//! STL (ASCII and binary) reading and writing for mesh walls. Errors name the file and the line
//! (ASCII) or byte offset (binary) at fault.

use super::Vec3;
use std::io::{self, Write};
use std::path::Path;
use wetdem_core::output::write_atomic;

#[derive(Debug, thiserror::Error)]
pub enum StlError {
    #[error("{path}: {source}")]
    Io { path: String, source: io::Error },
    #[error("{path}:{line}: {message}")]
    Ascii {
        path: String,
        line: usize,
        message: String,
    },
    #[error("{path}: byte {offset}: {message}")]
    Binary {
        path: String,
        offset: usize,
        message: String,
    },
}

/// Reads an STL file, ASCII or binary, as triangle soup.
pub fn read(path: &Path) -> Result<Vec<[Vec3; 3]>, StlError> {
    let bytes = std::fs::read(path).map_err(|source| StlError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse(&bytes, &path.display().to_string())
}

/// Parses STL bytes; `name` is used in errors.
pub fn parse(bytes: &[u8], name: &str) -> Result<Vec<[Vec3; 3]>, StlError> {
    let binary_size = |b: &[u8]| {
        b.len() >= 84
            && b.len() == 84 + 50 * u32::from_le_bytes([b[80], b[81], b[82], b[83]]) as usize
    };
    let looks_ascii = bytes.trim_ascii_start().starts_with(b"solid");
    if binary_size(bytes)
        && !(looks_ascii && std::str::from_utf8(bytes).is_ok_and(|s| s.contains("facet")))
    {
        return Ok(parse_binary(bytes));
    }
    if looks_ascii {
        let text = std::str::from_utf8(bytes).map_err(|e| StlError::Ascii {
            path: name.into(),
            line: bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&c| c == b'\n')
                .count()
                + 1,
            message: "not UTF-8 text (and not a binary STL of consistent size)".into(),
        })?;
        return parse_ascii(text, name);
    }
    if bytes.len() < 84 {
        return Err(StlError::Binary {
            path: name.into(),
            offset: bytes.len(),
            message: format!(
                "file ends after {} bytes: a binary STL needs an 84-byte header",
                bytes.len()
            ),
        });
    }
    let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    let whole = (bytes.len() - 84) / 50;
    Err(StlError::Binary {
        path: name.into(),
        offset: 84 + 50 * whole.min(count),
        message: format!(
            "header announces {count} triangles ({} bytes) but the file has {} bytes",
            84 + 50 * count,
            bytes.len()
        ),
    })
}

fn parse_binary(bytes: &[u8]) -> Vec<[Vec3; 3]> {
    let count = (bytes.len() - 84) / 50;
    (0..count)
        .map(|t| {
            let base = 84 + 50 * t + 12;
            let f = |k: usize| {
                let o = base + 4 * k;
                f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64
            };
            [0, 1, 2].map(|v| Vec3::new(f(3 * v), f(3 * v + 1), f(3 * v + 2)))
        })
        .collect()
}

fn parse_ascii(text: &str, name: &str) -> Result<Vec<[Vec3; 3]>, StlError> {
    let err = |line: usize, message: String| StlError::Ascii {
        path: name.into(),
        line,
        message,
    };
    let mut tris = Vec::new();
    let mut corners: Vec<Vec3> = Vec::new();
    // Expected next keyword, to catch truncated or shuffled files.
    #[derive(PartialEq, Clone, Copy, Debug)]
    enum State {
        Solid,
        Facet,
        Loop,
        Vertex,
        EndLoop,
        EndFacet,
        Done,
    }
    let mut state = State::Solid;
    let mut last_line = 0;
    for (n, line) in text.lines().enumerate() {
        let line_no = n + 1;
        last_line = line_no;
        let mut words = line.split_whitespace();
        let Some(word) = words.next() else { continue };
        match (state, word) {
            (State::Solid, "solid") => state = State::Facet,
            (State::Facet, "facet") => state = State::Loop,
            (State::Facet, "endsolid") => state = State::Done,
            (State::Loop, "outer") => state = State::Vertex,
            (State::Vertex, "vertex") => {
                let nums: Vec<&str> = words.collect();
                if nums.len() != 3 {
                    return Err(err(
                        line_no,
                        format!("`vertex` needs 3 coordinates, found {}", nums.len()),
                    ));
                }
                let mut p = [0.0; 3];
                for (k, s) in nums.iter().enumerate() {
                    p[k] = s
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite())
                        .ok_or_else(|| {
                            err(
                                line_no,
                                format!(
                                    "vertex coordinate {} is not a finite number: `{s}`",
                                    "xyz".as_bytes()[k] as char
                                ),
                            )
                        })?;
                }
                corners.push(Vec3::new(p[0], p[1], p[2]));
                if corners.len() == 3 {
                    tris.push([corners[0], corners[1], corners[2]]);
                    corners.clear();
                    state = State::EndLoop;
                }
            }
            (State::EndLoop, "endloop") => state = State::EndFacet,
            (State::EndFacet, "endfacet") => state = State::Facet,
            (State::Done, _) => {
                return Err(err(line_no, format!("text after `endsolid`: `{word}`")))
            }
            (s, w) => {
                let expected = match s {
                    State::Solid => "`solid`",
                    State::Facet => "`facet` or `endsolid`",
                    State::Loop => "`outer loop`",
                    State::Vertex => "`vertex`",
                    State::EndLoop => "`endloop` (a facet has exactly 3 vertices)",
                    State::EndFacet => "`endfacet`",
                    State::Done => unreachable!("handled above"),
                };
                return Err(err(line_no, format!("expected {expected}, found `{w}`")));
            }
        }
    }
    if state != State::Done {
        return Err(err(last_line, "file ends before `endsolid`".into()));
    }
    Ok(tris)
}

fn normal(t: &[Vec3; 3]) -> Vec3 {
    let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
    let len = n.norm();
    if len > 0.0 {
        n / len
    } else {
        Vec3::zeros()
    }
}

/// Writes ASCII STL, with coordinates to full precision.
pub fn write_ascii(path: &Path, solid: &str, tris: &[[Vec3; 3]]) -> io::Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "solid {solid}")?;
        for t in tris {
            let n = normal(t);
            writeln!(w, "facet normal {:e} {:e} {:e}", n.x, n.y, n.z)?;
            writeln!(w, " outer loop")?;
            for p in t {
                writeln!(w, "  vertex {:e} {:e} {:e}", p.x, p.y, p.z)?;
            }
            writeln!(w, " endloop")?;
            writeln!(w, "endfacet")?;
        }
        writeln!(w, "endsolid {solid}")
    })
}

/// Writes binary STL (single precision, as the format defines).
pub fn write_binary(path: &Path, tris: &[[Vec3; 3]]) -> io::Result<()> {
    let count = u32::try_from(tris.len())
        .map_err(|_| io::Error::other("too many triangles for binary STL"))?;
    write_atomic(path, |w| {
        let mut header = [b' '; 80];
        header[..13].copy_from_slice(b"wetdem binary");
        w.write_all(&header)?;
        w.write_all(&count.to_le_bytes())?;
        for t in tris {
            for v in std::iter::once(normal(t)).chain(t.iter().copied()) {
                for c in [v.x, v.y, v.z] {
                    w.write_all(&(c as f32).to_le_bytes())?;
                }
            }
            w.write_all(&[0, 0])?;
        }
        Ok(())
    })
}
