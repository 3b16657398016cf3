//! A thin layer over `fitsio` for what every writer needs: header keywords of every type on
//! the current HDU, binary-table columns, and the rule that a file is complete or absent.
//!
//! `fitsio` covers tables, images and string/number keywords; logical keywords, keyword
//! deletion, random groups and an explicit flush are cfitsio calls through `fitsio::sys`.

use std::ffi::CString;
use std::path::{Path, PathBuf};

use fitsio::FitsFile;
use fitsio::hdu::FitsHdu;
use fitsio::tables::{ColumnDataType, ColumnDescription, ConcreteColumnDescription, WritesCol};

use crate::ExchangeError;

/// An open FITS file being written, with the path for error messages.
pub(crate) struct Writer {
    pub file: FitsFile,
    pub path: PathBuf,
}

/// cfitsio's statuses of a failed file operation: opening, creating, writing, reading,
/// closing (`FILE_NOT_OPENED` .. `FILE_NOT_CLOSED`), after which `errno` holds the reason.
const FILE_STATUSES: std::ops::RangeInclusive<i32> = 104..=110;

/// cfitsio's message for a status code; for a failed file operation also the operating
/// system's reason (cfitsio keeps only its own code, "error writing to FITS file", and drops
/// "No space left on device").
pub(crate) fn status_text(status: i32) -> String {
    let os = std::io::Error::last_os_error();
    let os = match os.raw_os_error() {
        Some(code) if code != 0 && FILE_STATUSES.contains(&status) => format!(": {os}"),
        _ => String::new(),
    };
    let mut buf = [0 as std::os::raw::c_char; 31];
    // SAFETY: ffgerr writes at most 30 characters and a NUL into the 31-byte buffer.
    unsafe { fitsio::sys::ffgerr(status, buf.as_mut_ptr()) };
    let bytes: Vec<u8> = buf
        .iter()
        .take_while(|c| **c != 0)
        .map(|c| *c as u8)
        .collect();
    format!(
        "{} (cfitsio status {status}){os}",
        String::from_utf8_lossy(&bytes)
    )
}

/// The `fitsio` crate's error, with the operating system's reason for a failed file
/// operation as [`status_text`] gives it.
pub(crate) fn fitsio_text(e: &fitsio::errors::Error) -> String {
    match e {
        fitsio::errors::Error::Fits(f) => status_text(f.status),
        other => other.to_string(),
    }
}

