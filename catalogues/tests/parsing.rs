//! The readers against the files' own definitions, on unchanged excerpts (fixtures/README.md).
//! Expected values are read off the excerpt text by hand.

use catalogues::{CatalogueError, Flux, Format, ReadOptions, Source, parse};

const RFC: &str = include_str!("fixtures/rfc_excerpt.key");
const VLBA: &str = include_str!("fixtures/vlba_excerpt.txt");

fn hms(h: f64, m: f64, s: f64) -> f64 {
    (h + m / 60.0 + s / 3600.0) * 15f64.to_radians()
}
fn dms(sign: f64, d: f64, m: f64, s: f64) -> f64 {
    sign * (d + m / 60.0 + s / 3600.0).to_radians()
}
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}
fn band(s: &Source, ghz: f64) -> Option<&catalogues::BandFluxes> {
    s.bands.iter().find(|b| close(b.frequency_hz, ghz * 1e9))
}

#[test]
fn rfc_excerpt_positions_fluxes_and_upper_limits() {
    let cat = parse(RFC, "rfc_excerpt.key", None, &ReadOptions::default()).unwrap();
    let names: Vec<&str> = cat.sources.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "J0000+0816",
            "J0000-3221",
            "J0001+6051",
            "J0001+1914",
            "J0002+6058"
        ]
    );
    assert!(cat.skipped.is_empty());

    let s = &cat.sources[0];
    assert_eq!(s.aliases, ["2357+080"]);
    assert!(close(s.ra_rad, hms(0.0, 0.0, 7.031143)));
    assert!(close(s.dec_rad, dms(1.0, 8.0, 16.0, 45.05178)));
    assert_eq!(s.ra_error_mas, Some(0.46));
    assert_eq!(s.dec_error_mas, Some(0.85));
    // FLUX= 8.4, 0.020, -0.014: X only, the unresolved flux an upper limit of 14 mJy.
    assert_eq!(s.bands.len(), 1);
    let x = band(s, 8.4).unwrap();
    assert_eq!(x.points[0].baseline_m, 0.0);
    assert_eq!(x.points[0].flux, Flux::Measured(0.020));
    assert_eq!(x.points[1].baseline_m, 8_000e3);
    assert_eq!(x.points[1].flux, Flux::UpperLimit(0.014));
    assert!(band(s, 2.2).is_none(), "no S band");

    // A negative declination keeps its sign on every field.
    let s = &cat.sources[1];
    assert!(close(s.dec_rad, dms(-1.0, 32.0, 21.0, 1.23370)));
    assert_eq!(band(s, 2.2).unwrap().points[1].flux, Flux::Measured(0.363));

    let s = &cat.sources[2];
    assert_eq!(s.bands.len(), 3);
    assert_eq!(band(s, 22.2).unwrap().points[0].flux, Flux::Measured(0.095));

    let s = &cat.sources[3];
    assert_eq!(
        band(s, 22.2).unwrap().points[1].flux,
        Flux::UpperLimit(0.327)
    );
    // K band only: neither S nor X.
    let s = &cat.sources[4];
    assert_eq!(s.bands.len(), 1);
    assert!(band(s, 8.4).is_none());
}

#[test]
fn rfc_unresolved_baseline_is_configurable() {
    let options = ReadOptions {
        rfc_unresolved_baseline_m: 6_000e3,
        ..ReadOptions::default()
    };
    let cat = parse(RFC, "x", Some(Format::Rfc), &options).unwrap();
    assert_eq!(cat.sources[1].bands[1].points[1].baseline_m, 6_000e3);
}

