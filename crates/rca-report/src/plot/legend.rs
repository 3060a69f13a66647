//! Where the legend goes: the corner of the plot with the fewest data points under it.

use plotters::chart::SeriesLabelPosition;

/// The corner (of upper-right, upper-left, lower-right, lower-left, in that order of
/// preference) whose box of 40 % of the width and `frac_h` of the height holds the fewest
/// of `points`, given the axis ranges.
pub(crate) fn best_corner(
    points: impl Iterator<Item = (f64, f64)> + Clone,
    x: (f64, f64),
    y: (f64, f64),
    frac_h: f64,
) -> SeriesLabelPosition {
    let corners = [
        (true, true, SeriesLabelPosition::UpperRight),
        (false, true, SeriesLabelPosition::UpperLeft),
        (true, false, SeriesLabelPosition::LowerRight),
        (false, false, SeriesLabelPosition::LowerLeft),
    ];
    let (w, h) = (x.1 - x.0, y.1 - y.0);
    let count = |right: bool, upper: bool| {
        points
            .clone()
            .filter(|&(px, py)| {
                let fx = (px - x.0) / w;
                let fy = (py - y.0) / h;
                let in_x = if right { fx >= 0.6 } else { fx <= 0.4 };
                let in_y = if upper {
                    fy >= 1.0 - frac_h
                } else {
                    fy <= frac_h
                };
                in_x && in_y
            })
            .count()
    };
    corners
        .into_iter()
        .min_by_key(|(r, u, _)| count(*r, *u))
        .map(|(_, _, p)| p)
        .unwrap_or(SeriesLabelPosition::UpperRight)
}