fn cstring(s: &str) -> CString {
    // Keyword names and values are ours: ASCII without NUL.
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl Writer {
    /// The error of `what` with cfitsio's message.
    pub fn fail(&self, what: &str, message: impl std::fmt::Display) -> ExchangeError {
        ExchangeError::Fits {
            path: self.path.clone(),
            what: what.to_string(),
            message: message.to_string(),
        }
    }

    fn check(&self, what: &str, status: i32) -> Result<(), ExchangeError> {
        if status == 0 {
            Ok(())
        } else {
            Err(self.fail(what, status_text(status)))
        }
    }

    /// A new file with an empty primary HDU (`NAXIS = 0`), an existing one replaced. Made
    /// with cfitsio directly: `fitsio`'s own empty primary has `NAXIS = 1`, `NAXIS1 = 0` and
    /// `EXTNAME = '_PRIMARY'`, which a strict FITS-IDI reader does not expect.
    pub fn create_empty(path: &Path) -> Result<Self, ExchangeError> {
        Self::create_with(path, |fptr, status| {
            // SAFETY: a live fitsfile from ffinit; no axes.
            unsafe { fitsio::sys::ffcrim(fptr, 8, 0, std::ptr::null_mut(), status) };
        })
    }

    /// A new file (an existing one replaced) whose primary header `primary` writes through
    /// cfitsio.
    pub fn create_with(
        path: &Path,
        primary: impl FnOnce(*mut fitsio::sys::fitsfile, &mut i32),
    ) -> Result<Self, ExchangeError> {
        remove_existing(path)?;
        let fail = |what: &str, message: String| ExchangeError::Fits {
            path: path.to_path_buf(),
            what: what.to_string(),
            message,
        };
        let name = CString::new(path.to_string_lossy().as_bytes())
            .map_err(|_| fail("creating the file", "the path holds a NUL byte".into()))?;
        let mut fptr: *mut fitsio::sys::fitsfile = std::ptr::null_mut();
        let mut status = 0;
        // SAFETY: a NUL-terminated path and an out pointer; cfitsio allocates the fitsfile.
        unsafe { fitsio::sys::ffinit(&mut fptr, name.as_ptr(), &mut status) };
        if status != 0 || fptr.is_null() {
            return Err(fail("creating the file", status_text(status)));
        }
        primary(fptr, &mut status);
        // SAFETY: fptr came from ffinit; FitsFile closes it when dropped.
        let file = unsafe { FitsFile::from_raw(fptr, fitsio::FileOpenMode::READWRITE) }
            .map_err(|e| fail("opening the new file", e.to_string()))?;
        if status != 0 {
            return Err(fail("writing the primary header", status_text(status)));
        }
        Ok(Writer {
            file,
            path: path.to_path_buf(),
        })
    }

    /// A string keyword on the current HDU.
    pub fn key_str(&mut self, name: &str, value: &str, comment: &str) -> Result<(), ExchangeError> {
        let (n, v, c) = (cstring(name), cstring(value), cstring(comment));
        let mut status = 0;
        // SAFETY: valid NUL-terminated strings, a live fitsfile pointer.
        unsafe {
            fitsio::sys::ffukys(
                self.file.as_raw(),
                n.as_ptr(),
                v.as_ptr(),
                c.as_ptr(),
                &mut status,
            )
        };
        self.check(&format!("keyword {name}"), status)
    }

    /// A floating-point keyword (full double precision) on the current HDU.
    pub fn key_f64(&mut self, name: &str, value: f64, comment: &str) -> Result<(), ExchangeError> {
        let (n, c) = (cstring(name), cstring(comment));
        let mut status = 0;
        // SAFETY: as in key_str; -17 asks for 17 significant digits in E format.
        unsafe {
            fitsio::sys::ffukyd(
                self.file.as_raw(),
                n.as_ptr(),
                value,
                -17,
                c.as_ptr(),
                &mut status,
            )
        };
        self.check(&format!("keyword {name}"), status)
    }

    /// An integer keyword on the current HDU.
    pub fn key_i64(&mut self, name: &str, value: i64, comment: &str) -> Result<(), ExchangeError> {
        let (n, c) = (cstring(name), cstring(comment));
        let mut status = 0;
        // SAFETY: as in key_str.
        unsafe {
            fitsio::sys::ffukyj(
                self.file.as_raw(),
                n.as_ptr(),
                value,
                c.as_ptr(),
                &mut status,
            )
        };
        self.check(&format!("keyword {name}"), status)
    }

    /// A logical keyword on the current HDU.
    pub fn key_bool(
        &mut self,
        name: &str,
        value: bool,
        comment: &str,
    ) -> Result<(), ExchangeError> {
        let (n, c) = (cstring(name), cstring(comment));
        let mut status = 0;
        // SAFETY: as in key_str.
        unsafe {
            fitsio::sys::ffukyl(
                self.file.as_raw(),
                n.as_ptr(),
                i32::from(value),
                c.as_ptr(),
                &mut status,
            )
        };
        self.check(&format!("keyword {name}"), status)
    }

    /// A HISTORY card on the current HDU.
    pub fn history(&mut self, text: &str) -> Result<(), ExchangeError> {
        let t = cstring(text);
        let mut status = 0;
        // SAFETY: as in key_str.
        unsafe { fitsio::sys::ffphis(self.file.as_raw(), t.as_ptr(), &mut status) };
        self.check("HISTORY", status)
    }

    /// Deletes a keyword of the current HDU if it is there.
    pub fn delete_key(&mut self, name: &str) -> Result<(), ExchangeError> {
        let n = cstring(name);
        let mut status = 0;
        // SAFETY: as in key_str.
        unsafe { fitsio::sys::ffdkey(self.file.as_raw(), n.as_ptr(), &mut status) };
        // 202: keyword not found.
        if status == 202 {
            Ok(())
        } else {
            self.check(&format!("deleting {name}"), status)
        }
    }

    /// Writes the buffers to disk, reporting a failure (dropping the file would not).
    pub fn flush(&mut self) -> Result<(), ExchangeError> {
        let mut status = 0;
        // SAFETY: a live fitsfile pointer.
        unsafe { fitsio::sys::ffflus(self.file.as_raw(), &mut status) };
        self.check("flushing to disk", status)
    }

    /// Appends a binary table and makes it current.
    pub fn table(
        &mut self,
        extname: &str,
        columns: &[ConcreteColumnDescription],
    ) -> Result<FitsHdu, ExchangeError> {
        self.file
            .create_table(extname.to_string(), columns)
            .map_err(|e| self.fail(&format!("table {extname}"), e))
    }

    /// Writes a whole column (a vector column takes `repeat` values per row, row after row).
    pub fn column<T: WritesCol>(
        &mut self,
        hdu: &FitsHdu,
        name: &str,
        data: &[T],
    ) -> Result<(), ExchangeError> {
        hdu.write_col(&mut self.file, name, data)
            .map(|_| ())
            .map_err(|e| self.fail(&format!("column {name}"), e))
    }
}

/// A column description: `repeat` values of `typ` per row.
pub(crate) fn col(
    name: &str,
    typ: ColumnDataType,
    repeat: usize,
) -> Result<ConcreteColumnDescription, ExchangeError> {
    let mut d = ColumnDescription::new(name);
    d.with_type(typ).that_repeats(repeat);
    d.create().map_err(|e| ExchangeError::Fits {
        path: PathBuf::new(),
        what: format!("column description {name}"),
        message: e.to_string(),
    })
}

/// A text column of `width` characters.
pub(crate) fn text_col(
    name: &str,
    width: usize,
) -> Result<ConcreteColumnDescription, ExchangeError> {
    let mut d = ColumnDescription::new(name);
    d.with_type(ColumnDataType::String).that_repeats(width);
    d.create().map_err(|e| ExchangeError::Fits {
        path: PathBuf::new(),
        what: format!("column description {name}"),
        message: e.to_string(),
    })
}

/// Removes an earlier file at `path` (cfitsio refuses to create over one).
pub(crate) fn remove_existing(path: &Path) -> Result<(), ExchangeError> {
    match std::fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(source) => Err(ExchangeError::Io {
            path: path.to_path_buf(),
            source,
        }),
    }
}

