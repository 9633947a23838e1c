//! The workbench's tiles: every part of the window below the toolbar is a [`Pane`] in an
//! `egui_tiles` tree the user rearranges by dragging tabs and resizes by dragging the gaps.
//! The tree is saved in the session; a saved tree that lacks a pane (or holds one twice) is
//! replaced by the default layout.
//!
//! `egui_tiles` (rerun's) rather than `egui_dock`: nested horizontal/vertical splits, grids and
//! tabs in one serialisable tree, with drag-and-drop between any of them, and the pane drawing
//! left to one trait — the workbench keeps its state, the tree only the arrangement.

mod behavior;
mod default_layout;
mod pane;

use egui_tiles::{Tile, Tree};
use serde::{Deserialize, Serialize};

use behavior::TilesBehavior;
pub use pane::{Pane, PaneBackgrounds, PaneHost};

/// The arrangement of the panes.
#[derive(Clone, PartialEq, Serialize, Deserialize)]
pub struct Dock {
    /// The tiles.
    pub tree: Tree<Pane>,
}

impl std::fmt::Debug for Dock {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Dock")
            .field("panes", &self.panes().collect::<Vec<_>>())
            .finish()
    }
}

impl Default for Dock {
    fn default() -> Self {
        Self {
            tree: default_layout::tree(),
        }
    }
}

impl Dock {
    /// A dock holding only `panes`, as tabs (for hosts that show a subset, such as tests).
    pub fn tabs(panes: &[Pane]) -> Self {
        Self {
            tree: Tree::new_tabs(egui::Id::unique("voltf-dock"), panes.to_vec()),
        }
    }

    /// Draws the tiles in `ui`, each pane through `host`.
    pub fn ui<H: PaneHost>(&mut self, ui: &mut egui::Ui, host: &mut H) {
        let mut behavior = TilesBehavior { host };
        self.tree.ui(&mut behavior, ui);
    }

    /// The panes in the tree.
    pub fn panes(&self) -> impl Iterator<Item = Pane> + '_ {
        self.tree.tiles.tiles().filter_map(|tile| match tile {
            Tile::Pane(pane) => Some(*pane),
            Tile::Container(_) => None,
        })
    }

    /// Whether every pane is in the tree exactly once (a saved layout from another version may
    /// not be).
    pub fn is_complete(&self) -> bool {
        let panes: Vec<Pane> = self.panes().collect();
        panes.len() == Pane::ALL.len() && Pane::ALL.iter().all(|p| panes.contains(p))
    }

    /// Brings `pane` to the front of its tab group.
    pub fn show(&mut self, pane: Pane) {
        self.tree
            .make_active(|_, tile| matches!(tile, Tile::Pane(p) if *p == pane));
    }

    /// Whether `pane` is drawn (the active tab of its group).
    pub fn is_shown(&self, pane: Pane) -> bool {
        self.tree
            .active_tiles()
            .into_iter()
            .any(|id| matches!(self.tree.tiles.get(id), Some(Tile::Pane(p)) if *p == pane))
    }

    /// Where `pane` was last drawn, if it was.
    pub fn rect(&self, pane: Pane) -> Option<egui::Rect> {
        let id = self.tree.tiles.find_pane(&pane)?;
        self.tree.tiles.rect(id)
    }
}