#[test]
fn vlba_excerpt_short_long_baselines_missing_and_limits() {
    let cat = parse(VLBA, "vlba_excerpt.txt", None, &ReadOptions::default()).unwrap();
    let names: Vec<&str> = cat.sources.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "J0000-3221",
            "J0000+0307",
            "J0000+3918",
            "J0001+1914",
            "J0000+030B"
        ]
    );
    let s = &cat.sources[0];
    assert_eq!(s.aliases, ["2357-326", "J000020.3-322101"]);
    assert!(close(s.ra_rad, hms(0.0, 0.0, 20.39997606)));
    assert!(close(s.dec_rad, dms(-1.0, 32.0, 21.0, 1.2337415)));
    assert_eq!(s.ra_error_mas, Some(0.12));
    // S: Sh 0.569 at 400 km, Lg 0.428 at 5000 km; C is `-- --`: absent; X at 8.6 GHz.
    let sb = band(s, 2.2).unwrap();
    assert_eq!(sb.points[0].baseline_m, 400e3);
    assert_eq!(sb.points[0].flux, Flux::Measured(0.569));
    assert_eq!(sb.points[1].baseline_m, 5_000e3);
    assert_eq!(sb.points[1].flux, Flux::Measured(0.428));
    assert!(band(s, 4.8).is_none());
    assert_eq!(band(s, 8.6).unwrap().points[1].flux, Flux::Measured(0.138));
    assert_eq!(s.bands.len(), 2);
    // J0000+3918 has no ICRF3 name: the dashes are not a name.
    assert_eq!(cat.sources[2].aliases, ["2358+390"]);
    // K band: Sh 0.220, Lg <0.327.
    let k = band(&cat.sources[3], 23.0).unwrap();
    assert_eq!(k.points[0].flux, Flux::Measured(0.220));
    assert_eq!(k.points[1].flux, Flux::UpperLimit(0.327));
    // S band: Sh 0.035, Lg `--`: one point only.
    let sb = band(&cat.sources[4], 2.2).unwrap();
    assert_eq!(sb.points.len(), 1);
    assert_eq!(sb.points[0].baseline_m, 400e3);
}

fn line_error(e: CatalogueError) -> (usize, String) {
    match e {
        CatalogueError::Line { line, message, .. } => (line, message),
        other => panic!("expected a line error, got {other}"),
    }
}

#[test]
fn a_bad_rfc_value_names_its_line() {
    let text = "source= 'A', 'J0000+0000'\n  RA= 00:00:00.0 DEC= +00:00:00.0 /\nsource= 'B', 'J0100+0000'\n  RA= 25:00:00.0 DEC= +00:00:00.0 /\n";
    let e = parse(text, "t.key", Some(Format::Rfc), &ReadOptions::default()).unwrap_err();
    assert!(e.to_string().starts_with("t.key, line 4:"), "{e}");
    let (line, message) = line_error(e);
    assert_eq!(line, 4);
    assert!(message.contains("25:00:00.0"), "{message}");
}

#[test]
fn rfc_flux_must_be_triples() {
    let text = "source= 'A'\n RA= 00:00:00 DEC= +01:00:00\n FLUX= 8.4, 0.1 /\n";
    let (line, message) =
        line_error(parse(text, "t", Some(Format::Rfc), &ReadOptions::default()).unwrap_err());
    assert_eq!(line, 3);
    assert!(message.contains("triples"), "{message}");
}

#[test]
fn a_truncated_rfc_file_is_an_error_or_a_skipped_record() {
    // The excerpt cut in the middle of its third record (J0001+6051).
    let cut: String = RFC.lines().take(32).collect::<Vec<_>>().join("\n");
    assert!(cut.ends_with("CALCODE='V'"), "{cut}");
    let (line, message) =
        line_error(parse(&cut, "cut.key", None, &ReadOptions::default()).unwrap_err());
    assert_eq!(line, 31, "the record starts on line 31");
    assert!(message.contains("not closed"), "{message}");

    let skip = ReadOptions {
        skip_bad_lines: true,
        ..ReadOptions::default()
    };
    let cat = parse(&cut, "cut.key", None, &skip).unwrap();
    assert_eq!(cat.sources.len(), 2);
    assert_eq!(cat.skipped.len(), 1);
    assert_eq!(cat.skipped[0].line, 31);

    // A record cut before the next one starts: the cut record is reported, the next one read.
    let mut lines: Vec<&str> = RFC.lines().collect();
    lines.remove(29); // the REMARKS ... / line of J0000-3221
    let joined = lines.join("\n");
    let (line, message) =
        line_error(parse(&joined, "t", None, &ReadOptions::default()).unwrap_err());
    assert_eq!(line, 27);
    assert!(message.contains("no closing"), "{message}");
    let cat = parse(&joined, "t", None, &skip).unwrap();
    assert_eq!(cat.sources.len(), 4);
    assert_eq!(cat.skipped.len(), 1);
}

