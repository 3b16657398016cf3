//! SCHED keyin records as the RFC is distributed for SCHED (`rfc_2015a_cat.key`):
//!
//! ```text
//! source= '2357-326', 'J0000-3221'
//!          RA= 00:00:20.399948  DEC= -32:21:01.23370  RAER= 0.38  DECER= 0.71  EQUINOX= 'J2000'
//!          FLUX= 2.2, 0.503, 0.363,   8.4, 0.210, 0.114  FLUXREF='rfc_2015a'
//!          REMARKS= "rfc_2015a Petrov, 2015, unpublished.  55 observations" /
//! ```
//!
//! `!` starts a comment (outside quotes), a record ends with `/`. Keys are case-insensitive;
//! those not listed here are ignored. FLUX holds triples (frequency GHz, total Jy, unresolved
//! Jy); a negative flux density is an upper limit (the file's header).

use crate::error::CatalogueError;
use crate::read::{ReadOptions, Sink, dec_deg_to_rad, number, ra_hours_to_rad};
use crate::source::{BandFluxes, Flux, Source, VisibilityPoint};

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Key(String),
    Value(String),
    End,
}

/// The record being gathered: its first line, its tokens, or the first problem in it.
#[derive(Default)]
struct Record {
    start: Option<usize>,
    tokens: Vec<(usize, Token)>,
    problem: Option<(usize, String)>,
}

impl Record {
    fn push(&mut self, line: usize, t: Token) {
        self.start.get_or_insert(line);
        self.tokens.push((line, t));
    }
    fn has_source_key(&self) -> bool {
        self.tokens
            .iter()
            .any(|(_, t)| matches!(t, Token::Key(k) if k.eq_ignore_ascii_case("source")))
    }
}

/// Split one line into tokens; an unterminated quote is an error.
fn tokenize_line(line: &str) -> Result<Vec<Token>, String> {
    let mut out = Vec::new();
    let chars: Vec<char> = line.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() || c == ',' {
            i += 1;
        } else if c == '!' {
            break;
        } else if c == '/' {
            out.push(Token::End);
            i += 1;
        } else if c == '\'' || c == '"' {
            let close = chars[i + 1..]
                .iter()
                .position(|&d| d == c)
                .ok_or_else(|| format!("unterminated quoted value starting with {c}"))?;
            out.push(Token::Value(chars[i + 1..i + 1 + close].iter().collect()));
            i += close + 2;
        } else if c == '=' {
            return Err("`=` without a key".to_string());
        } else {
            let start = i;
            while i < chars.len()
                && !chars[i].is_whitespace()
                && !matches!(chars[i], ',' | '=' | '\'' | '"' | '/' | '!')
            {
                i += 1;
            }
            let word: String = chars[start..i].iter().collect();
            // A key is a word followed (after optional spaces) by `=`.
            let mut j = i;
            while j < chars.len() && chars[j].is_whitespace() {
                j += 1;
            }
            if j < chars.len() && chars[j] == '=' {
                out.push(Token::Key(word));
                i = j + 1;
            } else {
                out.push(Token::Value(word));
            }
        }
    }
    Ok(out)
}

pub(crate) fn parse(
    text: &str,
    options: &ReadOptions,
    sink: &mut Sink<'_>,
) -> Result<(), CatalogueError> {
    let mut record = Record::default();
    for (k, line) in text.lines().enumerate() {
        let n = k + 1;
        let tokens = match tokenize_line(line) {
            Ok(t) => t,
            Err(e) => {
                record.start.get_or_insert(n);
                if record.problem.is_none() {
                    record.problem = Some((n, e));
                }
                continue;
            }
        };
        for t in tokens {
            if let Token::Key(key) = &t
                && key.eq_ignore_ascii_case("source")
                && record.has_source_key()
            {
                // A new record begins before the previous one ended: that one is truncated.
                let start = record.start.unwrap_or(n);
                let old = std::mem::take(&mut record);
                let problem = old.problem.unwrap_or((
                    start,
                    format!("the record starting here has no closing `/` before the next source= on line {n}"),
                ));
                sink.bad(problem.0, problem.1)?;
            }
            if t == Token::End {
                let done = std::mem::take(&mut record);
                finish(done, options, sink)?;
            } else {
                record.push(n, t);
            }
        }
    }
    if let Some(start) = record.start {
        let problem = record.problem.unwrap_or((
            start,
            "the record starting here is not closed by `/` (truncated file?)".to_string(),
        ));
        sink.bad(problem.0, problem.1)?;
    }
    Ok(())
}

/// A complete record: a source, or a bad line.
fn finish(
    record: Record,
    options: &ReadOptions,
    sink: &mut Sink<'_>,
) -> Result<(), CatalogueError> {
    let Some(start) = record.start else {
        return Ok(()); // a lone `/` (e.g. `! endcat /` is a comment; `srccat /` has no keys)
    };
    if let Some((line, message)) = record.problem {
        return sink.bad(line, message);
    }
    if !record
        .tokens
        .iter()
        .any(|(_, t)| matches!(t, Token::Key(_)))
    {
        // Words with no key, e.g. SCHED's `srccat /` header.
        let words: Vec<String> = record
            .tokens
            .iter()
            .filter_map(|(_, t)| match t {
                Token::Value(v) => Some(v.clone()),
                _ => None,
            })
            .collect();
        if words.len() == 1 && words[0].eq_ignore_ascii_case("srccat") {
            return Ok(());
        }
        return sink.bad(
            start,
            format!("expected `key= value` pairs, found {words:?}"),
        );
    }
    match source_from(&record, options) {
        Ok(s) => {
            sink.sources.push(s);
            Ok(())
        }
        Err((line, message)) => sink.bad(line, message),
    }
}

