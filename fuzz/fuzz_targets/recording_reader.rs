//! Fuzz the recording reader: any bytes given to `scan` (and every message it yields given
//! to the decoders) must give a report or an error, never a panic, a hang or a crash.
//!
//!     RUSTC_BOOTSTRAP=1 cargo fuzz run recording_reader -- -max_total_time=300
#![no_main]

use libfuzzer_sys::fuzz_target;
use recordings::products::{ImageResult, StampedImage};
use recordings::recording::scan;
use recordings::wire::{CalibratedBatch, FringeBatch, SolutionBatch, decode};
use recordings::StationSample;

fuzz_target!(|data: &[u8]| {
    let report = scan(data, |m| {
        let _ = decode::<StationSample>(m.data);
        let _ = decode::<FringeBatch>(m.data);
        let _ = decode::<SolutionBatch>(m.data);
        let _ = decode::<CalibratedBatch>(m.data);
        let _ = decode::<StampedImage>(m.data);
        let _ = decode::<ImageResult>(m.data);
    });
    let _ = report.is_complete();
    let _ = report.readable_extent();
    let _ = report.header("fuzz");
});