#[test]
fn rfc_unterminated_quote_names_its_line() {
    let text = "source= 'A\n RA= 00:00:00 DEC= +01:00:00 /\n";
    let (line, message) =
        line_error(parse(text, "t", Some(Format::Rfc), &ReadOptions::default()).unwrap_err());
    assert_eq!(line, 1);
    assert!(message.contains("unterminated"), "{message}");
}

#[test]
fn a_truncated_vlba_line_is_an_error_or_skipped() {
    let mut lines: Vec<String> = VLBA.lines().map(String::from).collect();
    lines[18] = lines[18][..60].to_string(); // line 19: J0000+3918 cut after its RA
    let text = lines.join("\n");
    let (line, message) =
        line_error(parse(&text, "v.txt", None, &ReadOptions::default()).unwrap_err());
    assert_eq!(line, 19);
    assert!(message.contains("expected 20 fields"), "{message}");
    let cat = parse(
        &text,
        "v.txt",
        None,
        &ReadOptions {
            skip_bad_lines: true,
            ..ReadOptions::default()
        },
    )
    .unwrap();
    assert_eq!(cat.sources.len(), 4);
    assert_eq!(cat.skipped.len(), 1);

    lines[18] = VLBA.lines().nth(18).unwrap().replace("0.094", "0.0x4");
    let (line, message) =
        line_error(parse(&lines.join("\n"), "v.txt", None, &ReadOptions::default()).unwrap_err());
    assert_eq!(line, 19);
    assert!(message.contains("X Sh \"0.0x4\""), "{message}");
}

#[test]
fn csv_through_a_column_mapping() {
    let text = "j2000,ra_deg,dec_deg,X_tot,X_unres,S_tot,S_unres\nJ1,10.0,-5.5,0.2,-0.05,,\nJ2,20.0,45.0,0.3,0.1,0.5,<0.2\nJ3,x,1,,,,\n";
    let map = catalogues::csv::ColumnMap::parse(
        "name=j2000;ra=ra_deg;dec=dec_deg;8.4GHz=X_tot@0km,X_unres@8000km;2.3GHz=S_tot@0km,S_unres@8000km",
    )
    .unwrap();
    let (line, _) = line_error(
        parse(
            text,
            "c.csv",
            Some(Format::Csv(map.clone())),
            &ReadOptions::default(),
        )
        .unwrap_err(),
    );
    assert_eq!(line, 4);
    let text = &text[..text.find("J3").unwrap()];
    let cat = parse(
        text,
        "c.csv",
        Some(Format::Csv(map)),
        &ReadOptions::default(),
    )
    .unwrap();
    assert_eq!(cat.sources.len(), 2);
    let a = &cat.sources[0];
    assert!(close(a.dec_rad, (-5.5f64).to_radians()));
    assert_eq!(a.bands.len(), 1);
    assert_eq!(a.bands[0].points[1].flux, Flux::UpperLimit(0.05));
    let b = &cat.sources[1];
    assert_eq!(b.bands[1].points[1].flux, Flux::UpperLimit(0.2));
    assert_eq!(b.bands[1].points[1].baseline_m, 8_000e3);
}

#[test]
fn the_built_in_catalogue_reads_whole() {
    let cat = parse(
        catalogues::RFC_2015A,
        catalogues::RFC_2015A_NAME,
        None,
        &ReadOptions::default(),
    )
    .unwrap();
    // Its header: "Number of objects: 9120"; counted in the file: X band for 7,892 sources,
    // S band for 4,299.
    assert_eq!(cat.sources.len(), 9120);
    let with = |lo: f64, hi: f64| {
        cat.sources
            .iter()
            .filter(|s| s.band_in(lo..=hi).is_some())
            .count()
    };
    assert_eq!(with(8.3e9, 8.5e9), 7892);
    assert_eq!(with(2.1e9, 2.3e9), 4299);
}
