//! The default arrangement: the volume's information and the library over the histograms on the
//! left, the viewport in the centre, the editors as tabs filling the right column (so the 2D
//! editor has the column's full height).

use egui_tiles::{Container, Linear, LinearDir, Tiles, Tree};

use super::pane::Pane;
use crate::gui::editors::Tab;

/// Width shares of the left, centre and right columns.
const COLUMN_SHARES: [f32; 3] = [0.9, 2.0, 1.5];
/// Height shares of the left column's two groups.
const LEFT_SHARES: [f32; 2] = [1.0, 1.3];

/// The default tree.
pub(super) fn tree() -> Tree<Pane> {
    let mut tiles = Tiles::default();
    let tabs = |tiles: &mut Tiles<Pane>, panes: &[Pane]| {
        let ids = panes.iter().map(|&p| tiles.insert_pane(p)).collect();
        tiles.insert_tab_tile(ids)
    };
    let info = tabs(
        &mut tiles,
        &[Pane::Volume, Pane::Library, Pane::Channels, Pane::Labels],
    );
    let histograms = tabs(&mut tiles, &[Pane::Histograms]);
    let viewport = tabs(&mut tiles, &[Pane::Viewport]);
    let editors: Vec<Pane> = Tab::ALL.iter().map(|&t| Pane::Editor(t)).collect();
    let editors = tabs(&mut tiles, &editors);

    let mut left = Linear::new(LinearDir::Vertical, vec![info, histograms]);
    left.shares.set_share(info, LEFT_SHARES[0]);
    left.shares.set_share(histograms, LEFT_SHARES[1]);
    let left = tiles.insert_container(Container::Linear(left));

    let columns = [left, viewport, editors];
    let mut root = Linear::new(LinearDir::Horizontal, columns.to_vec());
    for (id, share) in columns.into_iter().zip(COLUMN_SHARES) {
        root.shares.set_share(id, share);
    }
    let root = tiles.insert_container(Container::Linear(root));
    Tree::new(egui::Id::unique("voltf-dock"), root, tiles)
}
