//! The committed raw results are held to what the suites compute (`report::committed`), and the
//! figures read them through checked columns (`report::Table`): a stale row, a bad cell or a missing
//! column is reported, naming the file, the line and the column.

use dewsph::report::committed::check_or_refresh;
use dewsph::report::{Columns, Table};

fn dir() -> tempfile::TempDir {
    tempfile::tempdir_in(env!("CARGO_TARGET_TMPDIR")).unwrap()
}

#[test]
fn a_changed_number_makes_a_committed_report_stale_and_a_wall_clock_column_does_not() {
    if dewsph::report::committed::refreshing() {
        return; // the refresh writes instead of comparing
    }
    let d = dir();
    let path = d.path().join("r.csv");
    std::fs::write(&path, "case,error,wall_s\na,1.0,3.0\n").unwrap();
    assert!(check_or_refresh(&path, b"case,error,wall_s\na,1.0,7.0\n").is_ok());
    // Within the stated relative tolerance (1e-9): a last-place difference.
    assert!(check_or_refresh(&path, b"case,error,wall_s\na,1.0000000000001,7.0\n").is_ok());
    // The stated tolerance, relative 1e-9: 5e-10 passes, 2e-9 does not.
    assert!(check_or_refresh(&path, b"case,error,wall_s\na,1.0000000005,3.0\n").is_ok());
    assert!(check_or_refresh(&path, b"case,error,wall_s\na,1.000000002,3.0\n").is_err());
    // A 1e-6 change is not.
    let err = check_or_refresh(&path, b"case,error,wall_s\na,1.000001,3.0\n").unwrap_err();
    assert!(err.contains("line 2: column `error`"), "{err}");
    assert!(err.contains(".ci/refresh-reports"), "{err}");
    assert!(check_or_refresh(&path, b"case,error,wall_s\nb,1.0,3.0\n").is_err());
    assert!(check_or_refresh(&path, b"case,error\na,1.0\n").is_err());
    assert!(check_or_refresh(&path, b"case,error,wall_s\na,1.0,3.0\na,2.0,3.0\n").is_err());
    assert!(check_or_refresh(&d.path().join("missing.csv"), b"case\n").is_err());
}

#[test]
fn a_bad_cell_or_a_missing_column_is_an_error_naming_the_file_line_and_column() {
    let d = dir();
    let path = d.path().join("t.csv");
    std::fs::write(&path, "case,n,error_l2\nsine,8,0.1\nsine,16,oops\n").unwrap();
    let cols = Columns {
        text: &["case"],
        numbers: &["n", "error_l2"],
    };
    let err = Table::read(&path, cols).unwrap_err().0;
    assert!(
        err.contains("t.csv: line 3: column `error_l2`: `oops` is not a number"),
        "{err}"
    );
    let missing = Columns {
        text: &["scheme"],
        numbers: &[],
    };
    let err = Table::read(&path, missing).unwrap_err().0;
    assert!(err.contains("no column `scheme`"), "{err}");
    // An empty cell is an absent value, read as NaN.
    std::fs::write(&path, "case,n,error_l2\nsine,8,\n").unwrap();
    let t = Table::read(&path, cols).unwrap().unwrap();
    assert!(t.num(&t.rows[0], "error_l2").is_nan());
    assert_eq!(t.num(&t.rows[0], "n"), 8.0);
    assert!(
        Table::read(&d.path().join("absent.csv"), cols)
            .unwrap()
            .is_none()
    );
}

/// Every committed report is read by `dewsph report` without an error (no stale column layout).
#[test]
fn the_committed_reports_are_readable_by_the_figures() {
    let out = dir();
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("reports");
    // Draw into a copy, so that the committed figures are not touched.
    copy_csv(&src, out.path());
    dewsph::report::build_all(out.path()).unwrap_or_else(|e| panic!("{e}"));
}

fn copy_csv(from: &std::path::Path, to: &std::path::Path) {
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let dest = to.join(p.file_name().unwrap());
        if p.is_dir() {
            std::fs::create_dir_all(&dest).unwrap();
            copy_csv(&p, &dest);
        } else if p.extension().is_some_and(|x| x == "csv") {
            std::fs::copy(&p, &dest).unwrap();
        }
    }
}
