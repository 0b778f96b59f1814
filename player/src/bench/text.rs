//! `w!`, the line writer of the benchmarks' text and markdown renderings (as `wbc`'s CLI
//! has its own).

/// Appends a line to a `String`: `w!(o)` an empty one, `w!(o, "fmt", args…)` a formatted one.
macro_rules! w {
    ($o:expr) => {
        $o.push('\n')
    };
    ($o:expr, $($t:tt)*) => {{
        use std::fmt::Write as _;
        let _ = writeln!($o, $($t)*);
    }};
}