/// Runs `write` on `path`; on an error removes whatever it left there.
pub(crate) fn complete_or_absent(
    path: &Path,
    write: impl FnOnce() -> Result<(), ExchangeError>,
) -> Result<(), ExchangeError> {
    let result = write();
    if result.is_err() {
        let _ = std::fs::remove_file(path);
    }
    result
}

/// `s` cut to `n` characters (FITS text columns and keywords are fixed-width ASCII).
pub(crate) fn fit(s: &str, n: usize) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii() && !c.is_ascii_control() {
                c
            } else {
                '_'
            }
        })
        .take(n)
        .collect()
}

/// A number type cfitsio writes into binary-table cells.
pub(crate) trait Cell: Copy {
    /// cfitsio's datatype code.
    const CODE: i32;
}

impl Cell for f64 {
    const CODE: i32 = 82; // TDOUBLE
}

impl Cell for f32 {
    const CODE: i32 = 42; // TFLOAT
}

impl Cell for i32 {
    const CODE: i32 = 31; // TINT
}

impl Writer {
    /// Writes `data` into the column `name` of the current table from row `first_row`
    /// (0-based) on: a vector column takes its repeat count of values per row.
    pub fn cells<V: Cell>(
        &mut self,
        name: &str,
        first_row: usize,
        data: &[V],
    ) -> Result<(), ExchangeError> {
        let template = cstring(name);
        let mut colno = 0;
        let mut status = 0;
        // SAFETY: a live fitsfile pointer, a NUL-terminated template, an out parameter.
        unsafe {
            fitsio::sys::ffgcno(
                self.file.as_raw(),
                1,
                template.as_ptr() as *mut _,
                &mut colno,
                &mut status,
            )
        };
        self.check(&format!("column {name}"), status)?;
        // SAFETY: `data` holds `data.len()` values of the type named by V::CODE; cfitsio only
        // reads them.
        unsafe {
            fitsio::sys::ffpcl(
                self.file.as_raw(),
                V::CODE,
                colno,
                first_row as i64 + 1,
                1,
                data.len() as i64,
                data.as_ptr() as *mut std::os::raw::c_void,
                &mut status,
            )
        };
        self.check(&format!("column {name}"), status)
    }
}
