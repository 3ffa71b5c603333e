//! The leaderboard's web page from a written `leaderboard.json`, for Python
//! (`throwlab_eval::leaderboard::html`; `throwlab leaderboard --render-from`).

use pyo3::prelude::*;
use throwlab_eval::leaderboard::Leaderboard;

use crate::sweep::leaderboard_error;

/// Writes `out/index.html` from the leaderboard.json at `json` and the figures/ beside it
/// (`throwlab leaderboard --render-from JSON --out OUT`). Raises ThrowlabError naming the
/// file when it cannot be read, is not a leaderboard, or `out` cannot be written.
#[pyfunction]
pub fn render_leaderboard_html(
    py: Python<'_>,
    json: std::path::PathBuf,
    out: std::path::PathBuf,
) -> PyResult<()> {
    py.detach(|| Leaderboard::render_from(&json, &out).map(|_| ()))
        .map_err(|e| leaderboard_error(py, &e))
}
