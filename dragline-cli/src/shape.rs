//! How a compiled model is laid out for drawing: which points a link joins, where each loop
//! closes, and the model's description. The one place `report` and `view` read the compiled
//! model's layout, so a change of that layout is made here once.

use dragline::Model;

/// A link of a drawing: from each point to the point its definition starts from
/// (`point B = A + ...` gives `(A, B)`), as indices `(parent, child)`.
pub fn construction_links(model: &Model) -> Vec<(usize, usize)> {
    model.compiled().model.points.iter().enumerate().filter_map(|(i, p)| p.parent.map(|j| (j, i))).collect()
}

/// For each loop, the first points of its two sides (`loop l: E1 + v == F1` gives `(E1, F1)`):
/// the link that closes the loop in a drawing.
pub fn loop_links(model: &Model) -> Vec<(usize, usize)> {
    model.compiled().model.loop_links.clone()
}

/// The model's description (`mechanism NAME "..."`), empty without one.
pub fn description(model: &Model) -> String {
    model.compiled().model.description.clone().unwrap_or_default()
}