/// The values after each key.
/// A key= and its values: (line of the key, KEY, [(line, value)]).
type Field = (usize, String, Vec<(usize, String)>);

fn fields(record: &Record) -> Result<Vec<Field>, (usize, String)> {
    let mut out: Vec<Field> = Vec::new();
    for (line, t) in &record.tokens {
        match t {
            Token::Key(k) => out.push((*line, k.to_ascii_uppercase(), Vec::new())),
            Token::Value(v) => match out.last_mut() {
                Some(f) => f.2.push((*line, v.clone())),
                None => return Err((*line, format!("value \"{v}\" before any key"))),
            },
            Token::End => {}
        }
    }
    Ok(out)
}

fn source_from(record: &Record, options: &ReadOptions) -> Result<Source, (usize, String)> {
    let start = record.start.unwrap_or(0);
    let fields = fields(record)?;
    let get = |key: &str| fields.iter().find(|f| f.1 == key);
    let single = |key: &str| -> Result<Option<(usize, String)>, (usize, String)> {
        match get(key) {
            None => Ok(None),
            Some((_, _, values)) if values.len() == 1 => Ok(Some(values[0].clone())),
            Some((line, _, values)) => Err((
                *line,
                format!("{key}= should have one value, found {}", values.len()),
            )),
        }
    };
    let (names_line, names) = match get("SOURCE") {
        Some((line, _, v)) if !v.is_empty() => (*line, v),
        Some((line, _, _)) => return Err((*line, "source= has no name".to_string())),
        None => return Err((start, "record without source=".to_string())),
    };
    let names: Vec<String> = names.iter().map(|(_, n)| n.trim().to_string()).collect();
    let j2000 = names.iter().position(|n| n.starts_with('J')).unwrap_or(0);
    let name = names[j2000].clone();
    let aliases = names
        .iter()
        .enumerate()
        .filter(|(k, _)| *k != j2000)
        .map(|(_, n)| n.clone())
        .collect();
    let missing = |key: &str| (names_line, format!("source {name}: {key}= is missing"));
    let (ra_line, ra_text) = single("RA")?.ok_or_else(|| missing("RA"))?;
    let ra_rad = ra_hours_to_rad(&ra_text, &[':', 'h', 'm', 's']).map_err(|e| (ra_line, e))?;
    let (dec_line, dec_text) = single("DEC")?.ok_or_else(|| missing("DEC"))?;
    let dec_rad = dec_deg_to_rad(&dec_text, &[':', 'd', '\'', '"']).map_err(|e| (dec_line, e))?;
    if let Some((line, eq)) = single("EQUINOX")?
        && !eq.eq_ignore_ascii_case("J2000")
    {
        return Err((
            line,
            format!("equinox '{eq}' is not supported (J2000 only)"),
        ));
    }
    let error = |key: &str| -> Result<Option<f64>, (usize, String)> {
        match single(key)? {
            None => Ok(None),
            Some((line, v)) => number(&v, key).map(Some).map_err(|e| (line, e)),
        }
    };
    let ra_error_mas = error("RAER")?;
    let dec_error_mas = error("DECER")?;
    let mut bands = Vec::new();
    if let Some((line, _, values)) = get("FLUX") {
        if values.len() % 3 != 0 || values.is_empty() {
            return Err((
                *line,
                format!(
                    "FLUX= should hold triples (GHz, total Jy, unresolved Jy), found {} values",
                    values.len()
                ),
            ));
        }
        for triple in values.chunks(3) {
            let v = |k: usize, what: &str| number(&triple[k].1, what).map_err(|e| (triple[k].0, e));
            let ghz = v(0, "FLUX frequency")?;
            if ghz <= 0.0 {
                return Err((
                    triple[0].0,
                    format!("FLUX frequency {ghz} GHz is not positive"),
                ));
            }
            let flux = |x: f64| {
                if x < 0.0 {
                    Flux::UpperLimit(-x)
                } else {
                    Flux::Measured(x)
                }
            };
            bands.push(BandFluxes {
                frequency_hz: ghz * 1e9,
                points: vec![
                    VisibilityPoint {
                        baseline_m: 0.0,
                        flux: flux(v(1, "FLUX total")?),
                    },
                    VisibilityPoint {
                        baseline_m: options.rfc_unresolved_baseline_m,
                        flux: flux(v(2, "FLUX unresolved")?),
                    },
                ],
            });
        }
    }
    Ok(Source {
        name,
        aliases,
        ra_rad,
        dec_rad,
        ra_error_mas,
        dec_error_mas,
        bands,
        line: start,
    })
}
